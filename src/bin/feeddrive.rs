//! `feeddrive`: command-line front end. Thin: parses, validates, calls the library, prints.
//! Exit codes: 0 success, 2 error (1 is reserved for "discrepancy found").

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};
use feeddrive::diagnose;
use feeddrive::identify;
use feeddrive::linear::{frequency_lines, Channel, LinearDrive, LinearOptions, ScrewBasisKind};
use feeddrive::report::{self, BodeSeries};
use feeddrive::urdf::{self, UrdfOptions};
use num_complex::Complex64;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "feeddrive",
    version,
    about = "Virtual prototyping of ball-screw feed drives"
)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(clap::Args)]
struct ModelArgs {
    /// Drive file: URDF with a <feed_drive> extension.
    #[arg(long, default_value = "urdf/feed_drive.urdf")]
    model: PathBuf,
    /// Table positions in mm, comma separated (default: the three positions of paper 000).
    #[arg(long, value_delimiter = ',', default_value = "50,200,350")]
    positions_mm: Vec<f64>,
    /// Use the unreduced screw FE model (slow; a reference for the reduction).
    #[arg(long)]
    full: bool,
}

#[derive(Subcommand)]
enum Cmd {
    /// Natural frequencies, damping ratios and dominant motions at table positions.
    Modes {
        #[command(flatten)]
        m: ModelArgs,
        /// Highest frequency listed [Hz].
        #[arg(long, default_value_t = 1000.0)]
        max_hz: f64,
        /// Print JSON instead of a table.
        #[arg(long)]
        json: bool,
        /// Also write a modes-vs-position plot (SVG) to this file.
        #[arg(long)]
        plot: Option<PathBuf>,
    },
    /// FRF between two channels at table positions, as CSV (and a Bode plot).
    Frf {
        #[command(flatten)]
        m: ModelArgs,
        /// Input channel, e.g. motor.torque, table.force.x.
        #[arg(long)]
        input: String,
        /// Output channel, e.g. motor.angle, table.disp.x, table.accel.y, screw.disp.y@0.3.
        #[arg(long)]
        output: String,
        /// First frequency line [Hz].
        #[arg(long, default_value_t = 10.0)]
        from_hz: f64,
        /// Last frequency line [Hz].
        #[arg(long, default_value_t = 1000.0)]
        to_hz: f64,
        /// Number of frequency lines.
        #[arg(long, default_value_t = 1000)]
        lines: usize,
        /// Space the lines logarithmically.
        #[arg(long)]
        log: bool,
        /// CSV output (position_m,input,output,freq_hz,re,im).
        #[arg(long)]
        out: PathBuf,
        /// Also write a Bode plot (SVG) to this file.
        #[arg(long)]
        plot: Option<PathBuf>,
    },
    /// Identify modes (frequency, damping, participation) from measured FRFs (LSCF with a
    /// stabilisation diagram, LSFD residues, half-power and paper-000 damping cross-checks).
    Identify {
        /// FRF CSV (position_m,input,output,freq_hz,re,im); positions and channels are read
        /// from the data.
        #[arg(long)]
        measured: PathBuf,
        /// Band start [Hz] (default: the lowest line).
        #[arg(long)]
        from_hz: Option<f64>,
        /// Band end [Hz] (default: the highest line).
        #[arg(long)]
        to_hz: Option<f64>,
        /// Highest LSCF model order.
        #[arg(long, default_value_t = 40)]
        max_order: usize,
        /// Write modal_table.csv, identify.json and one stabilisation diagram (SVG) per
        /// position here.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Find where the model and measured data disagree, name the missing effect, add it and
    /// show the gap shrink (writes diagnosis.json, report.md, frequencies.svg, Bode plots and
    /// the updated model, updated_model.urdf and updated_model.json, into --out).
    Diagnose {
        /// Drive file: URDF with a <feed_drive> extension, or a model JSON written by diagnose.
        #[arg(long, default_value = "urdf/feed_drive.urdf")]
        model: PathBuf,
        /// Measured data: FRF CSV (modes are identified) or modal-table CSV; repeat for more
        /// files. Positions and channels are read from the data.
        #[arg(long, required = true)]
        measured: Vec<PathBuf>,
        /// Effects to switch off in the baseline, comma separated (e.g. payload-mass).
        #[arg(long, value_delimiter = ',')]
        without: Vec<String>,
        /// Relative frequency tolerance of the model's unmeasured parameters.
        #[arg(long, default_value_t = 0.012)]
        model_tolerance: f64,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
    },
    /// Write synthetic "measured" data with hidden effects (for testing diagnose): FRFs or a
    /// modal table of the model with the effects switched on, scattered parameters and noise.
    Synth {
        /// Drive file.
        #[arg(long, default_value = "urdf/feed_drive.urdf")]
        model: PathBuf,
        /// Hidden change `id=value`: an effect (payload-mass=5 [kg], nut-preload=300 [N],
        /// thrust-torque=0.005 [m], coupling-compliance=0.6 [factor], …) or a parameter
        /// (parameter:nut.ball_stiffness=0.85 [factor]); repeat for more.
        #[arg(long)]
        hide: Vec<String>,
        /// Effects to switch off before hiding (so that a hidden effect of the file is hidden
        /// at another magnitude), comma separated.
        #[arg(long, value_delimiter = ',')]
        without: Vec<String>,
        /// Table positions in mm, comma separated.
        #[arg(long, value_delimiter = ',', default_value = "50,200,350")]
        positions_mm: Vec<f64>,
        /// `frf` (FRF CSV on the standard channel pairs) or `modal` (modal table).
        #[arg(long, default_value = "frf")]
        format: String,
        /// Band start [Hz].
        #[arg(long, default_value_t = 50.0)]
        from_hz: f64,
        /// Band end [Hz].
        #[arg(long, default_value_t = 1100.0)]
        to_hz: f64,
        /// Line spacing of FRFs [Hz].
        #[arg(long, default_value_t = 0.25)]
        df_hz: f64,
        /// Relative noise: of |H| per FRF line (frf), of each frequency (modal).
        #[arg(long, default_value_t = 0.01)]
        noise: f64,
        /// Relative scatter of every parameter (uniform ±).
        #[arg(long, default_value_t = 0.03)]
        perturb: f64,
        /// Random seed.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Excitation levels (rms of each input channel, SI units), comma separated: FRFs from
        /// periodic-random tests of the time-domain drive at each level, with a `level` column
        /// (lines every 4.9 Hz, the test's resolution; `--df-hz` does not apply). Needed for
        /// the level-dependent effects: `--hide coulomb-friction=30` [guideway Coulomb force,
        /// N], `--hide backlash=2e-6` [dead band, m].
        #[arg(long, value_delimiter = ',')]
        levels: Vec<f64>,
        /// Channel pairs `input>output`, comma separated (default: motor.torque>motor.angle
        /// and table.force.{x,y,z}>table.disp.{x,y,z}). With `--levels` each pair is excited at
        /// each level in its own units, so give pairs whose levels mean the same.
        #[arg(long, value_delimiter = ',')]
        channels: Vec<String>,
        /// Output CSV.
        #[arg(long)]
        out: PathBuf,
    },
}

/// Is `path` a model JSON (as `diagnose` writes it) rather than a URDF?
fn is_model_json(path: &std::path::Path) -> bool {
    path.extension().is_some_and(|e| e == "json")
}

/// A drive model from a URDF file or from a model JSON (as `diagnose` writes it).
fn load_model(path: &std::path::Path) -> Result<feeddrive::model::DriveModel> {
    if is_model_json(path) {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("{}: cannot read", path.display()))?;
        let m: feeddrive::model::DriveModel = serde_json::from_str(&text)
            .with_context(|| format!("{}: not a feeddrive model JSON", path.display()))?;
        m.validate()
            .with_context(|| format!("{}", path.display()))?;
        Ok(m)
    } else {
        Ok(urdf::load(path, &UrdfOptions::default())?.model)
    }
}

