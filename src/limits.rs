//! Upper bounds on the sizes feeddrive accepts, and the helpers that keep error messages
//! short. Each bound is stated with its reason in `docs/limits.md`; exceeding one is an error
//! that names the bound, never an abort or a run of hours.
//!
//! The bounds are generous for real drives and measurements (the default drive uses 40 screw
//! elements and 7 balls; a large modal test has ~60 000 FRF lines) and small enough that
//! the dense linear algebra behind them fits in memory and finishes in minutes.

use std::borrow::Cow;

/// Largest drive file (URDF or model JSON) read \[bytes\]: 16 MiB (the default drive has
/// 15 kB; the XML tree of a 16 MiB file takes ~0.5 GB).
pub const MAX_DRIVE_FILE_BYTES: u64 = 16 << 20;

/// Deepest nesting of XML elements in a drive file: 100 (a URDF nests 5 deep). urdf-rs reads
/// elements recursively, so unbounded nesting would overflow the stack.
pub const MAX_XML_DEPTH: usize = 100;

/// Most XML nodes (elements, text, comments) in a drive file: 1 000 000.
pub const MAX_XML_NODES: u32 = 1_000_000;

/// Most screw finite elements: 400 (2 406 DOFs; the full model's dense eigenproblem then
/// takes ~1 min and ~0.5 GB; the default drive uses 40, converged to 0.3 %).
pub const MAX_SCREW_ELEMENTS: usize = 400;

/// Most fixed-interface modes of the reduced screw: 200 (the default is 16).
pub const MAX_SCREW_MODES: usize = 200;

/// Most balls (contact points) of the nut, summed over its ball sets: 2 000 (a real nut has
/// tens to a few hundred; each ball is one contact element evaluated every step).
pub const MAX_BALLS: usize = 2_000;

/// Largest measured-data CSV file read \[bytes\]: 128 MiB (~1.5 million FRF lines).
pub const MAX_MEASURED_FILE_BYTES: u64 = 128 << 20;

/// Most data rows of a measured-data CSV file: 1 000 000 (a large modal test has ~60 000;
/// identification builds dense least-squares systems of about rows × order).
pub const MAX_MEASURED_ROWS: usize = 1_000_000;

/// Largest magnitude of an FRF value in a measured file (SI units): 1e30. No drive's FRF
/// comes near (torque → angle ~1e-3 rad/(N·m), force → acceleration ~1 m/s²/N); beyond it
/// the squares of the least-squares problem overflow.
pub const MAX_FRF_MAGNITUDE: f64 = 1e30;

/// Most frequency lines of one computed FRF (`frf --lines`, `synth` band / `--df-hz`):
/// 100 000.
pub const MAX_FRF_LINES: usize = 100_000;

/// Most rows of one written FRF table (lines × positions × channel pairs): 2 000 000 (~140 MB
/// of CSV).
pub const MAX_OUTPUT_ROWS: usize = 2_000_000;

/// Most table positions of one command: 1 000.
pub const MAX_POSITIONS: usize = 1_000;

/// Frequencies accepted on the command line \[Hz\]: 1e-3 … 1e6 (a drive's modes lie between
/// ~10 Hz and ~10 kHz; the bounds keep `--log` sweeps and plot axes finite).
pub const FREQ_RANGE_HZ: (f64, f64) = (1e-3, 1e6);

/// Highest LSCF model order (`identify --max-order`): 200 (the default is 40).
pub const MAX_MODEL_ORDER: usize = 200;

/// Characters of a value echoed in an error message before it is cut with `…`.
pub const MAX_ECHO_CHARS: usize = 40;

/// Longest attribute value in a drive file (characters): 256, or 4 096 for a mesh
/// `filename` (a path). Names are echoed in messages, in lists of names; numbers have ~25
/// characters at most.
pub const MAX_ATTRIBUTE_CHARS: usize = 256;

/// Items of a list echoed in a message before it ends with `… (N more)`.
pub const MAX_LIST_ITEMS: usize = 20;

/// A list of names for a message: each cut by [`shorten`], at most [`MAX_LIST_ITEMS`],
/// joined by `, `.
#[must_use]
pub fn list<S: AsRef<str>>(items: &[S]) -> String {
    let mut out: Vec<String> = items
        .iter()
        .take(MAX_LIST_ITEMS)
        .map(|s| shorten(s.as_ref()).into_owned())
        .collect();
    if items.len() > MAX_LIST_ITEMS {
        out.push(format!("… ({} more)", items.len() - MAX_LIST_ITEMS));
    }
    out.join(", ")
}

