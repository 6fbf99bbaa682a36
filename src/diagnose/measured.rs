//! Measured data for the diagnosis: FRF CSV files (modes identified with
//! [`crate::identify`], one common-denominator LSCF per position over every channel pair) or
//! modal-table CSV files (used as given). The format is read from each file's header.

use super::features::{MeasuredMode, MeasuredModes};
use crate::identify::{self, IdentifyError, IdentifyOptions};
use crate::report::{read_frf_csv, ReportError};
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Relative frequency uncertainty given to identified modes (LSCF on FRFs with a few percent
/// noise: ≤ 0.04 % measured in `tests/identify_lscf.rs`; stated generously).
pub const IDENTIFIED_FREQ_SIGMA: f64 = 0.001;

/// Why measured data could not be read.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MeasuredError {
    /// Reading a file failed.
    #[error(transparent)]
    Report(#[from] ReportError),
    /// Identification failed.
    #[error("{file}: identification: {source}")]
    Identify {
        /// The file.
        file: PathBuf,
        /// The cause.
        source: IdentifyError,
    },
    /// A modal table could not be read.
    #[error(transparent)]
    Table(IdentifyError),
    /// The header is neither format.
    #[error("{file}: header `{header}` is neither an FRF table (position_m,input,output,freq_hz,re,im) nor a modal table (position_m,mode,freq_hz[,damping_ratio])")]
    Format {
        /// The file.
        file: PathBuf,
        /// The header line.
        header: String,
    },
    /// Two files give the same position and mode.
    #[error("{file}: mode {mode} at {position_m} m is also given by another file")]
    Duplicate {
        /// The file.
        file: PathBuf,
        /// Position.
        position_m: f64,
        /// Mode.
        mode: usize,
    },
}

fn header(path: &Path) -> Result<String, MeasuredError> {
    use std::io::BufRead;
    let read_err = |e: std::io::Error| ReportError::Read {
        file: path.to_path_buf(),
        message: e.to_string(),
    };
    let mut line = String::new();
    std::io::BufReader::new(std::fs::File::open(path).map_err(read_err)?)
        .read_line(&mut line)
        .map_err(read_err)?;
    Ok(line.trim().to_string())
}

/// Read every file (FRF or modal table) into one set of measured modes. FRF rows of all
/// files are pooled first, so that each position is identified once over every channel pair
/// measured there (the channels share poles).
pub fn load(paths: &[PathBuf], opts: &IdentifyOptions) -> Result<MeasuredModes, MeasuredError> {
    let mut out = MeasuredModes::default();
    let mut frf_rows = Vec::new();
    let mut first_frf: Option<PathBuf> = None;
    let mut seen: BTreeMap<(i64, usize), PathBuf> = BTreeMap::new();
    for path in paths {
        let h = header(path)?;
        let cols: Vec<&str> = h.split(',').map(str::trim).collect();
        if cols.contains(&"re") && cols.contains(&"im") {
            frf_rows.extend(read_frf_csv(path)?);
            first_frf.get_or_insert_with(|| path.clone());
        } else if cols.contains(&"mode") && cols.contains(&"freq_hz") {
            for r in identify::read_modal_table(path).map_err(MeasuredError::Table)? {
                let key = ((r.position_m * 1e9).round() as i64, r.mode as usize);
                if seen.insert(key, path.clone()).is_some() {
                    return Err(MeasuredError::Duplicate {
                        file: path.clone(),
                        position_m: r.position_m,
                        mode: r.mode as usize,
                    });
                }
                out.modes.push(MeasuredMode {
                    position_m: r.position_m,
                    mode: r.mode as usize,
                    freq_hz: r.freq_hz,
                    damping_ratio: r.damping_ratio,
                    freq_rel_sigma: None,
                    visibility: BTreeMap::new(),
                });
            }
        } else {
            return Err(MeasuredError::Format {
                file: path.clone(),
                header: h,
            });
        }
    }
    if let Some(file) = first_frf {
        let ident_err = |source| MeasuredError::Identify {
            file: file.clone(),
            source,
        };
        let groups = identify::group_frf_rows(&frf_rows).map_err(ident_err)?;
        let results: Vec<_> = groups
            .par_iter()
            .map(|g| identify::identify_position(g, opts))
            .collect::<Result<_, _>>()
            .map_err(ident_err)?;
        let mut band = (f64::INFINITY, 0.0f64);
        for g in &groups {
            for c in &g.channels {
                let pair = (c.input.clone(), c.output.clone());
                if !out.channels.contains(&pair) {
                    out.channels.push(pair);
                }
                if let (Some(a), Some(b)) = (c.freq_hz.first(), c.freq_hz.last()) {
                    band = (band.0.min(*a), band.1.max(*b));
                }
            }
        }
        out.band_hz = band;
        out.frfs = frf_rows;
        for p in results {
            for (k, m) in p.modes.iter().enumerate() {
                out.modes.push(MeasuredMode {
                    position_m: p.position_m,
                    mode: k + 1,
                    freq_hz: m.freq_hz,
                    damping_ratio: Some(m.damping_ratio),
                    freq_rel_sigma: Some(IDENTIFIED_FREQ_SIGMA),
                    visibility: m
                        .channels
                        .iter()
                        .map(|c| (c.channel.clone(), c.visibility.min(1.0)))
                        .collect(),
                });
            }
        }
    }
    Ok(out)
}

/// The modal-table CSV text of measured modes (what `feeddrive synth --format modal` writes).
#[must_use]
pub fn modal_table_csv(modes: &[MeasuredMode]) -> String {
    let rows: Vec<identify::ModalTableRow> = modes
        .iter()
        .map(|m| identify::ModalTableRow {
            position_m: m.position_m,
            mode: u32::try_from(m.mode).unwrap_or(u32::MAX),
            freq_hz: m.freq_hz,
            damping_ratio: m.damping_ratio,
        })
        .collect();
    identify::modal_table_csv(&rows)
}
