//! Independent damping estimates read directly off the measured FRF near each identified mode,
//! to cross-check the LSCF/LSFD values: the half-power bandwidth
//! ([`half_power_damping`](crate::excite::half_power_damping)) and the real-part extrema of
//! paper 000, Eqs. 4–5.
//!
//! **Paper 000, Eq. 5** (`000_7d9a046e8a6ed4fa.txt`, §4): `ξ_i = (ω_ir − ω_il)/(2ω_i)` with
//! `ω_il`, `ω_ir` the two extrema of the real part of the receptance around mode `i` and `ω_i`
//! its natural frequency (the extracted text prints the difference the other way round; with
//! `ω_il < ω_ir` only this order gives a positive ratio). For a single-DOF receptance
//! `Re H ∝ (1 − r²)/((1 − r²)² + 4ζ²r²)`, whose extrema are exactly at `r² = 1 ∓ 2ζ`, so Eq. 5
//! reads `(√(1+2ζ) − √(1−2ζ))/2 = ζ(1 + ζ²/2 + …)`: +0.02 % at ζ = 2 %.
//! **Eq. 4**: `k_i = 1/(2 A_i ξ_i)`, the dynamic stiffness from the peak amplitude `A_i` of the
//! receptance (for a single DOF, `|H|_max = 1/(2ζk√(1−ζ²))`).
//!
//! Both are applied to the receptance (velocity and acceleration FRFs are divided by `iω`,
//! `−ω²` first), rotated by the phase of the mode's identified residue so that the mode looks
//! like a real mode with a positive modal constant (for such a mode the rotation is 1 and the
//! method is the paper's exactly; for a negative modal constant it swaps the extrema back).
//! They assume a mode well separated from its neighbours: close modes make them disagree, and
//! the report says so.

use super::lscf::BandFrf;
use crate::excite::half_power_damping;
use num_complex::Complex64;
use serde::Serialize;

/// The real-part-extrema estimate of paper 000, Eqs. 4–5.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RealPartExtrema {
    /// Frequency of the extremum below resonance, `ω_il/2π` \[Hz\].
    pub lower_hz: f64,
    /// Frequency of the extremum above resonance, `ω_ir/2π` \[Hz\].
    pub upper_hz: f64,
    /// Damping ratio by Eq. 5.
    pub damping_ratio: f64,
    /// Dynamic stiffness by Eq. 4, `1/(2 A ξ)` (SI, inverse of the receptance unit).
    pub dynamic_stiffness: f64,
}

/// The damping cross-check of one mode.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DampingCheck {
    /// The channel used (`input→output`), the one where the mode is most visible.
    pub channel: String,
    /// Half-power (−3 dB) damping ratio and its peak frequency \[Hz\], if the peak and both
    /// crossings lie in the mode's window.
    pub half_power: Option<(f64, f64)>,
    /// Paper 000 Eqs. 4–5, if both extrema lie inside the mode's window.
    pub real_part: Option<RealPartExtrema>,
    /// Either estimate differs from the identified damping by more than the tolerance.
    pub disagrees: bool,
}

/// Vertex of the parabola through `(x[i−1..=i+1], y[...])`: the interpolated abscissa.
fn parabolic_vertex(x: &[f64], y: &[f64], i: usize) -> f64 {
    let (x0, x1, x2) = (x[i - 1], x[i], x[i + 1]);
    let (y0, y1, y2) = (y[i - 1], y[i], y[i + 1]);
    let d01 = (y1 - y0) / (x1 - x0);
    let d12 = (y2 - y1) / (x2 - x1);
    let a = (d12 - d01) / (x2 - x0);
    if a == 0.0 {
        return x1;
    }
    let v = 0.5 * (x0 + x1) - d01 / (2.0 * a);
    if v.is_finite() && v >= x0 && v <= x2 {
        v
    } else {
        x1
    }
}

