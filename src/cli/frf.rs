//! `feeddrive frf`: the FRF between two channels at table positions, as the FRF CSV of
//! DESIGN.md, and optionally a Bode plot.

use super::common::{drive, ModelArgs};
use crate::linear::{frequency_lines, Channel};
use crate::report::{self, BodeSeries};
use anyhow::{bail, Result};
use num_complex::Complex64;
use std::path::PathBuf;

/// Arguments of `feeddrive frf`.
#[derive(clap::Args)]
pub struct Args {
    /// Model and positions.
    #[command(flatten)]
    pub m: ModelArgs,
    /// Input channel, e.g. motor.torque, table.force.x.
    #[arg(long)]
    pub input: String,
    /// Output channel, e.g. motor.angle, table.disp.x, table.accel.y, screw.disp.y@0.3.
    #[arg(long)]
    pub output: String,
    /// First frequency line [Hz].
    #[arg(long, default_value_t = 10.0)]
    pub from_hz: f64,
    /// Last frequency line [Hz].
    #[arg(long, default_value_t = 1000.0)]
    pub to_hz: f64,
    /// Number of frequency lines.
    #[arg(long, default_value_t = 1000)]
    pub lines: usize,
    /// Space the lines logarithmically.
    #[arg(long)]
    pub log: bool,
    /// CSV output (position_m,input,output,freq_hz,re,im).
    #[arg(long)]
    pub out: PathBuf,
    /// Also write a Bode plot (SVG) to this file.
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

/// Run `feeddrive frf`.
pub fn run(a: Args) -> Result<()> {
    let (from_hz, to_hz, lines) = (a.from_hz, a.to_hz, a.lines);
    if !(from_hz.is_finite() && to_hz.is_finite() && from_hz > 0.0 && to_hz > from_hz) {
        bail!("--from-hz {from_hz} --to-hz {to_hz}: expected 0 < from < to, finite");
    }
    if lines < 2 {
        bail!("--lines {lines}: expected at least 2");
    }
    let (ci, co) = (Channel::parse(&a.input)?, Channel::parse(&a.output)?);
    let (d, xs) = drive(&a.m)?;
    let f = frequency_lines(from_hz, to_hz, lines, a.log);
    let rows = d.frf_table(&ci, &co, &xs, &f)?;
    report::write_atomic(&a.out, report::frf_csv(&rows).as_bytes())?;
    eprintln!("wrote {} ({} lines)", a.out.display(), rows.len());
    if let Some(p) = a.plot {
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
        report::bode_svg(&p, &format!("{} / {}", a.output, a.input), "SI", &series)?;
        eprintln!("wrote {}", p.display());
    }
    Ok(())
}
