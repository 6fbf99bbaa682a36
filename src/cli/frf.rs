//! `feeddrive frf`: the FRF between two channels at table positions, as the FRF CSV of
//! DESIGN.md, and optionally a Bode plot.

use super::common::{check_band, drive, linear_context, note, ModelArgs};
use crate::limits::{MAX_FRF_LINES, MAX_OUTPUT_ROWS};
use crate::linear::{frequency_lines, Channel};
use crate::report::{self, BodeSeries, OutputGroup};
use anyhow::{bail, Context, Result};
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
    #[arg(long, default_value_t = 10.0, allow_negative_numbers = true)]
    pub from_hz: f64,
    /// Last frequency line [Hz] (default 1100: above the default drive's torsional mode).
    #[arg(long, default_value_t = 1100.0, allow_negative_numbers = true)]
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
    check_band(a.from_hz, a.to_hz)?;
    if !(2..=MAX_FRF_LINES).contains(&a.lines) {
        bail!(
            "--lines {}: expected 2 to {MAX_FRF_LINES} lines (see docs/limits.md)",
            a.lines
        );
    }
    let mut outputs = vec![("--out", a.out.as_path())];
    if let Some(p) = &a.plot {
        outputs.push(("--plot", p.as_path()));
    }
    report::check_outputs(&outputs, &[("--model", &a.m.model)])?;
    let (ci, co) = (Channel::parse(&a.input)?, Channel::parse(&a.output)?);
    let (d, xs) = drive(&a.m)?;
    if a.lines.saturating_mul(xs.len()) > MAX_OUTPUT_ROWS {
        bail!(
            "--lines {} at {} positions: {} rows; expected at most {MAX_OUTPUT_ROWS} (see \
             docs/limits.md)",
            a.lines,
            xs.len(),
            a.lines.saturating_mul(xs.len())
        );
    }
    let f = frequency_lines(a.from_hz, a.to_hz, a.lines, a.log);
    let mut rows = Vec::with_capacity(f.len() * xs.len());
    for &x in &xs {
        rows.extend(
            d.frf_table(&ci, &co, &[x], &f)
                .with_context(|| linear_context(&a.m.model, d.model(), x))?,
        );
    }
    report::check_frf_rows_finite(&rows, &a.out)?;
    let g = OutputGroup::begin();
    report::write_atomic(&a.out, report::frf_csv(&rows).as_bytes())?;
    if let Some(p) = &a.plot {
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
        report::bode_svg(
            p,
            &format!("{} / {}", a.output, a.input),
            &crate::linear::frf_unit(&ci, &co),
            &series,
        )?;
    }
    g.commit()?;
    note(&format!("wrote {} ({} lines)", a.out.display(), rows.len()));
    if let Some(p) = &a.plot {
        note(&format!("wrote {}", p.display()));
    }
    Ok(())
}
