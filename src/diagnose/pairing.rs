//! Pairing measured modes with model modes by frequency **and** shape (kinetic-energy shares
//! of the baseline partner) or channel visibility — not by index: a hidden effect can add a
//! mode or swap two. Where the data allow it (a mode showing on two or more outputs of one
//! input: a common reference, roving response), the shape is compared by the modal assurance
//! criterion of the complex residues, `MAC = |φ_mᴴφ_a|²/((φ_mᴴφ_m)(φ_aᴴφ_a))` (Allemang 2003),
//! instead of the visibility magnitudes on those channels.

use super::features::{MeasuredMode, ModelMode};
use crate::linear::Channel;
use num_complex::Complex64;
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

/// Weight of the shape term of the cost, `SHAPE_WEIGHT·(1 − similarity)`, whether the
/// similarity is the cosine of the channel visibilities or the MAC of the mode shapes
/// ([`shape_similarity`]): both lie in [0, 1], so one scale serves both. A complete shape
/// mismatch then costs as much as a 10 % frequency distance (the frequency term is
/// `|ln(f_model/f_meas)|/0.05`): two modes a few percent apart are told apart by their shape,
/// while a shape alone cannot pull a partner from further than about 10 % away.
pub const SHAPE_WEIGHT: f64 = 2.0;

/// A measured mode's shape over the outputs of one input (a common reference, roving
/// response): the receptance residues `A/sⁿ` of its channels (`n` each output's derivative
/// order, so that displacement, velocity and acceleration outputs can be compared), i.e. the
/// shape at those outputs times the reference's participation.
#[derive(Debug, Clone, PartialEq)]
pub struct ShapeGroup {
    /// The common input channel.
    pub input: String,
    /// The channel keys (`input→output`, as [`super::features::pair_key`]), one per output.
    pub keys: Vec<String>,
    /// Each output's derivative order.
    pub orders: Vec<u8>,
    /// The measured receptance residues, parallel to `keys`.
    pub shape: Vec<Complex64>,
}

/// The receptance residue `A/sⁿ` of a residue `A` of an FRF with output derivative order `n`,
/// for the pole `s = ω_n(−ζ + i√(1 − ζ²))` of natural frequency `freq_hz` and damping ratio
/// `zeta` (a mobility's or accelerance's residue is `s` or `s²` times the receptance's);
/// None if the pole or the residue is not a finite number of an underdamped mode.
fn receptance(a: Complex64, freq_hz: f64, zeta: f64, order: u8) -> Option<Complex64> {
    let ok = freq_hz.is_finite() && freq_hz > 0.0 && zeta.is_finite() && zeta.abs() < 1.0;
    if !ok || !a.re.is_finite() || !a.im.is_finite() {
        return None;
    }
    let wn = std::f64::consts::TAU * freq_hz;
    let s = Complex64::new(-zeta * wn, wn * (1.0 - zeta * zeta).sqrt());
    Some(a / s.powi(i32::from(order)))
}

/// The shape groups of measured mode `m`: per input, the channels where the mode shows with a
/// complex residue ([`MeasuredMode::shape_residues`]), where there are at least two of them
/// (one input, several outputs: a mode shape the MAC can compare). Empty for a modal table,
/// driving points with different inputs (the default feed-drive data), or a mode without
/// damping ratio.
#[must_use]
pub fn shape_groups(m: &MeasuredMode) -> Vec<ShapeGroup> {
    let Some(zeta) = m.damping_ratio else {
        return vec![];
    };
    // cheap first (this runs at every evaluation): does any input have two outputs?
    let inputs: Vec<&str> = m
        .shape_residues
        .keys()
        .filter_map(|k| k.split_once('→').map(|(i, _)| i))
        .collect();
    if !inputs
        .iter()
        .enumerate()
        .any(|(a, i)| inputs[..a].contains(i))
    {
        return vec![];
    }
    let mut by_input: BTreeMap<&str, ShapeGroup> = BTreeMap::new();
    for (key, r) in &m.shape_residues {
        let Some((input, output)) = key.split_once('→') else {
            continue;
        };
        let Ok(order) = Channel::parse(output).map(|c| c.order()) else {
            continue;
        };
        let Some(phi) = receptance(r.complex(), m.freq_hz, zeta, order) else {
            continue;
        };
        let g = by_input.entry(input).or_insert_with(|| ShapeGroup {
            input: input.to_string(),
            keys: vec![],
            orders: vec![],
            shape: vec![],
        });
        g.keys.push(key.clone());
        g.orders.push(order);
        g.shape.push(phi);
    }
    by_input
        .into_values()
        .filter(|g| g.keys.len() >= 2)
        .collect()
}

