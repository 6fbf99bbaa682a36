//! `feeddrive diagnose`: compare a model with measured data, name the missing effect, add it
//! and write the report and the updated model into a directory.

use super::common::{is_model_json, load_model, note, print, switch_off};
use super::progress::Spinner;
use crate::diagnose;
use crate::identify;
use crate::report::{self, OutputGroup, ReportError};
use anyhow::{bail, Result};
use std::path::PathBuf;

/// Arguments of `feeddrive diagnose`.
#[derive(clap::Args)]
pub struct Args {
    /// Drive file: URDF with a <feed_drive> extension, or a model JSON written by diagnose.
    #[arg(long, default_value = "urdf/feed_drive.urdf")]
    pub model: PathBuf,
    /// Measured data: FRF CSV (modes are identified) or modal-table CSV; repeat for more
    /// files. Positions and channels are read from the data.
    #[arg(long, required = true)]
    pub measured: Vec<PathBuf>,
    /// Effects to switch off in the baseline, comma separated (e.g. payload-mass).
    #[arg(long, value_delimiter = ',')]
    pub without: Vec<String>,
    /// Independent relative frequency tolerance of the model per mode (reduction error and
    /// what the parameter scatter does not cover).
    #[arg(long, default_value_t = 0.003, allow_negative_numbers = true)]
    pub model_tolerance: f64,
    /// Half-width of the uniform scatter of every unmeasured parameter (stiffnesses,
    /// masses), the same at every position: enters the features' covariance through the
    /// model's sensitivities (0: off, then --model-tolerance alone).
    #[arg(long, default_value_t = 0.03, allow_negative_numbers = true)]
    pub parameter_scatter: f64,
    /// Relative tolerance of the model's FRF amplitudes (residue magnitudes) beside the
    /// identification's own σ; with FRF data, each measured mode's residues on the channels
    /// where it stands clear are features beside its frequency (0: frequencies alone).
    #[arg(long, default_value_t = 0.1, allow_negative_numbers = true)]
    pub amplitude_tolerance: f64,
    /// Output directory.
    #[arg(long)]
    pub out: PathBuf,
}

/// The files `diagnose` writes whatever the data (the Bode plots' names depend on them).
const FIXED: [&str; 5] = [
    "diagnosis.json",
    "report.md",
    "frequencies.svg",
    "updated_model.urdf",
    "updated_model.json",
];

/// Run `feeddrive diagnose`.
pub fn run(a: Args) -> Result<()> {
    let model_tolerance = a.model_tolerance;
    if !(model_tolerance.is_finite() && model_tolerance > 0.0 && model_tolerance <= 0.5) {
        bail!(
            "--model-tolerance {}: expected a finite fraction in (0, 0.5] (0.003 is 0.3 %)",
            crate::limits::num(model_tolerance)
        );
    }
    let scatter = a.parameter_scatter;
    if !(scatter.is_finite() && (0.0..=0.3).contains(&scatter)) {
        bail!(
            "--parameter-scatter {}: expected a finite fraction in [0, 0.3] (0.03 is ±3 %)",
            crate::limits::num(scatter)
        );
    }
    let amplitude_tolerance = a.amplitude_tolerance;
    if !(amplitude_tolerance.is_finite() && (0.0..=2.0).contains(&amplitude_tolerance)) {
        bail!(
            "--amplitude-tolerance {}: expected a finite fraction in [0, 2] (0.1 is 10 %; 0 switches the amplitudes off)",
            crate::limits::num(amplitude_tolerance)
        );
    }
    if a.out.is_file() {
        bail!("--out {}: is a file; expected a directory", a.out.display());
    }
    let outs: Vec<PathBuf> = FIXED.iter().map(|n| a.out.join(n)).collect();
    let mut inputs = vec![("--model", a.model.as_path())];
    inputs.extend(a.measured.iter().map(|m| ("--measured", m.as_path())));
    report::check_outputs(
        &outs
            .iter()
            .map(|p| ("--out", p.as_path()))
            .collect::<Vec<_>>(),
        &inputs,
    )?;
    let mut baseline = load_model(&a.model)?;
    switch_off(&mut baseline, &a.without)?;
    let t0 = std::time::Instant::now();
    let spin = Spinner::start("reading the measured data and identifying its modes");
    let data = diagnose::measured::load(&a.measured, &identify::IdentifyOptions::default())?;
    spin.stage("pairing the modes and fitting every candidate effect");
    let opts = diagnose::DiagnoseOptions {
        model_tolerance,
        parameter_scatter: scatter,
        amplitude_tolerance,
        ..Default::default()
    };
    let mut d = diagnose::diagnose(&baseline, &data, &opts)?;
    spin.stage("writing the report and the updated model");
    let source = (!is_model_json(&a.model)).then_some(a.model.as_path());
    let g = OutputGroup::begin();
    match diagnose::report::write(&mut d, &a.out, source) {
        Ok(()) => g.commit()?,
        // by design every other file is written and the reason is in the report
        Err(e @ ReportError::UpdatedModel { .. }) => {
            g.commit()?;
            return Err(e.into());
        }
        Err(e) => return Err(e.into()),
    }
    drop(spin);
    note(&format!("wrote {}", a.out.display()));
    print(&format!(
        "verdict: {}, effect: {}, gap {:.2} % -> {:.2} % ({} modes at {} positions, {:.1} s)\n",
        // the JSON's spelling (`named`, `none`, …), not the Rust variant's
        format!("{:?}", d.verdict).to_lowercase(),
        d.effect,
        d.gap_before * 100.0,
        d.gap_after * 100.0,
        d.features,
        data.positions().len(),
        t0.elapsed().as_secs_f64()
    ))?;
    print(&headline_details(&d))
}

