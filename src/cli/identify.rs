//! `feeddrive identify`: modes from measured FRFs (a feeddrive FRF CSV or a UFF 58/58b file;
//! LSCF, stabilisation diagram, LSFD), printed as a table and optionally written as a modal
//! table, JSON, diagrams, mode shapes and MAC (CSV, JSON, SVG) and UFF 55.

use super::common::{check_freq, note, print};
use crate::identify;
use crate::limits::MAX_MODEL_ORDER;
use crate::report::{self, OutputGroup};
use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};

/// Arguments of `feeddrive identify`.
#[derive(clap::Args)]
pub struct Args {
    /// Measured FRFs: an FRF CSV (position_m,input,output,freq_hz,re,im; positions and
    /// channels are read from the data) or a universal file with data sets 58/58b (FRFs and
    /// coherences; channels from node and direction, e.g. 3+z), told apart by content.
    #[arg(long)]
    pub measured: PathBuf,
    /// What the FRFs are: receptance, mobility or accelerance (default: from the UFF record's
    /// ordinate type, or from the channel names of a CSV). Overrides the file for UFF data;
    /// for CSV data it applies to outputs that are not channels of the drive model.
    #[arg(long)]
    pub frf_type: Option<String>,
    /// UFF data: CSV lines `dof,input,output` naming the channel a DOF (e.g. 1+z) is when it
    /// is a reference (input) and when it is a response (output).
    #[arg(long)]
    pub channel_map: Option<PathBuf>,
    /// Keep only the identified modes nearest these frequencies [Hz], comma separated.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub poles: Vec<f64>,
    /// Stabilisation: a pole is stable in frequency if it moved less than this fraction since
    /// the previous order.
    #[arg(long, default_value_t = 0.01)]
    pub freq_tol: f64,
    /// Stabilisation: … in damping if its damping ratio moved less than this fraction …
    #[arg(long, default_value_t = 0.2)]
    pub damping_tol: f64,
    /// Stabilisation: … and in shape if the MAC of its vector over the channels with the
    /// previous order's is at least this. (The diagram's markers use 0.5 %, 5 %, 0.98.)
    #[arg(long, default_value_t = 0.98)]
    pub min_mac: f64,
    /// The FRFs were measured with an exponential window of this time constant [s]: remove
    /// the damping it adds (excite::Window::corrected_damping).
    #[arg(long)]
    pub exp_window_tau_s: Option<f64>,
    /// Band start [Hz] (default: the lowest line).
    #[arg(long, allow_negative_numbers = true)]
    pub from_hz: Option<f64>,
    /// Band end [Hz] (default: the highest line).
    #[arg(long, allow_negative_numbers = true)]
    pub to_hz: Option<f64>,
    /// Highest LSCF model order of the first attempt.
    #[arg(long, default_value_t = 40)]
    pub max_order: usize,
    /// Where a channel's fit stays above its noise, the order rises by half up to this
    /// (--order-limit 0: never).
    #[arg(long, default_value_t = 120)]
    pub order_limit: usize,
    /// Write modal_table.csv, identify.json and one stabilisation diagram (SVG) per
    /// position here; where channels share a DOF also mode_shapes.csv, mac.csv,
    /// mode_shapes.json, mac.svg and (UFF input) modes.uff (data set 55).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// The file name of the stabilisation diagram at `position_m` (`None`: data of any
/// structure, one diagram).
fn diagram_name(position_m: Option<f64>) -> String {
    position_m.map_or_else(
        || "stabilisation.svg".into(),
        |x| format!("stabilisation_{:.1}mm.svg", x * 1e3),
    )
}

/// The measured data: grouped FRFs, whether they are a drive's table positions, UFF details.
struct Measured {
    data: Vec<identify::PositionFrfs>,
    uff: bool,
    label: Option<String>,
}

/// Read the FRF CSV or UFF file `path`.
fn read_measured(path: &Path, a: &Args) -> Result<Measured> {
    let frf_type = a
        .frf_type
        .as_deref()
        .map(identify::FrfType::parse)
        .transpose()?;
    // sniff the head of a regular file; anything else goes to the CSV reader's checks
    let head = match std::fs::metadata(path) {
        Ok(m) if m.is_file() => {
            use std::io::Read;
            let mut h = Vec::new();
            std::fs::File::open(path)
                .and_then(|f| f.take(4096).read_to_end(&mut h))
                .with_context(|| format!("--measured {}", path.display()))?;
            Some((h, m.len()))
        }
        _ => None,
    };
    if let Some((_, len)) = head.as_ref().filter(|(h, _)| crate::uff::looks_like_uff(h)) {
        let max = crate::limits::MAX_MEASURED_FILE_BYTES;
        if *len > max {
            bail!(
                "--measured {}: {len} bytes; expected a universal file of at most {max} bytes (docs/limits.md)",
                path.display()
            );
        }
        let bytes =
            std::fs::read(path).with_context(|| format!("--measured {}", path.display()))?;
        let recs = crate::uff::parse_uff58(&bytes, path)?;
        let map = match &a.channel_map {
            Some(m) => {
                let t = std::fs::read_to_string(m)
                    .with_context(|| format!("--channel-map {}", m.display()))?;
                identify::ChannelMap::parse(&t, &m.display().to_string())?
            }
            None => identify::ChannelMap::default(),
        };
        let u = identify::frfs_from_uff(&recs, frf_type, &map, &path.display().to_string())?;
        for n in &u.notes {
            note(n);
        }
        let name = path.file_name().map_or_else(
            || path.display().to_string(),
            |n| n.to_string_lossy().into_owned(),
        );
        let types: Vec<&str> = {
            let mut t: Vec<&str> = u.types.iter().map(|t| t.suffix()).collect();
            t.dedup();
            t
        };
        return Ok(Measured {
            data: vec![u.data],
            uff: true,
            label: Some(format!(
                "{name} ({} FRFs, {})",
                u.types.len(),
                types.join("/")
            )),
        });
    }
    if a.channel_map.is_some() {
        bail!(
            "--channel-map: applies to UFF data; {} is an FRF CSV",
            path.display()
        );
    }
    let mut rows = report::read_frf_csv(path)?;
    if let Some(t) = frf_type {
        for r in &mut rows {
            if crate::linear::Channel::parse(&r.output).is_err() {
                r.output = format!("{}.{}", r.output, t.suffix());
            }
        }
    }
    let data = identify::group_frf_rows(&rows).with_context(|| format!("{}", path.display()))?;
    let drive = data.iter().all(|p| {
        p.channels
            .iter()
            .all(identify::FrfChannel::is_drive_channel)
    });
    Ok(Measured {
        label: (!drive).then(|| {
            path.file_name().map_or_else(
                || path.display().to_string(),
                |n| n.to_string_lossy().into_owned(),
            )
        }),
        data,
        uff: false,
    })
}

/// Files written with `--out` where mode shapes exist.
const SHAPE_FILES: [&str; 5] = [
    "mode_shapes.csv",
    "mac.csv",
    "mode_shapes.json",
    "mac.svg",
    "modes.uff",
];

/// The shapes as UFF 55 modes, if every DOF is a node and direction (`3+z`).
fn uff55_modes(sh: &identify::ModalShapes) -> Option<Vec<crate::uff::Uff55Mode>> {
    use num_complex::Complex64;
    let dofs: Vec<crate::uff::Dof> = sh
        .dofs
        .iter()
        .map(|d| crate::uff::Dof::parse(d))
        .collect::<Option<_>>()?;
    let mut nodes: Vec<i64> = dofs.iter().map(|d| d.node).collect();
    nodes.sort_unstable();
    nodes.dedup();
    Some(
        sh.modes
            .iter()
            .enumerate()
            .map(|(k, m)| {
                let shape = nodes
                    .iter()
                    .map(|&n| {
                        let mut v = [Complex64::new(0.0, 0.0); 3];
                        for (d, z) in dofs.iter().zip(sh.shape(k)) {
                            let ax = d.dir.unsigned_abs() as usize;
                            if d.node == n && (1..=3).contains(&ax) {
                                v[ax - 1] = if d.dir < 0 { -z } else { z };
                            }
                        }
                        (n, v)
                    })
                    .collect();
                let wn = std::f64::consts::TAU * m.freq_hz;
                crate::uff::Uff55Mode {
                    number: m.mode,
                    pole: Complex64::new(
                        -m.damping_ratio * wn,
                        wn * (1.0 - m.damping_ratio.powi(2)).sqrt(),
                    ),
                    shape,
                }
            })
            .collect(),
    )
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
    if a.order_limit > MAX_MODEL_ORDER {
        bail!(
            "--order-limit {}: expected at most {MAX_MODEL_ORDER} (see docs/limits.md)",
            a.order_limit
        );
    }
    let opts = identify::IdentifyOptions {
        band,
        max_order: a.max_order,
        order_limit: a.order_limit,
        freq_tol: a.freq_tol,
        damping_tol: a.damping_tol,
        min_mac: a.min_mac,
        ..Default::default()
    };
    opts.validate()?;
    if let Some(tau) = a.exp_window_tau_s {
        if !(tau.is_finite() && tau > 0.0) {
            bail!("--exp-window-tau-s {tau}: expected a time constant > 0 [s]");
        }
    }
    if let Some(p) = a.poles.iter().find(|p| !(p.is_finite() && **p > 0.0)) {
        bail!("--poles {p}: expected frequencies > 0 [Hz]");
    }
    let measured = &a.measured;
    let fixed = |dir: &Path| [dir.join("modal_table.csv"), dir.join("identify.json")];
    if let Some(dir) = &a.out {
        if dir.is_file() {
            bail!("--out {}: is a file; expected a directory", dir.display());
        }
        let [t, j] = fixed(dir);
        report::check_outputs(&[("--out", &t), ("--out", &j)], &[("--measured", measured)])?;
    }
    let m = read_measured(measured, &a)?;
    let data = m.data;
    let drive = m.label.is_none();
    let diagram = |p: &identify::PositionFrfs| diagram_name(drive.then_some(p.position_m));
    if let Some(dir) = &a.out {
        let [t, j] = fixed(dir);
        let svgs: Vec<PathBuf> = data.iter().map(|p| dir.join(diagram(p))).collect();
        let extra: Vec<PathBuf> = SHAPE_FILES.iter().map(|f| dir.join(f)).collect();
        let mut outs = vec![("--out", t.as_path()), ("--out", j.as_path())];
        outs.extend(svgs.iter().map(|p| ("--out", p.as_path())));
        outs.extend(extra.iter().map(|p| ("--out", p.as_path())));
        report::check_outputs(&outs, &[("--measured", measured)])?;
    }
    let spin = super::progress::Spinner::start(&format!(
        "identifying the modes of {} FRF group(s)",
        data.len()
    ));
    // the positions (or groups) in parallel, results in their order
    let mut results = {
        use rayon::prelude::*;
        data.par_iter()
            .map(|p| identify::identify_position(p, &opts))
            .collect::<Result<Vec<_>, _>>()
            .with_context(|| format!("{}", measured.display()))?
    };
    drop(spin);
    for r in &mut results {
        if let Some(l) = &m.label {
            r.label.clone_from(l);
        }
        if let Some(tau) = a.exp_window_tau_s {
            identify::correct_exponential_window(r, tau);
        }
        if !a.poles.is_empty() {
            identify::keep_nearest_modes(r, &a.poles);
        }
    }
    if results.iter().any(|r| r.modes.is_empty()) {
        note(
            "hint: no mode passed the stabilisation somewhere; on lightly damped peaks only a \
             line or two wide, raise --max-order (e.g. 60) and --damping-tol (e.g. 0.5) and keep \
             the modes you expect with --poles (docs/identify_vs_sdypy.md, the measured beam)",
        );
    }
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
    let shapes: Vec<Option<identify::ModalShapes>> = results
        .iter()
        .zip(&data)
        .map(|(r, d)| identify::mode_shapes(r, d))
        .collect();
    // shapes are written for data of one structure (one position)
    let shapes_ok = results.len() == 1;
    if let Some(dir) = &a.out {
        let g = OutputGroup::begin();
        let table = identify::modal_table_csv(&table_rows);
        let [t, j] = fixed(dir);
        report::write_atomic(&t, table.as_bytes())?;
        let json = serde_json::to_string_pretty(&results)?;
        report::write_atomic(&j, json.as_bytes())?;
        for (r, d) in results.iter().zip(&data) {
            identify::stabilisation_svg(&dir.join(diagram(d)), r, d)?;
        }
        if let (true, Some(sh)) = (shapes_ok, shapes.first().and_then(|s| s.as_ref())) {
            report::write_atomic(&dir.join(SHAPE_FILES[0]), sh.csv().as_bytes())?;
            report::write_atomic(&dir.join(SHAPE_FILES[1]), sh.auto_mac_csv().as_bytes())?;
            let json = serde_json::to_string_pretty(sh)?;
            report::write_atomic(&dir.join(SHAPE_FILES[2]), json.as_bytes())?;
            identify::mac_svg(&dir.join(SHAPE_FILES[3]), sh, &results[0].label)?;
            if m.uff {
                if let Some(u55) = uff55_modes(sh) {
                    let b = crate::uff::uff55_bytes(&u55, &results[0].label);
                    report::write_atomic(&dir.join(SHAPE_FILES[4]), &b)?;
                }
            }
        }
        g.commit()?;
        note(&format!("wrote {}", dir.display()));
    }
    let mut text = identify::modal_results_table(&results);
    if let (true, Some(sh)) = (shapes_ok, shapes.first().and_then(|s| s.as_ref())) {
        text.push_str(&identify::shapes_table(sh));
    }
    print(&text)
}
