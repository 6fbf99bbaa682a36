//! Reading data sets 58 and 58b (see the module doc of [`super`] for the layout).

// UffError carries the file, data set, record, line, field, value and expectation (128 bytes);
// it is made once per failed read, so boxing it buys nothing
#![allow(clippy::result_large_err)]

use super::{AxisSpec, Dof, Uff58Record, UffError};
use num_complex::Complex64;
use std::path::Path;

/// Read every data set 58/58b of the universal file `path` (other data sets are skipped).
pub fn read_uff58(path: &Path) -> Result<Vec<Uff58Record>, UffError> {
    let bytes = std::fs::read(path).map_err(|e| UffError {
        file: path.to_path_buf(),
        dataset: 0,
        start_line: 0,
        record: 0,
        line: 0,
        field: "file".into(),
        value: e.to_string(),
        expected: "a readable universal file".into(),
    })?;
    parse_uff58(&bytes, path)
}

/// A cursor over the file's bytes that counts lines.
struct Cursor<'a> {
    bytes: &'a [u8],
    pos: usize,
    /// 1-based number of the line at `pos`.
    line: usize,
}

impl<'a> Cursor<'a> {
    /// The next line (without its `\n` or `\r\n`) and its number, or `None` at the end.
    fn next_line(&mut self) -> Option<(&'a [u8], usize)> {
        if self.pos >= self.bytes.len() {
            return None;
        }
        let rest = &self.bytes[self.pos..];
        let (len, adv) = match rest.iter().position(|&b| b == b'\n') {
            Some(k) => (k, k + 1),
            None => (rest.len(), rest.len()),
        };
        let mut l = &rest[..len];
        if l.last() == Some(&b'\r') {
            l = &l[..l.len() - 1];
        }
        self.pos += adv;
        let n = self.line;
        self.line += 1;
        Some((l, n))
    }

    /// Take `n` bytes (binary data), counting the newlines inside them.
    fn take(&mut self, n: usize) -> Option<&'a [u8]> {
        let end = self.pos.checked_add(n)?;
        let b = self.bytes.get(self.pos..end)?;
        self.line += b.iter().filter(|&&c| c == b'\n').count();
        self.pos = end;
        Some(b)
    }
}

fn is_delimiter(l: &[u8]) -> bool {
    String::from_utf8_lossy(l).trim() == "-1"
}

/// Context of one data set for error messages.
struct Ctx<'p> {
    file: &'p Path,
    dataset: usize,
    start_line: usize,
}

impl Ctx<'_> {
    fn err(
        &self,
        record: usize,
        line: usize,
        field: &str,
        value: &str,
        expected: &str,
    ) -> UffError {
        UffError {
            file: self.file.to_path_buf(),
            dataset: self.dataset,
            start_line: self.start_line,
            record,
            line,
            field: field.into(),
            value: value.chars().take(80).collect(),
            expected: expected.into(),
        }
    }
}

/// Columns `a..b` of a line (shorter lines give what they have), as text.
fn cols(l: &str, a: usize, b: usize) -> String {
    l.chars().skip(a).take(b.saturating_sub(a)).collect()
}

fn parse_int(ctx: &Ctx, record: usize, line: usize, field: &str, s: &str) -> Result<i64, UffError> {
    let t = s.trim();
    if t.is_empty() {
        return Ok(0);
    }
    t.parse::<i64>()
        .map_err(|_| ctx.err(record, line, field, t, "an integer"))
}

fn parse_i32(ctx: &Ctx, record: usize, line: usize, field: &str, s: &str) -> Result<i32, UffError> {
    let v = parse_int(ctx, record, line, field, s)?;
    i32::try_from(v).map_err(|_| ctx.err(record, line, field, s.trim(), "a 32-bit integer"))
}

fn parse_real(
    ctx: &Ctx,
    record: usize,
    line: usize,
    field: &str,
    s: &str,
) -> Result<f64, UffError> {
    let t = s.trim();
    let v: f64 = t
        .replace(['D', 'd'], "E")
        .parse()
        .map_err(|_| ctx.err(record, line, field, t, "a real number"))?;
    if !v.is_finite() {
        return Err(ctx.err(record, line, field, t, "a finite number"));
    }
    Ok(v)
}

/// A blank-separated token split where a sign follows a digit or a point: fixed-width Fortran
/// fields with no blank between them (`1.23456E-100-2.5E+00`: a three-digit exponent fills the
/// width of `E13.5`).
fn split_glued(tok: &str) -> Vec<&str> {
    let b = tok.as_bytes();
    let mut out = Vec::new();
    let mut start = 0;
    for k in 1..b.len() {
        if (b[k] == b'-' || b[k] == b'+') && (b[k - 1].is_ascii_digit() || b[k - 1] == b'.') {
            out.push(&tok[start..k]);
            start = k;
        }
    }
    out.push(&tok[start..]);
    out
}

