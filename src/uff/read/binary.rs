//! Data set 58b: the binary layout on the identifier line, and the values as IEEE 754 numbers
//! of the ordinate's precision after the eleventh header line.

use super::super::UffError;
use super::cursor::{is_delimiter, Cursor};
use super::fields::{cols, parse_int, Ctx};

/// The 58b identifier line `I6,A1,I6,I6,I12,I12,…` (`id`, at line `id_line`): the byte order
/// (`true`: little endian), checked to be IEEE 754 with 11 ASCII lines and a byte count ≥ 0.
pub(super) fn little_endian(ctx: &Ctx, id: &str, id_line: usize) -> Result<bool, UffError> {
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
    let check = |ok: bool, field: &str, value: i64, expected: &str| {
        if ok {
            Ok(())
        } else {
            Err(ctx.err(0, id_line, field, &value.to_string(), expected))
        }
    };
    check(
        order == 1 || order == 2,
        "byte ordering",
        order,
        "1 (little endian) or 2 (big endian)",
    )?;
    check(format == 2, "floating-point format", format, "2 (IEEE 754)")?;
    check(n_ascii == 11, "number of ASCII lines", n_ascii, "11")?;
    // pyuff 2.5.8 writes num_pts × 8 bytes for complex doubles (16 each): record 7's count
    // decides how many bytes are read, this one is only checked
    let fits = usize::try_from(n_bytes).is_ok();
    check(fits, "number of bytes", n_bytes, "a byte count ≥ 0")?;
    Ok(order == 1)
}

/// Read `count` values of `double` (else single) precision in the byte order `little` and the
/// closing `-1` after them (possibly after a line end).
pub(super) fn values(
    cur: &mut Cursor,
    ctx: &Ctx,
    little: bool,
    double: bool,
    count: usize,
) -> Result<Vec<f64>, UffError> {
    let data_line = cur.line;
    let size = if double { 8 } else { 4 };
    let n_bytes = count * size;
    let b = cur.take(n_bytes).ok_or_else(|| {
        ctx.err(
            12,
            data_line,
            "binary data",
            &format!("{} bytes left", cur.remaining()),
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
    let mut next = cur.next_line();
    if matches!(next, Some(([], _))) {
        next = cur.next_line();
    }
    match next {
        Some((l, _)) if is_delimiter(l) => Ok(v),
        other => {
            let (t, n) = other.map_or(("end of file".to_string(), cur.line), |(l, n)| {
                (String::from_utf8_lossy(l).into_owned(), n)
            });
            Err(ctx.err(
                12,
                n,
                "end of data set",
                &t,
                "a closing -1 line after the binary data",
            ))
        }
    }
}