/// MAC of group `g`'s measured shape with model mode `j`'s receptance residues on the same
/// channels ([`crate::identify::mac`], at most 1); None if the model lacks a finite residue on
/// one of them (or the MAC is not a number).
fn group_mac(g: &ShapeGroup, j: &ModelMode) -> Option<f64> {
    let model: Option<Vec<Complex64>> = g
        .keys
        .iter()
        .zip(&g.orders)
        .map(|(k, &n)| receptance(*j.complex_residues.get(k)?, j.freq_hz, j.damping_ratio, n))
        .collect();
    let v = crate::identify::mac(&g.shape, &model?);
    v.is_finite().then(|| v.min(1.0))
}

/// The MACs of `groups` with model mode `j`, per usable group.
fn group_macs<'a>(groups: &'a [ShapeGroup], j: &ModelMode) -> Vec<(&'a ShapeGroup, f64)> {
    groups
        .iter()
        .filter_map(|g| group_mac(g, j).map(|v| (g, v)))
        .collect()
}

/// The mean of the groups' MACs weighted by their channel counts (each channel counted once),
/// and the number of channels; None without any group.
fn weighted_mac(macs: &[(&ShapeGroup, f64)]) -> Option<(f64, usize)> {
    let n: usize = macs.iter().map(|(g, _)| g.keys.len()).sum();
    let sum: f64 = macs.iter().map(|(g, v)| g.keys.len() as f64 * v).sum();
    (n > 0).then(|| (sum / n as f64, n))
}

/// The MAC between measured mode `m`'s shape and model mode `j`'s, where the data allow it
/// (two or more channels of one input where the mode shows, [`shape_groups`], and the model's
/// complex residues on them); over several inputs, the mean weighted by channel count.
#[must_use]
pub fn mac(m: &MeasuredMode, j: &ModelMode) -> Option<f64> {
    weighted_mac(&group_macs(&shape_groups(m), j)).map(|(v, _)| v)
}

/// How alike measured mode `m` (with its shape groups `groups`, [`shape_groups`]) and model
/// mode `j` are, in [0, 1]: the cosine of their channel visibilities ([`cosine`], 0 when it is
/// not defined) where no shape group is usable; else, channel by channel, the MAC on the
/// channels of the shape groups **instead of** the visibility cosine there, and the cosine
/// on the remaining channels, weighted by their channel counts.
#[must_use]
pub fn shape_similarity(m: &MeasuredMode, groups: &[ShapeGroup], j: &ModelMode) -> f64 {
    let macs = group_macs(groups, j);
    let Some((mac, n_mac)) = weighted_mac(&macs) else {
        return cosine(&m.visibility, &j.visibility).unwrap_or(0.0);
    };
    let in_mac = |k: &String| macs.iter().any(|(g, _)| g.keys.contains(k));
    let rest: BTreeMap<String, f64> = m
        .visibility
        .iter()
        .filter(|(k, _)| !in_mac(k) && j.visibility.contains_key(*k))
        .map(|(k, v)| (k.clone(), *v))
        .collect();
    if rest.is_empty() {
        return mac;
    }
    let cos = cosine(&rest, &j.visibility).unwrap_or(0.0);
    let (a, b) = (n_mac as f64, rest.len() as f64);
    (a * mac + b * cos) / (a + b)
}

