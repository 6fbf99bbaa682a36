//! The evaluation context of a diagnosis (stages *features → pairing*): the measured
//! modes per position, their uncertainty (independent σ and the correlated parameter scatter
//! of [`super::nuisance`]), the baseline's pairing, and the evaluation of any model against
//! them: model modes, pairs, whitened residuals. Also one candidate's bounded fit.

use super::candidates::{self, apply, Candidate};
use super::features::{self, model_modes, ChannelPair, ModelMode};
use super::{amplitudes, fit, nuisance, pairing, DiagnoseError};
use crate::linear::LinearDrive;
use crate::model::DriveModel;
use nalgebra::{DMatrix, DVector};
use rayon::prelude::*;
use std::collections::BTreeMap;

/// The evaluation context: the data, their uncertainties, and the baseline's pairing.
pub(super) struct Problem<'a> {
    pub(super) positions: Vec<f64>,
    pub(super) channels: Vec<ChannelPair>,
    pub(super) band: (f64, f64),
    /// Per position, the measured modes (ascending frequency).
    pub(super) per_position: Vec<Vec<&'a features::MeasuredMode>>,
    /// Per position and measured mode, the baseline partner's shares.
    pub(super) references: Vec<Vec<Option<BTreeMap<String, f64>>>>,
    /// Per position and measured mode, the independent σ (relative).
    pub(super) sigma: Vec<Vec<f64>>,
    /// Per position, the amplitude features: (measured mode, channel key, independent σ of
    /// `ln |A|`), after all the frequency features in the feature vector.
    pub(super) amplitudes: Vec<Vec<amplitudes::AmplitudeFeature>>,
    /// The features' covariance with the correlated parameter scatter ([`nuisance`]); None:
    /// independent σ only.
    pub(super) cov: Option<nuisance::Covariance>,
    pub(super) lin0: LinearDrive,
    /// The largest common log offset of a model's frequencies that the pairing lets go free
    /// of cost ([`Problem::pair`]): the parameter scatter (0: none).
    pub(super) offset_limit: f64,
    /// Model evaluations so far (each: the modes at the evaluated positions).
    pub(super) evaluations: std::sync::atomic::AtomicUsize,
}

/// Evaluated model: pairs and residuals.
pub(super) struct Evaluation {
    pub(super) modes: Vec<Vec<ModelMode>>,
    pub(super) pairs: Vec<Vec<Option<usize>>>,
    /// Whitened residuals (χ² = their squared norm).
    pub(super) residuals: DVector<f64>,
    /// Log frequency errors `ln(f_model/f_meas)` (unpaired: `ln 1.25`), per feature.
    pub(super) raw: DVector<f64>,
}