/// Paper 000 Eqs. 4–5 on the receptance `h` at `f` (one mode's window), natural frequency
/// `f_n` \[Hz\]. `None` if an extremum is on the window's edge.
pub(crate) fn real_part_extrema(f: &[f64], h: &[Complex64], f_n: f64) -> Option<RealPartExtrema> {
    let n = f.len();
    if n < 5 || f_n <= f[0] || f_n >= f[n - 1] {
        return None;
    }
    let re: Vec<f64> = h.iter().map(|z| z.re).collect();
    let split = f.iter().position(|&x| x >= f_n)?;
    let i_max = (0..split).max_by(|&a, &b| re[a].total_cmp(&re[b]))?;
    let i_min = (split..n).min_by(|&a, &b| re[a].total_cmp(&re[b]))?;
    if i_max == 0 || i_min == n - 1 || re[i_max] <= 0.0 || re[i_min] >= 0.0 {
        return None;
    }
    let lower = parabolic_vertex(f, &re, i_max);
    let upper = parabolic_vertex(f, &re, i_min);
    // paper 000, Eq. 5: ξ = (ω_r − ω_l)/(2 ω_n)
    let zeta = (upper - lower) / (2.0 * f_n);
    let peak = h.iter().map(|z| z.norm()).fold(0.0, f64::max);
    // paper 000, Eq. 4: k = 1/(2 A ξ)
    let k = 1.0 / (2.0 * peak * zeta);
    (zeta > 0.0 && k.is_finite()).then_some(RealPartExtrema {
        lower_hz: lower,
        upper_hz: upper,
        damping_ratio: zeta,
        dynamic_stiffness: k,
    })
}

/// Cross-check one mode (natural frequency `f_n` \[Hz\], identified damping `zeta`, residue
/// `residue` in channel `frf`) on the lines of `frf` within `window` \[Hz\].
pub(crate) fn check(
    frf: &BandFrf,
    channel: String,
    f_n: f64,
    zeta: f64,
    residue: Complex64,
    window: (f64, f64),
    tol: f64,
) -> DampingCheck {
    let tau = std::f64::consts::TAU;
    // rotate so the mode term is A'/(iω − s) with i·A' real positive (a real mode, c > 0)
    let u = if residue.norm() > 0.0 {
        Complex64::i() * residue / residue.norm()
    } else {
        Complex64::new(1.0, 0.0)
    };
    let (mut f, mut h) = (Vec::new(), Vec::new());
    for (&om, &z) in frf.omega.iter().zip(&frf.h) {
        let fh = om / tau;
        if fh >= window.0 && fh <= window.1 {
            f.push(fh);
            h.push(z / Complex64::new(0.0, om).powi(i32::from(frf.order)) / u);
        }
    }
    let half_power = half_power_damping(&f, &h).map(|(fp, z)| (z, fp));
    let real_part = real_part_extrema(&f, &h, f_n);
    let off = |z: f64| (z / zeta - 1.0).abs() > tol;
    let disagrees =
        half_power.is_some_and(|(z, _)| off(z)) || real_part.is_some_and(|r| off(r.damping_ratio));
    DampingCheck {
        channel,
        half_power,
        real_part,
        disagrees,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::excite::Sdof;

    /// On an exact single-DOF receptance (lines every B/40), Eq. 5 gives
    /// `(√(1+2ζ) − √(1−2ζ))/2` (extrema at `r² = 1 ∓ 2ζ`, derived in the module doc) up to
    /// the parabolic interpolation, and Eq. 4
    /// gives `k·√(1−ζ²)` (peak `1/(2ζk√(1−ζ²))`) up to the line spacing.
    #[test]
    fn eq5_on_an_exact_receptance() {
        for zeta in [0.01f64, 0.02, 0.05] {
            let k = 4.0e6;
            let s = Sdof::new(2.5, k, zeta).unwrap();
            let fnat = s.natural_frequency_hz();
            let df = 2.0 * zeta * fnat / 40.0; // B/40
            let f: Vec<f64> = (0..400)
                .map(|i| fnat * (1.0 - 5.0 * zeta) + i as f64 * df)
                .collect();
            let h: Vec<Complex64> = f.iter().map(|&x| s.receptance(x)).collect();
            let r = real_part_extrema(&f, &h, fnat).unwrap();
            let exact = ((1.0 + 2.0 * zeta).sqrt() - (1.0 - 2.0 * zeta).sqrt()) / 2.0;
            // the 3-point parabola misplaces the (asymmetric) extrema by a few % of a line:
            // measured 1.3e-3 on ζ at 1 % damping
            assert!(
                (r.damping_ratio / exact - 1.0).abs() < 2e-3,
                "ζ={zeta}: {r:?}"
            );
            assert!((r.lower_hz / (fnat * (1.0 - 2.0 * zeta).sqrt()) - 1.0).abs() < 1e-4);
            let k_eq4 = k * (1.0 - zeta * zeta).sqrt();
            assert!((r.dynamic_stiffness / k_eq4 - 1.0).abs() < 2e-3, "{r:?}");
        }
    }
}
