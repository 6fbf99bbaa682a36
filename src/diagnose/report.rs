//! Writing a diagnosis: `diagnosis.json` (the interface), `report.md` (for people), plots of
//! measured vs baseline vs updated frequencies per position, and the updated model (as a copy of
//! the drive file with the changes written in, and as JSON).

use super::{Diagnosis, Verdict};
use crate::report::axes::{LegendEntry, Swatch};
use crate::report::{
    bode_svg, write_atomic, xy_svg_with, BodeSeries, ReportError, XyOptions, XySeries,
};
use crate::urdf::{self, UrdfOptions};
use plotters::style::RGBColor;
use std::fmt::Write as _;
use std::path::Path;

/// Write `diagnosis.json`, `report.md`, `frequencies.svg`, the Bode overlays and the updated
/// model into `dir` (created if missing), each atomically.
///
/// The updated model is always written as `updated_model.json` (`d.updated_model_json`).
/// When the baseline came from a drive file, `source` names it, and `updated_model.urdf` is
/// that file with the changes written in ([`urdf::write_updated`]: the effect switched on, its
/// fitted parameters, the rest of the text kept); `d.updated_model` then points at the URDF,
/// else at the JSON. If the URDF cannot be written exactly, every other file is still written
/// (the report says why) and the error is returned.
pub fn write(d: &mut Diagnosis, dir: &Path, source: Option<&Path>) -> Result<(), ReportError> {
    std::fs::create_dir_all(dir).map_err(|source| ReportError::Write {
        file: dir.to_path_buf(),
        source,
    })?;
    let model_path = dir.join("updated_model.json");
    let model_json = serde_json::to_string_pretty(&d.updated).map_err(|e| ReportError::Plot {
        file: model_path.clone(),
        message: e.to_string(),
    })?;
    write_atomic(&model_path, model_json.as_bytes())?;
    d.updated_model_json = Some(model_path.display().to_string());
    d.updated_model = d.updated_model_json.clone();
    let urdf_path = dir.join("updated_model.urdf");
    let mut urdf_error = None;
    let note = match source {
        Some(src) => {
            match urdf::write_updated(src, &urdf_path, &d.updated, &UrdfOptions::default()) {
                Ok(text) => {
                    write_atomic(&urdf_path, text.as_bytes())?;
                    d.updated_model = Some(urdf_path.display().to_string());
                    format!(
                        "`updated_model.urdf` is `{}` with the changes written in (edited in \
                         place; an added effect element is marked `added by feeddrive \
                         diagnose`).",
                        src.display()
                    )
                }
                Err(e) => {
                    let note = format!("No `updated_model.urdf` was written: {e}.");
                    urdf_error = Some(e);
                    note
                }
            }
        }
        None => "No `updated_model.urdf` is written: the model came from a model JSON, which \
                 `--model` accepts again."
            .into(),
    };
    let json_path = dir.join("diagnosis.json");
    let json = serde_json::to_string_pretty(d).map_err(|e| ReportError::Plot {
        file: json_path.clone(),
        message: e.to_string(),
    })?;
    write_atomic(&json_path, json.as_bytes())?;
    plot(d, &dir.join("frequencies.svg"))?;
    for c in &d.frf_curves {
        let name = format!(
            "frf_{:.0}mm_{}_{}.svg",
            c.position_m * 1e3,
            c.input.replace('.', "_"),
            c.output.replace('.', "_")
        );
        let series = |label: &str, h: &[num_complex::Complex64], dashed: bool| BodeSeries {
            label: label.into(),
            freq_hz: c.freq_hz.clone(),
            h: h.to_vec(),
            dashed,
        };
        let mut all = vec![
            series("measured", &c.measured, false),
            series("baseline", &c.baseline, true),
        ];
        if d.verdict == Verdict::Named {
            all.push(series("updated", &c.updated, false));
        }
        let unit = match (
            crate::linear::Channel::parse(&c.input),
            crate::linear::Channel::parse(&c.output),
        ) {
            (Ok(i), Ok(o)) => crate::linear::frf_unit(&i, &o),
            _ => "SI".to_string(),
        };
        bode_svg(
            &dir.join(name),
            &format!("{} → {} at {:.0} mm", c.input, c.output, c.position_m * 1e3),
            &unit,
            &all,
        )?;
    }
    let md = format!("{}{note}\n", markdown(d));
    write_atomic(&dir.join("report.md"), md.as_bytes())?;
    match urdf_error {
        Some(e) => Err(ReportError::UpdatedModel {
            file: urdf_path,
            source: Box::new(e),
        }),
        None => Ok(()),
    }
}

