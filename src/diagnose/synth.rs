//! "Measured" data with a hidden effect, for testing the diagnosis: a model with chosen
//! effects switched on (or parameters changed) at chosen magnitudes, plus what real modal
//! tests carry (DESIGN.md, "What measured data look like"): a random scatter of every
//! parameter (the same offset at every position), flat modal damping (optional), relative
//! noise of each FRF line **and an absolute noise floor per FRF** (a fraction of that FRF's
//! maximum: sensor noise, quantisation, leakage), a limited band, and — for a modal table —
//! only the modes that stand out of that floor in some measured channel. Nothing but the
//! data goes to `diagnose`.
//!
//! Decoys (effects the baseline lacks and the truth lacks too) are made by switching the
//! effect off in the model given here *and* in the baseline given to `diagnose`.

use super::candidates::{apply, candidates, Candidate, Parameter};
use super::features::{default_channels, pair_key, ChannelPair, MeasuredMode, MeasuredModes};
use super::DiagnoseError;
use crate::excite::SplitMix64;
use crate::linear::{Channel, LinearDrive, LinearError, LinearOptions, LinearSystem};
use crate::model::DriveModel;
use num_complex::Complex64;
use std::collections::BTreeMap;

/// What to hide in the data and how realistic to make them.
#[derive(Debug, Clone)]
pub struct SynthSpec {
    /// Hidden changes: a candidate id (`payload-mass`, `parameter:nut.ball_stiffness`, …) and
    /// its value (the candidate's parameter: a mass, preload, coefficient or factor). An
    /// effect the model already has is set to the value (its knob applied on top).
    pub hidden: Vec<(String, f64)>,
    /// Table positions \[m\].
    pub positions: Vec<f64>,
    /// Channel pairs "measured" (default: [`default_channels`]).
    pub channels: Vec<ChannelPair>,
    /// Band \[Hz\].
    pub band_hz: (f64, f64),
    /// Relative scatter of every parameter (uniform in ±`perturb`, default 0.03).
    pub perturb: f64,
    /// Relative standard deviation of the frequency noise of a modal table (default 0.005).
    pub freq_noise: f64,
    /// A mode is listed in a modal table where its own term reaches this fraction of the
    /// whole FRF at its resonance in a channel (default 0.05).
    pub visibility: f64,
    /// Absolute noise floor of each FRF: standard deviation of complex Gaussian noise as a
    /// fraction of that FRF's largest magnitude in the band (default 0.002, i.e. 0.2 %).
    pub floor: f64,
    /// A mode is listed in a modal table only where its peak stands at least this many times
    /// above the floor in some channel (default 4).
    pub floor_factor: f64,
    /// Flat modal damping ratio of every elastic mode (`None`: the model's element dampers;
    /// default `None`).
    pub modal_damping: Option<f64>,
    /// Random seed.
    pub seed: u64,
}

impl Default for SynthSpec {
    fn default() -> Self {
        SynthSpec {
            hidden: vec![],
            positions: vec![0.05, 0.2, 0.35],
            channels: default_channels(),
            band_hz: (50.0, 1100.0),
            perturb: 0.03,
            freq_noise: 0.005,
            visibility: 0.05,
            floor: 0.002,
            floor_factor: 4.0,
            modal_damping: None,
            seed: 1,
        }
    }
}

/// Look up a candidate of `model` by id (the same knobs `diagnose` fits). An effect that
/// `model` already has is found too (its knob scales the model's own values).
pub fn knob(model: &DriveModel, id: &str) -> Result<Candidate, DiagnoseError> {
    if let Some(c) = candidates(model).into_iter().find(|c| c.id == id) {
        return Ok(c);
    }
    if let Some(e) = crate::model::Effect::ALL
        .into_iter()
        .find(|e| e.id() == id && model.has(*e))
    {
        let mut without = model.clone();
        without.effects.disable(e);
        if let Some(c) = candidates(&without).into_iter().find(|c| c.id == id) {
            return Ok(c);
        }
    }
    Err(DiagnoseError::UnknownCandidate {
        id: id.to_string(),
        expected: candidates(model)
            .iter()
            .map(|c| c.id.clone())
            .collect::<Vec<_>>()
            .join(", "),
    })
}

/// The true model: every parameter scattered by ±`spec.perturb`, then the hidden changes.
pub fn truth_model(model: &DriveModel, spec: &SynthSpec) -> Result<DriveModel, DiagnoseError> {
    let mut rng = SplitMix64::new(spec.seed);
    let mut truth = model.clone();
    // scatter every parameter the diagnosis could recalibrate (also those it will not name)
    for p in Parameter::ALL {
        let c = Candidate {
            id: String::new(),
            knob: super::candidates::Knob::Recalibrate(p),
            params: vec![],
        };
        let f = 1.0 + spec.perturb * (2.0 * rng.next_f64() - 1.0);
        truth = apply(&truth, &c, &[f]);
    }
    for (id, v) in &spec.hidden {
        let c = knob(&truth, id)?;
        truth = apply(&truth, &c, &[*v]);
    }
    Ok(truth)
}

