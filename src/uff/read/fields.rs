//! Fields of a line: fixed columns, integers and reals, and the error context that names the
//! file, data set, record, line and field.

use super::super::UffError;
use std::path::Path;

/// Context of one data set for error messages.
pub(super) struct Ctx<'p> {
    pub(super) file: &'p Path,
    pub(super) dataset: usize,
    pub(super) start_line: usize,
}

impl Ctx<'_> {
    /// The error of `field` in `record` at `line`: `value` (at most 80 characters kept) where
    /// `expected` was expected.
    pub(super) fn err(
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
pub(super) fn cols(l: &str, a: usize, b: usize) -> String {
    l.chars().skip(a).take(b.saturating_sub(a)).collect()
}

/// An integer field (blank: 0).
pub(super) fn parse_int(
    ctx: &Ctx,
    record: usize,
    line: usize,
    field: &str,
    s: &str,
) -> Result<i64, UffError> {
    let t = s.trim();
    if t.is_empty() {
        return Ok(0);
    }
    t.parse::<i64>()
        .map_err(|_| ctx.err(record, line, field, t, "an integer"))
}

/// A 32-bit integer field (blank: 0).
pub(super) fn parse_i32(
    ctx: &Ctx,
    record: usize,
    line: usize,
    field: &str,
    s: &str,
) -> Result<i32, UffError> {
    let v = parse_int(ctx, record, line, field, s)?;
    i32::try_from(v).map_err(|_| ctx.err(record, line, field, s.trim(), "a 32-bit integer"))
}

/// A finite real field (a Fortran `D` exponent accepted).
pub(super) fn parse_real(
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