/// Cost of pairing measured mode `m` (with its shape groups `groups`) with model mode `j`;
/// `reference`: the kinetic-energy shares of the baseline's partner (tracking a mode through
/// parameter changes).
/// `offset`: the common log offset of the model's frequencies ([`pair_shifted`]); the
/// frequency distance is that of `ln(f_model/f_meas)` from the interval between 0 and it.
fn cost(
    m: &MeasuredMode,
    groups: &[ShapeGroup],
    j: &ModelMode,
    reference: Option<(&BTreeMap<String, f64>, f64)>,
    offset: f64,
) -> f64 {
    let d = log_distance((j.freq_hz / m.freq_hz).ln(), offset);
    if d > MAX_DISTANCE.ln_1p() {
        return f64::INFINITY;
    }
    let mut c = d / 0.05;
    if let Some((r, w)) = reference {
        c += w * (1.0 - cosine(r, &j.parts).unwrap_or(0.0));
    }
    if !m.visibility.is_empty() {
        c += SHAPE_WEIGHT * (1.0 - shape_similarity(m, groups, j));
    }
    c
}

/// The pairing cost of every measured mode (rows) with every model mode (columns), as
/// [`pair`] weighs it (∞ beyond [`MAX_DISTANCE`]); `with_mac: false` leaves the shapes' MAC
/// out (the cost before MAC pairing: the visibility cosine on every channel), for comparison.
#[must_use]
pub fn costs(
    measured: &[&MeasuredMode],
    model: &[ModelMode],
    references: &[Option<BTreeMap<String, f64>>],
    with_mac: bool,
) -> Vec<Vec<f64>> {
    let all: Vec<usize> = (0..model.len()).collect();
    cost_matrix(measured, model, &all, references, with_mac, 0.0)
}

/// [`cost`] of every measured mode (rows) with the model modes `cols` (columns, indices into
/// `model`), each measured mode's shape groups built once.
fn cost_matrix(
    measured: &[&MeasuredMode],
    model: &[ModelMode],
    cols: &[usize],
    references: &[Option<BTreeMap<String, f64>>],
    with_mac: bool,
    offset: f64,
) -> Vec<Vec<f64>> {
    measured
        .iter()
        .enumerate()
        .map(|(i, m)| {
            let groups = if with_mac { shape_groups(m) } else { vec![] };
            let r = reference(measured, references, i);
            cols.iter()
                .map(|&j| cost(m, &groups, &model[j], r, offset))
                .collect()
        })
        .collect()
}

/// The baseline partner's shares of measured mode `i` with their weight, used only when the
/// data carry no channel information.
fn reference<'a>(
    measured: &[&MeasuredMode],
    references: &'a [Option<BTreeMap<String, f64>>],
    i: usize,
) -> Option<(&'a BTreeMap<String, f64>, f64)> {
    references
        .get(i)
        .and_then(Option::as_ref)
        .filter(|_| measured[i].visibility.is_empty())
        .map(|r| (r, 0.25))
}

/// Pair the measured modes of one position with model modes: the assignment of least total
/// cost (Hungarian method, Kuhn 1955 / Munkres 1957), each model mode used at most once, a
/// measured mode left without partner at the cost of the largest distance.
/// `references[i]`: kinetic-energy shares of measured mode `i`'s baseline partner, used only
/// when the data carry no channel information to tell modes apart (then a shape change is
/// penalised mildly so that two close modes do not swap partners between evaluations).
/// Where a measured mode shows on two or more outputs of one input, the MAC of its shape
/// with the model mode's replaces the visibility cosine on those channels
/// ([`shape_similarity`]).
#[must_use]
pub fn pair(
    measured: &[&MeasuredMode],
    model: &[ModelMode],
    references: &[Option<BTreeMap<String, f64>>],
) -> Vec<Option<usize>> {
    pair_with(measured, model, references, true, 0.0)
}

