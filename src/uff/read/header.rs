//! The eleven header lines of a data set 58 (records 1–11): the ids, the function and its DOFs
//! (record 6), the data's layout (record 7) and the four axes (records 8–11).

use super::super::{AxisSpec, Dof, UffError};
use super::cursor::{is_delimiter, Cursor};
use super::fields::{cols, parse_i32, parse_int, parse_real, Ctx};

/// The header lines, records 1–11, each with its line number.
pub(super) fn lines(cur: &mut Cursor, ctx: &Ctx) -> Result<Vec<(String, usize)>, UffError> {
    let mut hdr: Vec<(String, usize)> = Vec::with_capacity(11);
    for r in 1..=11 {
        let (value, line) = match cur.next_line() {
            Some((l, n)) if !is_delimiter(l) => {
                hdr.push((String::from_utf8_lossy(l).into_owned(), n));
                continue;
            }
            Some((_, n)) => ("-1", n),
            None => ("end of file", cur.line),
        };
        return Err(ctx.err(
            r,
            line,
            &format!("record {r}"),
            value,
            "11 header records before the data",
        ));
    }
    Ok(hdr)
}

/// Record 6: the function and its response and reference DOFs.
pub(super) struct Record6 {
    /// Function type, function id, version, load case.
    pub(super) function: [i32; 4],
    pub(super) response_entity: String,
    pub(super) response: Dof,
    pub(super) reference_entity: String,
    pub(super) reference: Dof,
}

/// Record 6, fixed columns `I5,I10,I5,I10,1X,A10,I10,I4,1X,A10,I10,I4`; a line that does not
/// parse that way but holds ten blank-separated fields is read by fields.
pub(super) fn record6(ctx: &Ctx, l: &str, line: usize) -> Result<Record6, UffError> {
    let fixed = || -> Result<_, UffError> {
        let i = |a, b, f: &str| parse_i32(ctx, 6, line, f, &cols(l, a, b));
        let n = |a, b, f: &str| parse_int(ctx, 6, line, f, &cols(l, a, b));
        Ok(Record6 {
            function: [
                i(0, 5, "function type")?,
                i(5, 15, "function id")?,
                i(15, 20, "version")?,
                i(20, 30, "load case")?,
            ],
            response_entity: cols(l, 31, 41).trim().to_string(),
            response: Dof {
                node: n(41, 51, "response node")?,
                dir: i(51, 55, "response direction")?,
            },
            reference_entity: cols(l, 56, 66).trim().to_string(),
            reference: Dof {
                node: n(66, 76, "reference node")?,
                dir: i(76, 80, "reference direction")?,
            },
        })
    };
    let e = match fixed() {
        Ok(v) => return Ok(v),
        Err(e) => e,
    };
    let t: Vec<&str> = l.split_whitespace().collect();
    if t.len() != 10 {
        return Err(e);
    }
    let i = |k: usize, f: &str| parse_i32(ctx, 6, line, f, t[k]);
    let n = |k: usize, f: &str| parse_int(ctx, 6, line, f, t[k]);
    Ok(Record6 {
        function: [
            i(0, "function type")?,
            i(1, "function id")?,
            i(2, "version")?,
            i(3, "load case")?,
        ],
        response_entity: t[4].to_string(),
        response: Dof {
            node: n(5, "response node")?,
            dir: i(6, "response direction")?,
        },
        reference_entity: t[7].to_string(),
        reference: Dof {
            node: n(8, "reference node")?,
            dir: i(9, "reference direction")?,
        },
    })
}

/// Record 7: how the values are laid out.
pub(super) struct Record7 {
    /// 2, 4 (real single/double), 5, 6 (complex single/double).
    pub(super) ordinate_type: i32,
    pub(super) complex: bool,
    /// Double precision.
    pub(super) double: bool,
    /// Number of points.
    pub(super) num: usize,
    /// Even abscissa spacing (`x_min + k·dx`); uneven: an `x` per point.
    pub(super) even: bool,
    pub(super) x_min: f64,
    pub(super) dx: f64,
    pub(super) z_value: f64,
}

impl Record7 {
    /// Values per point: `y` (real or `re, im`), after `x` if the spacing is uneven.
    pub(super) fn per_point(&self) -> usize {
        usize::from(!self.even) + if self.complex { 2 } else { 1 }
    }
}

/// Record 7, read by fields: ordinate type, points, spacing, minimum, increment[, z value].
pub(super) fn record7(ctx: &Ctx, l: &str, line: usize) -> Result<Record7, UffError> {
    let t: Vec<&str> = l.split_whitespace().collect();
    let err = |field: &str, value: &str, expected: &str| ctx.err(7, line, field, value, expected);
    if t.len() < 5 {
        return Err(err(
            "record 7",
            l,
            "ordinate type, points, spacing, minimum, increment[, z value]",
        ));
    }
    let int = |k: usize, field: &str| parse_int(ctx, 7, line, field, t[k]);
    let real = |s: &str, field: &str| parse_real(ctx, 7, line, field, s);
    let ordinate_type = parse_i32(ctx, 7, line, "ordinate data type", t[0])?;
    let (complex, double) = match ordinate_type {
        2 => (false, false),
        4 => (false, true),
        5 => (true, false),
        6 => (true, true),
        _ => {
            return Err(err(
                "ordinate data type",
                t[0],
                "2, 4 (real single/double), 5 or 6 (complex single/double)",
            ))
        }
    };
    let num = usize::try_from(int(1, "number of points")?)
        .ok()
        .filter(|&n| n > 0 && n <= 100_000_000)
        .ok_or_else(|| err("number of points", t[1], "a count in 1..=100000000"))?;
    let even = match int(2, "abscissa spacing")? {
        1 => true,
        0 => false,
        _ => return Err(err("abscissa spacing", t[2], "1 (even) or 0 (uneven)")),
    };
    let x_min = real(t[3], "abscissa minimum")?;
    let dx = real(t[4], "abscissa increment")?;
    let z_value = match t.get(5) {
        Some(s) => real(s, "z-axis value")?,
        None => 0.0,
    };
    if even && dx <= 0.0 {
        return Err(err(
            "abscissa increment",
            t[4],
            "an increment > 0 for even spacing",
        ));
    }
    Ok(Record7 {
        ordinate_type,
        complex,
        double,
        num,
        even,
        x_min,
        dx,
        z_value,
    })
}

/// Records 8–11: `I10,3I5,2(1X,A20)`; the four integers are read by fields.
pub(super) fn axis(ctx: &Ctx, record: usize, l: &str, line: usize) -> Result<AxisSpec, UffError> {
    let head = cols(l, 0, 25);
    let t: Vec<&str> = head.split_whitespace().collect();
    let names = [
        "specific data type",
        "length exponent",
        "force exponent",
        "temperature exponent",
    ];
    let mut v = [0i32; 4];
    for (k, name) in names.iter().enumerate() {
        if let Some(s) = t.get(k) {
            v[k] = parse_i32(ctx, record, line, name, s)?;
        } else if k == 0 {
            return Err(ctx.err(record, line, names[0], l, "an integer in columns 1-10"));
        }
    }
    Ok(AxisSpec {
        data_type: v[0],
        length_exp: v[1],
        force_exp: v[2],
        temperature_exp: v[3],
        label: cols(l, 26, 46).trim().to_string(),
        units: cols(l, 47, 67).trim().to_string(),
    })
}