/// Measured (markers), baseline (dashed) and updated (solid) frequency of every measured mode
/// vs table position.
fn plot(d: &Diagnosis, path: &Path) -> Result<(), ReportError> {
    // one line per mode branch (followed across positions by shape), not per mode number
    let mut series = Vec::new();
    let mut groups = Vec::new();
    for (k, v) in super::locate::branches(&d.findings).iter().enumerate() {
        let mode = format!(
            "{} {}",
            k + 1,
            v[0].dominant.as_deref().unwrap_or("unpaired")
        );
        let pts = |g: &dyn Fn(&super::Finding) -> Option<f64>| -> Vec<(f64, f64)> {
            v.iter()
                .filter_map(|f| g(f).map(|y| (f.position_m * 1e3, y)))
                .collect()
        };
        // one colour per branch, listed once; the line style says which model
        series.push(XySeries {
            label: format!("branch {mode}"),
            points: pts(&|f| Some(f.measured_hz)),
            dashed: false,
            markers: true,
        });
        series.push(XySeries {
            label: String::new(),
            points: pts(&|f| f.model_hz),
            dashed: true,
            markers: false,
        });
        groups.extend([k, k]);
        if d.verdict == Verdict::Named {
            series.push(XySeries {
                label: String::new(),
                points: pts(&|f| f.updated_hz),
                dashed: false,
                markers: false,
            });
            groups.push(k);
        }
    }
    let grey = RGBColor(90, 90, 90);
    let mut key = vec![
        LegendEntry {
            label: "measured (markers)".into(),
            color: grey,
            swatch: Swatch::LineMarker,
        },
        LegendEntry {
            label: "baseline model (dashed)".into(),
            color: grey,
            swatch: Swatch::Dashed,
        },
    ];
    if d.verdict == Verdict::Named {
        key.push(LegendEntry {
            label: "updated model (solid)".into(),
            color: grey,
            swatch: Swatch::Line,
        });
    }
    xy_svg_with(
        path,
        &format!("measured vs baseline vs updated ({})", d.effect),
        "table position [mm]",
        "frequency [Hz]",
        &series,
        &XyOptions {
            groups,
            key,
            ..Default::default()
        },
    )
}

fn opt(x: Option<f64>, scale: f64, digits: usize) -> String {
    x.map_or("—".into(), |v| format!("{:.*}", digits, v * scale))
}

