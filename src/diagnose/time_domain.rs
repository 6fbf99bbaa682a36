//! The time-domain check of a level-dependent discrepancy ([`super::levels`]).
//!
//! For each routed nonlinear candidate (`coulomb-friction`, `backlash`, `nut-preload`), the
//! drive with the candidate switched on is tested in the time domain exactly as the data were
//! measured: a periodic-random test ([`RandomTest`]) at the measured input channel, at the
//! lowest and the highest measured level over the data's band, the FRF identified with the same
//! LSCF as the measured data. The candidate's one parameter (a Coulomb force, a dead band, a preload) is
//! scanned on a log grid, and the value whose predicted shift between the levels is closest to
//! the measured one is refined twice by simulating the log-midpoints to its neighbours, then by
//! interpolating between the two values that bracket the measured shift. A candidate is
//! **consistent** when, at that value, (a) the predicted shift is within 3 σ of the measured
//! shift and (b) the predicted frequency at the highest level is within 3 σ of the measured one
//! (σ: measurement and the model tolerance) — a preload so low that the nut unloads moves the
//! modes as well, but also softens the drive at every level, which (b) rejects.

use super::features::{MeasuredModes, ModelMode};
use super::levels::{as_partner, LevelDependence, LevelShift};
use super::pairing::pair;
use super::{DiagnoseError, DiagnoseOptions};
use crate::identify::IdentifyOptions;
use crate::model::{BacklashSpec, DriveModel, Effect, FrictionSpec};
use crate::report::frf_rows;
use crate::sim::RandomTest;
use rayon::prelude::*;
use serde::Serialize;
use std::collections::BTreeMap;

/// Settings of the time-domain check.
#[derive(Debug, Clone, Serialize)]
pub struct CheckOptions {
    /// Time step \[s\] (default 1e-4: the trapezoidal rule's frequency warp, (ωh)²/12, is
    /// 0.3 % at 300 Hz and the same at both levels, so it cancels in the shift).
    pub dt: f64,
    /// Samples per period (default 2048: Δf = 4.9 Hz at the default step).
    pub n_fft: usize,
    /// Periods before recording (default 3) and periods averaged (default 2).
    pub settle: usize,
    /// Periods averaged (default 2).
    pub averaged: usize,
    /// Grid points of the parameter scan (default 5).
    pub grid: usize,
    /// Relative frequency uncertainty of a simulated, identified mode (default 0.002).
    pub sim_sigma: f64,
}

impl Default for CheckOptions {
    fn default() -> Self {
        CheckOptions {
            dt: 1e-4,
            n_fft: 2048,
            settle: 3,
            averaged: 2,
            grid: 5,
            sim_sigma: 0.002,
        }
    }
}