/// The distance of a log frequency ratio `r` from the interval between 0 and `offset`: 0
/// for any ratio in it, else to its nearer end.
fn log_distance(r: f64, offset: f64) -> f64 {
    let (lo, hi) = if offset < 0.0 {
        (offset, 0.0)
    } else {
        (0.0, offset)
    };
    (lo - r).max(r - hi).max(0.0)
}

/// [`pair`] where a model whose frequencies are off by a common factor `e^offset` (a ±2–3 %
/// scatter of its masses and stiffnesses, [`super::nuisance`]) pays nothing for a ratio
/// between none and that offset: the frequency distance is that of `ln(f_model/f_meas)`
/// from the interval `[0, offset]` (each mode's own share of the scatter lies somewhere
/// between, since each depends on other parameters). Without it, a measured mode whose own
/// partner is 1.7 % above it, beside a mode the identification merged into it 0.7 % below,
/// takes the merged mode's partner (null FRF draws 1021 and 1039 of the trials, a lateral
/// mode paired with the rocking one, 7σ after whitening). A plain shift by the offset instead
/// (tried first) swaps two torsional modes 2.5 % apart that do not follow it (a hidden
/// coupling compliance, `tests/diagnose_hidden.rs`). The residuals stay
/// `ln(f_model/f_meas)`: only the choice of partner follows the offset.
#[must_use]
pub fn pair_shifted(
    measured: &[&MeasuredMode],
    model: &[ModelMode],
    references: &[Option<BTreeMap<String, f64>>],
    offset: f64,
) -> Vec<Option<usize>> {
    pair_with(measured, model, references, true, offset)
}

/// The common log offset `median ln(f_model/f_meas)` over every paired mode of `pairs`
/// (per position: measured modes `measured[p]`, model modes `model[p]`, partner indices),
/// limited to ±`limit`; 0 without pairs. The median, not the mean: a hidden effect that
/// moves a few modes far does not move it.
#[must_use]
pub fn common_log_offset(
    measured: &[&[&MeasuredMode]],
    model: &[Vec<ModelMode>],
    pairs: &[Vec<Option<usize>>],
    limit: f64,
) -> f64 {
    let mut d: Vec<f64> = measured
        .iter()
        .zip(model)
        .zip(pairs)
        .flat_map(|((ms, mm), pr)| {
            ms.iter()
                .zip(pr)
                .filter_map(|(m, j)| j.map(|j| (mm[j].freq_hz / m.freq_hz).ln()))
        })
        .filter(|x| x.is_finite())
        .collect();
    if d.is_empty() {
        return 0.0;
    }
    crate::identify::median(&mut d).clamp(-limit.abs(), limit.abs())
}

