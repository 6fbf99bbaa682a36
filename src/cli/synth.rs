//! `feeddrive synth`: synthetic "measured" data with hidden effects (FRFs or a modal table),
//! for testing `diagnose`.

use super::common::{load_model, switch_off};
use crate::diagnose;
use crate::linear::Channel;
use crate::model::Effect;
use crate::report;
use anyhow::{bail, Context, Result};
use std::path::PathBuf;

/// Arguments of `feeddrive synth`.
#[derive(clap::Args)]
pub struct Args {
    /// Drive file.
    #[arg(long, default_value = "urdf/feed_drive.urdf")]
    pub model: PathBuf,
    /// Hidden change `id=value`: an effect (payload-mass=5 [kg], nut-preload=300 [N],
    /// thrust-torque=0.005 [m], coupling-compliance=0.6 [factor], …) or a parameter
    /// (parameter:nut.ball_stiffness=0.85 [factor]); repeat for more.
    #[arg(long)]
    pub hide: Vec<String>,
    /// Effects to switch off before hiding (so that a hidden effect of the file is hidden
    /// at another magnitude), comma separated.
    #[arg(long, value_delimiter = ',')]
    pub without: Vec<String>,
    /// Table positions in mm, comma separated.
    #[arg(long, value_delimiter = ',', default_value = "50,200,350")]
    pub positions_mm: Vec<f64>,
    /// `frf` (FRF CSV on the standard channel pairs) or `modal` (modal table).
    #[arg(long, default_value = "frf")]
    pub format: String,
    /// Band start [Hz].
    #[arg(long, default_value_t = 50.0)]
    pub from_hz: f64,
    /// Band end [Hz].
    #[arg(long, default_value_t = 1100.0)]
    pub to_hz: f64,
    /// Line spacing of FRFs [Hz].
    #[arg(long, default_value_t = 0.25)]
    pub df_hz: f64,
    /// Relative noise: of |H| per FRF line (frf), of each frequency (modal).
    #[arg(long, default_value_t = 0.01)]
    pub noise: f64,
    /// Relative scatter of every parameter (uniform ±).
    #[arg(long, default_value_t = 0.03)]
    pub perturb: f64,
    /// Random seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Excitation levels (rms of each input channel, SI units), comma separated: FRFs from
    /// periodic-random tests of the time-domain drive at each level, with a `level` column
    /// (lines every 4.9 Hz, the test's resolution; `--df-hz` does not apply). Needed for
    /// the level-dependent effects: `--hide coulomb-friction=30` [guideway Coulomb force,
    /// N], `--hide backlash=2e-6` [dead band, m].
    #[arg(long, value_delimiter = ',')]
    pub levels: Vec<f64>,
    /// Channel pairs `input>output`, comma separated (default: motor.torque>motor.angle
    /// and table.force.{x,y,z}>table.disp.{x,y,z}). With `--levels` each pair is excited at
    /// each level in its own units, so give pairs whose levels mean the same.
    #[arg(long, value_delimiter = ',')]
    pub channels: Vec<String>,
    /// Output CSV.
    #[arg(long)]
    pub out: PathBuf,
}

/// Run `feeddrive synth`.
pub fn run(a: Args) -> Result<()> {
    let mut base = load_model(&a.model)?;
    switch_off(&mut base, &a.without)?;
    let levels = &a.levels;
    let mut hidden = Vec::new();
    let mut nonlinear = Vec::new();
    for h in &a.hide {
        let (id, v) = h
            .split_once('=')
            .with_context(|| format!("--hide {h}: expected id=value"))?;
        let v: f64 = v
            .trim()
            .parse()
            .with_context(|| format!("--hide {h}: `{v}` is not a number"))?;
        let id = id.trim();
        match Effect::ALL
            .into_iter()
            .find(|e| e.id() == id && diagnose::candidates::NONLINEAR.contains(e))
        {
            Some(e) if levels.is_empty() => bail!(
                "--hide {h}: {} is level-dependent and does not show in a linear model; give --levels (e.g. --levels 0.01,1) for time-domain data",
                e.id()
            ),
            Some(e) => nonlinear.push((e, v)),
            None => hidden.push((id.to_string(), v)),
        }
    }
    if let Some(l) = levels.iter().find(|l| !(l.is_finite() && **l > 0.0)) {
        bail!("--levels: {l} is not a level; expected rms values > 0 (SI units of the input channels)");
    }
    let (from_hz, to_hz, df_hz) = (a.from_hz, a.to_hz, a.df_hz);
    for (name, v) in [
        ("--df-hz", df_hz),
        ("--noise", a.noise),
        ("--perturb", a.perturb),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            bail!("{name} {v}: expected a finite value ≥ 0");
        }
    }
    if !(from_hz > 0.0 && to_hz > from_hz && df_hz > 0.0) {
        bail!("band {from_hz}–{to_hz} Hz with lines every {df_hz} Hz: expected 0 < from < to and df > 0");
    }
    let mut pairs = Vec::new();
    for c in &a.channels {
        let (i, o) = c.split_once('>').with_context(|| {
            format!("--channels {c}: expected input>output, e.g. motor.torque>motor.angle")
        })?;
        for ch in [i, o] {
            Channel::parse(ch.trim()).with_context(|| format!("--channels {c}"))?;
        }
        pairs.push((i.trim().to_string(), o.trim().to_string()));
    }
    let spec = diagnose::synth::SynthSpec {
        channels: if pairs.is_empty() {
            diagnose::features::default_channels()
        } else {
            pairs
        },
        hidden,
        positions: a.positions_mm.iter().map(|p| p * 1e-3).collect(),
        band_hz: (from_hz, to_hz),
        perturb: a.perturb,
        freq_noise: a.noise,
        seed: a.seed,
        ..Default::default()
    };
    let noise = a.noise;
    let text = match a.format.as_str() {
        "frf" if !levels.is_empty() => {
            eprintln!(
                "time-domain tests: {} positions × {} channel pairs × {} levels …",
                spec.positions.len(),
                spec.channels.len(),
                levels.len()
            );
            diagnose::synth::frf_csv_with_levels(
                &diagnose::synth::synthesize_levels(
                    &base,
                    &spec,
                    &nonlinear,
                    levels,
                    noise,
                    &diagnose::time_domain::CheckOptions::default(),
                )?
                .1,
            )
        }
        "modal" if !levels.is_empty() => {
            bail!("--levels gives FRFs from time-domain tests: use --format frf")
        }
        "frf" => report::frf_csv(&diagnose::synth::synthesize_frf(&base, &spec, df_hz, noise)?.1),
        "modal" => {
            diagnose::measured::modal_table_csv(&diagnose::synth::synthesize(&base, &spec)?.1.modes)
        }
        f => bail!("--format {f}: expected frf or modal"),
    };
    report::write_atomic(&a.out, text.as_bytes())?;
    eprintln!("wrote {}", a.out.display());
    Ok(())
}
