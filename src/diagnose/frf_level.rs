//! The FRF-level comparison of a diagnosis: every measured FRF against the baseline's and
//! the updated model's on the same lines, rms dB errors per octave band.

use super::problem::Problem;
use super::{BandError, DiagnoseError, FrfCurves};
use crate::linear::LinearError;
use crate::model::DriveModel;

/// The FRF-level comparison: every measured FRF against the baseline's and the updated
/// model's on the same lines, as rms dB errors per octave band (bands from the lowest line,
/// doubling).
pub(super) fn frf_level(
    prob: &Problem<'_>,
    baseline: &DriveModel,
    updated: &DriveModel,
    rows: &[crate::report::FrfRow],
) -> Result<(Vec<BandError>, Vec<FrfCurves>), DiagnoseError> {
    if rows.is_empty() {
        return Ok((vec![], vec![]));
    }
    let groups = crate::identify::group_frf_rows(rows).map_err(|e| {
        DiagnoseError::Model(LinearError::Eigen {
            x_t: f64::NAN,
            message: format!("measured FRFs: {e}"),
        })
    })?;
    let lb = prob.lin0.with_model(baseline)?;
    let lu = prob.lin0.with_model(updated)?;
    let mut bands = Vec::new();
    let mut curves = Vec::new();
    for g in &groups {
        let fmax = g
            .channels
            .iter()
            .filter_map(|c| c.freq_hz.last().copied())
            .fold(0.0, f64::max);
        let (sb, su) = (lb.at(g.position_m)?, lu.at(g.position_m)?);
        let (ab, au) = (sb.modes_below(fmax * 2.0)?, su.modes_below(fmax * 2.0)?);
        for c in &g.channels {
            let (ci, co) = (
                crate::linear::Channel::parse(&c.input).map_err(LinearError::from)?,
                crate::linear::Channel::parse(&c.output).map_err(LinearError::from)?,
            );
            let hb = sb.frf(&ab, &ci, &co, &c.freq_hz)?;
            let hu = su.frf(&au, &ci, &co, &c.freq_hz)?;
            let db = |m: &num_complex::Complex64, h: &num_complex::Complex64| {
                20.0 * (m.norm().max(1e-300) / h.norm().max(1e-300)).log10()
            };
            let f0 = c.freq_hz.first().copied().unwrap_or(1.0).max(1e-3);
            let mut lo = f0;
            while lo < fmax {
                let hi = 2.0 * lo;
                let idx: Vec<usize> = (0..c.freq_hz.len())
                    .filter(|&i| c.freq_hz[i] >= lo && c.freq_hz[i] < hi)
                    .collect();
                if !idx.is_empty() {
                    let rms = |h: &[num_complex::Complex64]| {
                        (idx.iter().map(|&i| db(&h[i], &c.h[i]).powi(2)).sum::<f64>()
                            / idx.len() as f64)
                            .sqrt()
                    };
                    bands.push(BandError {
                        position_m: g.position_m,
                        channel: format!("{}→{}", c.input, c.output),
                        band_hz: (lo, hi.min(fmax)),
                        lines: idx.len(),
                        rms_db_before: rms(&hb),
                        rms_db_after: rms(&hu),
                    });
                }
                lo = hi;
            }
            curves.push(FrfCurves {
                position_m: g.position_m,
                input: c.input.clone(),
                output: c.output.clone(),
                freq_hz: c.freq_hz.clone(),
                measured: c.h.clone(),
                baseline: hb,
                updated: hu,
            });
        }
    }
    Ok((bands, curves))
}