/// [`pair`], with the shapes' MAC (`with_mac: true`) or without (as before MAC pairing), the
/// ratios between none and the common log offset `offset` free ([`pair_shifted`]).
#[must_use]
pub fn pair_with(
    measured: &[&MeasuredMode],
    model: &[ModelMode],
    references: &[Option<BTreeMap<String, f64>>],
    with_mac: bool,
    offset: f64,
) -> Vec<Option<usize>> {
    let n = measured.len();
    let cols: Vec<usize> = (0..model.len())
        .filter(|&j| model[j].visible(VISIBLE))
        .collect();
    let pair_costs = cost_matrix(measured, model, &cols, references, with_mac, offset);
    let miss = MAX_DISTANCE.ln_1p() / 0.05 + 1.0;
    // square cost matrix: rows = measured (+ dummies), columns = model (+ "no partner")
    let size = n + cols.len();
    let mut c = vec![vec![0.0; size]; size];
    for i in 0..size {
        for k in 0..size {
            c[i][k] = if i < n && k < cols.len() {
                let v = pair_costs[i][k];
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
    use super::*;
    use crate::diagnose::features::Residue;
    use crate::identify::mac as complex_mac;
    use crate::linear::min_cost_assignment as hungarian;

    fn c(re: f64, im: f64) -> Complex64 {
        Complex64::new(re, im)
    }

    /// MAC closed forms: a vector with itself times any complex scalar is 1; orthogonal real
    /// vectors are 0; by hand, `a = (1, i)`, `b = (1, 1)`: `aᴴb = 1 − i`, `|aᴴb|² = 2`,
    /// `aᴴa = bᴴb = 2`, MAC = 2/4 = 0.5; `(1, 2)` and `(2, 1)`: 4²/(5·5) = 0.64.
    #[test]
    fn complex_mac_closed_forms() {
        let v = [c(1.0, 2.0), c(-0.5, 0.3), c(2.0, 0.0)];
        for k in [c(0.3, -1.7), c(-2.0, 0.0), c(0.0, 1e-6)] {
            let w: Vec<Complex64> = v.iter().map(|x| k * x).collect();
            assert!((complex_mac(&v, &w) - 1.0).abs() < 1e-14);
            assert!((complex_mac(&w, &v) - 1.0).abs() < 1e-14);
        }
        let (a, b) = (
            [c(1.0, 0.0), c(1.0, 0.0), c(0.0, 0.0)],
            [c(1.0, 0.0), c(-1.0, 0.0), c(5.0, 0.0)],
        );
        assert!(complex_mac(&a, &b).abs() < 1e-15);
        let (a, b) = ([c(1.0, 0.0), c(0.0, 1.0)], [c(1.0, 0.0), c(1.0, 0.0)]);
        assert!((complex_mac(&a, &b) - 0.5).abs() < 1e-15);
        let (a, b) = ([c(1.0, 0.0), c(2.0, 0.0)], [c(2.0, 0.0), c(1.0, 0.0)]);
        assert!((complex_mac(&a, &b) - 0.64).abs() < 1e-15);
        assert_eq!(complex_mac(&a, &[c(0.0, 0.0); 2]), 0.0);
    }

    const DISP: &str = "table.force.x→table.disp.x";
    const ANGLE: &str = "table.force.x→motor.angle";
    const ACCEL: &str = "table.force.x→table.accel.x";

    /// The pole of a mode (as [`receptance`] builds it).
    fn pole(f: f64, zeta: f64) -> Complex64 {
        let wn = std::f64::consts::TAU * f;
        c(-zeta * wn, wn * (1.0 - zeta * zeta).sqrt())
    }

    /// A model mode at `f` with receptance shape `phi` on `keys` (residues `φ·sⁿ` as the FRF
    /// of each output's order gives them) and visibility 1 on each.
    fn model_mode(f: f64, keys: &[(&str, u8)], phi: &[Complex64]) -> ModelMode {
        let s = pole(f, 0.02);
        ModelMode {
            freq_hz: f,
            damping_ratio: 0.02,
            dominant: String::new(),
            parts: BTreeMap::new(),
            visibility: keys.iter().map(|(k, _)| ((*k).to_string(), 1.0)).collect(),
            residues: BTreeMap::new(),
            complex_residues: keys
                .iter()
                .zip(phi)
                .map(|((k, n), p)| ((*k).to_string(), p * s.powi(i32::from(*n))))
                .collect(),
        }
    }

    /// A measured mode at `f` with receptance shape `phi` on `keys` (times `scale`, the
    /// reference's participation) and visibility 1 on each.
    fn measured_mode(
        f: f64,
        keys: &[(&str, u8)],
        phi: &[Complex64],
        scale: Complex64,
    ) -> MeasuredMode {
        let s = pole(f, 0.02);
        MeasuredMode {
            position_m: 0.2,
            mode: 1,
            freq_hz: f,
            damping_ratio: Some(0.02),
            freq_rel_sigma: Some(0.001),
            visibility: keys.iter().map(|(k, _)| ((*k).to_string(), 1.0)).collect(),
            level: None,
            residues: BTreeMap::new(),
            shape_residues: keys
                .iter()
                .zip(phi)
                .map(|((k, n), p)| {
                    let a = scale * p * s.powi(i32::from(*n));
                    let r = Residue {
                        abs: a.norm(),
                        rel_sigma: 0.01,
                        noise_sigma: 0.01,
                        phase_rad: a.arg(),
                    };
                    ((*k).to_string(), r)
                })
                .collect(),
        }
    }

    /// Outputs of different derivative order are compared as receptances: a displacement and
    /// an acceleration of one shape give MAC 1 whatever the reference's complex factor, the
    /// other shape MAC 0; channels of different inputs make no group.
    #[test]
    fn shapes_of_mixed_orders_compare_as_receptances() {
        let keys = [(DISP, 0), (ACCEL, 2)];
        let one = [c(1.0, 0.0), c(0.5, 0.0)];
        let other = [c(-0.5, 0.0), c(1.0, 0.0)];
        let m = measured_mode(101.0, &keys, &one, c(0.2, -3.0));
        let g = shape_groups(&m);
        assert_eq!(g.len(), 1);
        assert_eq!(g[0].orders, vec![2, 0], "keys in map order: accel, disp");
        let same = mac(&m, &model_mode(100.0, &keys, &one)).unwrap();
        assert!((same - 1.0).abs() < 1e-12, "{same}");
        let orth = mac(&m, &model_mode(100.0, &keys, &other)).unwrap();
        assert!(orth < 1e-12, "{orth}");
        let drive = [(DISP, 0), ("motor.torque→motor.angle", 0)];
        let m = measured_mode(101.0, &drive, &one, c(1.0, 0.0));
        assert!(shape_groups(&m).is_empty());
        assert_eq!(mac(&m, &model_mode(100.0, &drive, &one)), None);
    }

    /// Two model modes 2 % apart (100 and 102 Hz) with equal visibilities but orthogonal
    /// shapes over two outputs of one input; the measured mode at 101.8 Hz (nearer the
    /// second) has the first one's shape. The visibility cosine cannot tell them apart, so the
    /// old cost takes the nearer frequency; the MAC takes the right shape.
    #[test]
    fn mac_pairs_close_modes_by_shape() {
        let keys = [(DISP, 0), (ANGLE, 0)];
        let a = model_mode(100.0, &keys, &[c(1.0, 0.0), c(1.0, 0.0)]);
        let b = model_mode(102.0, &keys, &[c(1.0, 0.0), c(-1.0, 0.0)]);
        let model = [a, b];
        let m = measured_mode(101.8, &keys, &[c(1.0, 0.0), c(1.0, 0.0)], c(0.0, -2.5));
        let before = pair_with(&[&m], &model, &[None], false, 0.0);
        let after = pair(&[&m], &model, &[None]);
        assert_eq!(before, vec![Some(1)], "old cost: nearer frequency");
        assert_eq!(after, vec![Some(0)], "MAC: the matching shape");
        let old = costs(&[&m], &model, &[None], false);
        let new = costs(&[&m], &model, &[None], true);
        // old: the shape terms are equal (cosine 1), the frequency decides
        assert!(old[0][1] < old[0][0]);
        // new: the wrong shape costs SHAPE_WEIGHT on top of its frequency term
        assert!((new[0][1] - old[0][1] - SHAPE_WEIGHT).abs() < 1e-9);
        assert!((new[0][0] - old[0][0]).abs() < 1e-9);
    }

    /// The MAC replaces the visibility cosine on its channels only: a third channel of
    /// another input keeps its cosine, weighted by its channel count (1 of 3).
    #[test]
    fn the_mac_replaces_the_cosine_on_its_channels_only() {
        let keys = [(DISP, 0), (ANGLE, 0)];
        let phi = [c(1.0, 0.0), c(1.0, 0.0)];
        let mut m = measured_mode(100.0, &keys, &phi, c(1.0, 0.0));
        let mut j = model_mode(100.0, &keys, &[c(1.0, 0.0), c(-1.0, 0.0)]);
        let key3 = "motor.torque→motor.angle".to_string();
        m.visibility.insert(key3.clone(), 0.0);
        j.visibility.insert(key3, 1.0);
        // MAC 0 on two channels; the third alone: the cosine of (0) and (1) is not defined (0)
        assert!(shape_similarity(&m, &shape_groups(&m), &j).abs() < 1e-12);
        j.complex_residues.clear();
        // no model shapes: the visibility cosine on every channel, as before
        let want = cosine(&m.visibility, &j.visibility).unwrap();
        assert_eq!(shape_similarity(&m, &shape_groups(&m), &j), want);
    }

    /// Bad numbers make no group rather than a NaN cost.
    #[test]
    fn non_finite_residues_and_poles_make_no_shape() {
        let keys = [(DISP, 0), (ANGLE, 0)];
        let phi = [c(1.0, 0.0), c(1.0, 0.0)];
        let mut m = measured_mode(100.0, &keys, &phi, c(1.0, 0.0));
        m.damping_ratio = Some(f64::NAN);
        assert!(shape_groups(&m).is_empty());
        let m = measured_mode(100.0, &keys, &phi, c(1.0, 0.0));
        let mut j = model_mode(100.0, &keys, &phi);
        j.complex_residues
            .insert(DISP.into(), c(f64::NAN, f64::NAN));
        assert_eq!(mac(&m, &j), None);
        let cost = costs(&[&m], &[j], &[None], true)[0][0];
        assert!(cost.is_finite());
    }

    /// The case of the null FRF draws 1021/1039: two model modes (406.4 and 416.55 Hz,
    /// alike on the channels), the data hold only the upper one (409.4 Hz; the lower merged
    /// into it), and every paired mode of the model is 1.7 % above its measured partner. By
    /// the raw frequency distance the measured mode takes the lower model mode (0.7 % away);
    /// with the common offset free, its own (1.7 %, within [0, 1.7 %]).
    #[test]
    fn a_ratio_up_to_the_common_offset_is_free() {
        assert_eq!(log_distance(0.01, 0.017), 0.0);
        assert!((log_distance(-0.007, 0.017) - 0.007).abs() < 1e-15);
        assert!((log_distance(0.02, 0.017) - 0.003).abs() < 1e-15);
        assert!((log_distance(-0.02, -0.017) - 0.003).abs() < 1e-15);
        assert!((log_distance(0.005, -0.017) - 0.005).abs() < 1e-15);
        assert_eq!(log_distance(0.0, 0.0), 0.0);
        let keys = [(DISP, 0), (ANGLE, 0)];
        let phi = [c(1.0, 0.0), c(0.5, 0.0)];
        let model = [
            model_mode(406.4, &keys, &phi),
            model_mode(416.55, &keys, &phi),
        ];
        let m = measured_mode(409.4, &keys, &phi, c(1.0, 0.0));
        assert_eq!(pair(&[&m], &model, &[None]), vec![Some(0)]);
        let offset = (416.55f64 / 409.4).ln();
        assert_eq!(pair_shifted(&[&m], &model, &[None], offset), vec![Some(1)]);
        // the offset from other positions' pairs: the median, limited
        let others: Vec<MeasuredMode> = [100.0, 200.0, 300.0]
            .iter()
            .map(|&f| measured_mode(f, &keys, &phi, c(1.0, 0.0)))
            .collect();
        let refs: Vec<&MeasuredMode> = others.iter().collect();
        let mm = vec![vec![
            model_mode(101.7, &keys, &phi),
            model_mode(203.4, &keys, &phi),
            model_mode(330.0, &keys, &phi),
        ]];
        let pairs = vec![vec![Some(0), Some(1), Some(2)]];
        let o = common_log_offset(&[refs.as_slice()], &mm, &pairs, 0.03);
        assert!(
            (o - 1.017f64.ln()).abs() < 1e-12,
            "median, not the 10 % outlier: {o}"
        );
        assert!((common_log_offset(&[refs.as_slice()], &mm, &pairs, 0.01) - 0.01).abs() < 1e-15);
        let none = vec![vec![None, None, None]];
        assert_eq!(common_log_offset(&[refs.as_slice()], &mm, &none, 0.03), 0.0);
    }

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
