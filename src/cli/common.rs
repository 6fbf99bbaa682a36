//! What several commands share: the model arguments, loading a model (URDF or JSON),
//! switching effects off, building the linear drive at the requested positions.

use crate::linear::{LinearDrive, LinearOptions, ScrewBasisKind};
use crate::model::{DriveModel, Effect};
use crate::urdf::{self, UrdfOptions};
use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};

/// The model, the table positions and the screw basis (`modes`, `frf`).
#[derive(clap::Args)]
pub struct ModelArgs {
    /// Drive file: URDF with a <feed_drive> extension.
    #[arg(long, default_value = "urdf/feed_drive.urdf")]
    pub model: PathBuf,
    /// Table positions in mm, comma separated (default: the three positions of paper 000).
    #[arg(long, value_delimiter = ',', default_value = "50,200,350")]
    pub positions_mm: Vec<f64>,
    /// Use the unreduced screw FE model (slow; a reference for the reduction).
    #[arg(long)]
    pub full: bool,
}

/// Is `path` a model JSON (as `diagnose` writes it) rather than a URDF?
pub(crate) fn is_model_json(path: &Path) -> bool {
    path.extension().is_some_and(|e| e == "json")
}

/// A drive model from a URDF file or from a model JSON (as `diagnose` writes it).
pub(crate) fn load_model(path: &Path) -> Result<DriveModel> {
    if is_model_json(path) {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("{}: cannot read", path.display()))?;
        let m: DriveModel = serde_json::from_str(&text)
            .with_context(|| format!("{}: not a feeddrive model JSON", path.display()))?;
        m.validate()
            .with_context(|| format!("{}", path.display()))?;
        Ok(m)
    } else {
        Ok(urdf::load(path, &UrdfOptions::default())?.model)
    }
}

/// Switch off the effects of `--without`.
pub(crate) fn switch_off(model: &mut DriveModel, ids: &[String]) -> Result<()> {
    for id in ids.iter().filter(|s| !s.trim().is_empty()) {
        let e: Effect = id.parse().with_context(|| "--without".to_string())?;
        model.effects.disable(e);
    }
    Ok(())
}

/// The linear drive of `--model` and the table positions of `--positions-mm` in metres.
pub(crate) fn drive(m: &ModelArgs) -> Result<(LinearDrive, Vec<f64>)> {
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
