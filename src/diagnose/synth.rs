//! "Measured" data with a hidden effect, for testing the diagnosis: a model with chosen
//! effects switched on (or parameters changed) at chosen magnitudes, plus measurement
//! realism — a small random scatter of every other parameter, frequency noise, a limited
//! band and only the modes that show in the measured channels. Nothing but the data goes
//! to `diagnose`.

use super::candidates::{apply, candidates, Candidate, Parameter};
use super::features::{default_channels, modes_of, ChannelPair, MeasuredMode, MeasuredModes};
use super::DiagnoseError;
use crate::excite::SplitMix64;
use crate::linear::LinearError;
use crate::model::DriveModel;
use std::collections::BTreeMap;

/// What to hide in the data and how realistic to make them.
#[derive(Debug, Clone)]
pub struct SynthSpec {
    /// Hidden changes: a candidate id (`payload-mass`, `parameter:nut.ball_stiffness`, …) and
    /// its value (the candidate's parameter: a mass, preload, coefficient or factor).
    pub hidden: Vec<(String, f64)>,
    /// Table positions \[m\].
    pub positions: Vec<f64>,
    /// Channel pairs "measured" (default: [`default_channels`]).
    pub channels: Vec<ChannelPair>,
    /// Band \[Hz\].
    pub band_hz: (f64, f64),
    /// Relative scatter of every parameter (uniform in ±`perturb`, default 0.03).
    pub perturb: f64,
    /// Relative standard deviation of the frequency noise (default 0.005).
    pub freq_noise: f64,
    /// A mode is listed where its relative peak reaches this in a channel (default 0.05).
    pub visibility: f64,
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
            seed: 1,
        }
    }
}

/// Look up a candidate of `model` by id (the same knobs `diagnose` fits).
pub fn knob(model: &DriveModel, id: &str) -> Result<Candidate, DiagnoseError> {
    candidates(model)
        .into_iter()
        .find(|c| c.id == id)
        .ok_or_else(|| DiagnoseError::UnknownCandidate {
            id: id.to_string(),
            expected: candidates(model)
                .iter()
                .map(|c| c.id.clone())
                .collect::<Vec<_>>()
                .join(", "),
        })
}

/// The true model (scattered, with the hidden changes) and its measured modes.
pub fn synthesize(
    model: &DriveModel,
    spec: &SynthSpec,
) -> Result<(DriveModel, MeasuredModes), DiagnoseError> {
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
    let modes = modes_of(&truth, &spec.positions, &spec.channels, spec.band_hz)?;
    let mut out = MeasuredModes {
        modes: vec![],
        channels: vec![],
        band_hz: spec.band_hz,
        frfs: vec![],
        frf_levels: vec![],
    };
    for (x, ms) in spec.positions.iter().zip(modes) {
        let listed = ms.iter().filter(|m| {
            m.freq_hz >= spec.band_hz.0 && m.freq_hz <= spec.band_hz.1 && m.visible(spec.visibility)
        });
        for (k, m) in listed.enumerate() {
            out.modes.push(MeasuredMode {
                position_m: *x,
                mode: k + 1,
                freq_hz: m.freq_hz * (1.0 + spec.freq_noise * rng.next_gaussian()),
                damping_ratio: Some(m.damping_ratio),
                freq_rel_sigma: Some(spec.freq_noise),
                visibility: BTreeMap::new(),
                level: None,
            });
        }
    }
    Ok((truth, out))
}

/// Measured FRFs instead of modes: the true model's FRFs on `spec.channels` at
/// `spec.positions` on lines `from_hz, from_hz + df_hz, …, to_hz` (`spec.band_hz`), each line
/// with complex Gaussian noise of relative standard deviation `frf_noise` (of `|H|`).
pub fn synthesize_frf(
    model: &DriveModel,
    spec: &SynthSpec,
    df_hz: f64,
    frf_noise: f64,
) -> Result<(DriveModel, Vec<crate::report::FrfRow>), DiagnoseError> {
    let (truth, _) = synthesize(model, spec)?;
    let mut rng = SplitMix64::new(spec.seed ^ 0x9e37_79b9_7f4a_7c15);
    let n = ((spec.band_hz.1 - spec.band_hz.0) / df_hz).floor() as usize + 1;
    let freqs: Vec<f64> = (0..n).map(|i| spec.band_hz.0 + df_hz * i as f64).collect();
    let lin = crate::linear::LinearDrive::new(&truth, &crate::linear::LinearOptions::default())?;
    let mut rows = Vec::new();
    for &x in &spec.positions {
        let sys = lin.at(x)?;
        let a = sys.modes_below(spec.band_hz.1 * 2.0)?;
        for (i, o) in &spec.channels {
            let (ci, co) = (
                crate::linear::Channel::parse(i).map_err(LinearError::from)?,
                crate::linear::Channel::parse(o).map_err(LinearError::from)?,
            );
            let h = sys.frf(&a, &ci, &co, &freqs)?;
            rows.extend(noisy_rows(x, (i, o), &freqs, &h, frf_noise, &mut rng));
        }
    }
    Ok((truth, rows))
}

/// FRF rows of channel pair `(input, output)` at `x` with complex Gaussian noise of relative
/// standard deviation `frf_noise` (of `|H|`) on every line.
fn noisy_rows(
    x: f64,
    (input, output): (&str, &str),
    freqs: &[f64],
    h: &[num_complex::Complex64],
    frf_noise: f64,
    rng: &mut SplitMix64,
) -> Vec<crate::report::FrfRow> {
    freqs
        .iter()
        .zip(h)
        .map(|(f, h)| {
            let s = frf_noise * h.norm() / std::f64::consts::SQRT_2;
            crate::report::FrfRow {
                position_m: x,
                input: input.to_string(),
                output: output.to_string(),
                freq_hz: *f,
                re: h.re + s * rng.next_gaussian(),
                im: h.im + s * rng.next_gaussian(),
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
    let (mut truth, _) = synthesize(model, spec)?;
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
        let r = noisy_rows(*x, (i, o), &est.freq_hz, &est.h, frf_noise, &mut rng);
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
