//! Tables: the FRF CSV (`docs/formats.md`), the modes JSON of
//! the CLI, and a plain-text modes table.

use super::ReportError;
use crate::linear::ModalAnalysis;
use num_complex::Complex64;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// One FRF line: `position_m,input,output,freq_hz,re,im`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FrfRow {
    /// Table position \[m\].
    pub position_m: f64,
    /// Input channel.
    pub input: String,
    /// Output channel.
    pub output: String,
    /// Frequency \[Hz\].
    pub freq_hz: f64,
    /// Real part of output/input (SI).
    pub re: f64,
    /// Imaginary part.
    pub im: f64,
}

/// The FRF CSV text for `rows`.
#[must_use]
pub fn frf_csv(rows: &[FrfRow]) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        // serialising plain numbers and strings into memory cannot fail
        w.serialize(r).expect("in-memory CSV");
    }
    String::from_utf8(w.into_inner().expect("in-memory CSV")).expect("CSV is UTF-8")
}

/// Read an FRF CSV file.
pub fn read_frf_csv(path: &Path) -> Result<Vec<FrfRow>, ReportError> {
    let mut r = csv::Reader::from_path(path).map_err(|e| ReportError::Read {
        file: path.to_path_buf(),
        message: e.to_string(),
    })?;
    let mut out = Vec::new();
    for (i, rec) in r.deserialize::<FrfRow>().enumerate() {
        let row = rec.map_err(|e| ReportError::Read {
            file: path.to_path_buf(),
            message: format!(
                "line {}: {e}; expected position_m,input,output,freq_hz,re,im",
                i + 2
            ),
        })?;
        for (name, v) in [
            ("position_m", row.position_m),
            ("freq_hz", row.freq_hz),
            ("re", row.re),
            ("im", row.im),
        ] {
            if !v.is_finite() {
                return Err(ReportError::Read {
                    file: path.to_path_buf(),
                    message: format!("line {}: {name} = {v} is not finite", i + 2),
                });
            }
        }
        out.push(row);
    }
    Ok(out)
}

/// Rows of one FRF.
#[must_use]
pub fn frf_rows(
    position_m: f64,
    input: &str,
    output: &str,
    f: &[f64],
    h: &[Complex64],
) -> Vec<FrfRow> {
    f.iter()
        .zip(h)
        .map(|(&freq_hz, z)| FrfRow {
            position_m,
            input: input.to_string(),
            output: output.to_string(),
            freq_hz,
            re: z.re,
            im: z.im,
        })
        .collect()
}

/// One mode in the JSON of `feeddrive modes --json`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ModeEntry {
    /// Natural frequency \[Hz\].
    pub freq_hz: f64,
    /// Damping ratio [-].
    pub damping_ratio: f64,
    /// Dominant motion.
    pub dominant: String,
    /// Kinetic-energy share per direction.
    pub directions: BTreeMap<String, f64>,
    /// Kinetic-energy share per body part.
    pub parts: BTreeMap<String, f64>,
}

/// Modes at one position.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PositionModes {
    /// Table position \[m\].
    pub position_m: f64,
    /// Modes, ascending.
    pub modes: Vec<ModeEntry>,
}

/// The JSON document of `feeddrive modes --json`: `{"positions": [...], ...}`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ModesReport {
    /// Model name.
    pub model: String,
    /// Number of reduced coordinates of the linear model.
    pub coordinates: usize,
    /// Per position.
    pub positions: Vec<PositionModes>,
}

impl PositionModes {
    /// From a modal analysis.
    #[must_use]
    pub fn from_analysis(a: &ModalAnalysis) -> Self {
        PositionModes {
            position_m: a.x_t,
            modes: a
                .modes
                .iter()
                .map(|m| ModeEntry {
                    freq_hz: m.freq_hz,
                    damping_ratio: m.damping_ratio,
                    dominant: m.dominant.clone(),
                    directions: m.directions.clone(),
                    parts: m.parts.clone(),
                })
                .collect(),
        }
    }
}

/// Pretty JSON of a modes report.
#[must_use]
pub fn modes_json(r: &ModesReport) -> String {
    serde_json::to_string_pretty(r).expect("plain data serialises")
}

/// A plain-text table: per position, each mode's frequency, damping and dominant motion.
#[must_use]
pub fn modes_table(r: &ModesReport) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "model {} ({} reduced coordinates)",
        r.model, r.coordinates
    );
    for p in &r.positions {
        let _ = writeln!(s, "\ntable at {:.1} mm", p.position_m * 1e3);
        let _ = writeln!(
            s,
            "  mode   freq [Hz]   damping [%]  dominant         largest parts"
        );
        for (i, m) in p.modes.iter().enumerate() {
            let mut parts: Vec<(&String, &f64)> =
                m.parts.iter().filter(|(_, v)| **v >= 0.1).collect();
            parts.sort_by(|a, b| b.1.total_cmp(a.1));
            let parts: Vec<String> = parts
                .iter()
                .map(|(k, v)| format!("{k} {:.0}%", **v * 100.0))
                .collect();
            let _ = writeln!(
                s,
                "  {:>4}  {:>10.2}  {:>12.2}  {:<16} {}",
                i + 1,
                m.freq_hz,
                m.damping_ratio * 100.0,
                m.dominant,
                parts.join(", ")
            );
        }
    }
    s
}
