//! `feeddrive identify`: modes from a measured FRF CSV (LSCF, stabilisation diagram, LSFD),
//! printed as a table and optionally written as a modal table, JSON and diagrams.

use super::common::{check_freq, note, print};
use crate::identify;
use crate::limits::MAX_MODEL_ORDER;
use crate::report::{self, OutputGroup};
use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};

/// Arguments of `feeddrive identify`.
#[derive(clap::Args)]
pub struct Args {
    /// FRF CSV (position_m,input,output,freq_hz,re,im); positions and channels are read
    /// from the data.
    #[arg(long)]
    pub measured: PathBuf,
    /// Band start [Hz] (default: the lowest line).
    #[arg(long, allow_negative_numbers = true)]
    pub from_hz: Option<f64>,
    /// Band end [Hz] (default: the highest line).
    #[arg(long, allow_negative_numbers = true)]
    pub to_hz: Option<f64>,
    /// Highest LSCF model order.
    #[arg(long, default_value_t = 40)]
    pub max_order: usize,
    /// Write modal_table.csv, identify.json and one stabilisation diagram (SVG) per
    /// position here.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// The file name of the stabilisation diagram at `position_m`.
fn diagram_name(position_m: f64) -> String {
    format!("stabilisation_{:.1}mm.svg", position_m * 1e3)
}

/// Run `feeddrive identify`.
pub fn run(a: Args) -> Result<()> {
    for (name, v) in [("--from-hz", a.from_hz), ("--to-hz", a.to_hz)] {
        if let Some(v) = v {
            check_freq(name, v)?;
        }
    }
    if let (Some(f), Some(t)) = (a.from_hz, a.to_hz) {
        if f >= t {
            bail!("--from-hz {f} --to-hz {t}: expected from < to");
        }
    }
    if !(2..=MAX_MODEL_ORDER).contains(&a.max_order) {
        bail!(
            "--max-order {}: expected 2 to {MAX_MODEL_ORDER} (see docs/limits.md)",
            a.max_order
        );
    }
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
    let fixed = |dir: &Path| [dir.join("modal_table.csv"), dir.join("identify.json")];
    if let Some(dir) = &a.out {
        if dir.is_file() {
            bail!("--out {}: is a file; expected a directory", dir.display());
        }
        let [t, j] = fixed(dir);
        report::check_outputs(&[("--out", &t), ("--out", &j)], &[("--measured", measured)])?;
    }
    let rows = report::read_frf_csv(measured)?;
    let data =
        identify::group_frf_rows(&rows).with_context(|| format!("{}", measured.display()))?;
    if let Some(dir) = &a.out {
        let [t, j] = fixed(dir);
        let svgs: Vec<PathBuf> = data
            .iter()
            .map(|p| dir.join(diagram_name(p.position_m)))
            .collect();
        let mut outs = vec![("--out", t.as_path()), ("--out", j.as_path())];
        outs.extend(svgs.iter().map(|p| ("--out", p.as_path())));
        report::check_outputs(&outs, &[("--measured", measured)])?;
    }
    let results = data
        .iter()
        .map(|p| identify::identify_position(p, &opts))
        .collect::<Result<Vec<_>, _>>()
        .with_context(|| format!("{}", measured.display()))?;
    let table_rows = identify::modal_table_rows(&results);
    if let Some(r) = table_rows
        .iter()
        .find(|r| !r.freq_hz.is_finite() || !r.damping_ratio.is_some_and(f64::is_finite))
    {
        bail!(
            "{}: identification gave mode {} at {} m a frequency of {} Hz and a damping ratio \
             of {:?}: not finite; nothing was written",
            measured.display(),
            r.mode,
            r.position_m,
            r.freq_hz,
            r.damping_ratio
        );
    }
    if let Some(dir) = &a.out {
        let g = OutputGroup::begin();
        let table = identify::modal_table_csv(&table_rows);
        let [t, j] = fixed(dir);
        report::write_atomic(&t, table.as_bytes())?;
        let json = serde_json::to_string_pretty(&results)?;
        report::write_atomic(&j, json.as_bytes())?;
        for (r, d) in results.iter().zip(&data) {
            identify::stabilisation_svg(&dir.join(diagram_name(r.position_m)), r, d)?;
        }
        g.commit()?;
        note(&format!("wrote {}", dir.display()));
    }
    print(&identify::modal_results_table(&results))
}
