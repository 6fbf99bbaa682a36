//! Pairing measured modes with model modes by frequency **and** shape (kinetic-energy shares
//! of the baseline partner) or channel visibility — not by index: a hidden effect can add a
//! mode or swap two.

use super::features::{MeasuredMode, ModelMode};
use std::collections::BTreeMap;

/// A model mode must show at least this relative peak in one channel pair to be pairable.
pub const VISIBLE: f64 = 0.02;
/// Largest relative frequency distance of a pair.
pub const MAX_DISTANCE: f64 = 0.25;

fn cosine(a: &BTreeMap<String, f64>, b: &BTreeMap<String, f64>) -> Option<f64> {
    let keys: Vec<&String> = a.keys().filter(|k| b.contains_key(*k)).collect();
    if keys.is_empty() {
        return None;
    }
    let (mut ab, mut aa, mut bb) = (0.0, 0.0, 0.0);
    for k in keys {
        let (x, y) = (a[k].max(0.0).sqrt(), b[k].max(0.0).sqrt());
        ab += x * y;
        aa += x * x;
        bb += y * y;
    }
    (aa > 0.0 && bb > 0.0).then(|| ab / (aa * bb).sqrt())
}

/// Cost of pairing measured mode `m` with model mode `j`; `reference`: the kinetic-energy
/// shares of the baseline's partner (tracking a mode through parameter changes).
fn cost(m: &MeasuredMode, j: &ModelMode, reference: Option<&BTreeMap<String, f64>>) -> f64 {
    let d = (j.freq_hz / m.freq_hz).ln().abs();
    if d > MAX_DISTANCE.ln_1p() {
        return f64::INFINITY;
    }
    let mut c = d / 0.05;
    if let Some(r) = reference {
        c += 4.0 * (1.0 - cosine(r, &j.parts).unwrap_or(0.0));
    }
    if !m.visibility.is_empty() {
        c += 2.0 * (1.0 - cosine(&m.visibility, &j.visibility).unwrap_or(0.0));
    }
    c
}

/// Pair the measured modes of one position with model modes (each used at most once,
/// cheapest pairs first). `references[i]`: shares of measured mode `i`'s baseline partner.
/// Returns, per measured mode, the index of its model mode.
#[must_use]
pub fn pair(
    measured: &[&MeasuredMode],
    model: &[ModelMode],
    references: &[Option<BTreeMap<String, f64>>],
) -> Vec<Option<usize>> {
    let mut all = Vec::new();
    for (i, m) in measured.iter().enumerate() {
        for (j, mm) in model.iter().enumerate() {
            if !mm.visible(VISIBLE) {
                continue;
            }
            let c = cost(m, mm, references.get(i).and_then(Option::as_ref));
            if c.is_finite() {
                all.push((c, i, j));
            }
        }
    }
    all.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut out = vec![None; measured.len()];
    let mut used = vec![false; model.len()];
    for (_, i, j) in all {
        if out[i].is_none() && !used[j] {
            out[i] = Some(j);
            used[j] = true;
        }
    }
    out
}