fn switch_off(model: &mut feeddrive::model::DriveModel, ids: &[String]) -> Result<()> {
    for id in ids.iter().filter(|s| !s.trim().is_empty()) {
        let e: feeddrive::model::Effect = id.parse().with_context(|| "--without".to_string())?;
        model.effects.disable(e);
    }
    Ok(())
}

fn drive(m: &ModelArgs) -> Result<(LinearDrive, Vec<f64>)> {
    let loaded = urdf::load(&m.model, &UrdfOptions::default())?;
    let basis = if m.full {
        ScrewBasisKind::Full
    } else {
        ScrewBasisKind::Reduced
    };
    let d = LinearDrive::new(&loaded.model, &LinearOptions { basis })
        .with_context(|| format!("{}: building the linear model", m.model.display()))?;
    let mut xs = Vec::new();
    for &mm in &m.positions_mm {
        if !mm.is_finite() {
            bail!("--positions-mm: {mm} is not a finite number");
        }
        let x = mm * 1e-3;
        d.model()
            .check_position(x)
            .with_context(|| format!("--positions-mm {mm}"))?;
        xs.push(x);
    }
    Ok((d, xs))
}

fn run(cli: Cli) -> Result<()> {
    match cli.cmd {
        Cmd::Modes {
            m,
            max_hz,
            json,
            plot,
        } => {
            if !(max_hz.is_finite() && max_hz > 0.0) {
                bail!("--max-hz {max_hz}: expected a finite frequency > 0");
            }
            let (d, xs) = drive(&m)?;
            let r = d.modes_report(&xs, max_hz)?;
            if json {
                println!("{}", report::modes_json(&r));
            } else {
                print!("{}", report::modes_table(&r));
            }
            if let Some(p) = plot {
                report::modes_vs_position_svg(&p, &r)?;
                eprintln!("wrote {}", p.display());
            }
        }
        Cmd::Frf {
            m,
            input,
            output,
            from_hz,
            to_hz,
            lines,
            log,
            out,
            plot,
        } => {
            if !(from_hz.is_finite() && to_hz.is_finite() && from_hz > 0.0 && to_hz > from_hz) {
                bail!("--from-hz {from_hz} --to-hz {to_hz}: expected 0 < from < to, finite");
            }
            if lines < 2 {
                bail!("--lines {lines}: expected at least 2");
            }
            let (ci, co) = (Channel::parse(&input)?, Channel::parse(&output)?);
            let (d, xs) = drive(&m)?;
            let f = frequency_lines(from_hz, to_hz, lines, log);
            let rows = d.frf_table(&ci, &co, &xs, &f)?;
            report::write_atomic(&out, report::frf_csv(&rows).as_bytes())?;
            eprintln!("wrote {} ({} lines)", out.display(), rows.len());
            if let Some(p) = plot {
                let series: Vec<BodeSeries> = xs
                    .iter()
                    .map(|&x| BodeSeries {
                        label: format!("x_t = {:.0} mm", x * 1e3),
                        freq_hz: f.clone(),
                        h: rows
                            .iter()
                            .filter(|r| r.position_m == x)
                            .map(|r| Complex64::new(r.re, r.im))
                            .collect(),
                        dashed: false,
                    })
                    .collect();
                report::bode_svg(&p, &format!("{output} / {input}"), "SI", &series)?;
                eprintln!("wrote {}", p.display());
            }
        }
        Cmd::Identify {
            measured,
            from_hz,
            to_hz,
            max_order,
            out,
        } => {
            let band = match (from_hz, to_hz) {
                (None, None) => None,
                (a, b) => Some((a.unwrap_or(0.0), b.unwrap_or(f64::MAX))),
            };
            let opts = identify::IdentifyOptions {
                band,
                max_order,
                ..Default::default()
            };
            let rows = report::read_frf_csv(&measured)?;
            let data = identify::group_frf_rows(&rows)
                .with_context(|| format!("{}", measured.display()))?;
            let results = data
                .iter()
                .map(|p| identify::identify_position(p, &opts))
                .collect::<Result<Vec<_>, _>>()
                .with_context(|| format!("{}", measured.display()))?;
            print!("{}", identify::modal_results_table(&results));
            if let Some(dir) = out {
                let table = identify::modal_table_csv(&identify::modal_table_rows(&results));
                report::write_atomic(&dir.join("modal_table.csv"), table.as_bytes())?;
                let json = serde_json::to_string_pretty(&results)?;
                report::write_atomic(&dir.join("identify.json"), json.as_bytes())?;
                for (r, d) in results.iter().zip(&data) {
                    let name = format!("stabilisation_{:.1}mm.svg", r.position_m * 1e3);
                    identify::stabilisation_svg(&dir.join(name), r, d)?;
                }
                eprintln!("wrote {}", dir.display());
            }
        }
        Cmd::Diagnose {
            model,
            measured,
            without,
            model_tolerance,
            out,
        } => {
            if !(model_tolerance.is_finite() && model_tolerance > 0.0) {
                bail!("--model-tolerance {model_tolerance}: expected a finite fraction > 0");
            }
            let mut baseline = load_model(&model)?;
            switch_off(&mut baseline, &without)?;
            let t0 = std::time::Instant::now();
            let data = diagnose::measured::load(&measured, &identify::IdentifyOptions::default())?;
            let opts = diagnose::DiagnoseOptions {
                model_tolerance,
                ..Default::default()
            };
            let mut d = diagnose::diagnose(&baseline, &data, &opts)?;
            let source = (!is_model_json(&model)).then_some(model.as_path());
            diagnose::report::write(&mut d, &out, source)?;
            println!(
                "verdict: {:?}, effect: {}, gap {:.2} % -> {:.2} % ({} modes at {} positions, {:.1} s)",
                d.verdict,
                d.effect,
                d.gap_before * 100.0,
                d.gap_after * 100.0,
                d.features,
                data.positions().len(),
                t0.elapsed().as_secs_f64()
            );
            eprintln!("wrote {}", out.display());
        }
        Cmd::Synth {
            model,
            hide,
            without,
            positions_mm,
            format,
            from_hz,
            to_hz,
            df_hz,
            noise,
            perturb,
            seed,
            levels,
            channels,
            out,
        } => {
            let mut base = load_model(&model)?;
            switch_off(&mut base, &without)?;
            let mut hidden = Vec::new();
            let mut nonlinear = Vec::new();
            for h in &hide {
                let (id, v) = h
                    .split_once('=')
                    .with_context(|| format!("--hide {h}: expected id=value"))?;
                let v: f64 = v
                    .trim()
                    .parse()
                    .with_context(|| format!("--hide {h}: `{v}` is not a number"))?;
                let id = id.trim();
                match feeddrive::model::Effect::ALL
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
            for (name, v) in [
                ("--df-hz", df_hz),
                ("--noise", noise),
                ("--perturb", perturb),
            ] {
                if !(v.is_finite() && v >= 0.0) {
                    bail!("{name} {v}: expected a finite value ≥ 0");
                }
            }
            if !(from_hz > 0.0 && to_hz > from_hz && df_hz > 0.0) {
                bail!("band {from_hz}–{to_hz} Hz with lines every {df_hz} Hz: expected 0 < from < to and df > 0");
            }
            let mut pairs = Vec::new();
            for c in &channels {
                let (i, o) = c.split_once('>').with_context(|| {
                    format!("--channels {c}: expected input>output, e.g. motor.torque>motor.angle")
                })?;
                for ch in [i, o] {
                    feeddrive::linear::Channel::parse(ch.trim())
                        .with_context(|| format!("--channels {c}"))?;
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
                positions: positions_mm.iter().map(|p| p * 1e-3).collect(),
                band_hz: (from_hz, to_hz),
                perturb,
                freq_noise: noise,
                seed,
                ..Default::default()
            };
            let text = match format.as_str() {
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
                            &levels,
                            noise,
                            &diagnose::time_domain::CheckOptions::default(),
                        )?
                        .1,
                    )
                }
                "modal" if !levels.is_empty() => {
                    bail!("--levels gives FRFs from time-domain tests: use --format frf")
                }
                "frf" => {
                    report::frf_csv(&diagnose::synth::synthesize_frf(&base, &spec, df_hz, noise)?.1)
                }
                "modal" => diagnose::measured::modal_table_csv(
                    &diagnose::synth::synthesize(&base, &spec)?.1.modes,
                ),
                f => bail!("--format {f}: expected frf or modal"),
            };
            report::write_atomic(&out, text.as_bytes())?;
            eprintln!("wrote {}", out.display());
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}
