//! The discrepancy workflow: find where a model and a measurement disagree, name the missing
//! effect, add it, and show the gap shrink.
//!
//! 1. **Features**: measured modes per table position (a modal table, or modes identified from
//!    FRFs), and the same from the model ([`features`]).
//! 2. **Pair** measured with model modes by frequency and shape ([`pairing`]); the baseline's
//!    partner's kinetic-energy shares track each mode through every parameter change.
//! 3. **Locate**: per mode and position, the relative frequency error, normalised by its
//!    uncertainty `σ² = σ_meas² + σ_model²` (identification uncertainty, and a stated model
//!    tolerance for the parameters nobody measured to better than a few percent).
//! 4. **Explain**: every candidate ([`candidates`]: each effect of the vocabulary the baseline
//!    lacks, each existing parameter recalibrated alone) is fitted by bounded least squares
//!    ([`fit`]) and scored by the Bayesian information criterion with known variance,
//!    `BIC = χ² + k·ln n` (Schwarz 1978), `n` features, `k` fitted parameters.
//! 5. **Decide** ([`Verdict`]): `none` when the baseline's χ² is within the 99 % quantile of
//!    χ²(n) (the data's noise explains the gap; false-alarm rate 1 % when σ is right);
//!    otherwise the best candidate is added if it lowers the BIC by at least 10 ("very strong"
//!    on Kass & Raftery's 1995 scale) and no runner-up is within 6 ("strong"), else
//!    `ambiguous`; greedy, one effect at a time, while the remaining χ² is significant;
//!    `named` only if what was added removes at least 70 % of the excess `χ² − n`, else
//!    `unexplained`.
//! 6. **Add** the effect(s) to the model and re-simulate: the gap before and after.

pub mod candidates;
pub mod features;
pub mod fit;
pub mod levels;
pub mod measured;
pub mod nuisance;
pub mod pairing;
pub mod report;
pub mod synth;
pub mod time_domain;
pub mod trials;

use crate::linear::{LinearDrive, LinearError, LinearOptions};
use crate::model::DriveModel;
use candidates::{apply, Candidate, NONLINEAR};
use features::{default_channels, model_modes, ChannelPair, MeasuredModes, ModelMode};
use nalgebra::{DMatrix, DVector};
use rayon::prelude::*;
use serde::Serialize;
use std::collections::BTreeMap;

/// Why a diagnosis could not be made.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DiagnoseError {
    /// The model could not be evaluated.
    #[error("baseline model: {0}")]
    Model(#[from] LinearError),
    /// No measured modes.
    #[error("the measured data hold no modes (need at least one mode at one position)")]
    NoData,
    /// Some measured modes state an excitation level and some do not.
    #[error("{with} measured modes state an excitation level (a `level` column) and {without} do not; give the level for every file or for none")]
    MixedLevels {
        /// Modes with a level.
        with: usize,
        /// Modes without.
        without: usize,
    },
    /// The time-domain check failed.
    #[error("time-domain check: {0}")]
    TimeDomain(String),
    /// A candidate id is not known for this model.
    #[error("unknown candidate `{id}` for this model; expected one of: {expected}")]
    UnknownCandidate {
        /// The id.
        id: String,
        /// The ids this model offers.
        expected: String,
    },
    /// A measured position is outside the model's travel.
    #[error("measured position {position_m} m is outside the model's travel [{min_m}, {max_m}] m")]
    Position {
        /// Position.
        position_m: f64,
        /// Travel start.
        min_m: f64,
        /// Travel end.
        max_m: f64,
    },
}

impl DiagnoseError {
    /// A time-domain check failure from any error.
    pub(crate) fn time_domain(e: impl std::fmt::Display) -> Self {
        DiagnoseError::TimeDomain(e.to_string())
    }
}

/// Settings of the statistics (defaults stated in the module docs).
#[derive(Debug, Clone, Serialize)]
pub struct DiagnoseOptions {
    /// Independent relative frequency tolerance of the model per mode, for what the
    /// correlated parameter scatter does not cover: the reduction's error, the linearisation
    /// of the scatter (default 0.003).
    pub model_tolerance: f64,
    /// Half-width of the uniform scatter of every parameter nobody measured (stiffnesses,
    /// masses), the same offset at every position: enters the features' covariance through
    /// the model's sensitivities ([`nuisance`]; default 0.03, i.e. ±3 %). 0 switches the
    /// correlated model off (then `model_tolerance` alone, independent per mode).
    pub parameter_scatter: f64,
    /// Relative frequency uncertainty of measured modes that do not state one (a published
    /// modal table; default 0.005).
    pub default_freq_sigma: f64,
    /// Quantile of χ²(n) below which the gap is noise (default 0.99).
    pub significance: f64,
    /// BIC gain an added effect needs (default 10).
    pub min_bic_gain: f64,
    /// BIC distance within which two candidates are equally good (default 6).
    pub ambiguity_bic: f64,
    /// Fraction of the excess χ² the named effect(s) must remove (default 0.7).
    pub explained_fraction: f64,
    /// Most effects added one after the other (default 3).
    pub max_effects: usize,
    /// Grid points per parameter before the Levenberg–Marquardt refinement (default 9).
    pub grid: usize,
    /// The time-domain check of a level-dependent discrepancy ([`time_domain`]).
    pub time_domain: time_domain::CheckOptions,
}

impl DiagnoseOptions {
    /// A typical frequency tolerance of one mode, independent part and scatter together:
    /// `√(model_tolerance² + 2·(½·a/√3)²)` (a frequency moves by about half the relative
    /// change of a stiffness or a mass, two of which matter per mode): 1.3 % at the defaults.
    /// Used where one number per mode is needed (the time-domain check, the separating
    /// measurement), not in the χ² (which uses the correlated covariance).
    #[must_use]
    pub fn per_mode_tolerance(&self) -> f64 {
        let s = 0.5 * nuisance::uniform_sd(self.parameter_scatter);
        (self.model_tolerance.powi(2) + 2.0 * s * s).sqrt()
    }
}

