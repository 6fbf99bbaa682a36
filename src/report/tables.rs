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

/// Table positions accepted in data files \[m\]: |x| ≤ 100 m (a drive's travel is metres at
/// most; the bound keeps a mistyped `1e300` out of file names and sums).
pub const MAX_ABS_POSITION_M: f64 = 100.0;

/// Largest ratio of one FRF value's magnitude to the median magnitude of its FRF: 1e9. A
/// resonance of ζ = 0.05 % over a mass line across three decades stays below 1e7; a value
/// beyond is a typo that would ruin the fit of its channel.
pub const MAX_OUTLIER_RATIO: f64 = 1e9;

/// Fewest lines of one FRF (position and channel pair) in a file: 4. Fewer lines are most
/// likely a mistyped `position_m` or channel name on a few rows.
pub const MIN_LINES_PER_FRF: usize = 4;

fn line_error(path: &Path, line: u64, message: String) -> ReportError {
    ReportError::Data {
        file: path.to_path_buf(),
        line,
        message,
    }
}

fn read_error(path: &Path, message: String) -> ReportError {
    ReportError::Read {
        file: path.to_path_buf(),
        message,
    }
}

/// A measured-data file as text: at most [`crate::limits::MAX_MEASURED_FILE_BYTES`], UTF-8
/// (else an error with line:column), not a directory.
pub(crate) fn read_measured_text(path: &Path) -> Result<String, ReportError> {
    crate::limits::read_text(
        path,
        crate::limits::MAX_MEASURED_FILE_BYTES,
        "the bound on measured-data files",
    )
    .map_err(|e| match e {
        crate::limits::ReadTextError::Utf8 {
            line,
            col,
            offset,
            byte,
        } => ReportError::Data {
            file: path.to_path_buf(),
            line: line as u64,
            message: format!(
                "column {col}: invalid UTF-8 at byte {offset} (0x{byte:02x}); expected a UTF-8 \
                 text file"
            ),
        },
        crate::limits::ReadTextError::Io(io) => read_error(path, io.to_string()),
        e => read_error(path, e.to_string()),
    })
}

/// Read an FRF CSV file (see [`read_frf_csv_lines`]).
pub fn read_frf_csv(path: &Path) -> Result<Vec<FrfRow>, ReportError> {
    Ok(read_frf_csv_lines(path)?.0)
}

/// Read an FRF CSV file, with the file line of each row (the header is line 1).
///
/// Checked, each error naming the file, the line, the column, the value (cut if long) and
/// what was expected: the header names `position_m,input,output,freq_hz,re,im` (in any order;
/// other columns such as `level` are ignored); at least one data row and at most
/// [`crate::limits::MAX_MEASURED_ROWS`]; every number finite, `|position_m|` ≤
/// [`MAX_ABS_POSITION_M`], `freq_hz` > 0, `|re|`, `|im|` ≤
/// [`crate::limits::MAX_FRF_MAGNITUDE`]; the lines of each FRF (position, channel pair, and
/// `level` if there is one) in strictly increasing frequency in file order (rows of other FRFs
/// may come in between), at least [`MIN_LINES_PER_FRF`] of them.
pub fn read_frf_csv_lines(path: &Path) -> Result<(Vec<FrfRow>, Vec<u64>), ReportError> {
    let text = read_measured_text(path)?;
    frf_rows_from_text(&text, path)
}

