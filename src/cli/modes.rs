//! `feeddrive modes`: natural frequencies, damping ratios and dominant motions at table
//! positions, as a table or JSON, and optionally a modes-vs-position plot.

use super::common::{drive, ModelArgs};
use crate::report;
use anyhow::{bail, Result};
use std::path::PathBuf;

/// Arguments of `feeddrive modes`.
#[derive(clap::Args)]
pub struct Args {
    /// Model and positions.
    #[command(flatten)]
    pub m: ModelArgs,
    /// Highest frequency listed [Hz].
    #[arg(long, default_value_t = 1000.0)]
    pub max_hz: f64,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Also write a modes-vs-position plot (SVG) to this file.
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

/// Run `feeddrive modes`.
pub fn run(a: Args) -> Result<()> {
    if !(a.max_hz.is_finite() && a.max_hz > 0.0) {
        bail!("--max-hz {}: expected a finite frequency > 0", a.max_hz);
    }
    let (d, xs) = drive(&a.m)?;
    let r = d.modes_report(&xs, a.max_hz)?;
    if a.json {
        println!("{}", report::modes_json(&r));
    } else {
        print!("{}", report::modes_table(&r));
    }
    if let Some(p) = a.plot {
        report::modes_vs_position_svg(&p, &r)?;
        eprintln!("wrote {}", p.display());
    }
    Ok(())
}
