//! Stage *locate*: per measured mode the disagreement before and after ([`Finding`]),
//! sentences on where it sits and how it varies with position, and the measurement that
//! would separate two candidates.

use super::candidates::apply;
use super::features::{default_channels, model_modes, ModelMode};
use super::problem::{Evaluation, Fitted, Problem};
use super::{pairing, DiagnoseError, DiagnoseOptions, Finding};
use crate::model::DriveModel;
use std::collections::BTreeMap;

pub(super) fn findings(prob: &Problem<'_>, e0: &Evaluation, e1: &Evaluation) -> Vec<Finding> {
    let mut out = Vec::new();
    let mut k = 0usize;
    for (p, ms) in prob.per_position.iter().enumerate() {
        for (i, m) in ms.iter().enumerate() {
            let b = e0.pairs[p][i].map(|j| &e0.modes[p][j]);
            let a = e1.pairs[p][i].map(|j| &e1.modes[p][j]);
            out.push(Finding {
                position_m: prob.positions[p],
                mode: m.mode,
                measured_hz: m.freq_hz,
                model_hz: b.map(|x| x.freq_hz),
                updated_hz: a.map(|x| x.freq_hz),
                rel_error_before: b.map(|x| x.freq_hz / m.freq_hz - 1.0),
                rel_error_after: a.map(|x| x.freq_hz / m.freq_hz - 1.0),
                sigma_before: e0.raw[k] / prob.marginal_sd(k),
                sigma_after: e1.raw[k] / prob.marginal_sd(k),
                measured_damping: m.damping_ratio,
                model_damping: b.map(|x| x.damping_ratio),
                dominant: b.map(|x| x.dominant.clone()),
                mac: b.and_then(|x| super::pairing::mac(m, x)),
                parts: b.map(|x| x.parts.clone()).unwrap_or_default(),
            });
            k += 1;
        }
    }
    out
}

/// The findings grouped into mode branches across positions (ascending position; each branch
/// in position order): the baseline partners followed by their kinetic-energy shares with
/// [`crate::linear::track_branches`]; a measured mode without partner is a branch of its own.
pub(super) fn branches(f: &[Finding]) -> Vec<Vec<&Finding>> {
    let mut xs: Vec<f64> = f.iter().map(|x| x.position_m).collect();
    xs.sort_by(f64::total_cmp);
    xs.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    let at: Vec<Vec<&Finding>> = xs
        .iter()
        .map(|&x| {
            f.iter()
                .filter(|m| (m.position_m - x).abs() < 1e-9)
                .collect()
        })
        .collect();
    let modes: Vec<Vec<crate::linear::BranchMode<'_>>> = at
        .iter()
        .map(|v| {
            v.iter()
                .map(|m| crate::linear::BranchMode {
                    freq_hz: m.measured_hz,
                    parts: &m.parts,
                })
                .collect()
        })
        .collect();
    crate::linear::track_branches(&modes, &crate::linear::BranchOptions::default())
        .iter()
        .map(|b| b.points().map(|(p, k)| at[p][k]).collect::<Vec<&Finding>>())
        .filter(|v| !v.is_empty())
        .collect()
}

