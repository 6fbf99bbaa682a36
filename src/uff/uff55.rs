//! Writing identified complex modes as data set 55 (data at nodes): analysis type 3 (complex
//! eigenvalue, first order), data characteristic 2 (three translations per node), complex data.

use super::write::fortran_e;
use num_complex::Complex64;
use std::fmt::Write;

/// One complex mode for data set 55.
#[derive(Debug, Clone, PartialEq)]
pub struct Uff55Mode {
    /// Mode number (1-based).
    pub number: usize,
    /// Pole `s = −ζω + iω√(1−ζ²)` \[rad/s\] (record 8's eigenvalue).
    pub pole: Complex64,
    /// Per node: node number and the complex shape in X, Y, Z (0 where a direction was not
    /// measured).
    pub shape: Vec<(i64, [Complex64; 3])>,
}

/// The modes as a universal file of data sets 55 (ASCII, values `E13.5`), one per mode, with
/// `description` as `id1`. Modal A and B of record 8 are written as 0.
#[must_use]
pub fn uff55_bytes(modes: &[Uff55Mode], description: &str) -> Vec<u8> {
    let mut s = String::new();
    for m in modes {
        let _ = writeln!(s, "{:>6}\n{:>6}{:74}", -1, 55, "");
        let id1: String = description.chars().take(80).collect();
        let _ = writeln!(s, "{id1:<80}");
        let _ = writeln!(s, "{:<80}", format!("mode {}", m.number));
        for _ in 0..3 {
            let _ = writeln!(s, "{:<80}", "NONE");
        }
        // model type 1, analysis 3, characteristic 2, specific type 8 (displacement), data
        // type 5 (complex), 3 values per node
        let _ = writeln!(s, "{:>10}{:>10}{:>10}{:>10}{:>10}{:>10}", 1, 3, 2, 8, 5, 3);
        let _ = writeln!(s, "{:>10}{:>10}{:>10}{:>10}", 2, 6, 1, m.number);
        let rec8 = [m.pole.re, m.pole.im, 0.0, 0.0, 0.0, 0.0];
        for v in rec8 {
            s.push_str(&fortran_e(v, 13, 5));
        }
        s.push('\n');
        for (node, v) in &m.shape {
            let _ = writeln!(s, "{node:>10}");
            for z in v {
                s.push_str(&fortran_e(z.re, 13, 5));
                s.push_str(&fortran_e(z.im, 13, 5));
            }
            s.push('\n');
        }
        let _ = writeln!(s, "{:>6}", -1);
    }
    s.into_bytes()
}