/// The linear system of `lin` at `x`, with `spec`'s flat modal damping if set.
fn system_at(lin: &LinearDrive, x: f64, spec: &SynthSpec) -> Result<LinearSystem, LinearError> {
    let sys = lin.at(x)?;
    match spec.modal_damping {
        Some(z) => sys.with_flat_modal_damping(z),
        None => Ok(sys),
    }
}

fn parse_pair((i, o): &ChannelPair) -> Result<(Channel, Channel), LinearError> {
    Ok((Channel::parse(i)?, Channel::parse(o)?))
}

/// The lines `from, from + df, …` of a band (at least two).
fn band_lines(band: (f64, f64), df: f64) -> Vec<f64> {
    let n = (((band.1 - band.0) / df).floor() as usize + 1).max(2);
    (0..n).map(|i| band.0 + df * i as f64).collect()
}

/// The true model (scattered, with the hidden changes) and its measured modes: per position
/// the modes in the band that are visible in a channel (their own term ≥ `spec.visibility`
/// of the FRF at their resonance) **and** stand ≥ `spec.floor_factor` × the floor above it
/// there, each frequency with relative Gaussian noise `spec.freq_noise`.
pub fn synthesize(
    model: &DriveModel,
    spec: &SynthSpec,
) -> Result<(DriveModel, MeasuredModes), DiagnoseError> {
    let truth = truth_model(model, spec)?;
    // the frequency noise draws from the scatter's stream, after it (as before the floor)
    let mut rng = SplitMix64::new(spec.seed);
    for _ in Parameter::ALL {
        rng.next_f64();
    }
    let lin = LinearDrive::new(&truth, &LinearOptions::default())?;
    let coarse = band_lines(spec.band_hz, (spec.band_hz.1 - spec.band_hz.0) / 2000.0);
    let mut out = MeasuredModes {
        modes: vec![],
        channels: vec![],
        band_hz: spec.band_hz,
        frfs: vec![],
        frf_levels: vec![],
    };
    for &x in &spec.positions {
        let sys = system_at(&lin, x, spec)?;
        let a = sys.modes_below(spec.band_hz.1 * 1.3)?;
        let mut listed = vec![false; a.modes.len()];
        let mut vis = vec![BTreeMap::new(); a.modes.len()];
        for pair in &spec.channels {
            let (ci, co) = parse_pair(pair)?;
            let v = sys.mode_visibility(&a, &ci, &co)?;
            let peaks = sys.mode_peaks(&a, &ci, &co)?;
            let hmax = sys
                .frf(&a, &ci, &co, &coarse)?
                .iter()
                .map(|h| h.norm())
                .fold(0.0, f64::max);
            for k in 0..a.modes.len() {
                let above_floor =
                    spec.floor <= 0.0 || peaks[k] >= spec.floor_factor * spec.floor * hmax;
                if v[k] >= spec.visibility && above_floor {
                    listed[k] = true;
                }
                vis[k].insert(pair_key(pair), v[k]);
            }
        }
        let in_band = |f: f64| f >= spec.band_hz.0 && f <= spec.band_hz.1;
        let kept = a
            .modes
            .iter()
            .zip(&listed)
            .filter(|(m, l)| **l && in_band(m.freq_hz));
        for (k, (m, _)) in kept.enumerate() {
            out.modes.push(MeasuredMode {
                position_m: x,
                mode: k + 1,
                freq_hz: m.freq_hz * (1.0 + spec.freq_noise * rng.next_gaussian()),
                damping_ratio: Some(m.damping_ratio),
                freq_rel_sigma: Some(spec.freq_noise),
                visibility: BTreeMap::new(),
                level: None,
                residues: BTreeMap::new(),
                shape_residues: BTreeMap::new(),
            });
        }
    }
    Ok((truth, out))
}

/// Measured FRFs instead of modes: the true model's FRFs on `spec.channels` at
/// `spec.positions` on lines `from_hz, from_hz + df_hz, …, to_hz` (`spec.band_hz`; with
/// `spec.modal_damping`, flat modal damping), each line with complex Gaussian noise of
/// relative standard deviation `frf_noise` (of `|H|`) plus the absolute floor
/// `spec.floor · max|H|` of that FRF.
pub fn synthesize_frf(
    model: &DriveModel,
    spec: &SynthSpec,
    df_hz: f64,
    frf_noise: f64,
) -> Result<(DriveModel, Vec<crate::report::FrfRow>), DiagnoseError> {
    let truth = truth_model(model, spec)?;
    let mut rng = SplitMix64::new(spec.seed ^ 0x9e37_79b9_7f4a_7c15);
    let freqs = band_lines(spec.band_hz, df_hz);
    let lin = LinearDrive::new(&truth, &LinearOptions::default())?;
    let mut rows = Vec::new();
    for &x in &spec.positions {
        let sys = system_at(&lin, x, spec)?;
        let a = sys.modes_below(spec.band_hz.1 * 2.0)?;
        for pair in &spec.channels {
            let (ci, co) = parse_pair(pair)?;
            let h = sys.frf(&a, &ci, &co, &freqs)?;
            let max = h.iter().map(|h| h.norm()).fold(0.0, f64::max);
            // a channel that does not move in the truth (the table's lateral channel of a
            // truth with rigid guideways) is not a measurement anyone would deliver: left out
            if max == 0.0 {
                continue;
            }
            let noise = Noise {
                relative: frf_noise,
                floor: spec.floor * max,
            };
            rows.extend(noisy_rows(
                x,
                (&pair.0, &pair.1),
                &freqs,
                &h,
                noise,
                &mut rng,
            ));
        }
    }
    Ok((truth, rows))
}

