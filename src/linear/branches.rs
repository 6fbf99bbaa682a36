//! Mode branches across table positions: which mode at one position is the same physical mode
//! as which at the next, by shape rather than by index.
//!
//! The modes of a feed drive move with the table, and they cross: the screw's lateral modes
//! rise from 137 to 373 Hz over the travel while the axial–torsional mode falls from 308 to
//! 271 Hz, so "mode 3" is a different mode at every position. [`track_branches`] follows each
//! mode by its kinetic-energy shares per body part ([`Mode::parts`](super::Mode::parts)): from
//! one position to the next it pairs the modes by the assignment of least total cost
//! (Hungarian method), the cost of a pair being its shape distance, `1 − s` with `s` the
//! [`share_similarity`], plus a small frequency term that only breaks ties between modes of
//! the same shape, and a penalty for each position a branch skips. A pair less similar than
//! [`BranchOptions::min_similarity`] is not made: the
//! mode starts a new branch. Across a veering (two modes exchanging their shapes where their
//! frequencies come close) a branch follows the shape, not the frequency order.

use std::collections::BTreeMap;

/// One mode as the tracking sees it.
#[derive(Debug, Clone, Copy)]
pub struct BranchMode<'a> {
    /// Natural frequency \[Hz\].
    pub freq_hz: f64,
    /// Kinetic-energy share per body part (as [`Mode::parts`](super::Mode::parts)).
    pub parts: &'a BTreeMap<String, f64>,
}

/// Settings of [`track_branches`].
#[derive(Debug, Clone, Copy)]
pub struct BranchOptions {
    /// Least [`share_similarity`] of two modes on one branch (default: 0.5).
    pub min_similarity: f64,
    /// Weight of the frequency distance `|ln(f₁/f₀)|` in the cost (default: 0.3: a mode whose
    /// frequency doubles costs as much as a shape similarity 0.2 lower).
    pub freq_weight: f64,
    /// Cost per position a branch skips to reach a mode (default: 0.2): a branch continues
    /// past a position without its mode only when no branch of the last position fits.
    pub skip_penalty: f64,
}

impl Default for BranchOptions {
    fn default() -> Self {
        BranchOptions {
            min_similarity: 0.5,
            freq_weight: 0.3,
            skip_penalty: 0.2,
        }
    }
}

/// One branch: the mode it holds at each position (`None` where it has no mode, e.g. above the
/// listed band there, or before it starts).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Branch {
    /// Per position (in the order given), the index of the branch's mode there.
    pub members: Vec<Option<usize>>,
}

impl Branch {
    /// The `(position index, mode index)` pairs of the branch, in position order.
    pub fn points(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        self.members
            .iter()
            .enumerate()
            .filter_map(|(p, m)| m.map(|m| (p, m)))
    }
}

/// Similarity of two modes' kinetic-energy shares: the cosine of the vectors of their square
/// roots (amplitude-like), `Σ √(aᵢ bᵢ) / √(Σaᵢ · Σbᵢ)` over the parts both list, in \[0, 1\]
/// (1: the same distribution of energy). 0 when they share no part or one is all zero.
#[must_use]
pub fn share_similarity(a: &BTreeMap<String, f64>, b: &BTreeMap<String, f64>) -> f64 {
    let (mut ab, mut aa, mut bb) = (0.0, 0.0, 0.0);
    for (k, x) in a {
        if let Some(y) = b.get(k) {
            let (x, y) = (x.max(0.0), y.max(0.0));
            ab += (x * y).sqrt();
            aa += x;
            bb += y;
        }
    }
    if aa > 0.0 && bb > 0.0 {
        (ab / (aa * bb).sqrt()).clamp(0.0, 1.0)
    } else {
        0.0
    }
}