impl Problem<'_> {
    /// Number of features: the measured modes' frequencies and their amplitudes.
    pub(super) fn n(&self) -> usize {
        self.n_modes() + self.amplitudes.iter().map(Vec::len).sum::<usize>()
    }

    /// Number of measured modes (the frequency features, first in the feature vector).
    pub(super) fn n_modes(&self) -> usize {
        self.per_position.iter().map(Vec::len).sum()
    }

    pub(super) fn evaluate_with(
        &self,
        model: &DriveModel,
        only: Option<&[usize]>,
    ) -> Result<Evaluation, DiagnoseError> {
        self.evaluations
            .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let lin = self.lin0.with_model(model)?;
        let idx: Vec<usize> =
            only.map_or_else(|| (0..self.positions.len()).collect(), <[usize]>::to_vec);
        let xs: Vec<f64> = idx.iter().map(|&i| self.positions[i]).collect();
        let modes = model_modes(&lin, &xs, &self.channels, self.band)?;
        let pairs = self.pair(&idx, &modes);
        Ok(self.features_of(&idx, modes, pairs, only.is_some()))
    }

    /// `model`'s evaluation with the partners `pairs` (as an [`Evaluation`]'s, every
    /// position) instead of its own pairing; None where they do not carry over
    /// ([`Problem::evaluate_paired`]) or the model cannot be evaluated.
    pub(super) fn evaluate_keeping(
        &self,
        model: &DriveModel,
        pairs: &[Vec<Option<usize>>],
    ) -> Option<Evaluation> {
        self.evaluations
            .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let lin = self.lin0.with_model(model).ok()?;
        let modes = model_modes(&lin, &self.positions, &self.channels, self.band).ok()?;
        self.evaluate_paired(&modes, pairs)
    }

    /// The evaluation of the model whose modes at every position are `modes` (as an
    /// [`Evaluation`]'s) with the partners `pairs` instead of its own pairing: None where
    /// they do not fit those modes (another number of positions or of modes at one, a
    /// partner index beyond them). Model modes are in ascending frequency at each position,
    /// so a pairing carries over between two models with as many modes where no two cross.
    pub(super) fn evaluate_paired(
        &self,
        modes: &[Vec<ModelMode>],
        pairs: &[Vec<Option<usize>>],
    ) -> Option<Evaluation> {
        let n = self.positions.len();
        let fits = modes.len() == n
            && pairs.len() == n
            && (0..n).all(|p| {
                pairs[p].len() == self.per_position[p].len()
                    && pairs[p].iter().flatten().all(|&j| j < modes[p].len())
            });
        fits.then(|| {
            let idx: Vec<usize> = (0..n).collect();
            self.features_of(&idx, modes.to_vec(), pairs.to_vec(), false)
        })
    }

    /// The features of model `modes` (one list per entry of `idx`) paired as `pairs`:
    /// frequency errors, amplitude errors, whitened (under the features' covariance, its
    /// subset for the positions `idx` where `subset`).
    fn features_of(
        &self,
        idx: &[usize],
        modes: Vec<Vec<ModelMode>>,
        pairs: Vec<Vec<Option<usize>>>,
        subset: bool,
    ) -> Evaluation {
        let mut raw = Vec::new();
        let mut sig = Vec::new();
        let mut features = Vec::new();
        for (k, &p) in idx.iter().enumerate() {
            let pr = &pairs[k];
            let offset: usize = self.per_position[..p].iter().map(Vec::len).sum();
            for (i, m) in self.per_position[p].iter().enumerate() {
                raw.push(pr[i].map_or(pairing::MAX_DISTANCE.ln_1p(), |j| {
                    (modes[k][j].freq_hz / m.freq_hz).ln()
                }));
                sig.push(self.sigma[p][i]);
                features.push(offset + i);
            }
        }
        // amplitude features: ln(|A_model| / |A_measured|) of each paired mode on each channel
        // where it shows clearly. 0 where this model gives the mode no amplitude of its own
        // there (unpaired: the frequency feature carries the miss; a partner the model barely
        // shows on the channel, or one with a neighbour on it: its residue is a matter of the
        // scatter, see `amplitudes`)
        let n_modes = self.n_modes();
        for (k, &p) in idx.iter().enumerate() {
            let offset: usize = n_modes + self.amplitudes[..p].iter().map(Vec::len).sum::<usize>();
            for (t, (i, key, s)) in self.amplitudes[p].iter().enumerate() {
                let measured = self.per_position[p][*i].residues.get(key).map(|r| r.abs);
                let model = pairs[k][*i]
                    .filter(|&j| {
                        amplitudes::clear_in_model(j, &modes[k], key, measured.unwrap_or(0.0))
                    })
                    .and_then(|j| modes[k][j].residues.get(key).copied());
                raw.push(match (model, measured) {
                    (Some(a), Some(b)) if a.is_finite() && a > 0.0 && b > 0.0 => (a / b).ln(),
                    _ => 0.0,
                });
                sig.push(*s);
                features.push(offset + t);
            }
        }
        let raw = DVector::from_vec(raw);
        let residuals = match &self.cov {
            Some(c) if !subset => c.whiten(&raw),
            Some(c) => c.subset(&features).map_or_else(
                || DVector::from_element(raw.len(), f64::NAN),
                |s| s.whiten(&raw),
            ),
            None => DVector::from_fn(raw.len(), |i, _| raw[i] / sig[i]),
        };
        Evaluation {
            modes,
            pairs,
            residuals,
            raw,
        }
    }

    /// The pairs of the measured modes at positions `idx` with `modes` (one list per entry of
    /// `idx`): paired once as they are, then again with any frequency ratio between none and
    /// the model's common offset (the median log ratio of the first pairs, at most the
    /// parameter scatter) free of cost ([`pairing::pair_shifted`]), so that a model off by a
    /// common factor is paired as a calibrated one would be.
    fn pair(&self, idx: &[usize], modes: &[Vec<ModelMode>]) -> Vec<Vec<Option<usize>>> {
        let first: Vec<Vec<Option<usize>>> = idx
            .iter()
            .zip(modes)
            .map(|(&p, m)| pairing::pair(&self.per_position[p], m, &self.references[p]))
            .collect();
        if self.offset_limit <= 0.0 {
            return first;
        }
        let measured: Vec<&[&features::MeasuredMode]> = idx
            .iter()
            .map(|&p| self.per_position[p].as_slice())
            .collect();
        let offset = pairing::common_log_offset(&measured, modes, &first, self.offset_limit);
        if offset == 0.0 {
            return first;
        }
        idx.iter()
            .zip(modes)
            .map(|(&p, m)| {
                pairing::pair_shifted(&self.per_position[p], m, &self.references[p], offset)
            })
            .collect()
    }

    /// Marginal σ of feature `k` (all positions): `√C_kk`, or the independent σ.
    pub(super) fn marginal_sd(&self, k: usize) -> f64 {
        if let Some(c) = &self.cov {
            return c.sd(k);
        }
        self.sigma.iter().flatten().nth(k).copied().unwrap_or(1.0)
    }

    /// The correlated covariance ([`nuisance`]): sensitivities of the features to each
    /// parameter that acts in `baseline`, by a forward difference of 1 % at the baseline's
    /// pairing. A sensitivity beyond ±1 (a 1 % change moving a frequency by more than 1 %)
    /// is a change of partner, not a slope, and is dropped.
    pub(super) fn correlated(
        &self,
        baseline: &DriveModel,
        e0: &Evaluation,
        scatter: f64,
    ) -> Option<nuisance::Covariance> {
        self.correlated_paired(baseline, e0, scatter, false)
    }

    /// [`Problem::correlated`]; with `keep_pairs`, every perturbed model is paired as `e0`
    /// is (its sensitivities at `e0`'s pairing, not at the perturbed model's own).
    pub(super) fn correlated_paired(
        &self,
        baseline: &DriveModel,
        e0: &Evaluation,
        scatter: f64,
        keep_pairs: bool,
    ) -> Option<nuisance::Covariance> {
        if scatter <= 0.0 {
            return None;
        }
        let params: Vec<candidates::Parameter> = candidates::Parameter::ALL
            .into_iter()
            .filter(|p| p.acts_in(baseline))
            .collect();
        let h = 0.01f64;
        let cols: Vec<Option<DVector<f64>>> = params
            .par_iter()
            .map(|&p| {
                let c = Candidate {
                    id: String::new(),
                    knob: candidates::Knob::Recalibrate(p),
                    params: vec![],
                };
                let perturbed = apply(baseline, &c, &[1.0 + h]);
                let e = if keep_pairs {
                    self.evaluate_keeping(&perturbed, &e0.pairs)?
                } else {
                    self.evaluate(&perturbed).ok()?
                };
                let n_modes = self.n_modes();
                Some(DVector::from_fn(e.raw.len(), |i, _| {
                    let s = (e.raw[i] - e0.raw[i]) / h.ln_1p();
                    // a frequency moving by more than the parameter, or an amplitude by more
                    // than 5 times it, is a change of partner, not a slope
                    let (same, max) = if i < n_modes {
                        let same = e.raw[i] != pairing::MAX_DISTANCE.ln_1p()
                            && e0.raw[i] != pairing::MAX_DISTANCE.ln_1p();
                        (same, 1.0)
                    } else {
                        (e.raw[i] != 0.0 && e0.raw[i] != 0.0, 5.0)
                    };
                    if same && s.abs() <= max {
                        s
                    } else {
                        0.0
                    }
                }))
            })
            .collect();
        let n = e0.raw.len();
        let cols: Vec<DVector<f64>> = cols.into_iter().flatten().collect();
        let s = DMatrix::from_fn(n, cols.len(), |i, j| cols[j][i]);
        let indep: Vec<f64> = self
            .sigma
            .iter()
            .flatten()
            .copied()
            .chain(self.amplitudes.iter().flatten().map(|a| a.2))
            .collect();
        nuisance::Covariance::new(&indep, &s, nuisance::uniform_sd(scatter))
    }

    pub(super) fn evaluate(&self, model: &DriveModel) -> Result<Evaluation, DiagnoseError> {
        self.evaluate_with(model, None)
    }

    /// The gap: rms relative frequency error over the measured modes (unpaired ones count
    /// at the largest pairing distance).
    pub(super) fn gap(&self, e: &Evaluation) -> f64 {
        let mut s = 0.0;
        let mut n = 0usize;
        for (p, pr) in e.pairs.iter().enumerate() {
            for (i, m) in self.per_position[p].iter().enumerate() {
                let rel = pr[i].map_or(pairing::MAX_DISTANCE, |j| {
                    e.modes[p][j].freq_hz / m.freq_hz - 1.0
                });
                s += rel * rel;
                n += 1;
            }
        }
        (s / n.max(1) as f64).sqrt()
    }
}

