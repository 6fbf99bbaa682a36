//! `feeddrive modes`: natural frequencies, damping ratios and dominant motions at table
//! positions, as a table or JSON, and optionally a modes-vs-position plot.

use super::common::{check_freq, drive, linear_context, note, print, ModelArgs};
use crate::report::{self, OutputGroup};
use anyhow::{bail, Context, Result};
use std::path::PathBuf;

/// Arguments of `feeddrive modes`.
#[derive(clap::Args)]
pub struct Args {
    /// Model and positions.
    #[command(flatten)]
    pub m: ModelArgs,
    /// Highest frequency listed [Hz] (default 1100: the default drive's torsional mode, rotor
    /// on the coupling, lies at 1009–1028 Hz).
    #[arg(long, default_value_t = 1100.0, allow_negative_numbers = true)]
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
    check_freq("--max-hz", a.max_hz)?;
    if let Some(p) = &a.plot {
        report::check_outputs(&[("--plot", p)], &[("--model", &a.m.model)])?;
    }
    let (d, xs) = drive(&a.m)?;
    let mut r = report::ModesReport {
        model: String::new(),
        coordinates: 0,
        positions: Vec::new(),
    };
    for &x in &xs {
        let one = d
            .modes_report(&[x], a.max_hz)
            .with_context(|| linear_context(&a.m.model, d.model(), x))?;
        r.model = one.model;
        r.coordinates = one.coordinates;
        r.positions.extend(one.positions);
    }
    for p in &r.positions {
        if let Some(m) = p
            .modes
            .iter()
            .find(|m| !(m.freq_hz.is_finite() && m.damping_ratio.is_finite()))
        {
            bail!(
                "{}: a mode at x_t = {} mm has frequency {} Hz and damping ratio {}: not \
                 finite; nothing was written (check the model's values)",
                a.m.model.display(),
                p.position_m * 1e3,
                m.freq_hz,
                m.damping_ratio
            );
        }
        if p.modes.is_empty() {
            note(&format!(
                "warning: no mode below {} Hz at x_t = {} mm (every mode overdamped, or above \
                 --max-hz)",
                a.max_hz,
                p.position_m * 1e3
            ));
        }
    }
    if let Some(p) = &a.plot {
        let g = OutputGroup::begin();
        report::modes_vs_position_svg(p, &r)?;
        g.commit()?;
        note(&format!("wrote {}", p.display()));
    }
    if a.json {
        print(&format!("{}\n", report::modes_json(&r)))
    } else {
        print(&report::modes_table(&r))
    }
}