impl Default for DiagnoseOptions {
    fn default() -> Self {
        DiagnoseOptions {
            model_tolerance: 0.003,
            parameter_scatter: 0.03,
            default_freq_sigma: 0.005,
            significance: 0.99,
            min_bic_gain: 10.0,
            ambiguity_bic: 6.0,
            explained_fraction: 0.7,
            max_effects: 3,
            grid: 9,
            time_domain: time_domain::CheckOptions::default(),
        }
    }
}

/// The four verdicts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Verdict {
    /// An effect (or a recalibrated parameter) explains the gap.
    Named,
    /// Two or more candidates explain it about equally.
    Ambiguous,
    /// No candidate removes most of the excess.
    Unexplained,
    /// The gap is within the noise.
    None,
}

/// One candidate's fit.
#[derive(Debug, Clone, Serialize)]
pub struct CandidateScore {
    /// `effect-id` or `parameter:<name>`.
    pub effect: String,
    /// BIC (lower is better).
    pub score: f64,
    /// χ² after the fit.
    pub chi2: f64,
    /// Fraction of the excess χ² (over the step's starting point) removed.
    pub removed_fraction: f64,
    /// Fitted values.
    pub params: BTreeMap<String, f64>,
    /// Their standard uncertainties.
    pub sigma: BTreeMap<String, f64>,
    /// A parameter ended on its bound (the candidate wanted more than allowed).
    pub at_bound: bool,
    /// Every fitted value inside its plausible range and none on a bound: only plausible
    /// candidates can be named (an implausible recalibration is a stand-in, not an
    /// explanation).
    pub plausible: bool,
    /// Greedy step (0: first effect).
    pub step: usize,
    /// Prediction test: mean χ² per feature on each position left out of the fit (fit on the
    /// others), for the best two candidates of the first step with ≥ 3 positions.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub held_out_chi2_per_feature: Option<f64>,
    /// How parallel this candidate's change of the residuals is to the winner's (cosine).
    pub parallel_to_best: f64,
}

/// Per measured mode: the disagreement before and after.
#[derive(Debug, Clone, Serialize)]
pub struct Finding {
    /// Table position \[m\].
    pub position_m: f64,
    /// Measured mode number.
    pub mode: usize,
    /// Measured frequency \[Hz\].
    pub measured_hz: f64,
    /// Paired baseline frequency \[Hz\] (None: no partner).
    pub model_hz: Option<f64>,
    /// Paired updated-model frequency \[Hz\].
    pub updated_hz: Option<f64>,
    /// Relative error before, `f_model/f_meas − 1`.
    pub rel_error_before: Option<f64>,
    /// Relative error after.
    pub rel_error_after: Option<f64>,
    /// Normalised residual before (σ units).
    pub sigma_before: f64,
    /// Normalised residual after.
    pub sigma_after: f64,
    /// Measured damping ratio.
    pub measured_damping: Option<f64>,
    /// Baseline damping ratio of the partner.
    pub model_damping: Option<f64>,
    /// Dominant motion of the baseline partner.
    pub dominant: Option<String>,
}

/// FRF-level disagreement of one channel pair at one position in one octave band:
/// `rms(20·log10(|H_model| / |H_measured|))` over the band's lines \[dB\].
#[derive(Debug, Clone, Serialize)]
pub struct BandError {
    /// Table position \[m\].
    pub position_m: f64,
    /// `input→output`.
    pub channel: String,
    /// Band \[Hz\].
    pub band_hz: (f64, f64),
    /// Lines in the band.
    pub lines: usize,
    /// Baseline \[dB\].
    pub rms_db_before: f64,
    /// Updated model \[dB\].
    pub rms_db_after: f64,
}

/// Measured, baseline and updated FRF of one channel pair at one position (for plots).
#[derive(Debug, Clone)]
pub struct FrfCurves {
    /// Table position \[m\].
    pub position_m: f64,
    /// Input channel.
    pub input: String,
    /// Output channel.
    pub output: String,
    /// Lines \[Hz\].
    pub freq_hz: Vec<f64>,
    /// Measured.
    pub measured: Vec<num_complex::Complex64>,
    /// Baseline model.
    pub baseline: Vec<num_complex::Complex64>,
    /// Updated model.
    pub updated: Vec<num_complex::Complex64>,
}

/// The result of a diagnosis; the field names of its JSON form are an interface.
#[derive(Debug, Clone, Serialize)]
pub struct Diagnosis {
    /// The verdict.
    pub verdict: Verdict,
    /// The named effect (`<id>`, `parameter:<name>`), the best candidate if ambiguous, or
    /// `none`.
    pub effect: String,
    /// Every effect added, in order (greedy).
    pub effects: Vec<String>,
    /// Candidates as good as the best (ambiguous verdict).
    pub ambiguous_with: Vec<String>,
    /// With an `unexplained` verdict: the candidate that fitted best although implausible
    /// (outside its plausible range), with its values — the best partial explanation.
    pub partial: Option<String>,
    /// Which extra measurement would separate ambiguous candidates.
    pub separating_measurement: Option<String>,
    /// What the gap measures.
    pub gap_metric: String,
    /// Gap of the baseline.
    pub gap_before: f64,
    /// Gap after adding the named effect(s).
    pub gap_after: f64,
    /// χ² of the baseline.
    pub chi2_before: f64,
    /// χ² after.
    pub chi2_after: f64,
    /// The χ²(n) quantile below which the gap is noise.
    pub chi2_threshold: f64,
    /// Number of features (measured modes).
    pub features: usize,
    /// Every candidate fitted, best first per step.
    pub candidates: Vec<CandidateScore>,
    /// Per measured mode.
    pub findings: Vec<Finding>,
    /// Where the disagreement sits (sentences).
    pub located: Vec<String>,
    /// Why the winner won (sentences).
    pub evidence: Vec<String>,
    /// Effects not tested by a linear model.
    pub not_tested: Vec<String>,
    /// FRF-level error per octave band, position and channel pair (FRF data only).
    pub frf_bands: Vec<BandError>,
    /// The FRFs behind `frf_bands` (for the report's Bode plots).
    #[serde(skip)]
    pub frf_curves: Vec<FrfCurves>,
    /// The comparison of excitation levels (data with a `level` column at two or more
    /// levels).
    pub level_dependence: Option<levels::LevelDependence>,
    /// The time-domain check of each routed nonlinear candidate (when the levels disagree).
    pub time_domain_checks: Vec<time_domain::TimeDomainCheck>,
    /// Path of the updated model file (set by the writer): `updated_model.urdf` when the model
    /// came from a URDF, else `updated_model.json`.
    pub updated_model: Option<String>,
    /// Path of the updated model as JSON (set by the writer, always written).
    pub updated_model_json: Option<String>,
    /// Statistics settings used.
    pub options: DiagnoseOptions,
    /// The updated model.
    #[serde(skip)]
    pub updated: DriveModel,
}

