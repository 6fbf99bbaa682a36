//! Reading data sets 58 and 58b (see the module doc of [`super`] for the layout): the data
//! sets of a file ([`parse_uff58`]), each one's header lines ([`header`]), and its values,
//! ASCII ([`ascii`]) or binary ([`binary`], 58b).

// UffError carries the file, data set, record, line, field, value and expectation (128 bytes);
// it is made once per failed read, so boxing it buys nothing
#![allow(clippy::result_large_err)]

mod ascii;
mod binary;
mod cursor;
mod fields;
mod header;

use super::{AxisSpec, Uff58Record, UffError};
use cursor::{is_delimiter, Cursor};
use fields::{cols, Ctx};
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

/// Parse every data set 58/58b in `bytes` (read from `file`, named in errors). Other data sets
/// are skipped; text between data sets is ignored. An unterminated data set, a malformed
/// header field, a value that is not a finite number or a wrong number of values is an error.
pub fn parse_uff58(bytes: &[u8], file: &Path) -> Result<Vec<Uff58Record>, UffError> {
    let mut cur = Cursor::new(bytes);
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
            skip_dataset(&mut cur, &ctx)?;
            continue;
        }
        out.push(dataset58(&mut cur, &ctx, &id, id_line, binary)?);
    }
    Ok(out)
}

/// Skip a data set of another type, up to its closing `-1`.
fn skip_dataset(cur: &mut Cursor, ctx: &Ctx) -> Result<(), UffError> {
    loop {
        match cur.next_line() {
            Some((l, _)) if is_delimiter(l) => return Ok(()),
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
}

/// One data set 58 (`binary`: 58b) after its identifier line `id` (at `id_line`): the binary
/// layout, the eleven header lines, the values.
fn dataset58(
    cur: &mut Cursor,
    ctx: &Ctx,
    id: &str,
    id_line: usize,
    binary: bool,
) -> Result<Uff58Record, UffError> {
    let little = if binary {
        Some(binary::little_endian(ctx, id, id_line)?)
    } else {
        None
    };
    let hdr = header::lines(cur, ctx)?;
    let ids: [String; 5] = std::array::from_fn(|k| hdr[k].0.trim_end().to_string());
    let r6 = header::record6(ctx, &hdr[5].0, hdr[5].1)?;
    let r7 = header::record7(ctx, &hdr[6].0, hdr[6].1)?;
    let mut ax = Vec::with_capacity(4);
    for r in 8..=11 {
        ax.push(header::axis(ctx, r, &hdr[r - 1].0, hdr[r - 1].1)?);
    }
    let count = r7.num * r7.per_point();
    let values = match little {
        Some(little) => binary::values(cur, ctx, little, r7.double, count)?,
        None => ascii::values(cur, ctx, count, r7.num)?,
    };
    let (x, y) = points(&values, &r7);
    let [abscissa, ordinate, denominator, z_axis]: [AxisSpec; 4] =
        ax.try_into().expect("four axes");
    let [function_type, function_id, version, load_case] = r6.function;
    Ok(Uff58Record {
        ids,
        function_type,
        function_id,
        version,
        load_case,
        response_entity: r6.response_entity,
        response: r6.response,
        reference_entity: r6.reference_entity,
        reference: r6.reference,
        ordinate_type: r7.ordinate_type,
        z_value: r7.z_value,
        abscissa,
        ordinate,
        denominator,
        z_axis,
        x,
        y,
        complex: r7.complex,
    })
}

/// The abscissae and ordinates of record 12's values as record 7 lays them out.
fn points(values: &[f64], r7: &header::Record7) -> (Vec<f64>, Vec<Complex64>) {
    let (mut x, mut y) = (
        Vec::with_capacity(values.len()),
        Vec::with_capacity(values.len()),
    );
    for (k, c) in values.chunks_exact(r7.per_point()).enumerate() {
        let (xv, rest) = if r7.even {
            (r7.x_min + k as f64 * r7.dx, c)
        } else {
            (c[0], &c[1..])
        };
        x.push(xv);
        y.push(if r7.complex {
            Complex64::new(rest[0], rest[1])
        } else {
            Complex64::new(rest[0], 0.0)
        });
    }
    (x, y)
}
