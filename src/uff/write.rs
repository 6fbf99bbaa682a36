//! Writing data sets 58 (ASCII) and 58b (binary, little endian, IEEE double).

use super::{AxisSpec, Uff58Record};
use std::fmt::Write;

/// `v` in Fortran `Ew.d` style: `d` digits after the point, exponent with sign and at least two
/// digits, right-aligned in `w` characters (e.g. `E20.12`: `  -1.234567890123E+02`).
pub(crate) fn fortran_e(v: f64, w: usize, d: usize) -> String {
    let s = format!("{v:.d$E}");
    let (mant, exp) = s.split_once('E').expect("E format has an exponent");
    let e: i32 = exp.parse().expect("integer exponent");
    let sign = if e < 0 { '-' } else { '+' };
    format!("{:>w$}", format!("{mant}E{sign}{:02}", e.abs()))
}

/// The abscissa's step if it is even: every line at `x₀ + k·dx` to 1e-9 of `dx`, with `x₀` and
/// `dx` exact in six digits.
fn even_step(x: &[f64]) -> Option<f64> {
    if x.len() < 2 {
        return Some(1.0);
    }
    let dx = x[1] - x[0];
    if dx <= 0.0 {
        return None;
    }
    // record 7 holds the minimum and increment as E13.5: six digits, from which a reader
    // rebuilds every line, so the spacing is even only if they hold them exactly
    let exact = |v: f64| {
        fortran_e(v, 13, 5)
            .trim()
            .parse::<f64>()
            .is_ok_and(|w| (w - v).abs() <= 1e-12 * v.abs().max(dx))
    };
    (exact(x[0])
        && exact(dx)
        && x.iter()
            .enumerate()
            .all(|(k, &v)| (v - (x[0] + k as f64 * dx)).abs() <= 1e-9 * dx))
    .then_some(dx)
}

fn fit(s: &str, n: usize) -> String {
    let t: String = s.chars().take(n).collect();
    if t.is_empty() {
        "NONE".chars().take(n).collect()
    } else {
        t
    }
}

fn axis_line(out: &mut String, a: &AxisSpec) {
    let _ = writeln!(
        out,
        "{:>10}{:>5}{:>5}{:>5} {:<20} {:<20}",
        a.data_type,
        a.length_exp,
        a.force_exp,
        a.temperature_exp,
        fit(&a.label, 20),
        fit(&a.units, 20)
    );
}

/// The records as a universal file: each one a data set 58 (ASCII, values `E20.12`, four a
/// line) or, with `binary`, 58b (little-endian IEEE doubles). Complex records are written as
/// ordinate type 6 (complex double), real ones as 4 (real double), whatever `ordinate_type`
/// says; the abscissa as even (minimum and increment) if its steps are equal to 1e-9, else
/// with every `x`.
#[must_use]
pub fn uff58_bytes(records: &[Uff58Record], binary: bool) -> Vec<u8> {
    let mut out = Vec::new();
    for r in records {
        let n = r.x.len().min(r.y.len());
        let dx = even_step(&r.x[..n]);
        let mut vals = Vec::with_capacity(3 * n);
        for k in 0..n {
            if dx.is_none() {
                vals.push(r.x[k]);
            }
            vals.push(r.y[k].re);
            if r.complex {
                vals.push(r.y[k].im);
            }
        }
        let mut h = String::new();
        let _ = writeln!(h, "{:>6}", -1);
        if binary {
            let _ = writeln!(
                h,
                "{:>6}b{:>6}{:>6}{:>12}{:>12}{:>6}{:>6}{:>12}{:>12}",
                58,
                1,
                2,
                11,
                8 * vals.len(),
                0,
                0,
                0,
                0
            );
        } else {
            let _ = writeln!(h, "{:>6}", 58);
        }
        for id in &r.ids {
            let _ = writeln!(h, "{:<80}", fit(id, 80));
        }
        let _ = writeln!(
            h,
            "{:>5}{:>10}{:>5}{:>10} {:<10}{:>10}{:>4} {:<10}{:>10}{:>4}",
            r.function_type,
            r.function_id,
            r.version,
            r.load_case,
            fit(&r.response_entity, 10),
            r.response.node,
            r.response.dir,
            fit(&r.reference_entity, 10),
            r.reference.node,
            r.reference.dir
        );
        let x0 = r.x.first().copied().unwrap_or(0.0);
        let _ = writeln!(
            h,
            "{:>10}{:>10}{:>10}{}{}{}",
            if r.complex { 6 } else { 4 },
            n,
            i32::from(dx.is_some()),
            fortran_e(if dx.is_some() { x0 } else { 0.0 }, 13, 5),
            fortran_e(dx.unwrap_or(0.0), 13, 5),
            fortran_e(r.z_value, 13, 5)
        );
        for a in [&r.abscissa, &r.ordinate, &r.denominator, &r.z_axis] {
            axis_line(&mut h, a);
        }
        out.extend_from_slice(h.as_bytes());
        if binary {
            for v in &vals {
                out.extend_from_slice(&v.to_le_bytes());
            }
        } else {
            let mut d = String::new();
            for c in vals.chunks(4) {
                for v in c {
                    d.push_str(&fortran_e(*v, 20, 12));
                }
                d.push('\n');
            }
            out.extend_from_slice(d.as_bytes());
        }
        out.extend_from_slice(format!("{:>6}\n", -1).as_bytes());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fortran_exponent_has_sign_and_two_digits() {
        assert_eq!(fortran_e(-123.456, 20, 12), " -1.234560000000E+02");
        assert_eq!(fortran_e(0.0, 13, 5), "  0.00000E+00");
        assert_eq!(fortran_e(1.5e-120, 13, 5), " 1.50000E-120");
    }
}
