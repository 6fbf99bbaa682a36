//! Pairing measured modes with model modes by frequency **and** shape (kinetic-energy shares
//! of the baseline partner) or channel visibility — not by index: a hidden effect can add a
//! mode or swap two.

use super::features::{MeasuredMode, ModelMode};
use std::collections::BTreeMap;

/// A model mode must show at least this relative peak in one channel pair to be pairable.
pub const VISIBLE: f64 = 0.02;
/// Largest relative frequency distance of a pair.
pub const MAX_DISTANCE: f64 = 0.25;

/// Cosine between two share maps taken as vectors of square roots (amplitude-like), over the
/// keys both hold; None when they share no key or one is zero.
pub(crate) fn cosine(a: &BTreeMap<String, f64>, b: &BTreeMap<String, f64>) -> Option<f64> {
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
fn cost(m: &MeasuredMode, j: &ModelMode, reference: Option<(&BTreeMap<String, f64>, f64)>) -> f64 {
    let d = (j.freq_hz / m.freq_hz).ln().abs();
    if d > MAX_DISTANCE.ln_1p() {
        return f64::INFINITY;
    }
    let mut c = d / 0.05;
    if let Some((r, w)) = reference {
        c += w * (1.0 - cosine(r, &j.parts).unwrap_or(0.0));
    }
    if !m.visibility.is_empty() {
        c += 2.0 * (1.0 - cosine(&m.visibility, &j.visibility).unwrap_or(0.0));
    }
    c
}

/// Pair the measured modes of one position with model modes: the assignment of least total
/// cost (Hungarian method, Kuhn 1955 / Munkres 1957), each model mode used at most once, a
/// measured mode left without partner at the cost of the largest distance.
/// `references[i]`: kinetic-energy shares of measured mode `i`'s baseline partner, used only
/// when the data carry no channel information to tell modes apart (then a shape change is
/// penalised mildly so that two close modes do not swap partners between evaluations).
#[must_use]
pub fn pair(
    measured: &[&MeasuredMode],
    model: &[ModelMode],
    references: &[Option<BTreeMap<String, f64>>],
) -> Vec<Option<usize>> {
    let n = measured.len();
    let cols: Vec<usize> = (0..model.len())
        .filter(|&j| model[j].visible(VISIBLE))
        .collect();
    let miss = MAX_DISTANCE.ln_1p() / 0.05 + 1.0;
    // square cost matrix: rows = measured (+ dummies), columns = model (+ "no partner")
    let size = n + cols.len();
    let mut c = vec![vec![0.0; size]; size];
    for i in 0..size {
        for k in 0..size {
            c[i][k] = if i < n && k < cols.len() {
                let r = references
                    .get(i)
                    .and_then(Option::as_ref)
                    .filter(|_| measured[i].visibility.is_empty());
                let v = cost(measured[i], &model[cols[k]], r.map(|r| (r, 0.25)));
                if v.is_finite() {
                    v
                } else {
                    1e6
                }
            } else if i < n {
                miss
            } else {
                0.0
            };
        }
    }
    let assign = crate::linear::min_cost_assignment(&c);
    (0..n)
        .map(|i| {
            let k = assign[i];
            (k < cols.len() && c[i][k] < 1e5).then(|| cols[k])
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use crate::linear::min_cost_assignment as hungarian;

    /// A 3×3 problem solved by hand: the greedy choice (0.1 first) is not optimal.
    #[test]
    fn hungarian_finds_the_optimal_assignment() {
        let c = vec![
            vec![0.1, 1.0, 5.0],
            vec![0.2, 5.0, 5.0],
            vec![5.0, 0.3, 1.0],
        ];
        // optimum: row0→col1 (1.0), row1→col0 (0.2), row2→col2 (1.0): 2.2 (greedy: 0.1+5+1)
        assert_eq!(hungarian(&c), vec![1, 0, 2]);
    }
}