/// Measurement noise of one FRF: relative (of `|H|` per line) and an absolute floor (the same
/// standard deviation on every line), both complex Gaussian.
#[derive(Debug, Clone, Copy)]
struct Noise {
    relative: f64,
    floor: f64,
}

/// FRF rows of channel pair `(input, output)` at `x` with `noise` on every line.
fn noisy_rows(
    x: f64,
    (input, output): (&str, &str),
    freqs: &[f64],
    h: &[Complex64],
    noise: Noise,
    rng: &mut SplitMix64,
) -> Vec<crate::report::FrfRow> {
    freqs
        .iter()
        .zip(h)
        .map(|(f, h)| {
            let rel = noise.relative * h.norm() / std::f64::consts::SQRT_2;
            let abs = noise.floor / std::f64::consts::SQRT_2;
            crate::report::FrfRow {
                position_m: x,
                input: input.to_string(),
                output: output.to_string(),
                freq_hz: *f,
                re: h.re + rel * rng.next_gaussian() + abs * rng.next_gaussian(),
                im: h.im + rel * rng.next_gaussian() + abs * rng.next_gaussian(),
            }
        })
        .collect()
}

/// Time-domain "measured" FRFs at several excitation levels, for level-dependent (nonlinear)
/// effects: the true model (`spec`'s scatter and linear hidden changes, then each of
/// `nonlinear`'s effects switched on at its value with
/// [`super::time_domain::apply_nonlinear`]) in a periodic-random test ([`RandomTest`]) on each
/// of `spec.channels` at each of `spec.positions` and `levels` (the noise's rms over
/// `spec.band_hz`), with the check's step and record settings; each line gets complex
/// Gaussian noise of relative standard deviation `frf_noise`. Rows come with their level.
///
/// [`RandomTest`]: crate::sim::RandomTest
pub fn synthesize_levels(
    model: &DriveModel,
    spec: &SynthSpec,
    nonlinear: &[(crate::model::Effect, f64)],
    levels: &[f64],
    frf_noise: f64,
    test: &super::time_domain::CheckOptions,
) -> Result<(DriveModel, Vec<(crate::report::FrfRow, f64)>), DiagnoseError> {
    use rayon::prelude::*;
    let mut truth = truth_model(model, spec)?;
    for (e, v) in nonlinear {
        truth = super::time_domain::apply_nonlinear(&truth, *e, *v)?;
    }
    let runs: Vec<(f64, &ChannelPair, f64)> = spec
        .positions
        .iter()
        .flat_map(|&x| {
            spec.channels
                .iter()
                .flat_map(move |c| levels.iter().map(move |&l| (x, c, l)))
        })
        .collect();
    let results: Vec<crate::excite::FrfEstimate> = runs
        .par_iter()
        .map(|(x, (i, o), l)| {
            let t = super::time_domain::test_for(
                &format!("{i}→{o}"),
                *l,
                spec.band_hz,
                spec.band_hz,
                test,
                spec.seed,
            );
            t.run(&truth, *x, &|_| {})
                .map_err(DiagnoseError::time_domain)
        })
        .collect::<Result<_, _>>()?;
    let mut rng = SplitMix64::new(spec.seed ^ 0x5851_f42d_4c95_7f2d);
    let mut rows = Vec::new();
    for ((x, (i, o), l), est) in runs.iter().zip(results) {
        let floor = spec.floor * est.h.iter().map(|h| h.norm()).fold(0.0, f64::max);
        let noise = Noise {
            relative: frf_noise,
            floor,
        };
        let r = noisy_rows(*x, (i, o), &est.freq_hz, &est.h, noise, &mut rng);
        rows.extend(r.into_iter().map(|r| (r, *l)));
    }
    Ok((truth, rows))
}

/// The FRF CSV text of rows with their excitation level (DESIGN.md's FRF table plus a `level`
/// column), as `feeddrive synth --levels` writes it.
#[must_use]
pub fn frf_csv_with_levels(rows: &[(crate::report::FrfRow, f64)]) -> String {
    use std::fmt::Write as _;
    let mut s = String::from("position_m,input,output,freq_hz,re,im,level\n");
    for (r, l) in rows {
        let _ = writeln!(
            s,
            "{},{},{},{},{:e},{:e},{:e}",
            r.position_m, r.input, r.output, r.freq_hz, r.re, r.im, l
        );
    }
    s
}