/// The lines under the verdict: each added effect's fitted values (as fitted at its greedy
/// step; report.md has the backfit), what a `none` verdict's data would have shown, and the
/// rivals of an ambiguous verdict with whether these data could tell them apart and the
/// measurement that would.
fn headline_details(d: &diagnose::Diagnosis) -> String {
    let sig = |v: f64| {
        if v == 0.0 || !v.is_finite() {
            format!("{v}")
        } else {
            let decimals = (3 - v.abs().log10().floor() as i32).clamp(0, 12) as usize;
            format!("{v:.decimals$}")
        }
    };
    let mut out = String::new();
    for (k, e) in d.effects.iter().enumerate() {
        if let Some(c) = d.candidates.iter().find(|c| c.step == k && &c.effect == e) {
            let vals: Vec<String> = c
                .params
                .iter()
                .map(|(n, v)| match c.sigma.get(n) {
                    Some(s) => format!("{n} = {} ± {}", sig(*v), sig(*s)),
                    None => format!("{n} = {}", sig(*v)),
                })
                .collect();
            let bound = if c.at_bound { " (at its bound)" } else { "" };
            out.push_str(&format!("  {e}: {}{bound}\n", vals.join(", ")));
        }
    }
    for w in &d.warnings {
        out.push_str(&format!("  warning: {w}\n"));
    }
    if let Some(p) = &d.partial {
        out.push_str(&format!(
            "  best partial candidate (implausible, not named): {p}\n"
        ));
    }
    let effects: Vec<String> = d
        .detection_limits
        .iter()
        .filter(|l| !l.candidate.starts_with("parameter:"))
        .map(diagnose::detectability::DetectionLimit::describe)
        .collect();
    if !effects.is_empty() {
        out.push_str("  these data would have shown (report.md: every candidate):\n");
        for e in effects {
            out.push_str(&format!("    {e}\n"));
        }
    }
    if !d.ambiguous_with.is_empty() {
        out.push_str(&format!("  as good: {}\n", d.ambiguous_with.join(", ")));
        if let Some(sep) = &d.separability {
            out.push_str(&format!(
                "  {} and {}: {} (λ = {:.1}, {:.1}; margin {})\n",
                sep.first,
                sep.second,
                sep.finding(),
                sep.second_on_first,
                sep.first_on_second,
                d.options.ambiguity_bic
            ));
        }
        if let Some(m) = &d.separating_measurement {
            out.push_str(&format!("  to separate them: {m}\n"));
        }
    }
    out
}