/// [`read_frf_csv_lines`] on text already read (`path` names it in errors).
pub(crate) fn frf_rows_from_text(
    text: &str,
    path: &Path,
) -> Result<(Vec<FrfRow>, Vec<u64>), ReportError> {
    use crate::limits::shorten;
    const EXPECTED: &str = "position_m,input,output,freq_hz,re,im";
    let mut r = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let header = r
        .headers()
        .map_err(|e| line_error(path, 1, format!("{e}; expected the header {EXPECTED}")))?
        .clone();
    if header.iter().all(str::is_empty) {
        return Err(read_error(
            path,
            format!("the file is empty; expected the header {EXPECTED} and data rows"),
        ));
    }
    let col = |name: &str| header.iter().position(|h| h == name);
    let mut cols = [0usize; 6];
    for (k, name) in ["position_m", "input", "output", "freq_hz", "re", "im"]
        .iter()
        .enumerate()
    {
        cols[k] = col(name).ok_or_else(|| {
            line_error(
                path,
                1,
                format!(
                    "the header has no `{name}` column; expected {EXPECTED}, found `{}`",
                    shorten(&header.iter().collect::<Vec<_>>().join(","))
                ),
            )
        })?;
    }
    let c_level = col("level");
    let mut rows = Vec::new();
    let mut lines = Vec::new();
    // last (frequency, line) and line count of each FRF: (position key, input, output, level)
    type Key = (i64, String, String, Option<u64>);
    let mut last: std::collections::HashMap<Key, (f64, u64, usize)> =
        std::collections::HashMap::new();
    // |H| and file line of every row, per FRF (for the outlier check)
    let mut mags: std::collections::HashMap<Key, Vec<(f64, u64)>> =
        std::collections::HashMap::new();
    let mut record = csv::StringRecord::new();
    loop {
        let more = r.read_record(&mut record).map_err(|e| {
            let line = e.position().map_or(0, |p| p.line());
            line_error(path, line, format!("{e}; expected {EXPECTED}"))
        })?;
        if !more {
            break;
        }
        let line = record.position().map_or(0, |p| p.line());
        if rows.len() == crate::limits::MAX_MEASURED_ROWS {
            return Err(line_error(
                path,
                line,
                format!(
                    "more than {} data rows; expected at most that many (see \
                     docs/limits.md)",
                    crate::limits::MAX_MEASURED_ROWS
                ),
            ));
        }
        let field = |k: usize| record.get(cols[k]).unwrap_or("");
        let num = |k: usize, name: &str, ok: &dyn Fn(f64) -> bool, expected: &str| {
            let raw = field(k);
            match raw.parse::<f64>() {
                Ok(v) if v.is_finite() && ok(v) => Ok(v),
                _ => Err(line_error(
                    path,
                    line,
                    format!("{name} = `{}`; expected {expected}", shorten(raw)),
                )),
            }
        };
        let position_m = num(
            0,
            "position_m",
            &|v| v.abs() <= MAX_ABS_POSITION_M,
            "a finite table position [m] within ±100 m",
        )?;
        let freq_hz = num(3, "freq_hz", &|v| v > 0.0, "a finite frequency > 0 [Hz]")?;
        let h_ok = |v: f64| v.abs() <= crate::limits::MAX_FRF_MAGNITUDE;
        let h_expected = "a finite FRF value (SI units) of magnitude ≤ 1e30 (see docs/limits.md)";
        let re = num(4, "re", &h_ok, h_expected)?;
        let im = num(5, "im", &h_ok, h_expected)?;
        let (input, output) = (field(1), field(2));
        for (name, v) in [("input", input), ("output", output)] {
            if v.is_empty() {
                return Err(line_error(
                    path,
                    line,
                    format!("{name} is empty; expected a channel name, e.g. motor.torque"),
                ));
            }
        }
        let level = c_level
            .and_then(|c| record.get(c))
            .and_then(|t| t.parse::<f64>().ok())
            .map(f64::to_bits);
        let key = (
            (position_m * 1e6).round() as i64,
            input.to_string(),
            output.to_string(),
            level,
        );
        mags.entry(key.clone())
            .or_default()
            .push((re.hypot(im), line));
        match last.get_mut(&key) {
            Some((f_prev, l_prev, n)) => {
                if freq_hz <= *f_prev {
                    let what = if freq_hz == *f_prev {
                        "repeats".to_string()
                    } else {
                        "is below".to_string()
                    };
                    return Err(line_error(
                        path,
                        line,
                        format!(
                            "freq_hz = {} {what} the previous line of the FRF {}→{} at \
                             {} m (line {l_prev}: {} Hz); expected the lines of each FRF in \
                             strictly increasing frequency (sort the file by position, channels \
                             and frequency)",
                            crate::limits::num(freq_hz),
                            shorten(input),
                            shorten(output),
                            crate::limits::num(position_m),
                            crate::limits::num(*f_prev)
                        ),
                    ));
                }
                *f_prev = freq_hz;
                *l_prev = line;
                *n += 1;
            }
            None => {
                last.insert(key, (freq_hz, line, 1));
            }
        }
        rows.push(FrfRow {
            position_m,
            input: input.to_string(),
            output: output.to_string(),
            freq_hz,
            re,
            im,
        });
        lines.push(line);
    }
    if rows.is_empty() {
        return Err(read_error(
            path,
            format!("no data rows after the header; expected lines of {EXPECTED}"),
        ));
    }
    // one value many orders above the rest of its FRF: a typo, which would ruin the fit of
    // the channel instead of being reported
    let mut worst: Option<(u64, f64, f64)> = None;
    for v in mags.values() {
        let mut m: Vec<f64> = v.iter().map(|x| x.0).filter(|x| *x > 0.0).collect();
        if m.len() < MIN_LINES_PER_FRF {
            continue;
        }
        m.sort_by(f64::total_cmp);
        let median = m[m.len() / 2];
        for &(x, l) in v {
            if x > MAX_OUTLIER_RATIO * median && worst.is_none_or(|w| l < w.0) {
                worst = Some((l, x, median));
            }
        }
    }
    if let Some((l, x, median)) = worst {
        return Err(line_error(
            path,
            l,
            format!(
                "|H| = {} is {:.1e} times the median {:.3e} of its FRF; expected a measured \
                 value (at most {} times the median; a typo in re or im?)",
                crate::limits::num(x),
                x / median,
                median,
                crate::limits::num(MAX_OUTLIER_RATIO)
            ),
        ));
    }
    // an FRF of a few lines: a mistyped position or channel name on those rows
    let most = last.values().map(|v| v.2).max().unwrap_or(0);
    let mut short: Vec<(&Key, &(f64, u64, usize))> = last
        .iter()
        .filter(|(_, v)| v.2 < MIN_LINES_PER_FRF && v.2 < most)
        .collect();
    short.sort_by_key(|(_, v)| v.1);
    if let Some(((_, i, o, _), (_, l, n))) = short.first() {
        let x = rows[lines.iter().position(|k| k == l).unwrap_or(0)].position_m;
        return Err(line_error(
            path,
            *l,
            format!(
                "the FRF {}→{} at position_m = {} m has only {n} line(s), other FRFs of \
                 the file up to {most}; expected at least {MIN_LINES_PER_FRF} lines per FRF (a \
                 mistyped position_m or channel name on this row?)",
                shorten(i),
                shorten(o),
                crate::limits::num(x)
            ),
        ));
    }
    Ok((rows, lines))
}

/// Check that every FRF row is finite before it is written (`file` names the output): a
/// NaN or infinite value is an error naming its position, channel and frequency.
pub fn check_frf_rows_finite(rows: &[FrfRow], file: &Path) -> Result<(), ReportError> {
    for r in rows {
        for (name, v) in [
            ("position_m", r.position_m),
            ("freq_hz", r.freq_hz),
            ("re", r.re),
            ("im", r.im),
        ] {
            if !v.is_finite() {
                return Err(ReportError::NonFinite {
                    file: file.to_path_buf(),
                    what: format!(
                        "{name} of the FRF {}→{} at {} mm, {} Hz",
                        r.input,
                        r.output,
                        crate::limits::num(r.position_m * 1e3),
                        crate::limits::num(r.freq_hz)
                    ),
                    value: v.to_string(),
                });
            }
        }
    }
    Ok(())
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