/// One simulated parameter value.
#[derive(Debug, Clone, Serialize)]
pub struct Trial {
    /// Parameter value.
    pub value: f64,
    /// Identified frequency at the lowest level \[Hz\] (None: no mode found near the measured one).
    pub freq_low_hz: Option<f64>,
    /// … at the highest level \[Hz\].
    pub freq_high_hz: Option<f64>,
    /// Predicted `f_high / f_low − 1`.
    pub rel_shift: Option<f64>,
    /// Why the simulation at this value failed (e.g. a nonlinear step that did not converge).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

/// The check of one nonlinear candidate.
#[derive(Debug, Clone, Serialize)]
pub struct TimeDomainCheck {
    /// Effect id.
    pub effect: String,
    /// What was scanned.
    pub parameter: String,
    /// Position \[m\], mode and channel pair checked (the strongest measured shift).
    pub position_m: f64,
    /// Channel pair `in→out`.
    pub channel: String,
    /// The lowest and highest levels.
    pub levels: (f64, f64),
    /// Measured `f_high / f_low − 1`, and its standard uncertainty.
    pub measured_rel_shift: f64,
    /// Standard uncertainty of the measured shift.
    pub measured_sigma: f64,
    /// Every value simulated (grid and refinements), ascending.
    pub trials: Vec<Trial>,
    /// The value that reproduces the measured shift best.
    pub best_value: Option<f64>,
    /// Its predicted shift.
    pub predicted_rel_shift: Option<f64>,
    /// Its predicted frequency at the highest level relative to the measured one, minus 1.
    pub high_level_error: Option<f64>,
    /// Both criteria hold (see the module docs).
    pub consistent: bool,
    /// One sentence for the report.
    pub note: String,
}

/// The scanned parameter of a nonlinear candidate: name and log-grid bounds.
fn scan(effect: Effect, baseline: &DriveModel) -> Option<(&'static str, f64, f64)> {
    match effect {
        Effect::CoulombFriction => Some(("guideway Coulomb force [N]", 1.0, 300.0)),
        Effect::Backlash => Some(("axial dead band of the nut [m]", 2e-7, 5e-5)),
        Effect::NutPreload => {
            let r = baseline
                .preload
                .as_ref()
                .map_or(1000.0, |p| p.reference_preload);
            Some(("preload per nut [N]", 0.02 * r, r))
        }
        _ => None,
    }
}

/// `model` with nonlinear effect `effect` switched on at parameter `value`: a guideway Coulomb
/// force (the model file's friction data scaled to it, bearing torque in proportion; without
/// data, presliding at its default and no bearing friction), a dead band, or a preload per nut
/// (as the linear candidate `nut-preload`). The same knobs make the test data
/// ([`super::synth`]).
pub fn apply_nonlinear(
    model: &DriveModel,
    effect: Effect,
    value: f64,
) -> Result<DriveModel, DiagnoseError> {
    let mut m = model.clone();
    match effect {
        Effect::CoulombFriction => {
            let spec = match &m.friction {
                Some(f) if f.guideway_coulomb > 0.0 => FrictionSpec {
                    guideway_coulomb: value,
                    bearing_coulomb: f.bearing_coulomb * value / f.guideway_coulomb,
                    ..f.clone()
                },
                _ => FrictionSpec {
                    guideway_coulomb: value,
                    bearing_coulomb: 0.0,
                    guideway_viscous: 0.0,
                    bearing_viscous: 0.0,
                    guideway_presliding: FrictionSpec::DEFAULT_GUIDEWAY_PRESLIDING,
                    bearing_presliding: FrictionSpec::DEFAULT_BEARING_PRESLIDING,
                    guideway_bristle_damping: 0.0,
                    bearing_bristle_damping: 0.0,
                },
            };
            m.friction = Some(spec);
        }
        Effect::Backlash => m.backlash = Some(BacklashSpec { width: value }),
        Effect::NutPreload => {
            let c = super::synth::knob(&m, effect.id())?;
            m = super::candidates::apply(&m, &c, &[value]);
        }
        _ => {
            return Err(DiagnoseError::UnknownCandidate {
                id: effect.id().to_string(),
                expected: "coulomb-friction, backlash, nut-preload".into(),
            })
        }
    }
    m.effects.enable(effect);
    Ok(m)
}

/// The random test of `channel` (`in→out`) at `level` for data measured over `data_band`,
/// in `band` around the mode, with the noise's spectral density of the measurement.
pub(crate) fn test_for(
    channel: &str,
    level: f64,
    data_band: (f64, f64),
    band: (f64, f64),
    opts: &CheckOptions,
    seed: u64,
) -> RandomTest {
    let (input, output) = channel
        .split_once('→')
        .unwrap_or(("motor.torque", "motor.angle"));
    let scale = ((band.1 - band.0) / (data_band.1 - data_band.0).max(band.1 - band.0)).sqrt();
    RandomTest {
        input: input.into(),
        output: output.into(),
        rms: level * scale,
        band_hz: band,
        dt: opts.dt,
        n_fft: opts.n_fft,
        settle: opts.settle,
        averaged: opts.averaged,
        hold_hz: 3.0,
        fade_s: 0.05,
        seed,
    }
}

/// The identified frequency of `model` nearest to `f_ref` in the random test `t` at `x`.
fn simulated_freq(
    model: &DriveModel,
    x: f64,
    t: &RandomTest,
    f_ref: f64,
) -> Result<Option<f64>, DiagnoseError> {
    let est = t
        .run(model, x, &|_| {})
        .map_err(DiagnoseError::time_domain)?;
    let rows = frf_rows(x, &t.input, &t.output, &est.freq_hz, &est.h);
    // the same identification as the measured data (the model order within the lines)
    let lines = est.freq_hz.len();
    let io = IdentifyOptions {
        max_order: IdentifyOptions::default()
            .max_order
            .min(lines.saturating_sub(2))
            .max(4),
        ..IdentifyOptions::default()
    };
    let n = rows.len();
    let Ok(sim) = super::measured::from_frf_rows(rows, vec![None; n], &io) else {
        return Ok(None);
    };
    // the identified mode paired with the measured one (the level comparison's pairing)
    let m = super::features::MeasuredMode {
        position_m: x,
        mode: 1,
        freq_hz: f_ref,
        damping_ratio: None,
        freq_rel_sigma: None,
        visibility: BTreeMap::new(),
        level: None,
        residues: BTreeMap::new(),
        shape_residues: BTreeMap::new(),
    };
    let partners: Vec<ModelMode> = sim.modes.iter().map(as_partner).collect();
    Ok(pair(&[&m], &partners, &[None])[0].map(|j| partners[j].freq_hz))
}

/// Check every routed candidate of `ld` on `base` (the linear diagnosis' model at the highest
/// level) against the measured shift with the largest |σ|.
pub fn check(
    base: &DriveModel,
    ld: &LevelDependence,
    measured: &MeasuredModes,
    diag: &DiagnoseOptions,
    opts: &CheckOptions,
) -> Result<Vec<TimeDomainCheck>, DiagnoseError> {
    let lowest = ld.levels[0];
    let Some(s) = ld
        .shifts
        .iter()
        .filter(|s| (s.level - lowest).abs() <= 1e-9 * lowest)
        .max_by(|a, b| a.sigma.abs().total_cmp(&b.sigma.abs()))
    else {
        return Ok(vec![]);
    };
    let mut out = Vec::new();
    for id in &ld.routed {
        let Some(effect) = Effect::ALL.into_iter().find(|e| e.id() == id) else {
            continue;
        };
        out.push(check_one(base, effect, s, measured, diag, opts)?);
    }
    Ok(out)
}

fn check_one(
    base: &DriveModel,
    effect: Effect,
    s: &LevelShift,
    measured: &MeasuredModes,
    diag: &DiagnoseOptions,
    opts: &CheckOptions,
) -> Result<TimeDomainCheck, DiagnoseError> {
    let channel = if s.channel.is_empty() {
        "motor.torque→motor.angle".to_string()
    } else {
        s.channel.clone()
    };
    let measured_sigma = (s.rel_shift / s.sigma).abs().max(1e-12);
    let mut result = TimeDomainCheck {
        effect: effect.id().to_string(),
        parameter: String::new(),
        position_m: s.position_m,
        channel: channel.clone(),
        levels: (s.level, s.reference_level),
        measured_rel_shift: s.rel_shift,
        measured_sigma,
        trials: vec![],
        best_value: None,
        predicted_rel_shift: None,
        high_level_error: None,
        consistent: false,
        note: String::new(),
    };
    if base.has(effect) {
        result.parameter = "the model's own values".into();
    }
    let Some((name, lo, hi)) = scan(effect, base) else {
        result.note = format!("{}: no time-domain knob", effect.id());
        return Ok(result);
    };
    result.parameter = name.into();
    let data_band = if measured.band_hz.1 > measured.band_hz.0 {
        measured.band_hz
    } else {
        (
            0.8 * s.freq_hz.min(s.reference_freq_hz),
            1.25 * s.reference_freq_hz,
        )
    };
    // the test as the data were measured: the data's band (within the step's Nyquist limit)
    let f_max = 0.45 / opts.dt;
    let band = (data_band.0.max(1.0), data_band.1.min(f_max));
    let t_low = test_for(&channel, s.level, data_band, band, opts, 11);
    let t_high = test_for(&channel, s.reference_level, data_band, band, opts, 11);
    let simulate = |v: f64| -> Result<Trial, DiagnoseError> {
        let m = if base.has(effect) {
            base.clone()
        } else {
            apply_nonlinear(base, effect, v)?
        };
        let run = || -> Result<(Option<f64>, Option<f64>), DiagnoseError> {
            Ok((
                simulated_freq(&m, s.position_m, &t_low, s.freq_hz)?,
                simulated_freq(&m, s.position_m, &t_high, s.reference_freq_hz)?,
            ))
        };
        Ok(match run() {
            Ok((fl, fh)) => Trial {
                value: v,
                freq_low_hz: fl,
                freq_high_hz: fh,
                rel_shift: fl.zip(fh).map(|(a, b)| b / a - 1.0),
                error: None,
            },
            // a run that fails at one value says nothing about the others
            Err(e) => Trial {
                value: v,
                freq_low_hz: None,
                freq_high_hz: None,
                rel_shift: None,
                error: Some(e.to_string()),
            },
        })
    };
    let n = if base.has(effect) {
        1
    } else {
        opts.grid.max(2)
    };
    let grid: Vec<f64> = (0..n)
        .map(|k| lo * (hi / lo).powf(k as f64 / (n - 1).max(1) as f64))
        .collect();
    let mut trials: Vec<Trial> = grid
        .par_iter()
        .map(|&v| simulate(v))
        .collect::<Result<_, _>>()?;
    // refine: twice, the log-midpoints between the best value so far and its neighbours
    // (a value whose run found no mode, e.g. a friction so strong that the drive sticks at
    // the highest level too, bounds the search like any other)
    let target = s.rel_shift;
    let dist = |t: &Trial| t.rel_shift.map_or(f64::INFINITY, |r| (r - target).abs());
    for _ in 0..2 {
        trials.sort_by(|a, b| a.value.total_cmp(&b.value));
        let Some(b) =
            (0..trials.len()).min_by(|&i, &j| dist(&trials[i]).total_cmp(&dist(&trials[j])))
        else {
            break;
        };
        if !dist(&trials[b]).is_finite() {
            break;
        }
        let mids: Vec<f64> = [b.checked_sub(1), Some(b + 1).filter(|&k| k < trials.len())]
            .into_iter()
            .flatten()
            .map(|k| (trials[k].value * trials[b].value).sqrt())
            .collect();
        let more: Vec<Trial> = mids
            .par_iter()
            .map(|&v| simulate(v))
            .collect::<Result<_, _>>()?;
        trials.extend(more);
    }
    trials.sort_by(|a, b| a.value.total_cmp(&b.value));
    // last, ln(value) interpolated between the two neighbours that bracket the measured shift
    let bracket = trials
        .windows(2)
        .find_map(|w| match (w[0].rel_shift, w[1].rel_shift) {
            (Some(a), Some(b)) if (a - target) * (b - target) < 0.0 => {
                let u = (target - a) / (b - a);
                Some((w[0].value.ln() * (1.0 - u) + w[1].value.ln() * u).exp())
            }
            _ => None,
        });
    if let Some(v) = bracket {
        trials.push(simulate(v)?);
        trials.sort_by(|a, b| a.value.total_cmp(&b.value));
    }
    let best = trials
        .iter()
        .min_by(|a, b| dist(a).total_cmp(&dist(b)))
        .cloned();
    if let Some(b) = best.as_ref().filter(|b| b.rel_shift.is_some()) {
        let pred = b.rel_shift.unwrap_or(0.0);
        let sig_shift = (measured_sigma.powi(2) + 2.0 * opts.sim_sigma.powi(2)).sqrt();
        let meas_sigma_f = measured_sigma / std::f64::consts::SQRT_2;
        let sig_high = (meas_sigma_f.powi(2) + diag.per_mode_tolerance().powi(2)).sqrt();
        let high_err = b.freq_high_hz.map(|f| f / s.reference_freq_hz - 1.0);
        let shift_ok = (pred - target).abs() <= 3.0 * sig_shift;
        let high_ok = high_err.is_some_and(|e| e.abs() <= 3.0 * sig_high);
        result.best_value = (!base.has(effect)).then_some(b.value);
        result.predicted_rel_shift = Some(pred);
        result.high_level_error = high_err;
        result.consistent = shift_ok && high_ok;
        result.note = format!(
            "{}: {} predicts a shift of {:+.2} % against {:+.2} ± {:.2} % measured ({}); at the highest level {} ({})",
            effect.id(),
            if base.has(effect) {
                "the model as it is".to_string()
            } else {
                format!("{name} = {:.3e}", b.value)
            },
            pred * 100.0,
            target * 100.0,
            sig_shift * 100.0,
            if shift_ok { "agrees" } else { "does not agree" },
            high_err.map_or("no mode found".to_string(), |e| format!(
                "{:+.2} % off the measured frequency",
                e * 100.0
            )),
            if high_ok { "agrees" } else { "does not agree" },
        );
    } else {
        result.note = format!(
            "{}: no simulated mode near {:.1} Hz at any value",
            effect.id(),
            s.freq_hz
        );
    }
    result.trials = trials;
    Ok(result)
}
