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
//! 5. **Decide** ([`Verdict`]): the best candidate is added if it lowers the BIC by at least
//!    6 ("strong" on Kass & Raftery's 1995 scale; the likelihood-ratio test of one parameter,
//!    which a one-parameter discrepancy cannot hide in, unlike the χ²(n) test over all
//!    features) and no runner-up is within 6, else `ambiguous`; greedy, one effect at a time,
//!    while the remaining χ² is beyond its 99 % quantile of χ²(n); `none` when nothing is
//!    added and nothing is ambiguous; `named` only if what was added removes at least 70 % of
//!    the excess `χ² − n`, else `unexplained`. An implausible fit (a recalibration outside its
//!    range) that beats everything plausible by 10 ("very strong") makes the gap `unexplained`.
//!    A gain the pairing makes (the best fit pairs a measured mode with another model mode,
//!    and at that pairing the model without it gains less than 6) is not added.
//! 6. **Add** the effect(s) to the model and re-simulate: the gap before and after.

pub mod amplitudes;
mod backfit;
pub mod candidates;
pub mod detectability;
mod explain;
pub mod features;
pub mod fit;
mod frf_level;
mod held_out;
pub mod levels;
mod locate;
pub mod measured;
pub mod nuisance;
pub mod pairing;
mod problem;
pub mod report;
pub mod separability;
mod stats;
pub mod synth;
pub mod time_domain;
pub mod trials;

use frf_level::frf_level;
use locate::{findings, locate, separating};
pub use problem::fmt_sig;
use problem::Problem;
pub use stats::chi2_quantile;

use crate::linear::{LinearDrive, LinearError, LinearOptions};
use crate::model::DriveModel;
use candidates::NONLINEAR;
use features::{default_channels, MeasuredModes};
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
    /// BIC gain an added effect needs (default 6, "strong" on Kass & Raftery's scale; on
    /// 100 null FRF draws the best plausible candidate's gain never exceeded 5.8, see
    /// `docs/identify_and_diagnose.md`).
    pub min_bic_gain: f64,
    /// BIC lead by which an implausible fit (outside its plausible range) outdoes the
    /// plausible candidates, so that what they explain is a stand-in and the gap
    /// `unexplained` (default 10, "very strong").
    pub decisive_bic: f64,
    /// BIC distance within which two candidates are equally good (default 6).
    pub ambiguity_bic: f64,
    /// Fraction of the excess χ² the named effect(s) must remove (default 0.7).
    pub explained_fraction: f64,
    /// Most effects added one after the other (default 3).
    pub max_effects: usize,
    /// Grid points per parameter before the Levenberg–Marquardt refinement (default 9).
    pub grid: usize,
    /// Relative tolerance of the model's residue magnitudes (the FRF amplitudes of its modes)
    /// beside the identification's own σ: the damping model, the reduction, the channels'
    /// calibration (default 0.1). 0 switches the amplitude features off (frequencies alone).
    /// Which residues are features, and their σ: [`amplitudes`].
    pub amplitude_tolerance: f64,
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

impl std::fmt::Display for Verdict {
    /// The JSON's spelling: `named`, `ambiguous`, `unexplained`, `none`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Verdict::Named => "named",
            Verdict::Ambiguous => "ambiguous",
            Verdict::Unexplained => "unexplained",
            Verdict::None => "none",
        })
    }
}