pub(super) struct Fitted {
    pub(super) cand: Candidate,
    pub(super) values: Vec<f64>,
    pub(super) sigma: Vec<f64>,
    pub(super) chi2: f64,
    pub(super) residuals: DVector<f64>,
    pub(super) at_bound: bool,
}

impl Fitted {
    /// Every value inside its parameter's plausible range, none on a bound.
    pub(super) fn plausible(&self) -> bool {
        !self.at_bound
            && self
                .cand
                .params
                .iter()
                .zip(&self.values)
                .all(|(p, v)| (p.plausible.0..=p.plausible.1).contains(v))
    }
    /// `name = value (plausible lo…hi)` for each parameter.
    pub(super) fn describe_values(&self) -> String {
        self.cand
            .params
            .iter()
            .zip(&self.values)
            .map(|(p, v)| {
                format!(
                    "{} = {} (plausible {}…{}{})",
                    p.name,
                    fmt_sig(*v),
                    fmt_sig(p.plausible.0),
                    fmt_sig(p.plausible.1),
                    if self.at_bound {
                        "; on the search bound"
                    } else {
                        ""
                    }
                )
            })
            .collect::<Vec<_>>()
            .join(", ")
    }
    /// `id (values)`.
    pub(super) fn describe(&self) -> String {
        format!("{} ({})", self.cand.id, self.describe_values())
    }
}

