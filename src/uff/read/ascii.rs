//! The values of an ASCII data set 58 (record 12): whitespace-separated numbers up to the
//! closing `-1`, fixed-width fields with no blank between them split at the sign.

use super::super::UffError;
use super::cursor::{is_delimiter, Cursor};
use super::fields::{parse_real, Ctx};

/// Read the `count` values of record 12 (record 7 gave `num` points) and the closing `-1`.
pub(super) fn values(
    cur: &mut Cursor,
    ctx: &Ctx,
    count: usize,
    num: usize,
) -> Result<Vec<f64>, UffError> {
    let mut v = Vec::with_capacity(count.min(cur.remaining() / 2));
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