impl Default for DiagnoseOptions {
    fn default() -> Self {
        DiagnoseOptions {
            model_tolerance: 0.003,
            parameter_scatter: 0.03,
            default_freq_sigma: 0.005,
            significance: 0.99,
            min_bic_gain: 6.0,
            decisive_bic: 10.0,
            ambiguity_bic: 6.0,
            explained_fraction: 0.7,
            max_effects: 3,
            grid: 9,
            amplitude_tolerance: 0.1,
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
    /// MAC of the measured mode's shape with the baseline partner's, where the data allow it
    /// and the pairing used it (two or more outputs of one input where the mode shows,
    /// [`pairing::mac`]); absent otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mac: Option<f64>,
    /// Kinetic-energy shares of the baseline partner (empty: no partner), for following a
    /// mode branch across positions.
    #[serde(skip)]
    pub parts: BTreeMap<String, f64>,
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
    /// With an `ambiguous` verdict: whether these data could tell its two best candidates
    /// apart at all ([`separability`]).
    pub separability: Option<separability::Separability>,
    /// With a `none` verdict: for each candidate, the strengths these data would have shown
    /// ([`detectability`]); empty otherwise.
    pub detection_limits: Vec<detectability::DetectionLimit>,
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
    /// Number of amplitude features (residue magnitudes of measured modes on the channels where
    /// they show clearly; 0 for a modal table); the χ² is over `features + amplitude_features`.
    pub amplitude_features: usize,
    /// Model evaluations the diagnosis spent (each: the model's modes at the measured
    /// positions): its cost in units of one `feeddrive modes` run.
    pub evaluations: usize,
    /// Every candidate fitted, best first per step.
    pub candidates: Vec<CandidateScore>,
    /// Per measured mode.
    pub findings: Vec<Finding>,
    /// Where the disagreement sits (sentences).
    pub located: Vec<String>,
    /// Why the winner won (sentences).
    pub evidence: Vec<String>,
    /// What a reader must not miss (also at the top of the report and under the console
    /// verdict): a fitted value outside what the model's tolerance assumes, a poor prediction
    /// of a position left out of the fit, a named explanation that leaves a significant
    /// misfit.
    pub warnings: Vec<String>,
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
    // amplitude features: each residue the identification found clear, σ of ln|A| from the
    // identification and the model's amplitude tolerance together. Not with data at several
    // excitation levels: a drive whose modes move with the level is nonlinear, and its
    // equivalent linear residues at one level are not a linear model's
    let use_amplitudes = opts.amplitude_tolerance > 0.0 && level_dependence.is_none();
    let amplitudes: Vec<Vec<amplitudes::AmplitudeFeature>> = per_position
        .iter()
        .map(|ms| {
            if use_amplitudes {
                amplitudes::from_data(ms, opts.amplitude_tolerance)
            } else {
                Vec::new()
            }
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
        amplitudes,
        cov: None,
        lin0,
        offset_limit: opts.parameter_scatter,
        evaluations: std::sync::atomic::AtomicUsize::new(0),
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
    // amplitudes only of modes whose baseline partner has no neighbour on the same channel
    prob.amplitudes = std::mem::take(&mut prob.amplitudes)
        .into_iter()
        .enumerate()
        .map(|(p, a)| {
            amplitudes::keep_clear_in_model(a, &prob.per_position[p], &e0.modes[p], &e0.pairs[p])
        })
        .collect();
    let mut e0 = prob.evaluate(baseline)?;
    prob.cov = prob.correlated(baseline, &e0, opts.parameter_scatter);
    // the same evaluation, its residuals whitened with the covariance just built
    if let Some(c) = &prob.cov {
        e0.residuals = c.whiten(&e0.raw);
    }
    let n = prob.n();
    let chi2_0 = e0.residuals.norm_squared();
    let threshold = chi2_quantile(opts.significance, n);
    let gap_before = prob.gap(&e0);
    let explain::Explained {
        ln_n,
        scores,
        added,
        current,
        ambiguous_with,
        ambiguous_best,
        mut evidence,
        partial,
    } = explain::explain(&mut prob, baseline, &e0, chi2_0, threshold, opts);
    let partial_bic = partial.as_ref().map_or(f64::INFINITY, |p| p.1);
    let partial = partial.map(|p| p.0);
    let e1 = prob.evaluate(&current)?;
    let chi2_after = e1.residuals.norm_squared();
    let removed = (chi2_0 - chi2_after) / (chi2_0 - n as f64).max(1e-12);
    // an implausible single recalibration that fits far better than everything named is
    // what the data say: the model's form is wrong there, the named effects are stand-ins
    let bic_after =
        chi2_after + added.iter().map(|f| f.cand.params.len()).sum::<usize>() as f64 * ln_n;
    let outdone = !added.is_empty() && partial_bic < bic_after - opts.decisive_bic;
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
    let mut separability = ambiguous_best
        .as_ref()
        .filter(|_| added.is_empty() && verdict == Verdict::Ambiguous)
        .and_then(|(a, b)| {
            separability::separability(&prob, &current, a, b, opts.grid, opts.ambiguity_bic)
        });
    if let Some(s) = &separability {
        evidence.push(s.sentence(opts.ambiguity_bic));
    }
    let detection_limits = if verdict == Verdict::None {
        detectability::detection_limits(
            &prob,
            baseline,
            &e0.residuals,
            &candidates::candidates(baseline),
            opts.min_bic_gain + ln_n,
        )
    } else {
        vec![]
    };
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
                separability = None;
                separating_measurement = Some("data at a third, intermediate level, and the damping at each level: friction adds damping as it starts to slide, a nut that unloads does not, and backlash raises the frequencies with the level".into());
                verdict = Verdict::Ambiguous;
            }
            _ => {}
        }
    }
    let warnings = warnings(&evidence, &scores, verdict, &effects, chi2_after, threshold);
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
        separability: separability.filter(|_| verdict == Verdict::Ambiguous),
        detection_limits: if verdict == Verdict::None {
            detection_limits
        } else {
            vec![]
        },
        gap_metric: "rms relative frequency error over the measured modes (model/measured − 1; a mode without a partner counts as 25 %)".into(),
        gap_before,
        gap_after,
        chi2_before: chi2_0,
        chi2_after: if verdict == Verdict::Named { chi2_after } else { chi2_0 },
        chi2_threshold: threshold,
        features: prob.n_modes(),
        amplitude_features: n - prob.n_modes(),
        evaluations: prob
            .evaluations
            .load(std::sync::atomic::Ordering::Relaxed),
        candidates: scores,
        findings,
        located,
        evidence,
        warnings,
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

/// The warnings a reader must not miss ([`Diagnosis::warnings`]).
fn warnings(
    evidence: &[String],
    scores: &[CandidateScore],
    verdict: Verdict,
    effects: &[String],
    chi2_after: f64,
    threshold: f64,
) -> Vec<String> {
    let mut w: Vec<String> = evidence
        .iter()
        .filter(|e| e.contains("far outside") || e.contains("fits far better"))
        .cloned()
        .collect();
    if verdict == Verdict::Named {
        if let Some(h) = effects.first().and_then(|e| {
            scores
                .iter()
                .find(|c| c.step == 0 && &c.effect == e)
                .and_then(|c| c.held_out_chi2_per_feature)
        }) {
            if h > 4.0 {
                w.push(format!(
                    "poor prediction: fitted on all positions but one, `{}` predicts the one left out with χ² {h:.1} per feature (≈ 1 expected): the fit may be a stand-in",
                    effects[0]
                ));
            }
        }
        if chi2_after > threshold {
            w.push(format!(
                "model-form mismatch: with {} added, χ² {chi2_after:.1} stays above the noise level {threshold:.1}",
                effects.join(" + ")
            ));
        }
    }
    w
}
