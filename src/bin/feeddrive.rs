//! `feeddrive`: command-line front end. Thin: parses, validates, calls the library, prints.
//! Exit codes: 0 success, 2 error (1 is reserved for "discrepancy found").

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};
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