/// `s` as echoed in a message: the first [`MAX_ECHO_CHARS`] characters and `…` (with the
/// total length) when it is longer.
#[must_use]
pub fn shorten(s: &str) -> Cow<'_, str> {
    match s.char_indices().nth(MAX_ECHO_CHARS) {
        None => Cow::Borrowed(s),
        Some((cut, _)) => Cow::Owned(format!("{}… ({} characters)", &s[..cut], s.chars().count())),
    }
}

/// A number as echoed in a message: plain for ordinary magnitudes, in exponent notation
/// (`1e300`, not 301 digits) for very large or very small ones.
#[must_use]
pub fn num(v: f64) -> String {
    let a = v.abs();
    if v.is_finite() && a != 0.0 && !(1e-5..1e15).contains(&a) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// Line and column (1-based, columns in characters) of byte `offset` of `bytes`; used for
/// invalid UTF-8, where the text before `offset` is valid.
#[must_use]
pub fn line_col(bytes: &[u8], offset: usize) -> (usize, usize) {
    let before = &bytes[..offset.min(bytes.len())];
    let line = before.iter().filter(|b| **b == b'\n').count() + 1;
    let start = before
        .iter()
        .rposition(|b| *b == b'\n')
        .map_or(0, |i| i + 1);
    let col = String::from_utf8_lossy(&before[start..]).chars().count() + 1;
    (line, col)
}

/// Why an input file could not be read as text.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReadTextError {
    /// The operating system refused.
    #[error("cannot read the file: {0}")]
    Io(std::io::Error),
    /// A directory where a file was expected.
    #[error("is a directory; expected a file")]
    Directory,
    /// The file exceeds its size bound.
    #[error("is larger than {limit} bytes ({what}); expected a smaller file (see docs/limits.md)")]
    TooLarge {
        /// The bound \[bytes\].
        limit: u64,
        /// What the bound is for.
        what: &'static str,
    },
    /// Not UTF-8.
    #[error(
        "{line}:{col}: invalid UTF-8 at byte {offset} (0x{byte:02x}); expected a UTF-8 text file"
    )]
    Utf8 {
        /// 1-based line of the first invalid byte.
        line: usize,
        /// 1-based column (characters).
        col: usize,
        /// Byte offset in the file.
        offset: usize,
        /// The first invalid byte.
        byte: u8,
    },
}

/// Read `path` as UTF-8 text, at most `limit` bytes (`what` says what the bound is for).
/// Devices without end (`/dev/zero`) stop at the bound; a FIFO blocks until its writer
/// closes it.
pub fn read_text(
    path: &std::path::Path,
    limit: u64,
    what: &'static str,
) -> Result<String, ReadTextError> {
    use std::io::Read;
    if path.is_dir() {
        return Err(ReadTextError::Directory);
    }
    let f = std::fs::File::open(path).map_err(ReadTextError::Io)?;
    let mut buf = Vec::new();
    f.take(limit + 1)
        .read_to_end(&mut buf)
        .map_err(ReadTextError::Io)?;
    if buf.len() as u64 > limit {
        return Err(ReadTextError::TooLarge { limit, what });
    }
    String::from_utf8(buf).map_err(|e| {
        let offset = e.utf8_error().valid_up_to();
        let bytes = e.as_bytes();
        let (line, col) = line_col(bytes, offset);
        ReadTextError::Utf8 {
            line,
            col,
            offset,
            byte: bytes.get(offset).copied().unwrap_or(0),
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shorten_cuts_long_values_and_keeps_short_ones() {
        assert_eq!(shorten("0.6"), "0.6");
        let long = "9".repeat(300);
        let s = shorten(&long);
        assert!(
            s.starts_with(&"9".repeat(40)) && s.ends_with("… (300 characters)"),
            "{s}"
        );
        assert_eq!(num(1e300), "1e300");
        assert_eq!(num(0.6), "0.6");
        assert_eq!(num(-2.1e11), "-210000000000");
    }

    #[test]
    fn utf8_errors_have_line_and_column() {
        let p = std::env::temp_dir().join(format!("feeddrive-utf8-{}", std::process::id()));
        std::fs::write(&p, b"ab\ncd\xffe").unwrap();
        let e = read_text(&p, 100, "test").unwrap_err().to_string();
        assert_eq!(
            e,
            "2:3: invalid UTF-8 at byte 5 (0xff); expected a UTF-8 text file"
        );
        std::fs::write(&p, vec![b'a'; 101]).unwrap();
        assert!(matches!(
            read_text(&p, 100, "test"),
            Err(ReadTextError::TooLarge { .. })
        ));
        let _ = std::fs::remove_file(&p);
        assert!(matches!(
            read_text(&std::env::temp_dir(), 100, "test"),
            Err(ReadTextError::Directory)
        ));
    }
}
