//! The universal file format's function records, data set 58 (ASCII) and 58b (binary): what
//! modal-test systems (LMS Test.Lab, m+p, Brüel & Kjær, pyuff/sdypy) export FRFs and coherences
//! in, read by [`read_uff58`] / [`parse_uff58`] and written by [`uff58_bytes`]; modal results go
//! back out as data set 55 (complex mode shapes, [`uff55_bytes`]).
//!
//! A data set sits between two lines holding `-1` in columns 1–6; its second line holds its type
//! (`58`, or `58b` followed by the binary layout). Data sets of other types are skipped. A
//! record 58 has eleven header lines (records 1–11) and then the data (record 12):
//!
//! | record | fields read |
//! |---|---|
//! | 1–5 | `id1`–`id5` (80 characters each: description, name, date, …) |
//! | 6 | function type (4 FRF, 6 coherence, …), function id, version, load case, response entity, **node**, **direction**, reference entity, **node**, **direction** (`I5,I10,I5,I10,1X,A10,I10,I4,1X,A10,I10,I4`) |
//! | 7 | ordinate data type (2 real single, 4 real double, 5 complex single, 6 complex double), number of points, abscissa spacing (1 even, 0 uneven), abscissa minimum, increment, z-axis value |
//! | 8–11 | abscissa, ordinate (numerator), ordinate denominator, z axis: specific data type (8 displacement, 11 velocity, 12 acceleration, 13 excitation force, 18 frequency, …), length/force/temperature unit exponents, label, unit label |
//! | 12 | the values: `y` (even spacing) or `x, y` pairs (uneven), complex `y` as `re, im` |
//!
//! ASCII values are read as whitespace-separated numbers (a Fortran `D` exponent is accepted;
//! fields with no blank between them are split at the sign).
//! In 58b the identifier line gives the byte order (1 little, 2 big endian), the floating-point
//! format (2 IEEE 754, the only one read), the number of ASCII lines (11) and of bytes; the values
//! follow the eleventh line in the order of the ASCII record, all of the ordinate's precision
//! (single: 4 bytes, double: 8; uneven abscissae included), as pyuff writes and reads them.
//! Directions: 0 scalar, ±1..3 ±X/Y/Z, ±4..6 ±rotation about X/Y/Z.
//!
//! Errors ([`UffError`]) name the file, the data set (its index in the file and first line), the
//! record, the line, the value and what was expected.
//!
//! # References
//! * Structural Dynamics Research Corporation, *I-DEAS Universal File Format*, data sets 55 and
//!   58 (the text reproduced in pyuff's `dataset_58.py`).
//! * UC-SDRL, *The binary 58 universal file format* (same source).

mod read;
mod uff55;
mod write;

pub use read::{parse_uff58, read_uff58};
pub use uff55::{uff55_bytes, Uff55Mode};
pub use write::uff58_bytes;

use num_complex::Complex64;
use std::path::PathBuf;

/// Function type 4 of record 6: frequency response function.
pub const FUNCTION_FRF: i32 = 4;
/// Function type 6 of record 6: coherence.
pub const FUNCTION_COHERENCE: i32 = 6;

/// A node and direction of a UFF record: a degree of freedom of the test structure.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize)]
pub struct Dof {
    /// Node (point) number.
    pub node: i64,
    /// Direction code: 0 scalar, ±1..3 ±X/Y/Z, ±4..6 ±rotation about X/Y/Z.
    pub dir: i32,
}

impl Dof {
    /// Parse a name written by [`Dof::name`] (`3+z`, `12-ry`, `7`).
    #[must_use]
    pub fn parse(name: &str) -> Option<Self> {
        let k = name.find(['+', '-']).unwrap_or(name.len());
        let node: i64 = name[..k].parse().ok()?;
        if k == name.len() {
            return Some(Self { node, dir: 0 });
        }
        let sign = if name[k..].starts_with('-') { -1 } else { 1 };
        let axis = match &name[k + 1..] {
            "x" => 1,
            "y" => 2,
            "z" => 3,
            "rx" => 4,
            "ry" => 5,
            "rz" => 6,
            _ => return None,
        };
        Some(Self {
            node,
            dir: sign * axis,
        })
    }

    /// The DOF as text: node, sign and axis, e.g. `3+z`, `12-ry`, or the node alone for a
    /// scalar (direction 0).
    #[must_use]
    pub fn name(&self) -> String {
        let axis = match self.dir.unsigned_abs() {
            0 => return self.node.to_string(),
            1 => "x",
            2 => "y",
            3 => "z",
            4 => "rx",
            5 => "ry",
            6 => "rz",
            _ => return format!("{}:{}", self.node, self.dir),
        };
        let sign = if self.dir < 0 { '-' } else { '+' };
        format!("{}{sign}{axis}", self.node)
    }
}

/// One axis of records 8–11: what the numbers are and in which units.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct AxisSpec {
    /// Specific data type (0 unknown, 8 displacement, 11 velocity, 12 acceleration, 13
    /// excitation force, 17 time, 18 frequency, …).
    pub data_type: i32,
    /// Length unit exponent.
    pub length_exp: i32,
    /// Force unit exponent.
    pub force_exp: i32,
    /// Temperature unit exponent.
    pub temperature_exp: i32,
    /// Axis label (at most 20 characters).
    pub label: String,
    /// Unit label (at most 20 characters).
    pub units: String,
}

