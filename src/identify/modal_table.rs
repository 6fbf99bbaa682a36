//! The modal-table CSV of `../shared/DESIGN.md` ("Measured-data formats"):
//! `position_m,mode,freq_hz[,damping_ratio]`, what papers publish and what
//! `feeddrive identify` writes. A modal table is used as given (no identification).

use super::{IdentifyError, PositionModal};
use serde::Serialize;
use std::path::Path;

/// One row of a modal table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModalTableRow {
    /// Table position \[m\].
    pub position_m: f64,
    /// Mode number (1-based, as numbered by the source).
    pub mode: u32,
    /// Natural frequency \[Hz\].
    pub freq_hz: f64,
    /// Damping ratio [-], if the source gives one.
    pub damping_ratio: Option<f64>,
}

/// Read a modal-table CSV. The header must name `position_m`, `mode`, `freq_hz` and may name
/// `damping_ratio` (in any order; other columns are ignored). Errors name the file, the line,
/// the column, the value and what was expected: positions finite, mode numbers positive
/// integers, frequencies positive and finite, damping ratios in `[0, 1)` (an empty damping
/// field means "not given").
pub fn read_modal_table(path: &Path) -> Result<Vec<ModalTableRow>, IdentifyError> {
    let text =
        crate::report::read_measured_text(path).map_err(|e| IdentifyError::ModalTableFile {
            file: path.to_path_buf(),
            message: match e {
                crate::report::ReportError::Read { message, .. } => message,
                crate::report::ReportError::Data { line, message, .. } => {
                    format!("line {line}: {message}")
                }
                e => e.to_string(),
            },
        })?;
    modal_table_from_text(&text, path)
}

/// [`read_modal_table`] on text already read (`path` names it in errors).
pub(crate) fn modal_table_from_text(
    text: &str,
    path: &Path,
) -> Result<Vec<ModalTableRow>, IdentifyError> {
    let file_err = |message: String| IdentifyError::ModalTableFile {
        file: path.to_path_buf(),
        message,
    };
    let mut r = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let header = r
        .headers()
        .map_err(|e| file_err(format!("cannot read the header: {e}")))?
        .clone();
    let col = |name: &str| header.iter().position(|h| h == name);
    let missing = |name: &str| {
        file_err(format!(
            "the header has no `{name}` column; expected position_m,mode,freq_hz[,damping_ratio], found `{}`",
            crate::limits::shorten(&header.iter().collect::<Vec<_>>().join(","))
        ))
    };
    let c_pos = col("position_m").ok_or_else(|| missing("position_m"))?;
    let c_mode = col("mode").ok_or_else(|| missing("mode"))?;
    let c_freq = col("freq_hz").ok_or_else(|| missing("freq_hz"))?;
    let c_damp = col("damping_ratio");
    let mut out = Vec::new();
    for rec in r.records() {
        let rec = rec.map_err(|e| {
            let line = e.position().map_or(0, |p| p.line());
            file_err(format!("line {line}: {e}"))
        })?;
        // the file's own line (blank lines and quoted line breaks counted)
        let line = rec.position().map_or(0, |p| p.line()) as usize;
        if out.len() == crate::limits::MAX_MEASURED_ROWS {
            return Err(file_err(format!(
                "line {line}: more than {} data rows; expected at most that many (see docs/limits.md)",
                crate::limits::MAX_MEASURED_ROWS
            )));
        }
        let field = |c: usize| rec.get(c).unwrap_or("").to_string();
        let bad =
            |field: &'static str, value: String, expected: &str| IdentifyError::ModalTableField {
                file: path.to_path_buf(),
                line,
                field,
                value: crate::limits::shorten(&value).into_owned(),
                expected: expected.into(),
            };
        let num = |name: &'static str, c: usize, ok: &dyn Fn(f64) -> bool, expected: &str| {
            let v = field(c);
            v.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite() && ok(*x))
                .ok_or_else(|| bad(name, v.clone(), expected))
        };
        let position_m = num(
            "position_m",
            c_pos,
            &|x| x.abs() <= crate::report::MAX_ABS_POSITION_M,
            "a finite table position [m] within ±100 m",
        )?;
        let mode_s = field(c_mode);
        let mode = mode_s
            .parse::<u32>()
            .ok()
            .filter(|m| *m >= 1)
            .ok_or_else(|| bad("mode", mode_s.clone(), "a mode number ≥ 1"))?;
        let freq_hz = num(
            "freq_hz",
            c_freq,
            &|x| x > 0.0 && x <= crate::limits::FREQ_RANGE_HZ.1,
            "a positive, finite frequency [Hz] up to 1e6",
        )?;
        let damping_ratio = match c_damp {
            Some(c) if !field(c).is_empty() => Some(num(
                "damping_ratio",
                c,
                &|x| (0.0..1.0).contains(&x),
                "a damping ratio in [0, 1) (not percent), or empty",
            )?),
            _ => None,
        };
        out.push(ModalTableRow {
            position_m,
            mode,
            freq_hz,
            damping_ratio,
        });
    }
    if out.is_empty() {
        return Err(file_err(
            "no data rows; expected position_m,mode,freq_hz[,damping_ratio] lines".into(),
        ));
    }
    Ok(out)
}

