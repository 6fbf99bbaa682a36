//! Measured FRFs of one table position, grouped by channel pair: what the identification
//! reads. Built from the rows of the FRF CSV (`report::read_frf_csv`) by [`group_frf_rows`].

use super::IdentifyError;
use crate::report::FrfRow;
use num_complex::Complex64;

/// One measured FRF: `output / input` on its own frequency lines.
#[derive(Debug, Clone, PartialEq)]
pub struct FrfChannel {
    /// Input channel name, e.g. `motor.torque`.
    pub input: String,
    /// Output channel name, e.g. `motor.angle`.
    pub output: String,
    /// Frequency lines \[Hz\], positive and strictly increasing.
    pub freq_hz: Vec<f64>,
    /// FRF values (SI), one per line.
    pub h: Vec<Complex64>,
}

impl FrfChannel {
    /// `input→output`, the name used in reports.
    #[must_use]
    pub fn name(&self) -> String {
        format!("{}→{}", self.input, self.output)
    }

    /// Time-derivative order of the output (0 displacement/angle, 1 velocity, 2
    /// acceleration), read from the channel name (`crate::linear::Channel`); 0 for names
    /// that are not channels of the model.
    #[must_use]
    /// Names that are not model channels may end in `.disp`, `.vel` or `.accel` (as the
    /// channels read from a UFF file do, e.g. `3+z.accel`): 0, 1, 2.
    pub fn output_order(&self) -> u8 {
        crate::linear::Channel::parse(&self.output).map_or_else(
            |_| match self.output.rsplit_once('.').map(|(_, q)| q) {
                Some("vel") => 1,
                Some("accel") => 2,
                _ => 0,
            },
            |c| c.order(),
        )
    }

    /// Whether input and output are channels of the drive model (`crate::linear::Channel`).
    #[must_use]
    pub fn is_drive_channel(&self) -> bool {
        crate::linear::Channel::parse(&self.input).is_ok()
            && crate::linear::Channel::parse(&self.output).is_ok()
    }
}

/// The FRFs measured at one table position (they share the drive's poles).
#[derive(Debug, Clone, PartialEq)]
pub struct PositionFrfs {
    /// Table position \[m\].
    pub position_m: f64,
    /// One entry per channel pair, in the order of first appearance in the data.
    pub channels: Vec<FrfChannel>,
}

impl PositionFrfs {
    /// `table at 200.0 mm` if every channel is a channel of the drive model, else
    /// `measured structure` (data of any structure have no table position).
    #[must_use]
    pub fn label(&self) -> String {
        if !self.channels.is_empty() && self.channels.iter().all(FrfChannel::is_drive_channel) {
            format!("table at {:.1} mm", self.position_m * 1e3)
        } else {
            "measured structure".into()
        }
    }

    /// Check that every channel has lines, finite values and positive, strictly increasing
    /// frequencies.
    pub fn validate(&self) -> Result<(), IdentifyError> {
        let x = self.position_m;
        for c in &self.channels {
            if c.freq_hz.len() != c.h.len() {
                return Err(IdentifyError::InvalidOption {
                    name: "channel",
                    value: format!(
                        "{} ({} lines, {} values)",
                        c.name(),
                        c.freq_hz.len(),
                        c.h.len()
                    ),
                    expected: "one FRF value per frequency line".into(),
                });
            }
            for (i, (&f, z)) in c.freq_hz.iter().zip(&c.h).enumerate() {
                for (field, value) in [("freq_hz", f), ("re", z.re), ("im", z.im)] {
                    if !value.is_finite() {
                        return Err(IdentifyError::NonFinite {
                            position_m: x,
                            channel: c.name(),
                            index: i,
                            field,
                            value,
                        });
                    }
                }
                let problem = if f <= 0.0 {
                    Some("is not positive".to_string())
                } else if i > 0 && f == c.freq_hz[i - 1] {
                    Some("repeats the previous line".to_string())
                } else if i > 0 && f < c.freq_hz[i - 1] {
                    Some(format!(
                        "is below the previous line {} Hz",
                        c.freq_hz[i - 1]
                    ))
                } else {
                    None
                };
                if let Some(problem) = problem {
                    return Err(IdentifyError::BadLines {
                        position_m: x,
                        channel: c.name(),
                        index: i,
                        freq_hz: f,
                        problem,
                    });
                }
            }
        }
        Ok(())
    }
}