/// A value with four significant digits, without float noise (`0.35`, not
/// `0.35000000000000003`).
#[must_use]
pub fn fmt_sig(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let digits = 4 - 1 - v.abs().log10().floor() as i32;
    if (0..=8).contains(&digits) {
        let s = format!("{v:.*}", usize::try_from(digits).unwrap_or(0));
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        format!("{v:.3e}")
    }
}

pub(super) fn fit_candidate(
    prob: &Problem<'_>,
    current: &DriveModel,
    cand: &Candidate,
    grid: usize,
    only: Option<&[usize]>,
    start: Option<&[f64]>,
) -> Option<Fitted> {
    let res = fit::fit_from(&cand.params, grid, start, |x| {
        let m = apply(current, cand, x);
        prob.evaluate_with(&m, only).ok().map(|e| e.residuals)
    })?;
    Some(Fitted {
        cand: cand.clone(),
        values: res.values,
        sigma: res.sigma,
        chi2: res.chi2,
        residuals: res.residuals,
        at_bound: res.at_bound,
    })
}

pub(super) fn cosine(a: &DVector<f64>, b: &DVector<f64>) -> f64 {
    let d = a.norm() * b.norm();
    if d > 0.0 {
        a.dot(b) / d
    } else {
        0.0
    }
}
