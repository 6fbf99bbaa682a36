//! Errors of the identification: unusable FRF data, bad options, bad modal-table files.

use std::path::PathBuf;

/// What went wrong in an identification. Each variant names the data (position, channel,
/// file and line), the value and what was expected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum IdentifyError {
    /// An option is out of its range.
    #[error("identify: option {name} = {value} is invalid; expected {expected}")]
    InvalidOption {
        /// The option, e.g. `"max_order"` or `"band"`.
        name: &'static str,
        /// The offending value, as text.
        value: String,
        /// What was expected.
        expected: String,
    },
    /// No FRF line lies in the band (or a channel has no lines at all).
    #[error("identify: position {position_m} m: no frequency line in {from_hz}..{to_hz} Hz in any channel; expected lines inside the band")]
    EmptyBand {
        /// Table position \[m\].
        position_m: f64,
        /// Band start \[Hz\].
        from_hz: f64,
        /// Band end \[Hz\].
        to_hz: f64,
    },
    /// A frequency or FRF value is NaN or infinite.
    #[error("identify: position {position_m} m, channel {channel}, frequency line #{index} (0-based, ascending): {field} = {value} is not finite; expected finite numbers")]
    NonFinite {
        /// Table position \[m\].
        position_m: f64,
        /// `input→output`.
        channel: String,
        /// Index of the line in the channel.
        index: usize,
        /// `freq_hz`, `re` or `im`.
        field: &'static str,
        /// The value.
        value: f64,
    },
    /// Frequencies are negative, repeated or not ascending.
    #[error("identify: position {position_m} m, channel {channel}: frequency {freq_hz} Hz (frequency line #{index}, 0-based, ascending) {problem}; expected positive, distinct frequency lines")]
    BadLines {
        /// Table position \[m\].
        position_m: f64,
        /// `input→output`.
        channel: String,
        /// Index of the line.
        index: usize,
        /// Its frequency \[Hz\].
        freq_hz: f64,
        /// What is wrong, e.g. "repeats the previous line".
        problem: String,
    },
    /// Too few lines in the band for the model order asked for.
    #[error("identify: position {position_m} m: {lines} lines in the band for model order {order}; expected at least {needed} (lower --max-order or widen the band)")]
    TooFewLines {
        /// Table position \[m\].
        position_m: f64,
        /// Lines in the band (summed over channels).
        lines: usize,
        /// The model order.
        order: usize,
        /// Lines needed.
        needed: usize,
    },
    /// A linear solve failed (the data carry no information at this order, e.g. all zero).
    #[error("identify: position {position_m} m: {what} is singular; expected FRFs that are not all zero")]
    Singular {
        /// Table position \[m\].
        position_m: f64,
        /// Which system, e.g. "the LSCF normal equations at order 12".
        what: String,
    },
    /// A modal-table file could not be read.
    #[error("{}: {message}", file.display())]
    ModalTableFile {
        /// The file.
        file: PathBuf,
        /// The cause.
        message: String,
    },
    /// A field of a modal-table file is bad.
    #[error("{}:{line}: {field} = `{value}` is invalid; expected {expected}", file.display())]
    ModalTableField {
        /// The file.
        file: PathBuf,
        /// The line (1-based, the header is line 1).
        line: usize,
        /// The column.
        field: &'static str,
        /// The value as written.
        value: String,
        /// What was expected.
        expected: String,
    },
}
