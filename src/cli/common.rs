//! What several commands share: the model arguments, loading a model (URDF or JSON) with its
//! warnings, switching effects off, checked positions and frequencies, the linear drive at
//! the requested positions, and writing to standard output and error without panicking.

use crate::limits::{self, FREQ_RANGE_HZ, MAX_POSITIONS};
use crate::linear::{LinearDrive, LinearOptions, ScrewBasisKind};
use crate::model::{DriveModel, Effect};
use crate::urdf::{self, UrdfOptions};
use anyhow::{anyhow, bail, Context, Result};
use std::path::{Path, PathBuf};

/// The model, the table positions and the screw basis (`modes`, `frf`).
#[derive(clap::Args)]
pub struct ModelArgs {
    /// Drive file: URDF with a <feed_drive> extension.
    #[arg(long, default_value = "urdf/feed_drive.urdf")]
    pub model: PathBuf,
    /// Table positions in mm, comma separated (default: the three positions of paper 000).
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "50,200,350",
        allow_hyphen_values = true
    )]
    pub positions_mm: Vec<f64>,
    /// Use the unreduced screw FE model (slow; a reference for the reduction).
    #[arg(long)]
    pub full: bool,
}

/// Standard output was closed by its reader (`feeddrive modes | head`): the program stops
/// quietly, with exit code 0.
#[derive(Debug)]
pub(crate) struct StdoutClosed;

impl std::fmt::Display for StdoutClosed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("standard output closed")
    }
}

impl std::error::Error for StdoutClosed {}

/// Print `text` to standard output: a closed pipe is [`StdoutClosed`], another failure an
/// error that says so (never a panic, unlike `print!`).
pub(crate) fn print(text: &str) -> Result<()> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Err(StdoutClosed.into()),
        Err(e) => Err(anyhow!("cannot write to standard output: {e}")),
    }
}

/// A line on standard error; if that fails there is nobody to tell.
pub(crate) fn note(text: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stderr(), "{text}");
}

/// Is `path` a model JSON (as `diagnose` writes it) rather than a URDF?
pub(crate) fn is_model_json(path: &Path) -> bool {
    path.extension().is_some_and(|e| e == "json")
}

/// A drive model from a URDF file or from a model JSON (as `diagnose` writes it); its
/// warnings (likely unit slips) go to standard error.
pub(crate) fn load_model(path: &Path) -> Result<DriveModel> {
    if is_model_json(path) {
        let text = limits::read_text(
            path,
            limits::MAX_DRIVE_FILE_BYTES,
            "the bound on drive files",
        )
        .map_err(|e| match e {
            limits::ReadTextError::Utf8 { .. } => anyhow!("{}:{e}", path.display()),
            e => anyhow!("{}: {e}", path.display()),
        })?;
        let m: DriveModel = serde_json::from_str(&text).map_err(|e| {
            anyhow!(
                "{}:{}:{}: not a feeddrive model JSON: {}",
                path.display(),
                e.line(),
                e.column(),
                limits::shorten(&e.to_string())
            )
        })?;
        m.validate()
            .with_context(|| format!("{}", path.display()))?;
        for w in m.warnings() {
            note(&format!("warning: {}: {w}", path.display()));
        }
        Ok(m)
    } else {
        let d = urdf::load(path, &UrdfOptions::default())?;
        for w in &d.warnings {
            note(&format!("warning: {w}"));
        }
        Ok(d.model)
    }
}

/// Switch off the effects of `--without`.
pub(crate) fn switch_off(model: &mut DriveModel, ids: &[String]) -> Result<()> {
    for id in ids.iter().filter(|s| !s.trim().is_empty()) {
        let e: Effect = id
            .parse()
            .with_context(|| format!("--without {}", limits::shorten(id)))?;
        model.effects.disable(e);
    }
    Ok(())
}

/// A frequency option: finite, in [`FREQ_RANGE_HZ`].
pub(crate) fn check_freq(name: &str, v: f64) -> Result<()> {
    if !(v.is_finite() && v >= FREQ_RANGE_HZ.0 && v <= FREQ_RANGE_HZ.1) {
        bail!(
            "{name} {}: expected a frequency in [{}, {}] Hz (a drive's modes lie between ~10 Hz \
             and ~10 kHz; see docs/limits.md)",
            limits::num(v),
            limits::num(FREQ_RANGE_HZ.0),
            limits::num(FREQ_RANGE_HZ.1)
        );
    }
    Ok(())
}

/// A band `--from-hz … --to-hz`: both frequencies in range, from < to.
pub(crate) fn check_band(from_hz: f64, to_hz: f64) -> Result<()> {
    check_freq("--from-hz", from_hz)?;
    check_freq("--to-hz", to_hz)?;
    if from_hz >= to_hz {
        bail!(
            "--from-hz {} --to-hz {}: expected from < to",
            limits::num(from_hz),
            limits::num(to_hz)
        );
    }
    Ok(())
}

/// Table positions of `--positions-mm` in metres: at least one, at most [`MAX_POSITIONS`],
/// each finite and inside the model's travel.
pub(crate) fn positions(model: &DriveModel, mm: &[f64]) -> Result<Vec<f64>> {
    if mm.is_empty() {
        bail!("--positions-mm: no position given; expected one or more positions in mm");
    }
    if mm.len() > MAX_POSITIONS {
        bail!(
            "--positions-mm: {} positions; expected at most {MAX_POSITIONS} (see docs/limits.md)",
            mm.len()
        );
    }
    let mut xs = Vec::with_capacity(mm.len());
    for &p in mm {
        if !p.is_finite() {
            bail!("--positions-mm: {p} is not a finite number");
        }
        // p / 1000 (not p · 1e-3): 350 mm is 0.35 m exactly as printed, not 0.35000000000000003
        let x = p / 1000.0;
        model
            .check_position(x)
            .with_context(|| format!("--positions-mm {}", limits::num(p)))?;
        xs.push(x);
    }
    Ok(xs)
}

/// The linear drive of `--model` and the table positions of `--positions-mm` in metres.
pub(crate) fn drive(m: &ModelArgs) -> Result<(LinearDrive, Vec<f64>)> {
    let model = load_model(&m.model)?;
    let xs = positions(&model, &m.positions_mm)?;
    let basis = if m.full {
        ScrewBasisKind::Full
    } else {
        ScrewBasisKind::Reduced
    };
    let d = LinearDrive::new(&model, &LinearOptions { basis })
        .with_context(|| linear_context(&m.model, &model, xs[0]))?;
    Ok((d, xs))
}

/// Where a failure of the linear analysis most likely comes from, for the error message:
/// the file, the position and the model values that are far outside their usual range.
pub(crate) fn linear_context(model_file: &Path, model: &DriveModel, x_m: f64) -> String {
    let odd: Vec<String> = model.warnings().into_iter().map(|w| w.field).collect();
    format!(
        "{}: the linear model at x_t = {} mm ({})",
        model_file.display(),
        limits::num(x_m * 1e3),
        if odd.is_empty() {
            "no value is outside its usual range; check the stiffness and mass values".into()
        } else {
            format!(
                "likely cause: {}, far outside the usual range (see the warnings)",
                limits::list(&odd)
            )
        }
    )
}