/// Record 6, fixed columns `I5,I10,I5,I10,1X,A10,I10,I4,1X,A10,I10,I4`; a line that does not
/// parse that way but holds ten blank-separated fields is read by fields.
#[allow(clippy::type_complexity)]
fn record6(
    ctx: &Ctx,
    l: &str,
    line: usize,
) -> Result<([i32; 4], String, Dof, String, Dof), UffError> {
    let fixed = || -> Result<_, UffError> {
        let i = |a, b, f: &str| parse_i32(ctx, 6, line, f, &cols(l, a, b));
        let n = |a, b, f: &str| parse_int(ctx, 6, line, f, &cols(l, a, b));
        Ok((
            [
                i(0, 5, "function type")?,
                i(5, 15, "function id")?,
                i(15, 20, "version")?,
                i(20, 30, "load case")?,
            ],
            cols(l, 31, 41).trim().to_string(),
            Dof {
                node: n(41, 51, "response node")?,
                dir: i(51, 55, "response direction")?,
            },
            cols(l, 56, 66).trim().to_string(),
            Dof {
                node: n(66, 76, "reference node")?,
                dir: i(76, 80, "reference direction")?,
            },
        ))
    };
    match fixed() {
        Ok(v) => Ok(v),
        Err(e) => {
            let t: Vec<&str> = l.split_whitespace().collect();
            if t.len() != 10 {
                return Err(e);
            }
            let i = |k: usize, f: &str| parse_i32(ctx, 6, line, f, t[k]);
            Ok((
                [
                    i(0, "function type")?,
                    i(1, "function id")?,
                    i(2, "version")?,
                    i(3, "load case")?,
                ],
                t[4].to_string(),
                Dof {
                    node: parse_int(ctx, 6, line, "response node", t[5])?,
                    dir: i(6, "response direction")?,
                },
                t[7].to_string(),
                Dof {
                    node: parse_int(ctx, 6, line, "reference node", t[8])?,
                    dir: i(9, "reference direction")?,
                },
            ))
        }
    }
}

