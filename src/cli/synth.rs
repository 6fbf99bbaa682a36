//! `feeddrive synth`: synthetic "measured" data with hidden effects (FRFs or a modal table),
//! for testing `diagnose`.

use super::common::{check_band, load_model, note, positions, switch_off};
use super::progress::Spinner;
use crate::diagnose;
use crate::limits::{self, MAX_FRF_LINES, MAX_OUTPUT_ROWS};
use crate::linear::Channel;
use crate::model::Effect;
use crate::report::{self, OutputGroup};
use anyhow::{bail, Context, Result};
use std::path::PathBuf;

/// Arguments of `feeddrive synth`.
#[derive(clap::Args)]
pub struct Args {
    /// Drive file.
    #[arg(long, default_value = "urdf/feed_drive.urdf")]
    pub model: PathBuf,
    /// Hidden change `id=value`: an effect the model lacks (payload-mass=5 [kg],
    /// nut-preload=300 [N], thrust-torque=0.005 [m]; a compliance the model has, e.g.
    /// coupling-compliance, after --without coupling-compliance, as a stiffness factor) or a
    /// parameter (parameter:nut.ball_stiffness=0.85 [factor]); repeat for more.
    #[arg(long)]
    pub hide: Vec<String>,
    /// Effects to switch off before hiding (so that a hidden effect of the file is hidden
    /// at another magnitude), comma separated.
    #[arg(long, value_delimiter = ',')]
    pub without: Vec<String>,
    /// Table positions in mm, comma separated.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "50,200,350",
        allow_hyphen_values = true
    )]
    pub positions_mm: Vec<f64>,
    /// `frf` (FRF CSV on the standard channel pairs) or `modal` (modal table).
    #[arg(long, default_value = "frf")]
    pub format: String,
    /// Band start [Hz].
    #[arg(long, default_value_t = 50.0, allow_negative_numbers = true)]
    pub from_hz: f64,
    /// Band end [Hz].
    #[arg(long, default_value_t = 1100.0, allow_negative_numbers = true)]
    pub to_hz: f64,
    /// Line spacing of FRFs [Hz].
    #[arg(long, default_value_t = 0.25, allow_negative_numbers = true)]
    pub df_hz: f64,
    /// Relative noise: of |H| per FRF line (frf), of each frequency (modal).
    #[arg(long, default_value_t = 0.01, allow_negative_numbers = true)]
    pub noise: f64,
    /// Absolute noise floor of each FRF: standard deviation as a fraction of that FRF's
    /// maximum (frf); a modal table lists only the modes ≥ 4× above it in some channel.
    #[arg(long, default_value_t = 0.002, allow_negative_numbers = true)]
    pub floor: f64,
    /// Flat modal damping ratio of every elastic mode (default: the model's dampers).
    #[arg(long, allow_negative_numbers = true)]
    pub modal_damping: Option<f64>,
    /// Relative scatter of every parameter (uniform ±).
    #[arg(long, default_value_t = 0.03, allow_negative_numbers = true)]
    pub perturb: f64,
    /// Random seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Excitation levels (rms of each input channel, SI units), comma separated: FRFs from
    /// periodic-random tests of the time-domain drive at each level, with a `level` column
    /// (lines every 4.9 Hz, the test's resolution; `--df-hz` does not apply). Needed for
    /// the level-dependent effects: `--hide coulomb-friction=30` [guideway Coulomb force,
    /// N], `--hide backlash=2e-6` [dead band, m].
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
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
    report::check_outputs(&[("--out", &a.out)], &[("--model", &a.model)])?;
    let levels = &a.levels;
    let mut hidden = Vec::new();
    let mut nonlinear = Vec::new();
    for h in &a.hide {
        let hs = limits::shorten(h);
        let (id, v) = h
            .split_once('=')
            .with_context(|| format!("--hide {hs}: expected id=value"))?;
        let v: f64 = v
            .trim()
            .parse()
            .ok()
            .filter(|v: &f64| v.is_finite())
            .with_context(|| {
                format!(
                    "--hide {hs}: `{}` is not a finite number",
                    limits::shorten(v)
                )
            })?;
        let id = id.trim();
        match Effect::ALL
            .into_iter()
            .find(|e| e.id() == id && diagnose::candidates::NONLINEAR.contains(e))
        {
            Some(e) if levels.is_empty() => bail!(
                "--hide {hs}: {} is level-dependent and does not show in a linear model; give --levels (e.g. --levels 0.01,1) for time-domain data",
                e.id()
            ),
            Some(e) => nonlinear.push((e, v)),
            None => hidden.push((id.to_string(), v)),
        }
    }
    if let Some(l) = levels
        .iter()
        .find(|l| !(l.is_finite() && **l > 0.0 && **l <= 1e9))
    {
        bail!(
            "--levels: {} is not a level; expected rms values in (0, 1e9] (SI units of the input channels)",
            limits::num(*l)
        );
    }
    for (i, l) in levels.iter().enumerate() {
        if let Some(k) = levels[..i]
            .iter()
            .position(|m| diagnose::features::same_level(*l, *m))
        {
            bail!(
                "--levels: level {} is given twice (entries {} and {}); expected distinct \
                 levels (diagnose compares the FRFs of different levels, and one level twice \
                 would repeat every frequency line)",
                limits::num(*l),
                k + 1,
                i + 1
            );
        }
    }
    let (from_hz, to_hz, df_hz) = (a.from_hz, a.to_hz, a.df_hz);
    check_band(from_hz, to_hz)?;
    if let Some(z) = a.modal_damping {
        if !(z.is_finite() && z > 0.0 && z < 1.0) {
            bail!(
                "--modal-damping {}: expected a damping ratio in (0, 1), e.g. 0.015",
                limits::num(z)
            );
        }
    }
    for (name, v, max) in [
        ("--noise", a.noise, 1.0),
        ("--perturb", a.perturb, 0.5),
        ("--floor", a.floor, 0.5),
    ] {
        if !(v.is_finite() && v >= 0.0 && v <= max) {
            bail!(
                "{name} {}: expected a relative value in [0, {max}]",
                limits::num(v)
            );
        }
    }
    if !(df_hz.is_finite() && df_hz > 0.0) {
        bail!(
            "--df-hz {}: expected a line spacing > 0 [Hz]",
            limits::num(df_hz)
        );
    }
    let n_lines = ((to_hz - from_hz) / df_hz).floor() + 1.0;
    if levels.is_empty() && n_lines > MAX_FRF_LINES as f64 {
        bail!(
            "--df-hz {}: {} lines in {from_hz}–{to_hz} Hz; expected at most {MAX_FRF_LINES} \
             lines per FRF (a larger --df-hz or a narrower band; see docs/limits.md)",
            limits::num(df_hz),
            limits::num(n_lines)
        );
    }
    if levels.is_empty() && a.format == "frf" && n_lines < report::MIN_LINES_PER_FRF as f64 {
        bail!(
            "--df-hz {}: only {n_lines} line(s) in {from_hz}–{to_hz} Hz; expected at least {} \
             lines per FRF (a smaller --df-hz or a wider band)",
            limits::num(df_hz),
            report::MIN_LINES_PER_FRF
        );
    }
    let mut base = load_model(&a.model)?;
    switch_off(&mut base, &a.without)?;
    let xs = positions(&base, &a.positions_mm)?;
    let mut pairs = Vec::new();
    for c in &a.channels {
        let cs = limits::shorten(c);
        let (i, o) = c.split_once('>').with_context(|| {
            format!("--channels {cs}: expected input>output, e.g. motor.torque>motor.angle")
        })?;
        for ch in [i, o] {
            Channel::parse(ch.trim()).with_context(|| format!("--channels {cs}"))?;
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
        positions: xs,
        band_hz: (from_hz, to_hz),
        perturb: a.perturb,
        freq_noise: a.noise,
        floor: a.floor,
        modal_damping: a.modal_damping,
        seed: a.seed,
        ..Default::default()
    };
    let rows_total = n_lines * (spec.positions.len() * spec.channels.len()) as f64;
    if levels.is_empty() && rows_total > MAX_OUTPUT_ROWS as f64 {
        bail!(
            "{} lines × {} positions × {} channel pairs = {} rows; expected at most \
             {MAX_OUTPUT_ROWS} (see docs/limits.md)",
            n_lines,
            spec.positions.len(),
            spec.channels.len(),
            limits::num(rows_total)
        );
    }
    let noise = a.noise;
    let text = match a.format.as_str() {
        "frf" if !levels.is_empty() => {
            note(&format!(
                "time-domain tests: {} positions × {} channel pairs × {} levels …",
                spec.positions.len(),
                spec.channels.len(),
                levels.len()
            ));
            let spin = Spinner::start("simulating the periodic-random tests");
            let rows = diagnose::synth::synthesize_levels(
                &base,
                &spec,
                &nonlinear,
                levels,
                noise,
                &diagnose::time_domain::CheckOptions::default(),
            )?
            .1;
            drop(spin);
            let plain: Vec<report::FrfRow> = rows.iter().map(|(r, _)| r.clone()).collect();
            report::check_frf_rows_finite(&plain, &a.out)?;
            diagnose::synth::frf_csv_with_levels(&rows)
        }
        "modal" if !levels.is_empty() => {
            bail!("--levels gives FRFs from time-domain tests: use --format frf")
        }
        "frf" => {
            let rows = diagnose::synth::synthesize_frf(&base, &spec, df_hz, noise)?.1;
            report::check_frf_rows_finite(&rows, &a.out)?;
            report::frf_csv(&rows)
        }
        "modal" => {
            let modes = diagnose::synth::synthesize(&base, &spec)?.1.modes;
            if let Some(m) = modes
                .iter()
                .find(|m| !m.freq_hz.is_finite() || m.damping_ratio.is_some_and(|z| !z.is_finite()))
            {
                bail!(
                    "{}: mode {} at {} m has frequency {} Hz, damping ratio {:?}: not finite; \
                     nothing was written",
                    a.out.display(),
                    m.mode,
                    m.position_m,
                    m.freq_hz,
                    m.damping_ratio
                );
            }
            diagnose::measured::modal_table_csv(&modes)
        }
        f => bail!("--format {}: expected frf or modal", limits::shorten(f)),
    };
    let g = OutputGroup::begin();
    report::write_atomic(&a.out, text.as_bytes())?;
    g.commit()?;
    note(&format!("wrote {}", a.out.display()));
    Ok(())
}
