//! Output for users: data tables (CSV, JSON), Bode plots, modes-vs-position plots along mode
//! branches, x–y and time-history plots (SVG, sharing the conventions of [`axes`]),
//! written atomically (to a temporary file next to the target, then renamed), so a failed run
//! never leaves a half-written file.

pub mod axes;
mod plots;
mod tables;
mod timeseries;

pub use plots::{
    bode_svg, modes_vs_position_svg, xy_svg, xy_svg_with, BodeSeries, XyOptions, XySeries,
};
pub use tables::{
    frf_csv, frf_rows, modes_json, modes_table, read_frf_csv, FrfRow, ModeEntry, ModesReport,
    PositionModes,
};
pub use timeseries::{time_series_svg, Panel, TimeSeries};

use std::io::Write;
use std::path::{Path, PathBuf};

/// Errors when writing or reading result files.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReportError {
    /// Writing failed.
    #[error("{file}: cannot write: {source}")]
    Write {
        /// The file.
        file: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// Reading failed.
    #[error("{file}: cannot read: {message}")]
    Read {
        /// The file.
        file: PathBuf,
        /// The cause.
        message: String,
    },
    /// The updated model could not be written into a copy of its drive file (the other
    /// result files are written).
    #[error(
        "{file}: cannot write the updated model as a URDF (updated_model.json holds it): {source}"
    )]
    UpdatedModel {
        /// The URDF that was to be written.
        file: PathBuf,
        /// Why.
        source: Box<crate::urdf::UrdfError>,
    },
    /// A plot could not be drawn.
    #[error("plot {file}: {message}")]
    Plot {
        /// The file.
        file: PathBuf,
        /// The cause.
        message: String,
    },
}

/// Write `contents` to `path` atomically (temporary file in the same directory, then rename).
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<(), ReportError> {
    let err = |source| ReportError::Write {
        file: path.to_path_buf(),
        source,
    };
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).map_err(err)?;
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    let tmp = dir.join(format!(".{name}.tmp{}", std::process::id()));
    let mut f = std::fs::File::create(&tmp).map_err(err)?;
    f.write_all(contents).map_err(err)?;
    f.sync_all().map_err(err)?;
    drop(f);
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        err(e)
    })
}