/// Records 8–11: `I10,3I5,2(1X,A20)`; the four integers are read by fields.
fn axis(ctx: &Ctx, record: usize, l: &str, line: usize) -> Result<AxisSpec, UffError> {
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

/// Parse every data set 58/58b in `bytes` (read from `file`, named in errors). Other data sets
/// are skipped; text between data sets is ignored. An unterminated data set, a malformed
/// header field, a value that is not a finite number or a wrong number of values is an error.
pub fn parse_uff58(bytes: &[u8], file: &Path) -> Result<Vec<Uff58Record>, UffError> {
    let mut cur = Cursor {
        bytes,
        pos: 0,
        line: 1,
    };
    let mut out = Vec::new();
    let mut dataset = 0;
    while let Some((l, n)) = cur.next_line() {
        if !is_delimiter(l) {
            continue;
        }
        dataset += 1;
        let mut start_line = n;
        // pyuff 2.5.8 opens a binary file with an empty "-1, -1": a delimiter right after a
        // delimiter starts the data set anew
        let (id, id_line) = loop {
            match cur.next_line() {
                Some((l, k)) if is_delimiter(l) => start_line = k,
                Some(x) => break x,
                None => {
                    let ctx = Ctx {
                        file,
                        dataset,
                        start_line,
                    };
                    return Err(ctx.err(
                        0,
                        cur.line,
                        "data set type",
                        "end of file",
                        "a data set type",
                    ));
                }
            }
        };
        let ctx = Ctx {
            file,
            dataset,
            start_line,
        };
        let id = String::from_utf8_lossy(id).into_owned();
        let ty = cols(&id, 0, 6).trim().to_string();
        let binary = id
            .chars()
            .nth(6)
            .is_some_and(|c| c.eq_ignore_ascii_case(&'b'));
        if ty != "58" {
            if ty.is_empty() || ty.parse::<i64>().is_err() {
                return Err(ctx.err(
                    0,
                    id_line,
                    "data set type",
                    &id,
                    "a data set number in columns 1-6",
                ));
            }
            // skip to the closing -1
            loop {
                match cur.next_line() {
                    Some((l, _)) if is_delimiter(l) => break,
                    Some(_) => {}
                    None => {
                        return Err(ctx.err(
                            0,
                            cur.line,
                            "end of data set",
                            "end of file",
                            "a closing -1 line",
                        ));
                    }
                }
            }
            continue;
        }
        out.push(dataset58(&mut cur, &ctx, &id, id_line, binary)?);
    }
    Ok(out)
}

fn dataset58(
    cur: &mut Cursor,
    ctx: &Ctx,
    id: &str,
    id_line: usize,
    binary: bool,
) -> Result<Uff58Record, UffError> {
    // 58b layout: I6,A1,I6,I6,I12,I12,...
    let mut bin = None;
    if binary {
        let rest = cols(id, 7, 200);
        let t: Vec<&str> = rest.split_whitespace().collect();
        let get = |k: usize, f: &str| -> Result<i64, UffError> {
            let s = t.get(k).copied().unwrap_or("");
            if s.is_empty() {
                return Err(ctx.err(
                    0,
                    id_line,
                    f,
                    id,
                    "the 58b fields: byte order, format, ASCII lines, bytes",
                ));
            }
            parse_int(ctx, 0, id_line, f, s)
        };
        let order = get(0, "byte ordering")?;
        let format = get(1, "floating-point format")?;
        let n_ascii = get(2, "number of ASCII lines")?;
        let n_bytes = get(3, "number of bytes")?;
        if order != 1 && order != 2 {
            return Err(ctx.err(
                0,
                id_line,
                "byte ordering",
                &order.to_string(),
                "1 (little endian) or 2 (big endian)",
            ));
        }
        if format != 2 {
            return Err(ctx.err(
                0,
                id_line,
                "floating-point format",
                &format.to_string(),
                "2 (IEEE 754)",
            ));
        }
        if n_ascii != 11 {
            return Err(ctx.err(
                0,
                id_line,
                "number of ASCII lines",
                &n_ascii.to_string(),
                "11",
            ));
        }
        let n_bytes = usize::try_from(n_bytes).map_err(|_| {
            ctx.err(
                0,
                id_line,
                "number of bytes",
                &n_bytes.to_string(),
                "a byte count ≥ 0",
            )
        })?;
        bin = Some((order == 1, n_bytes));
    }
    let mut hdr: Vec<(String, usize)> = Vec::with_capacity(11);
    for r in 1..=11 {
        match cur.next_line() {
            Some((l, n)) if !is_delimiter(l) => {
                hdr.push((String::from_utf8_lossy(l).into_owned(), n))
            }
            Some((_, n)) => {
                return Err(ctx.err(
                    r,
                    n,
                    &format!("record {r}"),
                    "-1",
                    "11 header records before the data",
                ))
            }
            None => {
                return Err(ctx.err(
                    r,
                    cur.line,
                    &format!("record {r}"),
                    "end of file",
                    "11 header records before the data",
                ))
            }
        }
    }
    let ids: [String; 5] = std::array::from_fn(|k| hdr[k].0.trim_end().to_string());
    let (l6, n6) = (&hdr[5].0, hdr[5].1);
    let (
        [function_type, function_id, version, load_case],
        response_entity,
        response,
        reference_entity,
        reference,
    ) = record6(ctx, l6, n6)?;
    let (l7, n7) = (&hdr[6].0, hdr[6].1);
    let t: Vec<&str> = l7.split_whitespace().collect();
    if t.len() < 5 {
        return Err(ctx.err(
            7,
            n7,
            "record 7",
            l7,
            "ordinate type, points, spacing, minimum, increment[, z value]",
        ));
    }
    let ordinate_type = parse_i32(ctx, 7, n7, "ordinate data type", t[0])?;
    let (complex, double) = match ordinate_type {
        2 => (false, false),
        4 => (false, true),
        5 => (true, false),
        6 => (true, true),
        _ => {
            return Err(ctx.err(
                7,
                n7,
                "ordinate data type",
                t[0],
                "2, 4 (real single/double), 5 or 6 (complex single/double)",
            ))
        }
    };
    let num = parse_int(ctx, 7, n7, "number of points", t[1])?;
    let num = usize::try_from(num)
        .ok()
        .filter(|&n| n > 0 && n <= 100_000_000)
        .ok_or_else(|| ctx.err(7, n7, "number of points", t[1], "a count in 1..=100000000"))?;
    let even = match parse_int(ctx, 7, n7, "abscissa spacing", t[2])? {
        1 => true,
        0 => false,
        _ => return Err(ctx.err(7, n7, "abscissa spacing", t[2], "1 (even) or 0 (uneven)")),
    };
    let x_min = parse_real(ctx, 7, n7, "abscissa minimum", t[3])?;
    let dx = parse_real(ctx, 7, n7, "abscissa increment", t[4])?;
    let z_value = match t.get(5) {
        Some(s) => parse_real(ctx, 7, n7, "z-axis value", s)?,
        None => 0.0,
    };
    if even && dx <= 0.0 {
        return Err(ctx.err(
            7,
            n7,
            "abscissa increment",
            t[4],
            "an increment > 0 for even spacing",
        ));
    }
    let mut ax = Vec::with_capacity(4);
    for r in 8..=11 {
        ax.push(axis(ctx, r, &hdr[r - 1].0, hdr[r - 1].1)?);
    }
    let per_point = usize::from(!even) + if complex { 2 } else { 1 };
    let count = num * per_point;
    let data_line = cur.line;
    let values: Vec<f64> = match bin {
        Some((little, n_bytes)) => {
            let size = if double { 8 } else { 4 };
            // pyuff 2.5.8 writes num_pts × 8 bytes for complex doubles (16 each): record 7's
            // count decides, and the closing -1 must follow those bytes
            let _ = n_bytes;
            let n_bytes = count * size;
            let b = cur.take(n_bytes).ok_or_else(|| {
                ctx.err(
                    12,
                    data_line,
                    "binary data",
                    &format!("{} bytes left", cur.bytes.len() - cur.pos),
                    &format!("{n_bytes} bytes"),
                )
            })?;
            let v: Vec<f64> = b
                .chunks_exact(size)
                .map(|c| match (double, little) {
                    (true, true) => f64::from_le_bytes(c.try_into().expect("8 bytes")),
                    (true, false) => f64::from_be_bytes(c.try_into().expect("8 bytes")),
                    (false, true) => f64::from(f32::from_le_bytes(c.try_into().expect("4 bytes"))),
                    (false, false) => f64::from(f32::from_be_bytes(c.try_into().expect("4 bytes"))),
                })
                .collect();
            if let Some(k) = v.iter().position(|x| !x.is_finite()) {
                return Err(ctx.err(
                    12,
                    data_line,
                    &format!("binary value #{}", k + 1),
                    &v[k].to_string(),
                    "finite numbers",
                ));
            }
            // the closing -1 follows the data, possibly after a line end
            match cur.next_line() {
                Some(([], _)) => match cur.next_line() {
                    Some((l, _)) if is_delimiter(l) => {}
                    other => {
                        let (t, n) = other
                            .map_or(("end of file".to_string(), cur.line), |(l, n)| {
                                (String::from_utf8_lossy(l).into_owned(), n)
                            });
                        return Err(ctx.err(
                            12,
                            n,
                            "end of data set",
                            &t,
                            "a closing -1 line after the binary data",
                        ));
                    }
                },
                Some((l, _)) if is_delimiter(l) => {}
                other => {
                    let (t, n) = other.map_or(("end of file".to_string(), cur.line), |(l, n)| {
                        (String::from_utf8_lossy(l).into_owned(), n)
                    });
                    return Err(ctx.err(
                        12,
                        n,
                        "end of data set",
                        &t,
                        "a closing -1 line after the binary data",
                    ));
                }
            }
            v
        }
        None => {
            let mut v = Vec::with_capacity(count.min(cur.bytes.len() / 2));
            loop {
                let Some((l, n)) = cur.next_line() else {
                    return Err(ctx.err(
                        12,
                        cur.line,
                        "end of data set",
                        "end of file",
                        "a closing -1 line",
                    ));
                };
                if is_delimiter(l) {
                    break;
                }
                let s = String::from_utf8_lossy(l);
                for tok in s.split_whitespace().flat_map(split_glued) {
                    if v.len() == count {
                        return Err(ctx.err(
                            12,
                            n,
                            "value",
                            tok,
                            &format!("{count} values (record 7: {num} points), then -1"),
                        ));
                    }
                    let k = v.len() + 1;
                    v.push(parse_real(ctx, 12, n, &format!("value #{k}"), tok)?);
                }
            }
            if v.len() != count {
                return Err(ctx.err(
                    12,
                    cur.line - 1,
                    "number of values",
                    &v.len().to_string(),
                    &format!("{count} (record 7: {num} points)"),
                ));
            }
            v
        }
    };
    let (mut x, mut y) = (
        Vec::with_capacity(values.len()),
        Vec::with_capacity(values.len()),
    );
    for (k, c) in values.chunks_exact(per_point).enumerate() {
        let (xv, rest) = if even {
            (x_min + k as f64 * dx, c)
        } else {
            (c[0], &c[1..])
        };
        x.push(xv);
        y.push(if complex {
            Complex64::new(rest[0], rest[1])
        } else {
            Complex64::new(rest[0], 0.0)
        });
    }
    let [abscissa, ordinate, denominator, z_axis]: [AxisSpec; 4] =
        ax.try_into().expect("four axes");
    Ok(Uff58Record {
        ids,
        function_type,
        function_id,
        version,
        load_case,
        response_entity,
        response,
        reference_entity,
        reference,
        ordinate_type,
        z_value,
        abscissa,
        ordinate,
        denominator,
        z_axis,
        x,
        y,
        complex,
    })
}
