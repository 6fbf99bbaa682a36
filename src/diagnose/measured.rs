//! Reading measured modes: the modal-table CSV of DESIGN.md,
//! `position_m,mode,freq_hz[,damping_ratio]` (what papers publish), with an optional
//! `freq_rel_sigma` column (relative standard uncertainty of the frequency).

use super::features::{MeasuredMode, MeasuredModes};
use crate::report::ReportError;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

#[derive(Debug, Deserialize)]
struct Row {
    position_m: f64,
    mode: usize,
    freq_hz: f64,
    #[serde(default)]
    damping_ratio: Option<f64>,
    #[serde(default)]
    freq_rel_sigma: Option<f64>,
}

/// One row of a modal table, for writing.
#[derive(Debug, Clone, Serialize)]
pub struct ModalTableRow {
    /// Table position [m].
    pub position_m: f64,
    /// Mode number (1-based per position).
    pub mode: usize,
    /// Natural frequency [Hz].
    pub freq_hz: f64,
    /// Damping ratio.
    pub damping_ratio: f64,
    /// Relative standard uncertainty of the frequency.
    pub freq_rel_sigma: f64,
}

/// The modal-table CSV text of `modes`.
#[must_use]
pub fn modal_table_csv(modes: &[MeasuredMode]) -> String {
    let mut s = String::from("position_m,mode,freq_hz,damping_ratio,freq_rel_sigma\n");
    for m in modes {
        s += &format!(
            "{},{},{},{},{}\n",
            m.position_m,
            m.mode,
            m.freq_hz,
            m.damping_ratio.map_or(String::new(), |d| d.to_string()),
            m.freq_rel_sigma.map_or(String::new(), |d| d.to_string())
        );
    }
    s
}

/// Read a modal table; every value is checked (finite, frequency > 0, 0 ≤ ζ < 1, σ ≥ 0,
/// mode ≥ 1, no mode twice at a position).
pub fn read_modal_table(path: &Path) -> Result<MeasuredModes, ReportError> {
    let err = |line: usize, message: String| ReportError::Read {
        file: path.to_path_buf(),
        message: format!("line {line}: {message}"),
    };
    let mut r = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_path(path)
        .map_err(|e| ReportError::Read {
            file: path.to_path_buf(),
            message: e.to_string(),
        })?;
    let headers = r
        .headers()
        .map_err(|e| err(1, e.to_string()))?
        .iter()
        .map(str::to_string)
        .collect::<Vec<_>>();
    for need in ["position_m", "mode", "freq_hz"] {
        if !headers.iter().any(|h| h == need) {
            return Err(err(
                1,
                format!("missing column `{need}`; expected position_m,mode,freq_hz[,damping_ratio][,freq_rel_sigma] (found {})", headers.join(",")),
            ));
        }
    }
    let mut out = MeasuredModes::default();
    let mut seen = BTreeMap::new();
    for (i, rec) in r.deserialize::<Row>().enumerate() {
        let line = i + 2;
        let row = rec.map_err(|e| {
            err(
                line,
                format!("{e}; expected position_m,mode,freq_hz[,damping_ratio]"),
            )
        })?;
        if !(row.position_m.is_finite()) {
            return Err(err(
                line,
                format!("position_m = {} is not finite", row.position_m),
            ));
        }
        if !(row.freq_hz.is_finite() && row.freq_hz > 0.0) {
            return Err(err(
                line,
                format!("freq_hz = {}: expected a finite frequency > 0", row.freq_hz),
            ));
        }
        if row.mode == 0 {
            return Err(err(line, "mode = 0: modes are numbered from 1".into()));
        }
        if let Some(z) = row.damping_ratio {
            if !(z.is_finite() && (0.0..1.0).contains(&z)) {
                return Err(err(
                    line,
                    format!("damping_ratio = {z}: expected 0 ≤ ζ < 1 (a ratio, not a percentage)"),
                ));
            }
        }
        if let Some(s) = row.freq_rel_sigma {
            if !(s.is_finite() && s >= 0.0) {
                return Err(err(
                    line,
                    format!("freq_rel_sigma = {s}: expected a finite relative uncertainty ≥ 0"),
                ));
            }
        }
        let key = ((row.position_m * 1e9).round() as i64, row.mode);
        if let Some(prev) = seen.insert(key, line) {
            return Err(err(
                line,
                format!(
                    "mode {} at position {} m is given twice (also on line {prev})",
                    row.mode, row.position_m
                ),
            ));
        }
        out.modes.push(MeasuredMode {
            position_m: row.position_m,
            mode: row.mode,
            freq_hz: row.freq_hz,
            damping_ratio: row.damping_ratio,
            freq_rel_sigma: row.freq_rel_sigma,
            visibility: BTreeMap::new(),
        });
    }
    if out.modes.is_empty() {
        return Err(err(2, "no rows: the table holds no modes".into()));
    }
    Ok(out)
}