/// Sentences on where the disagreement sits: the largest normalised errors, per mode across
/// positions, and the trend with position.
pub(super) fn locate(f: &[Finding]) -> Vec<String> {
    let mut out = Vec::new();
    // one line per mode branch, followed across positions by the baseline partner's
    // kinetic-energy shares (`linear::track_branches`), named by its first member's motion
    let mut count: BTreeMap<String, usize> = BTreeMap::new();
    for v in branches(f) {
        let kind = v[0].dominant.clone().unwrap_or_else(|| "unpaired".into());
        let r = {
            let c = count.entry(kind.clone()).or_insert(0);
            *c += 1;
            *c
        };
        let errs: Vec<String> = v
            .iter()
            .map(|x| match x.rel_error_before {
                Some(e) => format!(
                    "{:.0} mm (measured {:.1} Hz): {:+.2} % ({:+.1}σ)",
                    x.position_m * 1e3,
                    x.measured_hz,
                    e * 100.0,
                    x.sigma_before
                ),
                None => format!(
                    "{:.0} mm (measured {:.1} Hz): no partner",
                    x.position_m * 1e3,
                    x.measured_hz
                ),
            })
            .collect();
        let sig = v.iter().filter(|x| x.sigma_before.abs() > 2.0).count();
        let trend = if v.len() >= 2 {
            let (a, b) = (v[0].rel_error_before, v[v.len() - 1].rel_error_before);
            match (a, b) {
                (Some(a), Some(b)) if (b - a).abs() > 0.005 => format!(
                    "; the error {} with table position",
                    if b.abs() > a.abs() {
                        "grows"
                    } else {
                        "shrinks"
                    }
                ),
                _ => "; about the same at every position".into(),
            }
        } else {
            String::new()
        };
        out.push(format!(
            "{kind} mode {r}: {}{}{}",
            errs.join(", "),
            trend,
            if sig > 0 {
                format!(" — significant (> 2σ) at {sig} of {} positions", v.len())
            } else {
                String::new()
            }
        ));
    }
    out
}

/// Which extra measurement separates two candidates: the position over the travel and the
/// mode (on the default channels) where their fitted models differ most, in units of the
/// model tolerance.
pub(super) fn separating(
    prob: &Problem<'_>,
    current: &DriveModel,
    a: &Fitted,
    b: &Fitted,
    opts: &DiagnoseOptions,
) -> Result<String, DiagnoseError> {
    let ma = apply(current, &a.cand, &a.values);
    let mb = apply(current, &b.cand, &b.values);
    let (lo, hi) = current.table.travel;
    let xs: Vec<f64> = (0..7)
        .map(|i| lo + (hi - lo) * f64::from(i) / 6.0)
        .collect();
    let mut ch = default_channels();
    for c in &prob.channels {
        if !ch.contains(c) {
            ch.push(c.clone());
        }
    }
    let la = prob.lin0.with_model(&ma)?;
    let lb = prob.lin0.with_model(&mb)?;
    let fa = model_modes(&la, &xs, &ch, prob.band)?;
    let fb = model_modes(&lb, &xs, &ch, prob.band)?;
    let mut best = (0.0f64, 0usize, 0usize, 0usize);
    for (p, (va, vb)) in fa.iter().zip(&fb).enumerate() {
        for (i, m) in va.iter().enumerate().filter(|(_, m)| m.visible(0.05)) {
            // partner in b by shape
            let j = vb
                .iter()
                .enumerate()
                .filter(|(_, n)| n.visible(0.05))
                .min_by(|x, y| {
                    let c = |n: &ModelMode| {
                        (n.freq_hz / m.freq_hz).ln().abs()
                            + 0.2 * (1.0 - pairing::cosine(&m.parts, &n.parts).unwrap_or(0.0))
                    };
                    c(x.1).total_cmp(&c(y.1))
                })
                .map(|(j, _)| j);
            if let Some(j) = j {
                let d = (vb[j].freq_hz / m.freq_hz).ln().abs() / opts.per_mode_tolerance();
                if d > best.0 {
                    best = (d, p, i, j);
                }
            }
        }
    }
    let (d, p, i, j) = best;
    let mut s = format!(
        "a mode test at x_t = {:.0} mm: the {} mode near {:.1} Hz is {:.1} Hz under `{}` and {:.1} Hz under `{}` ({d:.1}× the model tolerance)",
        xs[p] * 1e3,
        fa[p][i].dominant,
        fa[p][i].freq_hz,
        fa[p][i].freq_hz,
        a.cand.id,
        fb[p][j].freq_hz,
        b.cand.id
    );
    if [&a.cand.id, &b.cand.id]
        .iter()
        .any(|c| c.contains("payload") || c.contains("mass") || c.contains("inertia"))
    {
        s += "; an added-mass test (a known mass fixed to the table) separates a mass from a stiffness directly";
    }
    Ok(s)
}
