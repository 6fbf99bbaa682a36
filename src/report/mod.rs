//! Output for users: data tables (CSV, JSON), Bode plots, modes-vs-position plots along mode
//! branches, x–y and time-history plots (SVG, sharing the conventions of [`axes`]),
//! written atomically (to a temporary file next to the target, then renamed), so a failed run
//! never leaves a half-written file.

mod atomic;
pub mod axes;
mod plots;
mod tables;
mod timeseries;

pub use atomic::{check_outputs, write_atomic, OutputGroup};
pub use plots::{
    bode_svg, modes_vs_position_svg, xy_svg, xy_svg_with, BodeSeries, XyOptions, XySeries,
};
pub use tables::{
    check_frf_rows_finite, frf_csv, frf_rows, modes_json, modes_table, read_frf_csv,
    read_frf_csv_lines, FrfRow, ModeEntry, ModesReport, PositionModes, MAX_ABS_POSITION_M,
    MIN_LINES_PER_FRF,
};
pub(crate) use tables::{frf_rows_from_text, read_measured_text};
pub use timeseries::{time_series_svg, Panel, TimeSeries};

use std::path::PathBuf;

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
    /// A line of a data file is bad.
    #[error("{}:{line}: {message}", file.display())]
    Data {
        /// The file.
        file: PathBuf,
        /// The file's line (1-based, the header is line 1).
        line: u64,
        /// What is wrong, the value (cut if long) and what was expected.
        message: String,
    },
    /// Output paths that would overwrite an input, each other, or cannot be written; found
    /// before anything is written.
    #[error("{file}: {problem}")]
    Output {
        /// The output file.
        file: PathBuf,
        /// What is wrong and what was expected.
        problem: String,
    },
    /// A computed value is NaN or infinite; nothing is written.
    #[error("{file}: {what} is not finite ({value}); nothing was written")]
    NonFinite {
        /// The file that was to hold it.
        file: PathBuf,
        /// Which value, e.g. `the FRF at 50 mm, 12.5 Hz`.
        what: String,
        /// The value.
        value: String,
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
