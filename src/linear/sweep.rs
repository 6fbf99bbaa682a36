//! Modes and FRFs over several table positions (what the CLI and the examples run).

use super::{Channel, LinearDrive, LinearError};
use crate::report::{frf_rows, FrfRow, ModesReport, PositionModes};

impl LinearDrive {
    /// Modes up to `max_hz` at each of `positions` \[m\].
    pub fn modes_report(&self, positions: &[f64], max_hz: f64) -> Result<ModesReport, LinearError> {
        let mut out = Vec::with_capacity(positions.len());
        let mut coordinates = 0;
        for &x in positions {
            let sys = self.at(x)?;
            coordinates = sys.n_coords();
            out.push(PositionModes::from_analysis(&sys.modes_below(max_hz)?));
        }
        Ok(ModesReport {
            model: self.model().name.clone(),
            coordinates,
            positions: out,
        })
    }

    /// FRF `output/input` at each of `positions` \[m\] on the frequency lines `freqs_hz`.
    pub fn frf_table(
        &self,
        input: &Channel,
        output: &Channel,
        positions: &[f64],
        freqs_hz: &[f64],
    ) -> Result<Vec<FrfRow>, LinearError> {
        let mut rows = Vec::new();
        for &x in positions {
            let sys = self.at(x)?;
            let modal = sys.modes_below(0.0)?;
            let h = sys.frf(&modal, input, output, freqs_hz)?;
            rows.extend(frf_rows(x, &input.name, &output.name, freqs_hz, &h));
        }
        Ok(rows)
    }
}

/// `n` frequency lines from `from_hz` to `to_hz` inclusive, linear or logarithmic.
#[must_use]
pub fn frequency_lines(from_hz: f64, to_hz: f64, n: usize, log: bool) -> Vec<f64> {
    if n == 1 {
        return vec![from_hz];
    }
    (0..n)
        .map(|i| {
            let a = i as f64 / (n - 1) as f64;
            if log {
                from_hz * (to_hz / from_hz).powf(a)
            } else {
                from_hz + (to_hz - from_hz) * a
            }
        })
        .collect()
}
