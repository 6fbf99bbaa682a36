//! `feeddrive identify`: modes from a measured FRF CSV (LSCF, stabilisation diagram, LSFD),
//! printed as a table and optionally written as a modal table, JSON and diagrams.

use crate::identify;
use crate::report;
use anyhow::{Context, Result};
use std::path::PathBuf;

/// Arguments of `feeddrive identify`.
#[derive(clap::Args)]
pub struct Args {
    /// FRF CSV (position_m,input,output,freq_hz,re,im); positions and channels are read
    /// from the data.
    #[arg(long)]
    pub measured: PathBuf,
    /// Band start [Hz] (default: the lowest line).
    #[arg(long)]
    pub from_hz: Option<f64>,
    /// Band end [Hz] (default: the highest line).
    #[arg(long)]
    pub to_hz: Option<f64>,
    /// Highest LSCF model order.
    #[arg(long, default_value_t = 40)]
    pub max_order: usize,
    /// Write modal_table.csv, identify.json and one stabilisation diagram (SVG) per
    /// position here.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Run `feeddrive identify`.
pub fn run(a: Args) -> Result<()> {
    let band = match (a.from_hz, a.to_hz) {
        (None, None) => None,
        (x, y) => Some((x.unwrap_or(0.0), y.unwrap_or(f64::MAX))),
    };
    let opts = identify::IdentifyOptions {
        band,
        max_order: a.max_order,
        ..Default::default()
    };
    let measured = &a.measured;
    let rows = report::read_frf_csv(measured)?;
    let data =
        identify::group_frf_rows(&rows).with_context(|| format!("{}", measured.display()))?;
    let results = data
        .iter()
        .map(|p| identify::identify_position(p, &opts))
        .collect::<Result<Vec<_>, _>>()
        .with_context(|| format!("{}", measured.display()))?;
    print!("{}", identify::modal_results_table(&results));
    if let Some(dir) = a.out {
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
    Ok(())
}