/// The human-readable report.
#[must_use]
pub fn markdown(d: &Diagnosis) -> String {
    let mut s = String::new();
    let verdict = match d.verdict {
        Verdict::Named => "named",
        Verdict::Ambiguous => "ambiguous",
        Verdict::Unexplained => "unexplained",
        Verdict::None => "none",
    };
    let _ = writeln!(s, "# Diagnosis\n");
    let _ = writeln!(s, "**Verdict: {verdict}** — effect: `{}`\n", d.effect);
    if !d.effects.is_empty() {
        let _ = writeln!(
            s,
            "Added, in order: {}\n",
            d.effects
                .iter()
                .map(|e| format!("`{e}`"))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    if !d.ambiguous_with.is_empty() {
        let _ = writeln!(
            s,
            "Equally good: {}\n",
            d.ambiguous_with
                .iter()
                .map(|e| format!("`{e}`"))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    if let Some(sep) = &d.separability {
        let _ = writeln!(
            s,
            "`{}` and `{}`: {}: λ = {:.1} and {:.1} (the χ² each, refitted, leaves against the other's noise-free features; the margin is {}).\n",
            sep.first,
            sep.second,
            sep.finding(),
            sep.second_on_first,
            sep.first_on_second,
            d.options.ambiguity_bic
        );
    }
    if let Some(m) = &d.separating_measurement {
        let _ = writeln!(s, "To separate them: {m}.\n");
    }
    if !d.detection_limits.is_empty() {
        let _ = writeln!(
            s,
            "What these data would have shown (each candidate alone, named in about half of such tests at the limit, more often beyond it; between the limits a `none` says what the data hold, not that the drive lacks it):\n"
        );
        for l in &d.detection_limits {
            let _ = writeln!(s, "- {}", l.describe());
        }
        let _ = writeln!(s);
    }
    if let Some(p) = &d.partial {
        let _ = writeln!(
            s,
            "Best partial candidate (implausible, not named): `{p}`\n"
        );
    }
    for w in &d.warnings {
        let _ = writeln!(s, "**Warning:** {w}\n");
    }
    let _ = writeln!(
        s,
        "Gap ({}): **{:.2} % before, {:.2} % after**. χ² {:.1} before, {:.1} after, over {} measured modes and {} of their FRF amplitudes; noise level (99 % quantile of χ²({})) {:.1}. {} model evaluations.\n",
        d.gap_metric,
        d.gap_before * 100.0,
        d.gap_after * 100.0,
        d.chi2_before,
        d.chi2_after,
        d.features,
        d.amplitude_features,
        d.features + d.amplitude_features,
        d.chi2_threshold,
        d.evaluations
    );
    let _ = writeln!(s, "![frequencies](frequencies.svg)\n");
    let _ = writeln!(s, "## Where model and measurement disagree\n");
    for l in &d.located {
        let _ = writeln!(s, "* {l}");
    }
    // a MAC column only where the pairing compared shapes (several outputs of one input)
    let with_mac = d.findings.iter().any(|f| f.mac.is_some());
    let (mac_head, mac_rule) = if with_mac {
        (" MAC |", "---|")
    } else {
        ("", "")
    };
    let _ = writeln!(s, "\n| position [mm] | mode | measured [Hz] | baseline [Hz] | error | σ | updated [Hz] | error after | measured ζ | model ζ | motion |{mac_head}");
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|---|{mac_rule}");
    for f in &d.findings {
        let mac = match (with_mac, f.mac) {
            (false, _) => String::new(),
            (true, Some(v)) => format!(" {v:.3} |"),
            (true, None) => " — |".to_string(),
        };
        let _ = writeln!(
            s,
            "| {:.0} | {} | {:.2} | {} | {} % | {:+.1} | {} | {} % | {} | {} | {} |{mac}",
            f.position_m * 1e3,
            f.mode,
            f.measured_hz,
            opt(f.model_hz, 1.0, 2),
            opt(f.rel_error_before, 100.0, 2),
            f.sigma_before,
            opt(f.updated_hz, 1.0, 2),
            opt(f.rel_error_after, 100.0, 2),
            opt(f.measured_damping, 100.0, 2),
            opt(f.model_damping, 100.0, 2),
            f.dominant.as_deref().unwrap_or("—")
        );
    }
    let _ = writeln!(s, "\n## Why\n");
    for l in &d.evidence {
        let _ = writeln!(s, "* {l}");
    }
    let _ = writeln!(
        s,
        "\n## Every candidate (BIC = χ² + k ln n; lower is better)\n"
    );
    let _ = writeln!(s, "| step | candidate | BIC | χ² | excess removed | fitted | ± | held-out χ²/feature | parallel to best |");
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|");
    for c in &d.candidates {
        let p = c
            .params
            .iter()
            .map(|(k, v)| format!("{k} = {v:.4}"))
            .collect::<Vec<_>>()
            .join("; ");
        let u = c
            .sigma
            .values()
            .map(|v| format!("{v:.3}"))
            .collect::<Vec<_>>()
            .join("; ");
        let _ = writeln!(
            s,
            "| {} | `{}` | {:.1} | {:.1} | {:.0} % | {}{} | {} | {} | {:.2} |",
            c.step,
            c.effect,
            c.score,
            c.chi2,
            c.removed_fraction.clamp(-9.99, 1.0) * 100.0,
            p,
            if c.at_bound { " (at bound)" } else { "" },
            u,
            opt(c.held_out_chi2_per_feature, 1.0, 2),
            c.parallel_to_best
        );
    }
    if !d.frf_bands.is_empty() {
        let _ = writeln!(
            s,
            "\n## FRF-level error per octave band (rms of 20·log10 |H_model/H_measured|)\n"
        );
        let _ = writeln!(
            s,
            "Bode plots per position and channel pair: `frf_<mm>mm_<input>_<output>.svg`.\n"
        );
        let _ = writeln!(
            s,
            "| position [mm] | channel | band [Hz] | lines | baseline [dB] | updated [dB] |"
        );
        let _ = writeln!(s, "|---|---|---|---|---|---|");
        for b in &d.frf_bands {
            let _ = writeln!(
                s,
                "| {:.0} | {} | {:.0}–{:.0} | {} | {:.2} | {} |",
                b.position_m * 1e3,
                b.channel,
                b.band_hz.0,
                b.band_hz.1,
                b.lines,
                b.rms_db_before,
                if d.verdict == Verdict::Named {
                    format!("{:.2}", b.rms_db_after)
                } else {
                    "—".into()
                }
            );
        }
    }
    if let Some(ld) = &d.level_dependence {
        s.push_str(&super::levels::markdown(ld, &d.time_domain_checks));
    }
    if !d.not_tested.is_empty() {
        let _ = writeln!(s, "\n## Not tested by this linear diagnosis\n");
        for l in &d.not_tested {
            let _ = writeln!(s, "* {l}");
        }
    }
    match (&d.updated_model, &d.updated_model_json) {
        (Some(p), Some(j)) if p != j => {
            let _ = writeln!(s, "\nUpdated model: `{p}` (also as JSON: `{j}`).");
        }
        (Some(p), _) => {
            let _ = writeln!(s, "\nUpdated model: `{p}`.");
        }
        _ => {}
    }
    s
}