/// Wilson–Hilferty approximation of the `p` quantile of χ²(k) (Wilson & Hilferty 1931;
/// within 0.5 % for k ≥ 3): `k (1 − 2/(9k) + z_p √(2/(9k)))³`.
#[must_use]
pub fn chi2_quantile(p: f64, k: usize) -> f64 {
    let k = k.max(1) as f64;
    let z = normal_quantile(p);
    let a = 2.0 / (9.0 * k);
    k * (1.0 - a + z * a.sqrt()).powi(3)
}

/// Standard normal quantile (Acklam's rational approximation, relative error < 1.2e-9).
fn normal_quantile(p: f64) -> f64 {
    let a = [
        -3.969_683_028_665_376e1,
        2.209_460_984_245_205e2,
        -2.759_285_104_469_687e2,
        1.383_577_518_672_69e2,
        -3.066_479_806_614_716e1,
        2.506_628_277_459_239,
    ];
    let b = [
        -5.447_609_879_822_406e1,
        1.615_858_368_580_409e2,
        -1.556_989_798_598_866e2,
        6.680_131_188_771_972e1,
        -1.328_068_155_288_572e1,
    ];
    let c = [
        -7.784_894_002_430_293e-3,
        -3.223_964_580_411_365e-1,
        -2.400_758_277_161_838,
        -2.549_732_539_343_734,
        4.374_664_141_464_968,
        2.938_163_982_698_783,
    ];
    let d = [
        7.784_695_709_041_462e-3,
        3.224_671_290_700_398e-1,
        2.445_134_137_142_996,
        3.754_408_661_907_416,
    ];
    let p = p.clamp(1e-300, 1.0 - 1e-16);
    let pl = 0.02425;
    if p < pl {
        let q = (-2.0 * p.ln()).sqrt();
        (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5])
            / ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0)
    } else if p <= 1.0 - pl {
        let q = p - 0.5;
        let r = q * q;
        (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q
            / (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0)
    } else {
        -normal_quantile(1.0 - p)
    }
}

/// The evaluation context: the data, their uncertainties, and the baseline's pairing.
struct Problem<'a> {
    positions: Vec<f64>,
    channels: Vec<ChannelPair>,
    band: (f64, f64),
    /// Per position, the measured modes (ascending frequency).
    per_position: Vec<Vec<&'a features::MeasuredMode>>,
    /// Per position and measured mode, the baseline partner's shares.
    references: Vec<Vec<Option<BTreeMap<String, f64>>>>,
    /// Per position and measured mode, the independent σ (relative).
    sigma: Vec<Vec<f64>>,
    /// The features' covariance with the correlated parameter scatter ([`nuisance`]); None:
    /// independent σ only.
    cov: Option<nuisance::Covariance>,
    lin0: LinearDrive,
}

/// Evaluated model: pairs and residuals.
struct Evaluation {
    modes: Vec<Vec<ModelMode>>,
    pairs: Vec<Vec<Option<usize>>>,
    /// Whitened residuals (χ² = their squared norm).
    residuals: DVector<f64>,
    /// Log frequency errors `ln(f_model/f_meas)` (unpaired: `ln 1.25`), per feature.
    raw: DVector<f64>,
}