impl AxisSpec {
    /// An axis of `data_type` with a label and unit label.
    #[must_use]
    pub fn new(data_type: i32, label: &str, units: &str) -> Self {
        Self {
            data_type,
            label: label.into(),
            units: units.into(),
            ..Default::default()
        }
    }
}

/// One function record (data set 58 or 58b): an FRF, a coherence or any other function of one
/// response DOF over one reference DOF.
#[derive(Debug, Clone, PartialEq)]
pub struct Uff58Record {
    /// Records 1–5 (`id1`: description, `id2`: name, `id3`: date, …), trailing blanks removed.
    pub ids: [String; 5],
    /// Function type (record 6): [`FUNCTION_FRF`], [`FUNCTION_COHERENCE`], 1 time response, …
    pub function_type: i32,
    /// Function identification number.
    pub function_id: i32,
    /// Version or sequence number.
    pub version: i32,
    /// Load case identification number.
    pub load_case: i32,
    /// Response entity name (at most 10 characters).
    pub response_entity: String,
    /// Response node and direction.
    pub response: Dof,
    /// Reference entity name (at most 10 characters).
    pub reference_entity: String,
    /// Reference node and direction.
    pub reference: Dof,
    /// Ordinate data type of record 7 as read (2, 4, 5 or 6); the writer writes 4 (real) or 6
    /// (complex) whatever it says.
    pub ordinate_type: i32,
    /// z-axis value (record 7).
    pub z_value: f64,
    /// Abscissa axis (record 8).
    pub abscissa: AxisSpec,
    /// Ordinate numerator axis (record 9).
    pub ordinate: AxisSpec,
    /// Ordinate denominator axis (record 10).
    pub denominator: AxisSpec,
    /// z axis (record 11).
    pub z_axis: AxisSpec,
    /// Abscissa values (e.g. frequency lines \[Hz\]), one per point.
    pub x: Vec<f64>,
    /// Ordinate values, one per point (imaginary part 0 for real data).
    pub y: Vec<Complex64>,
    /// Whether the ordinate is complex (types 5, 6).
    pub complex: bool,
}

impl Uff58Record {
    /// A complex FRF record (function type 4) of `response` over `reference`, ordinate of
    /// specific data type `ordinate_type` (8 displacement, 11 velocity, 12 acceleration) over
    /// excitation force, abscissa in Hz.
    #[must_use]
    pub fn frf(
        response: Dof,
        reference: Dof,
        ordinate_type: i32,
        freq_hz: Vec<f64>,
        h: Vec<Complex64>,
    ) -> Self {
        let (label, units) = match ordinate_type {
            8 => ("Displacement", "m"),
            11 => ("Velocity", "m/s"),
            12 => ("Acceleration", "m/s^2"),
            _ => ("NONE", "NONE"),
        };
        Self {
            ids: [
                "FRF".into(),
                "NONE".into(),
                "NONE".into(),
                "NONE".into(),
                "NONE".into(),
            ],
            function_type: FUNCTION_FRF,
            function_id: 0,
            version: 0,
            load_case: 0,
            response_entity: "NONE".into(),
            response,
            reference_entity: "NONE".into(),
            reference,
            ordinate_type: 6,
            z_value: 0.0,
            abscissa: AxisSpec::new(18, "Frequency", "Hz"),
            ordinate: AxisSpec::new(ordinate_type, label, units),
            denominator: AxisSpec::new(13, "Force", "N"),
            z_axis: AxisSpec::new(0, "NONE", "NONE"),
            x: freq_hz,
            y: h,
            complex: true,
        }
    }

    /// The FRF's output quantity from the ordinate's specific data type: `Some(0)`
    /// displacement (receptance), `Some(1)` velocity (mobility), `Some(2)` acceleration
    /// (accelerance), `None` for any other type.
    #[must_use]
    pub fn output_order(&self) -> Option<u8> {
        match self.ordinate.data_type {
            8 => Some(0),
            11 => Some(1),
            12 => Some(2),
            _ => None,
        }
    }
}

/// A UFF file that cannot be read: the file, the data set, record and line, the value and what
/// was expected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}: data set #{dataset} (starting at line {start_line}), record {record}, line {line}: {field} = {value:?}; expected {expected}", file.display())]
pub struct UffError {
    /// The file.
    pub file: PathBuf,
    /// 1-based index of the data set in the file (all types counted).
    pub dataset: usize,
    /// Line of the data set's opening `-1` (1-based).
    pub start_line: usize,
    /// Record of the data set (1–12; 0 for its identifier line).
    pub record: usize,
    /// Line of the file (1-based).
    pub line: usize,
    /// The field.
    pub field: String,
    /// The offending text.
    pub value: String,
    /// What was expected.
    pub expected: String,
}

/// Whether `bytes` look like a universal file: the first non-blank line is `-1`.
#[must_use]
pub fn looks_like_uff(bytes: &[u8]) -> bool {
    let head = &bytes[..bytes.len().min(4096)];
    String::from_utf8_lossy(head)
        .lines()
        .map(str::trim)
        .find(|l| !l.is_empty())
        .is_some_and(|l| l == "-1")
}