/// Follow the modes across positions (given in the order the branches should run, e.g.
/// ascending table position): each mode of each position lies on exactly one branch; branches
/// are ordered by the frequency of their first mode, those starting at the first position first.
/// A branch may skip a position where it has no partner and continue at a later one.
#[must_use]
pub fn track_branches(positions: &[Vec<BranchMode<'_>>], opts: &BranchOptions) -> Vec<Branch> {
    let n_pos = positions.len();
    let mut branches: Vec<Branch> = Vec::new();
    for (p, modes) in positions.iter().enumerate() {
        // the branches so far, each by its latest mode
        let last: Vec<(usize, BranchMode<'_>)> = branches
            .iter()
            .map(|b| {
                let (q, m) = b.points().last().expect("a branch has a mode");
                (q, positions[q][m])
            })
            .collect();
        let (nb, nm) = (last.len(), modes.len());
        let blocked = 1e6;
        let size = nb + nm;
        let mut c = vec![vec![0.0; size]; size];
        let open = 1.0 - opts.min_similarity; // the cost of leaving a mode or a branch unpaired
        for (i, row) in c.iter_mut().enumerate() {
            for (k, v) in row.iter_mut().enumerate() {
                *v = match (i < nb, k < nm) {
                    (true, true) => {
                        let (q, b) = last[i];
                        let s = share_similarity(b.parts, modes[k].parts);
                        let df = (modes[k].freq_hz / b.freq_hz).ln().abs();
                        let skipped = (p - q - 1) as f64;
                        if s >= opts.min_similarity && df.is_finite() {
                            1.0 - s + opts.freq_weight * df + opts.skip_penalty * skipped
                        } else {
                            blocked
                        }
                    }
                    (true, false) | (false, true) => open,
                    (false, false) => 0.0,
                };
            }
        }
        let assign = min_cost_assignment(&c);
        let mut taken = vec![false; nm];
        for (i, b) in branches.iter_mut().enumerate() {
            let k = assign[i];
            if k < nm && c[i][k] < blocked {
                b.members[p] = Some(k);
                taken[k] = true;
            }
        }
        for (k, t) in taken.iter().enumerate() {
            if !t {
                let mut members = vec![None; n_pos];
                members[p] = Some(k);
                branches.push(Branch { members });
            }
        }
    }
    let start = |b: &Branch| {
        let (p, m) = b.points().next().expect("a branch has a mode");
        (p, positions[p][m].freq_hz)
    };
    branches.sort_by(|a, b| {
        let (pa, fa) = start(a);
        let (pb, fb) = start(b);
        pa.cmp(&pb).then(fa.total_cmp(&fb))
    });
    branches
}

/// Minimum-cost assignment of a square cost matrix: `result[row]` is the row's column. O(n³),
/// the shortest-augmenting-path form of the Hungarian method (Kuhn 1955, Munkres 1957).
#[must_use]
pub fn min_cost_assignment(c: &[Vec<f64>]) -> Vec<usize> {
    let n = c.len();
    let inf = f64::INFINITY;
    let (mut u, mut v) = (vec![0.0; n + 1], vec![0.0; n + 1]);
    let (mut p, mut way) = (vec![0usize; n + 1], vec![0usize; n + 1]);
    for i in 1..=n {
        p[0] = i;
        let mut j0 = 0;
        let mut minv = vec![inf; n + 1];
        let mut used = vec![false; n + 1];
        loop {
            used[j0] = true;
            let i0 = p[j0];
            let mut delta = inf;
            let mut j1 = 0;
            for j in 1..=n {
                if !used[j] {
                    let cur = c[i0 - 1][j - 1] - u[i0] - v[j];
                    if cur < minv[j] {
                        minv[j] = cur;
                        way[j] = j0;
                    }
                    if minv[j] < delta {
                        delta = minv[j];
                        j1 = j;
                    }
                }
            }
            for j in 0..=n {
                if used[j] {
                    u[p[j]] += delta;
                    v[j] -= delta;
                } else {
                    minv[j] -= delta;
                }
            }
            j0 = j1;
            if p[j0] == 0 {
                break;
            }
        }
        loop {
            let j1 = way[j0];
            p[j0] = p[j1];
            j0 = j1;
            if j0 == 0 {
                break;
            }
        }
    }
    let mut ans = vec![0usize; n];
    for j in 1..=n {
        if p[j] > 0 {
            ans[p[j] - 1] = j - 1;
        }
    }
    ans
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parts(named: &[(&str, f64)]) -> BTreeMap<String, f64> {
        named.iter().map(|(k, v)| ((*k).to_string(), *v)).collect()
    }

    fn bm(freq_hz: f64, parts: &BTreeMap<String, f64>) -> BranchMode<'_> {
        BranchMode { freq_hz, parts }
    }

    #[test]
    fn assignment_is_optimal() {
        let c = vec![
            vec![4.0, 1.0, 3.0],
            vec![2.0, 0.0, 5.0],
            vec![3.0, 2.0, 2.0],
        ];
        assert_eq!(min_cost_assignment(&c), vec![1, 0, 2]);
    }

    #[test]
    fn similarity_is_one_for_equal_shares_and_zero_for_disjoint() {
        let a = parts(&[("table.x", 0.5), ("motor.rotation", 0.5)]);
        let b = parts(&[("table.y", 1.0), ("table.x", 0.0)]);
        assert!((share_similarity(&a, &a) - 1.0).abs() < 1e-12);
        assert_eq!(share_similarity(&a, &b), 0.0);
    }

    /// Two modes crossing in frequency: the branches follow the shapes, not the index.
    #[test]
    fn branches_follow_shapes_through_a_crossing() {
        let lat = parts(&[("screw.lateral-y", 0.9), ("screw.lateral-z", 0.1)]);
        let at = parts(&[("table.pitch", 0.6), ("motor.rotation", 0.4)]);
        let tor = parts(&[("screw.torsion", 0.75), ("motor.rotation", 0.25)]);
        let positions = vec![
            vec![bm(137.0, &lat), bm(307.0, &at), bm(1008.0, &tor)],
            vec![bm(234.0, &lat), bm(289.0, &at), bm(1018.0, &tor)],
            // crossed; and the torsional mode above the band
            vec![bm(271.0, &at), bm(363.0, &lat)],
        ];
        let b = track_branches(&positions, &BranchOptions::default());
        assert_eq!(b.len(), 3);
        assert_eq!(b[0].members, vec![Some(0), Some(0), Some(1)]);
        assert_eq!(b[1].members, vec![Some(1), Some(1), Some(0)]);
        assert_eq!(b[2].members, vec![Some(2), Some(2), None]);
    }

    /// A mode with no similar predecessor starts a branch of its own.
    #[test]
    fn a_new_shape_starts_a_new_branch() {
        let a = parts(&[("table.yaw", 1.0)]);
        let b = parts(&[("table.roll", 1.0)]);
        let positions = vec![vec![bm(300.0, &a)], vec![bm(301.0, &b)]];
        let br = track_branches(&positions, &BranchOptions::default());
        assert_eq!(br.len(), 2);
        assert_eq!(br[0].members, vec![Some(0), None]);
        assert_eq!(br[1].members, vec![None, Some(0)]);
    }
}