impl Problem<'_> {
    fn n(&self) -> usize {
        self.per_position.iter().map(Vec::len).sum()
    }

    fn evaluate_with(
        &self,
        model: &DriveModel,
        only: Option<&[usize]>,
    ) -> Result<Evaluation, DiagnoseError> {
        let lin = self.lin0.with_model(model)?;
        let idx: Vec<usize> =
            only.map_or_else(|| (0..self.positions.len()).collect(), <[usize]>::to_vec);
        let xs: Vec<f64> = idx.iter().map(|&i| self.positions[i]).collect();
        let modes = model_modes(&lin, &xs, &self.channels, self.band)?;
        let mut pairs = Vec::new();
        let mut raw = Vec::new();
        let mut sig = Vec::new();
        let mut features = Vec::new();
        for (k, &p) in idx.iter().enumerate() {
            let pr = pairing::pair(&self.per_position[p], &modes[k], &self.references[p]);
            let offset: usize = self.per_position[..p].iter().map(Vec::len).sum();
            for (i, m) in self.per_position[p].iter().enumerate() {
                raw.push(pr[i].map_or(pairing::MAX_DISTANCE.ln_1p(), |j| {
                    (modes[k][j].freq_hz / m.freq_hz).ln()
                }));
                sig.push(self.sigma[p][i]);
                features.push(offset + i);
            }
            pairs.push(pr);
        }
        let raw = DVector::from_vec(raw);
        let residuals = match &self.cov {
            Some(c) if only.is_none() => c.whiten(&raw),
            Some(c) => c.subset(&features).map_or_else(
                || DVector::from_element(raw.len(), f64::NAN),
                |s| s.whiten(&raw),
            ),
            None => DVector::from_fn(raw.len(), |i, _| raw[i] / sig[i]),
        };
        Ok(Evaluation {
            modes,
            pairs,
            residuals,
            raw,
        })
    }

    /// Marginal σ of feature `k` (all positions): `√C_kk`, or the independent σ.
    fn marginal_sd(&self, k: usize) -> f64 {
        if let Some(c) = &self.cov {
            return c.sd(k);
        }
        self.sigma.iter().flatten().nth(k).copied().unwrap_or(1.0)
    }

    /// The correlated covariance ([`nuisance`]): sensitivities of the features to each
    /// parameter that acts in `baseline`, by a forward difference of 1 % at the baseline's
    /// pairing. A sensitivity beyond ±1 (a 1 % change moving a frequency by more than 1 %)
    /// is a change of partner, not a slope, and is dropped.
    fn correlated(
        &self,
        baseline: &DriveModel,
        e0: &Evaluation,
        scatter: f64,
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
                let e = self.evaluate(&apply(baseline, &c, &[1.0 + h])).ok()?;
                Some(DVector::from_fn(e.raw.len(), |i, _| {
                    let same = e.raw[i] != pairing::MAX_DISTANCE.ln_1p()
                        && e0.raw[i] != pairing::MAX_DISTANCE.ln_1p();
                    let s = (e.raw[i] - e0.raw[i]) / h.ln_1p();
                    if same && s.abs() <= 1.0 {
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
        let indep: Vec<f64> = self.sigma.iter().flatten().copied().collect();
        nuisance::Covariance::new(&indep, &s, nuisance::uniform_sd(scatter))
    }

    fn evaluate(&self, model: &DriveModel) -> Result<Evaluation, DiagnoseError> {
        self.evaluate_with(model, None)
    }

    /// The gap: rms relative frequency error over the measured modes (unpaired ones count
    /// at the largest pairing distance).
    fn gap(&self, e: &Evaluation) -> f64 {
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

struct Fitted {
    cand: Candidate,
    values: Vec<f64>,
    sigma: Vec<f64>,
    chi2: f64,
    residuals: DVector<f64>,
    at_bound: bool,
}

impl Fitted {
    /// Every value inside its parameter's plausible range, none on a bound.
    fn plausible(&self) -> bool {
        !self.at_bound
            && self
                .cand
                .params
                .iter()
                .zip(&self.values)
                .all(|(p, v)| (p.plausible.0..=p.plausible.1).contains(v))
    }
    /// `name = value (plausible lo…hi)` for each parameter.
    fn describe_values(&self) -> String {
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
    fn describe(&self) -> String {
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

fn fit_candidate(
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

fn cosine(a: &DVector<f64>, b: &DVector<f64>) -> f64 {
    let d = a.norm() * b.norm();
    if d > 0.0 {
        a.dot(b) / d
    } else {
        0.0
    }
}

/// Diagnose `baseline` against `measured`.
pub fn diagnose(
    baseline: &DriveModel,
    measured: &MeasuredModes,
    opts: &DiagnoseOptions,
) -> Result<Diagnosis, DiagnoseError> {
    if measured.modes.is_empty() {
        return Err(DiagnoseError::NoData);
    }
    let with = measured.modes.iter().filter(|m| m.level.is_some()).count();
    if with > 0 && with < measured.modes.len() {
        return Err(DiagnoseError::MixedLevels {
            with,
            without: measured.modes.len() - with,
        });
    }
    // data at several levels: compared first; the linear diagnosis uses the highest level
    let all_levels = measured;
    let level_dependence = levels::compare(measured, opts);
    let selected;
    let measured = match &level_dependence {
        Some(ld) => {
            selected = measured.at_level(ld.used_level);
            &selected
        }
        None => measured,
    };
    let positions = measured.positions();
    let (lo, hi) = baseline.table.travel;
    for &x in &positions {
        if x < lo - 1e-9 || x > hi + 1e-9 {
            return Err(DiagnoseError::Position {
                position_m: x,
                min_m: lo,
                max_m: hi,
            });
        }
    }
    let channels = if measured.channels.is_empty() {
        default_channels()
    } else {
        measured.channels.clone()
    };
    let band = if measured.band_hz.1 > measured.band_hz.0 {
        measured.band_hz
    } else {
        let f = |g: fn(f64, f64) -> f64, init: f64| {
            measured.modes.iter().map(|m| m.freq_hz).fold(init, g)
        };
        (f(f64::min, f64::INFINITY) * 0.8, f(f64::max, 0.0) * 1.25)
    };
    let per_position: Vec<Vec<&features::MeasuredMode>> =
        positions.iter().map(|&x| measured.at(x)).collect();
    let sigma: Vec<Vec<f64>> = per_position
        .iter()
        .map(|ms| {
            ms.iter()
                .map(|m| {
                    let s = m.freq_rel_sigma.unwrap_or(opts.default_freq_sigma);
                    (s * s + opts.model_tolerance * opts.model_tolerance).sqrt()
                })
                .collect()
        })
        .collect();
    let lin0 = LinearDrive::new(baseline, &LinearOptions::default())?;
    let mut prob = Problem {
        positions: positions.clone(),
        channels,
        band,
        references: per_position.iter().map(|v| vec![None; v.len()]).collect(),
        per_position,
        sigma,
        cov: None,
        lin0,
    };
    // baseline pairing by frequency and channel visibility; then track by shape
    let e0 = prob.evaluate(baseline)?;
    prob.references = e0
        .pairs
        .iter()
        .enumerate()
        .map(|(p, pr)| {
            pr.iter()
                .map(|j| j.map(|j| e0.modes[p][j].parts.clone()))
                .collect()
        })
        .collect();
    let e0 = prob.evaluate(baseline)?;
    prob.cov = prob.correlated(baseline, &e0, opts.parameter_scatter);
    let e0 = prob.evaluate(baseline)?;
    let n = prob.n();
    let chi2_0 = e0.residuals.norm_squared();
    let threshold = chi2_quantile(opts.significance, n);
    let gap_before = prob.gap(&e0);
    let ln_n = (n.max(2) as f64).ln();
    let mut scores = Vec::new();
    let mut added: Vec<Fitted> = Vec::new();
    let mut current = baseline.clone();
    let mut chi2_current = chi2_0;
    let mut r_current = e0.residuals.clone();
    let mut ambiguous_with = Vec::new();
    let mut ambiguous_best: Option<(Fitted, Fitted)> = None;
    let mut evidence = Vec::new();
    let mut partial: Option<String> = None;
    let mut partial_bic = f64::INFINITY;
    // the candidates are fitted even when the baseline's χ² is within its quantile: a
    // one-parameter discrepancy (a 15 % soft nut) can hide in a χ²(n) test over many
    // features, but not in the likelihood-ratio test of the BIC gain (Δχ² ≥ 10 + ln n for
    // one parameter: p ≈ 2e-4 per candidate under the null)
    {
        for step in 0..opts.max_effects {
            let used: Vec<String> = added.iter().map(|f| f.cand.id.clone()).collect();
            let cands: Vec<Candidate> = candidates::candidates(&current)
                .into_iter()
                .filter(|c| !used.contains(&c.id))
                .collect();
            let mut fitted: Vec<Fitted> = cands
                .par_iter()
                .filter_map(|c| fit_candidate(&prob, &current, c, opts.grid, None, None))
                .collect();
            if fitted.is_empty() {
                break;
            }
            let bic = |f: &Fitted| f.chi2 + f.cand.params.len() as f64 * ln_n;
            fitted.sort_by(|a, b| bic(a).total_cmp(&bic(b)).then(a.cand.id.cmp(&b.cand.id)));
            // a fit outside its plausible range (or on a bound) is not an explanation: the
            // plausible ones decide, in BIC order; the best implausible one is reported
            let (mut ok, implausible): (Vec<Fitted>, Vec<Fitted>) =
                fitted.into_iter().partition(Fitted::plausible);
            if let Some(f) = implausible.first() {
                if ok
                    .first()
                    .is_none_or(|b| bic(f) < bic(b) - opts.min_bic_gain)
                {
                    if partial.is_none() {
                        partial = Some(f.describe());
                        partial_bic = bic(f);
                    }
                    evidence.push(format!(
                        "step {step}: the best fit `{}` needs {}: outside the plausible range, so not an explanation{}",
                        f.cand.id,
                        f.describe_values(),
                        ok.first().map_or(String::new(), |b| format!(
                            "; the best plausible candidate `{}` is worse by {:.1} in BIC",
                            b.cand.id,
                            bic(b) - bic(f)
                        ))
                    ));
                }
            }
            let n_ok = ok.len();
            ok.extend(implausible);
            let fitted = ok;
            let best_dr = &fitted[0].residuals - &r_current;
            let excess = (chi2_current - n as f64).max(1e-12);
            // prediction on held-out positions for the two best of the first step
            let mut held: BTreeMap<String, f64> = BTreeMap::new();
            if step == 0 && prob.positions.len() >= 3 {
                for f in fitted.iter().take(2) {
                    let mut tot = 0.0;
                    let mut cnt = 0usize;
                    for leave in 0..prob.positions.len() {
                        let keep: Vec<usize> =
                            (0..prob.positions.len()).filter(|&i| i != leave).collect();
                        let start = Some(f.values.as_slice());
                        if let Some(ff) =
                            fit_candidate(&prob, &current, &f.cand, opts.grid, Some(&keep), start)
                        {
                            let m = apply(&current, &f.cand, &ff.values);
                            if let Ok(e) = prob.evaluate_with(&m, Some(&[leave])) {
                                tot += e.residuals.norm_squared();
                                cnt += e.residuals.len();
                            }
                        }
                    }
                    if cnt > 0 {
                        held.insert(f.cand.id.clone(), tot / cnt as f64);
                    }
                }
            }
            for f in &fitted {
                let dr = &f.residuals - &r_current;
                scores.push(CandidateScore {
                    effect: f.cand.id.clone(),
                    score: bic(f),
                    chi2: f.chi2,
                    removed_fraction: (chi2_current - f.chi2) / excess,
                    params: f
                        .cand
                        .params
                        .iter()
                        .zip(&f.values)
                        .map(|(p, v)| (p.name.clone(), *v))
                        .collect(),
                    sigma: f
                        .cand
                        .params
                        .iter()
                        .zip(&f.sigma)
                        .map(|(p, v)| (p.name.clone(), *v))
                        .collect(),
                    at_bound: f.at_bound,
                    plausible: f.plausible(),
                    step,
                    held_out_chi2_per_feature: held.get(&f.cand.id).copied(),
                    parallel_to_best: cosine(&dr, &best_dr),
                });
            }
            let b0 = bic(&fitted[0]);
            let gain = chi2_current - b0;
            if n_ok == 0 {
                break;
            }
            if gain < opts.min_bic_gain {
                evidence.push(format!(
                    "step {step}: the best candidate `{}` lowers the BIC by only {gain:.1} (< {}): not added",
                    fitted[0].cand.id, opts.min_bic_gain
                ));
                break;
            }
            let rivals: Vec<&Fitted> = fitted[1..n_ok]
                .iter()
                .filter(|f| bic(f) - b0 < opts.ambiguity_bic)
                .collect();
            let removed_total = (chi2_0 - fitted[0].chi2) / (chi2_0 - n as f64).max(1e-12);
            if !rivals.is_empty() && removed_total < opts.explained_fraction {
                evidence.push(format!(
                    "step {step}: `{}` and {} rival(s) within {} of the BIC each remove only part of the excess ({:.0} % of it for the best): none explains the gap",
                    fitted[0].cand.id,
                    rivals.len(),
                    opts.ambiguity_bic,
                    removed_total * 100.0
                ));
                break;
            }
            if !rivals.is_empty() {
                ambiguous_with = std::iter::once(fitted[0].cand.id.clone())
                    .chain(rivals.iter().map(|f| f.cand.id.clone()))
                    .collect();
                evidence.push(format!(
                    "step {step}: `{}` (BIC {:.1}) and {} explain the data about equally (within {} of the BIC)",
                    fitted[0].cand.id,
                    b0,
                    rivals.iter().map(|f| format!("`{}` ({:.1})", f.cand.id, bic(f))).collect::<Vec<_>>().join(", "),
                    opts.ambiguity_bic
                ));
                let mut it = fitted.into_iter();
                let first = it.next().expect("non-empty");
                let second = it.next().expect("a rival exists");
                ambiguous_best = Some((first, second));
                break;
            }
            let best = fitted.into_iter().next().expect("non-empty");
            let runner = scores
                .iter()
                .filter(|s| s.step == step && s.effect != best.cand.id && s.plausible)
                .min_by(|a, b| a.score.total_cmp(&b.score));
            evidence.push(format!(
                "step {step}: `{}` fitted {} lowers χ² from {:.1} to {:.1} (BIC gain {gain:.1}){}",
                best.cand.id,
                best.cand
                    .params
                    .iter()
                    .zip(best.values.iter().zip(&best.sigma))
                    .map(|(p, (v, s))| format!("{} = {v:.4} ± {s:.2}", p.name))
                    .collect::<Vec<_>>()
                    .join(", "),
                chi2_current,
                best.chi2,
                runner.map_or(String::new(), |r| format!(
                    "; runner-up `{}` reaches χ² {:.1} (BIC {:.1} higher)",
                    r.effect,
                    r.chi2,
                    r.score - b0
                ))
            ));
            current = apply(&current, &best.cand, &best.values);
            chi2_current = best.chi2;
            r_current = best.residuals.clone();
            added.push(best);
            if chi2_current <= threshold {
                break;
            }
        }
    }
    if added.len() >= 2 {
        // backfitting: with the later effects in place, is an earlier choice still the best?
        // (greedy steps can pick a mimic first when two effects act at once)
        let first_step: Vec<String> = {
            let mut v: Vec<&CandidateScore> = scores.iter().filter(|c| c.step == 0).collect();
            v.sort_by(|a, b| a.score.total_cmp(&b.score));
            v.iter().take(5).map(|c| c.effect.clone()).collect()
        };
        for i in 0..added.len() {
            let others: Vec<&Fitted> = added
                .iter()
                .enumerate()
                .filter(|(k, _)| *k != i)
                .map(|(_, f)| f)
                .collect();
            let mut rest = baseline.clone();
            for f in &others {
                rest = apply(&rest, &f.cand, &f.values);
            }
            let ids: Vec<String> = others.iter().map(|f| f.cand.id.clone()).collect();
            let pool: Vec<Candidate> = candidates::candidates(&rest)
                .into_iter()
                .filter(|c| first_step.contains(&c.id) && !ids.contains(&c.id))
                .collect();
            // each alternative for slot i, then the other effects refitted once on top of it
            let trial = |c: &Candidate| -> Option<(Fitted, Vec<Fitted>, DriveModel, f64)> {
                let fi = fit_candidate(&prob, &rest, c, opts.grid, None, None)
                    .filter(Fitted::plausible)?;
                let mut m = apply(baseline, &fi.cand, &fi.values);
                let mut refit = Vec::new();
                let mut chi2 = fi.chi2;
                for f in &others {
                    let g = fit_candidate(&prob, &m, &f.cand, opts.grid, None, Some(&f.values))
                        .filter(Fitted::plausible)?;
                    m = apply(&m, &g.cand, &g.values);
                    chi2 = g.chi2;
                    refit.push(g);
                }
                Some((fi, refit, m, chi2))
            };
            let best = pool
                .par_iter()
                .filter_map(trial)
                .min_by(|a, b| a.3.total_cmp(&b.3).then(a.0.cand.id.cmp(&b.0.cand.id)));
            if let Some((b, refit, m, chi2)) = best {
                if chi2 < chi2_current - 1.0 && b.cand.id != added[i].cand.id {
                    evidence.push(format!(
                        "backfit: with the other effect(s) refitted, `{}` replaces `{}` (χ² {:.1} → {:.1})",
                        b.cand.id, added[i].cand.id, chi2_current, chi2
                    ));
                    current = m;
                    let mut next = vec![b];
                    next.extend(refit);
                    added = next;
                    break;
                }
            }
        }
    }
    // a fitted factor far outside the tolerance the model claims is itself a finding
    for f in &added {
        for (p, v) in f.cand.params.iter().zip(&f.values) {
            if p.name.ends_with("factor") && !(0.5..=2.0).contains(v) {
                evidence.push(format!(
                    "`{}` needs {} = {v:.3}, far outside the few percent the model tolerance assumes: the fit is a stand-in, the model's form (or the data's pairing) may be what is wrong",
                    f.cand.id, p.name
                ));
            }
        }
    }
    let e1 = prob.evaluate(&current)?;
    let chi2_after = e1.residuals.norm_squared();
    let removed = (chi2_0 - chi2_after) / (chi2_0 - n as f64).max(1e-12);
    // an implausible single recalibration that fits far better than everything named is
    // what the data say: the model's form is wrong there, the named effects are stand-ins
    let bic_after =
        chi2_after + added.iter().map(|f| f.cand.params.len()).sum::<usize>() as f64 * ln_n;
    let outdone = !added.is_empty() && partial_bic < bic_after - opts.min_bic_gain;
    if outdone {
        evidence.push(format!(
            "what was added leaves χ² {chi2_after:.1} (BIC {bic_after:.1}), while `{}` alone reaches BIC {partial_bic:.1}: an explanation outside the plausible ranges fits far better, so the gap is unexplained",
            partial.as_deref().unwrap_or("?")
        ));
    }
    let (verdict, effect) = if chi2_0 <= threshold && added.is_empty() && ambiguous_with.is_empty()
    {
        (Verdict::None, "none".to_string())
    } else if outdone {
        (Verdict::Unexplained, "none".to_string())
    } else if !ambiguous_with.is_empty() && added.is_empty() {
        (Verdict::Ambiguous, ambiguous_with[0].clone())
    } else if !added.is_empty() && removed >= opts.explained_fraction {
        (Verdict::Named, added[0].cand.id.clone())
    } else {
        (Verdict::Unexplained, "none".to_string())
    };
    if verdict == Verdict::Unexplained && !added.is_empty() {
        evidence.push(format!(
            "what was added removes only {:.0} % of the excess χ² (needs {:.0} %): a partial fit is not a finding",
            removed * 100.0,
            opts.explained_fraction * 100.0
        ));
    }
    let separating_measurement = ambiguous_best
        .as_ref()
        .filter(|_| added.is_empty())
        .and_then(|(a, b)| separating(&prob, &current, a, b, opts).ok());
    let findings = findings(&prob, &e0, &e1);
    let mut located = locate(&findings);
    let mut updated = if verdict == Verdict::Named {
        current
    } else {
        baseline.clone()
    };
    let gap_after = if verdict == Verdict::Named {
        prob.gap(&e1)
    } else {
        gap_before
    };
    let (bands, curves) = frf_level(&prob, baseline, &updated, &measured.frfs)?;
    let mut effects: Vec<String> = if verdict == Verdict::Named {
        added.iter().map(|f| f.cand.id.clone()).collect()
    } else {
        vec![]
    };
    let mut ambiguous_with = if verdict == Verdict::Ambiguous {
        ambiguous_with
    } else {
        vec![]
    };
    let (mut verdict, mut effect, mut separating_measurement) =
        (verdict, effect, separating_measurement);
    // level dependence: the nonlinear candidates checked in the time domain on the model of
    // the linear diagnosis (the highest level), and the verdict completed with what they show
    let mut time_domain_checks = Vec::new();
    if let Some(ld) = level_dependence.as_ref().filter(|l| l.significant) {
        located.extend(ld.summary.iter().skip(1).cloned());
        time_domain_checks = time_domain::check(&updated, ld, all_levels, opts, &opts.time_domain)?;
        evidence.extend(time_domain_checks.iter().map(|c| c.note.clone()));
        let consistent: Vec<&time_domain::TimeDomainCheck> =
            time_domain_checks.iter().filter(|c| c.consistent).collect();
        // a linear discrepancy left at the highest level that the one consistent nonlinear
        // candidate removes there (within the measurement's own 3 σ, no model tolerance) is
        // that candidate's too: backlash, say, still acts at the highest level
        let explains_highest = |c: &time_domain::TimeDomainCheck| {
            c.high_level_error
                .is_some_and(|e| e.abs() <= 3.0 * c.measured_sigma / std::f64::consts::SQRT_2)
        };
        if let ([one], Verdict::Unexplained) = (consistent.as_slice(), verdict) {
            if explains_highest(one) {
                evidence.push(format!(
                    "no linear candidate explains the highest level, but `{}` does: {:+.2} % off the measured frequency there, within 3 σ of the measurement",
                    one.effect,
                    one.high_level_error.unwrap_or(0.0) * 100.0
                ));
                verdict = Verdict::None;
                effect = "none".into();
                effects.clear();
                updated = baseline.clone();
            }
        }
        match (consistent.as_slice(), verdict) {
            ([one], Verdict::Named | Verdict::None) => {
                if let Some(v) = one.best_value {
                    if let Some(e) = crate::model::Effect::ALL
                        .into_iter()
                        .find(|e| e.id() == one.effect)
                    {
                        updated = time_domain::apply_nonlinear(&updated, e, v)?;
                    }
                }
                if let Some(p) = one.predicted_rel_shift {
                    evidence.push(format!(
                        "the level gap (shift between the levels, model − measured) of mode at {:.0} mm: {:.2} % before (a linear model shows none), {:.2} % with `{}`",
                        one.position_m * 1e3,
                        one.measured_rel_shift.abs() * 100.0,
                        (p - one.measured_rel_shift).abs() * 100.0,
                        one.effect
                    ));
                }
                if verdict == Verdict::None {
                    effect.clone_from(&one.effect);
                }
                effects.push(one.effect.clone());
                verdict = Verdict::Named;
            }
            ([], _) => {
                evidence.push("no nonlinear candidate reproduces the level dependence in the time domain: it stays unexplained".into());
                verdict = Verdict::Unexplained;
                effect = "none".into();
                effects.clear();
            }
            (many, _) if many.len() > 1 => {
                ambiguous_with = many.iter().map(|c| c.effect.clone()).collect();
                effect.clone_from(&ambiguous_with[0]);
                separating_measurement = Some("data at a third, intermediate level, and the damping at each level: friction adds damping as it starts to slide, a nut that unloads does not, and backlash raises the frequencies with the level".into());
                verdict = Verdict::Ambiguous;
            }
            _ => {}
        }
    }
    Ok(Diagnosis {
        verdict,
        effect,
        effects,
        ambiguous_with,
        partial: if verdict == Verdict::Unexplained {
            partial
        } else {
            None
        },
        separating_measurement,
        gap_metric: "rms relative frequency error over the measured modes (model/measured − 1; a mode without a partner counts as 25 %)".into(),
        gap_before,
        gap_after,
        chi2_before: chi2_0,
        chi2_after: if verdict == Verdict::Named { chi2_after } else { chi2_0 },
        chi2_threshold: threshold,
        features: n,
        candidates: scores,
        findings,
        located,
        evidence,
        not_tested: if level_dependence.is_some() {
            vec![]
        } else {
            NONLINEAR
                .iter()
                .filter(|e| !baseline.has(**e))
                .map(|e| format!("{e}: level-dependent, not visible to a linear model; give data at two or more excitation levels (a `level` column) for a time-domain check"))
                .collect()
        },
        level_dependence,
        time_domain_checks,
        frf_bands: bands,
        frf_curves: curves,
        updated_model: None,
        updated_model_json: None,
        options: opts.clone(),
        updated,
    })
}

fn findings(prob: &Problem<'_>, e0: &Evaluation, e1: &Evaluation) -> Vec<Finding> {
    let mut out = Vec::new();
    let mut k = 0usize;
    for (p, ms) in prob.per_position.iter().enumerate() {
        for (i, m) in ms.iter().enumerate() {
            let b = e0.pairs[p][i].map(|j| &e0.modes[p][j]);
            let a = e1.pairs[p][i].map(|j| &e1.modes[p][j]);
            out.push(Finding {
                position_m: prob.positions[p],
                mode: m.mode,
                measured_hz: m.freq_hz,
                model_hz: b.map(|x| x.freq_hz),
                updated_hz: a.map(|x| x.freq_hz),
                rel_error_before: b.map(|x| x.freq_hz / m.freq_hz - 1.0),
                rel_error_after: a.map(|x| x.freq_hz / m.freq_hz - 1.0),
                sigma_before: e0.raw[k] / prob.marginal_sd(k),
                sigma_after: e1.raw[k] / prob.marginal_sd(k),
                measured_damping: m.damping_ratio,
                model_damping: b.map(|x| x.damping_ratio),
                dominant: b.map(|x| x.dominant.clone()),
            });
            k += 1;
        }
    }
    out
}

/// Sentences on where the disagreement sits: the largest normalised errors, per mode across
/// positions, and the trend with position.
fn locate(f: &[Finding]) -> Vec<String> {
    let mut out = Vec::new();
    // one line per mode family: the baseline partner's dominant motion and its rank among
    // the modes of that motion at the position (measured mode numbers differ by position)
    let mut by_mode: BTreeMap<(String, usize), Vec<&Finding>> = BTreeMap::new();
    let mut rank: BTreeMap<(i64, String), usize> = BTreeMap::new();
    for x in f {
        let kind = x.dominant.clone().unwrap_or_else(|| "unpaired".into());
        let r = rank
            .entry(((x.position_m * 1e9).round() as i64, kind.clone()))
            .or_insert(0);
        *r += 1;
        by_mode.entry((kind, *r)).or_default().push(x);
    }
    for ((kind, r), v) in by_mode {
        let errs: Vec<String> = v
            .iter()
            .map(|x| match x.rel_error_before {
                Some(e) => format!(
                    "{:.0} mm (measured {:.1} Hz): {:+.2} % ({:+.1}σ)",
                    x.position_m * 1e3,
                    x.measured_hz,
                    e * 100.0,
                    x.sigma_before
                ),
                None => format!(
                    "{:.0} mm (measured {:.1} Hz): no partner",
                    x.position_m * 1e3,
                    x.measured_hz
                ),
            })
            .collect();
        let sig = v.iter().filter(|x| x.sigma_before.abs() > 2.0).count();
        let trend = if v.len() >= 2 {
            let (a, b) = (v[0].rel_error_before, v[v.len() - 1].rel_error_before);
            match (a, b) {
                (Some(a), Some(b)) if (b - a).abs() > 0.005 => format!(
                    "; the error {} with table position",
                    if b.abs() > a.abs() {
                        "grows"
                    } else {
                        "shrinks"
                    }
                ),
                _ => "; about the same at every position".into(),
            }
        } else {
            String::new()
        };
        out.push(format!(
            "{kind} mode {r}: {}{}{}",
            errs.join(", "),
            trend,
            if sig > 0 {
                format!(" — significant (> 2σ) at {sig} of {} positions", v.len())
            } else {
                String::new()
            }
        ));
    }
    out
}

/// Which extra measurement separates two candidates: the position over the travel and the
/// mode (on the default channels) where their fitted models differ most, in units of the
/// model tolerance.
fn separating(
    prob: &Problem<'_>,
    current: &DriveModel,
    a: &Fitted,
    b: &Fitted,
    opts: &DiagnoseOptions,
) -> Result<String, DiagnoseError> {
    let ma = apply(current, &a.cand, &a.values);
    let mb = apply(current, &b.cand, &b.values);
    let (lo, hi) = current.table.travel;
    let xs: Vec<f64> = (0..7)
        .map(|i| lo + (hi - lo) * f64::from(i) / 6.0)
        .collect();
    let mut ch = default_channels();
    for c in &prob.channels {
        if !ch.contains(c) {
            ch.push(c.clone());
        }
    }
    let la = prob.lin0.with_model(&ma)?;
    let lb = prob.lin0.with_model(&mb)?;
    let fa = model_modes(&la, &xs, &ch, prob.band)?;
    let fb = model_modes(&lb, &xs, &ch, prob.band)?;
    let mut best = (0.0f64, 0usize, 0usize, 0usize);
    for (p, (va, vb)) in fa.iter().zip(&fb).enumerate() {
        for (i, m) in va.iter().enumerate().filter(|(_, m)| m.visible(0.05)) {
            // partner in b by shape
            let j = vb
                .iter()
                .enumerate()
                .filter(|(_, n)| n.visible(0.05))
                .min_by(|x, y| {
                    let c = |n: &ModelMode| {
                        (n.freq_hz / m.freq_hz).ln().abs()
                            + 0.2 * (1.0 - pairing::cosine(&m.parts, &n.parts).unwrap_or(0.0))
                    };
                    c(x.1).total_cmp(&c(y.1))
                })
                .map(|(j, _)| j);
            if let Some(j) = j {
                let d = (vb[j].freq_hz / m.freq_hz).ln().abs() / opts.per_mode_tolerance();
                if d > best.0 {
                    best = (d, p, i, j);
                }
            }
        }
    }
    let (d, p, i, j) = best;
    let mut s = format!(
        "a mode test at x_t = {:.0} mm: the {} mode near {:.1} Hz is {:.1} Hz under `{}` and {:.1} Hz under `{}` ({d:.1}× the model tolerance)",
        xs[p] * 1e3,
        fa[p][i].dominant,
        fa[p][i].freq_hz,
        fa[p][i].freq_hz,
        a.cand.id,
        fb[p][j].freq_hz,
        b.cand.id
    );
    if [&a.cand.id, &b.cand.id]
        .iter()
        .any(|c| c.contains("payload") || c.contains("mass") || c.contains("inertia"))
    {
        s += "; an added-mass test (a known mass fixed to the table) separates a mass from a stiffness directly";
    }
    Ok(s)
}

/// The FRF-level comparison: every measured FRF against the baseline's and the updated
/// model's on the same lines, as rms dB errors per octave band (bands from the lowest line,
/// doubling).
fn frf_level(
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