/// Group FRF rows (any order, several positions and channel pairs mixed) by position and
/// channel pair, lines sorted by frequency. Positions are ascending; rows whose positions
/// differ by less than 1 µm belong to the same position. Errors on non-finite values and on a
/// frequency line that appears twice for one channel pair.
pub fn group_frf_rows(rows: &[FrfRow]) -> Result<Vec<PositionFrfs>, IdentifyError> {
    let mut positions: Vec<PositionFrfs> = Vec::new();
    for (i, r) in rows.iter().enumerate() {
        for (field, value) in [
            ("position_m", r.position_m),
            ("freq_hz", r.freq_hz),
            ("re", r.re),
            ("im", r.im),
        ] {
            if !value.is_finite() {
                return Err(IdentifyError::NonFinite {
                    position_m: r.position_m,
                    channel: format!("{}→{}", r.input, r.output),
                    index: i,
                    field,
                    value,
                });
            }
        }
        let p = match positions
            .iter_mut()
            .position(|p| (p.position_m - r.position_m).abs() < 1e-6)
        {
            Some(k) => &mut positions[k],
            None => {
                positions.push(PositionFrfs {
                    position_m: r.position_m,
                    channels: Vec::new(),
                });
                positions.last_mut().expect("just pushed")
            }
        };
        let c = match p
            .channels
            .iter_mut()
            .position(|c| c.input == r.input && c.output == r.output)
        {
            Some(k) => &mut p.channels[k],
            None => {
                p.channels.push(FrfChannel {
                    input: r.input.clone(),
                    output: r.output.clone(),
                    freq_hz: Vec::new(),
                    h: Vec::new(),
                });
                p.channels.last_mut().expect("just pushed")
            }
        };
        c.freq_hz.push(r.freq_hz);
        c.h.push(Complex64::new(r.re, r.im));
    }
    for p in &mut positions {
        for c in &mut p.channels {
            let mut idx: Vec<usize> = (0..c.freq_hz.len()).collect();
            idx.sort_by(|&a, &b| c.freq_hz[a].total_cmp(&c.freq_hz[b]));
            c.freq_hz = idx.iter().map(|&k| c.freq_hz[k]).collect();
            c.h = idx.iter().map(|&k| c.h[k]).collect();
        }
        p.validate()?;
    }
    positions.sort_by(|a, b| a.position_m.total_cmp(&b.position_m));
    Ok(positions)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(x: f64, i: &str, o: &str, f: f64, re: f64) -> FrfRow {
        FrfRow {
            position_m: x,
            input: i.into(),
            output: o.into(),
            freq_hz: f,
            re,
            im: 0.0,
        }
    }

    #[test]
    fn groups_by_position_and_channel_and_sorts_lines() {
        let rows = vec![
            row(0.2, "a", "b", 2.0, 2.0),
            row(0.05, "a", "b", 1.0, 1.0),
            row(0.2, "a", "b", 1.0, 1.0),
            row(0.2, "c", "d", 1.0, 5.0),
        ];
        let g = group_frf_rows(&rows).unwrap();
        assert_eq!(g.len(), 2);
        assert_eq!(g[0].position_m, 0.05);
        assert_eq!(g[1].channels.len(), 2);
        assert_eq!(g[1].channels[0].freq_hz, vec![1.0, 2.0]);
        assert_eq!(g[1].channels[0].h[1].re, 2.0);
        assert_eq!(g[1].channels[1].name(), "c→d");
    }

    #[test]
    fn repeated_line_and_nan_are_errors() {
        let rows = vec![row(0.2, "a", "b", 1.0, 1.0), row(0.2, "a", "b", 1.0, 2.0)];
        let e = group_frf_rows(&rows).unwrap_err().to_string();
        assert!(e.contains("repeats") && e.contains("a→b"), "{e}");
        let rows = vec![row(0.2, "a", "b", 1.0, f64::NAN)];
        let e = group_frf_rows(&rows).unwrap_err();
        assert!(
            matches!(e, IdentifyError::NonFinite { field: "re", .. }),
            "{e}"
        );
        let rows = vec![row(0.2, "a", "b", -1.0, 1.0)];
        assert!(group_frf_rows(&rows)
            .unwrap_err()
            .to_string()
            .contains("not positive"));
    }
}