/// The modal table of identification results: one row per mode, numbered from 1 per
/// position, with the identified damping ratio.
#[must_use]
pub fn modal_table_rows(results: &[PositionModal]) -> Vec<ModalTableRow> {
    results
        .iter()
        .flat_map(|p| {
            p.modes.iter().enumerate().map(|(i, m)| ModalTableRow {
                position_m: p.position_m,
                mode: i as u32 + 1,
                freq_hz: m.freq_hz,
                damping_ratio: Some(m.damping_ratio),
            })
        })
        .collect()
}

/// The CSV text of a modal table (`position_m,mode,freq_hz,damping_ratio`; an absent damping
/// ratio is an empty field).
#[must_use]
pub fn modal_table_csv(rows: &[ModalTableRow]) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    // plain numbers into memory: cannot fail
    w.write_record(["position_m", "mode", "freq_hz", "damping_ratio"])
        .expect("in-memory CSV");
    for r in rows {
        w.write_record([
            r.position_m.to_string(),
            r.mode.to_string(),
            r.freq_hz.to_string(),
            r.damping_ratio.map_or(String::new(), |z| z.to_string()),
        ])
        .expect("in-memory CSV");
    }
    String::from_utf8(w.into_inner().expect("in-memory CSV")).expect("CSV is UTF-8")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(name: &str, text: &str) -> std::path::PathBuf {
        let p = std::env::temp_dir().join(format!("feeddrive-mt-{}-{name}", std::process::id()));
        std::fs::write(&p, text).unwrap();
        p
    }

    /// Paper 000, Table 2 (measured, position 1): 122, 210, 722 Hz.
    #[test]
    fn reads_paper_000_table_2_and_round_trips() {
        let p = write(
            "ok.csv",
            "position_m,mode,freq_hz\n0.05,1,122\n0.05,2,210\n0.05,3,722\n",
        );
        let rows = read_modal_table(&p).unwrap();
        assert_eq!(rows.len(), 3);
        assert_eq!(rows[2].freq_hz, 722.0);
        assert_eq!(rows[0].damping_ratio, None);
        let mut with = rows.clone();
        with[1].damping_ratio = Some(0.015);
        let q = write("rt.csv", &modal_table_csv(&with));
        assert_eq!(read_modal_table(&q).unwrap(), with);
    }

    #[test]
    fn errors_name_line_field_and_expectation() {
        let p = write(
            "bad.csv",
            "position_m,mode,freq_hz,damping_ratio\n0.05,1,122,0.01\n0.05,2,-3,\n",
        );
        let e = read_modal_table(&p).unwrap_err().to_string();
        assert!(
            e.contains(":3:")
                && e.contains("freq_hz")
                && e.contains("-3")
                && e.contains("positive"),
            "{e}"
        );
        let p = write(
            "pct.csv",
            "position_m,mode,freq_hz,damping_ratio\n0.05,1,122,1.5\n",
        );
        let e = read_modal_table(&p).unwrap_err().to_string();
        assert!(
            e.contains("damping_ratio") && e.contains("not percent"),
            "{e}"
        );
        let p = write("mode.csv", "position_m,mode,freq_hz\n0.05,first,122\n");
        assert!(read_modal_table(&p)
            .unwrap_err()
            .to_string()
            .contains("mode"));
        let p = write("hdr.csv", "x,mode,freq_hz\n0.05,1,122\n");
        let e = read_modal_table(&p).unwrap_err().to_string();
        assert!(e.contains("position_m") && e.contains("header"), "{e}");
        let p = write("nan.csv", "position_m,mode,freq_hz\nNaN,1,122\n");
        assert!(read_modal_table(&p)
            .unwrap_err()
            .to_string()
            .contains("position_m"));
    }
}
