//! Modes the stabilisation diagram missed, found where the fit is not yet at the noise.
//!
//! The LSCF diagram finds the modes that dominate its equation error. A weak mode 3–5 % from
//! a dominant one (7× the floor in two channels next to a mode 500× the floor in the third)
//! stabilises late or never; the dominant pole then absorbs it and the fit of the weak
//! channels stays well above their noise. With every line weighted by its estimated noise
//! (`W = 1/σ`, see `noise.rs`), the normalised residual `e_ok = |H_o − Ĥ_o|/σ_ok` of a fit at
//! the noise has `E e² = 1`. This step scans windows of ±[`HALF_WIDTH`] around every line of
//! a sub-band's core for an excess `z = (Σe² − m)/√m` (`m` the number of values), over all
//! channels and in each channel alone ([`Z_CHANNEL_MIN`]): while one stands out, it proposes
//! a pole at the window's largest residual, refines all poles of the sub-band by variable
//! projection (maximum likelihood for this noise) and keeps the new pole
//! if it is physical, lies in the window, is another mode than its neighbours
//! ([`distinct_from`]: by its distance and its channel pattern), lowers the cost by more than
//! [`MIN_GAIN`] and its peak stands at least the options' `min_peak_over_noise` above the
//! noise in some channel. A window that gives no such pole is not tried again until a pole is
//! added elsewhere (the model changed); what is left is reported as misfit (the caller's
//! warning). Where the refinement of every pole runs the new one off to another window's
//! misfit, the model with the new pole held at its window's fit is tried as well.
//!
//! **Modes outside the sub-band are poles of its model too.** A mode just above or below a
//! sub-band (500× the floor, 2 % beyond its edge) is more than its two residual terms can
//! stand for; its tail then is the sub-band's largest misfit, and every proposal ran to it
//! and was refused as outside the band, while the weak modes inside stayed unproposed
//! (measured on `tests/identify_realistic.rs`'s documented draws: 10 of 23 missed modes, in
//! sub-bands whose neighbour held a dominant mode near the edge). The caller passes the modes
//! already known outside the sub-band within a factor 2 (`guests`): held where their own
//! sub-band put them, they shape the fit and are never reported by this one (more distant
//! ones, up to a factor 3, lost 2 % of the modes: their residues soak up the residual
//! terms' part). The top sub-band's model may likewise take a pole above the data's band
//! (`helpers_to`), held once added and never reported: the flank of a mode beyond the band
//! is more than the residual terms can stand for.
//!
//! An addition's damping is bounded by the sub-band's diagram modes that the lines resolve
//! (else the position's): a stray diagram pole on a line (ζ 0.0004) must not refuse a 1.5 %
//! mode. Where an addition frees such a stray pole and it runs out of the band, the
//! refinement is repeated with it held.

use super::lscf::{pole_damping, pole_freq_hz, pole_from, BandFrf};
use super::lsfd;
use num_complex::Complex64;
use std::f64::consts::TAU;

/// Half-width of a residual window, relative to its centre frequency (2 half-power
/// half-widths at 1.5 % damping).
pub(crate) const HALF_WIDTH: f64 = 0.03;
/// A window is misfit if its excess `z` exceeds this …
pub(crate) const Z_MIN: f64 = 5.0;
/// … and its excess `Σe² − m` exceeds this.
pub(crate) const EXCESS_MIN: f64 = 15.0;
/// A window is misfit as well where one channel alone has an excess `z` above this (and an
/// excess above [`EXCESS_MIN`]): a weak mode that stands out in one channel of several is
/// diluted in their sum (measured: documented draws, see `tests/identify_realistic.rs`).
pub(crate) const Z_CHANNEL_MIN: f64 = 6.0;
/// Smallest cost decrease (`Σe²`) for which a new pole is kept.
pub(crate) const MIN_GAIN: f64 = 25.0;
/// An added pole's damping is at most this multiple of the median damping of the
/// diagram's modes …
pub(crate) const ADDED_DAMPING_FACTOR: f64 = 2.5;
/// … but may always reach this …
pub(crate) const ADDED_DAMPING_MIN: f64 = 0.01;
/// … and this where the diagram gave no mode.
pub(crate) const ADDED_DAMPING_ALONE: f64 = 0.08;
/// Most proposals per sub-band.
const MAX_TRIES: usize = 5;

/// A window where the fit is not at the noise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Misfit {
    pub from_hz: f64,
    pub to_hz: f64,
    /// Excess `z`: over all channels, or of one channel alone where that is larger.
    pub z: f64,
    /// Frequency of the largest residual in the window \[Hz\].
    pub peak_hz: f64,
    /// `√(mean e²)` of the worst channel in the window, and that channel.
    pub worst: (usize, f64),
}

/// The lines of `frfs` within `(lo, hi)` \[Hz\].
pub(crate) fn restrict(frfs: &[BandFrf], lo: f64, hi: f64) -> Vec<BandFrf> {
    frfs.iter()
        .map(|f| {
            let (a, b) = (
                f.omega.partition_point(|&w| w < TAU * lo),
                f.omega.partition_point(|&w| w <= TAU * hi),
            );
            BandFrf {
                omega: f.omega[a..b].to_vec(),
                h: f.h[a..b].to_vec(),
                w: f.w[a..b].to_vec(),
                order: f.order,
            }
        })
        .collect()
}

/// Normalised squared residuals `e²` per channel and line (`frfs` weighted by `1/σ`).
pub(crate) fn residuals(frfs: &[BandFrf], poles: &[Complex64]) -> Option<Vec<Vec<f64>>> {
    let fit = lsfd::lsfd(frfs, poles)?;
    Some(
        frfs.iter()
            .enumerate()
            .map(|(o, f)| {
                let m = lsfd::synthesise(poles, &fit, o, f.order, &f.omega);
                f.h.iter()
                    .zip(&m)
                    .zip(&f.w)
                    .map(|((h, m), w)| (h - m).norm_sqr() * w * w)
                    .collect()
            })
            .collect(),
    )
}

/// The windows of `core` \[Hz\] where the residuals `e2` stand out, worst first, none
/// overlapping another or `exclude`.
pub(crate) fn misfits(
    frfs: &[BandFrf],
    e2: &[Vec<f64>],
    core: (f64, f64),
    exclude: &[(f64, f64)],
) -> Vec<Misfit> {
    // prefix sums per channel
    let pre: Vec<Vec<f64>> = e2
        .iter()
        .map(|e| {
            let mut p = vec![0.0];
            for v in e {
                p.push(p.last().unwrap() + v);
            }
            p
        })
        .collect();
    let freqs: Vec<Vec<f64>> = frfs
        .iter()
        .map(|f| f.omega.iter().map(|w| w / TAU).collect())
        .collect();
    let range = |o: usize, a: f64, b: f64| {
        let f = &freqs[o];
        (
            f.partition_point(|&x| x < a),
            f.partition_point(|&x| x <= b),
        )
    };
    let Some(grid) = freqs.first() else {
        return Vec::new();
    };
    let df = if grid.len() > 1 {
        (grid[grid.len() - 1] - grid[0]) / (grid.len() - 1) as f64
    } else {
        1.0
    };
    let mut cands: Vec<Misfit> = Vec::new();
    for &fc in grid
        .iter()
        .filter(|&&f| f >= core.0 && f <= core.1)
        .step_by(2)
    {
        let hw = (HALF_WIDTH * fc).max(4.0 * df);
        let (a, b) = (fc - hw, fc + hw);
        let (mut s, mut m) = (0.0, 0usize);
        let mut worst = (0, 0.0f64);
        let mut z_channel = f64::NEG_INFINITY;
        for (o, po) in pre.iter().enumerate() {
            let (i, j) = range(o, a, b);
            if j <= i {
                continue;
            }
            let (so, n) = (po[j] - po[i], (j - i) as f64);
            s += so;
            m += j - i;
            if so - n > EXCESS_MIN {
                z_channel = z_channel.max((so - n) / n.sqrt());
            }
            let r = (so / n).sqrt();
            if r > worst.1 {
                worst = (o, r);
            }
        }
        if m == 0 {
            continue;
        }
        let z_sum = (s - m as f64) / (m as f64).sqrt();
        let z = z_sum.max(z_channel);
        let misfit_sum = z_sum > Z_MIN && s - m as f64 > EXCESS_MIN;
        if misfit_sum || z_channel > Z_CHANNEL_MIN {
            // the line with the largest summed residual
            let (mut best, mut peak_hz) = (-1.0, fc);
            for o in 0..frfs.len() {
                let (i, j) = range(o, a, b);
                for k in i..j {
                    if e2[o][k] > best {
                        best = e2[o][k];
                        peak_hz = freqs[o][k];
                    }
                }
            }
            cands.push(Misfit {
                from_hz: a,
                to_hz: b,
                z,
                peak_hz,
                worst,
            });
        }
    }
    cands.sort_by(|a, b| b.z.total_cmp(&a.z));
    let mut out: Vec<Misfit> = Vec::new();
    for c in cands {
        let clear = |w: (f64, f64)| c.to_hz < w.0 || c.from_hz > w.1;
        if out.iter().all(|o| clear((o.from_hz, o.to_hz))) && exclude.iter().all(|&w| clear(w)) {
            out.push(c);
        }
    }
    out
}

/// The largest magnitude of a mode's own term `A/(iω − s) + Ā/(iω − s̄)` at the two lines of
/// `omega` \[rad/s\] nearest to its damped frequency: its peak as the lines show it (`|A|/σ`
/// for a mode resolved by the lines, less for one narrower than their spacing, and finite for
/// every mode).
pub(crate) fn line_peak(a: Complex64, s: Complex64, omega: &[f64]) -> f64 {
    line_peak_at(a, s, omega).0
}

/// [`line_peak`] and the index of the line where it is (0 for no lines).
pub(crate) fn line_peak_at(a: Complex64, s: Complex64, omega: &[f64]) -> (f64, usize) {
    if omega.is_empty() {
        return (0.0, 0);
    }
    let k = omega.partition_point(|&w| w < s.im);
    let term = |w: f64| {
        let x = Complex64::new(0.0, w);
        (a / (x - s) + a.conj() / (x - s.conj())).norm()
    };
    let lo = if k > 0 { term(omega[k - 1]) } else { 0.0 };
    let hi = if k < omega.len() { term(omega[k]) } else { 0.0 };
    if lo >= hi {
        (lo, k.saturating_sub(1))
    } else {
        (hi, k)
    }
}

/// The pole `s` is a mode of the band `(lo, hi)` \[Hz\]: its frequency within it, its
/// damping ratio in `(0, max_damping)`.
pub(crate) fn physical_in(s: Complex64, band: (f64, f64), max_damping: f64) -> bool {
    let (f, z) = (pole_freq_hz(s), pole_damping(s));
    f >= band.0 && f <= band.1 && z > 0.0 && z < max_damping
}

/// The pole `s` is resolved by lines `df_hz` apart: its half-power band `2ζf` spans at least
/// one line.
pub(crate) fn resolves(s: Complex64, df_hz: f64) -> bool {
    2.0 * pole_damping(s) * pole_freq_hz(s) >= df_hz
}

/// The line peak ([`line_peak`]) of every pole in every channel over the noise at the pole
/// (`noise_at(o, f_hz)`): per pole, per channel.
pub(crate) fn peaks_over_noise(
    frfs: &[BandFrf],
    poles: &[Complex64],
    noise_at: &dyn Fn(usize, f64) -> f64,
) -> Option<Vec<Vec<f64>>> {
    lsfd::lsfd(frfs, poles).map(|fit| patterns_of(&fit, frfs, poles, noise_at))
}

/// [`peaks_over_noise`] of an LSFD fit of `poles` to `frfs` already made.
fn patterns_of(
    fit: &lsfd::LsfdFit,
    frfs: &[BandFrf],
    poles: &[Complex64],
    noise_at: &dyn Fn(usize, f64) -> f64,
) -> Vec<Vec<f64>> {
    poles
        .iter()
        .enumerate()
        .map(|(r, s)| {
            (0..frfs.len())
                .map(|o| {
                    line_peak(fit.residues[o][r], *s, &frfs[o].omega)
                        / noise_at(o, pole_freq_hz(*s))
                })
                .collect()
        })
        .collect()
}

/// The modal assurance criterion of two poles' channel patterns (their peaks over the noise,
/// [`peaks_over_noise`]): 1 where they are parallel (one mode's pattern), 0 where they stand
/// in different channels (Allemang, "The modal assurance criterion – twenty years of use and
/// abuse", Sound & Vibration 2003, eq. 1, on real vectors).
pub(crate) fn pattern_mac(a: &[f64], b: &[f64]) -> f64 {
    let ab: f64 = a.iter().zip(b).map(|(x, y)| x * y).sum();
    let (aa, bb): (f64, f64) = (a.iter().map(|x| x * x).sum(), b.iter().map(|x| x * x).sum());
    if aa > 0.0 && bb > 0.0 {
        ab * ab / (aa * bb)
    } else {
        0.0
    }
}

/// Two poles' channel patterns ([`pattern_mac`]) are one if their MAC is at least this (the
/// usual threshold of "consistent" shapes, Allemang 2003).
pub(crate) const MAC_ONE: f64 = 0.9;
/// A pole weaker than this fraction of a neighbour within its half-power half-width, with
/// the neighbour's pattern, is the neighbour's shadow.
pub(crate) const SHADOW: f64 = 0.1;

/// Whether an added pole `new` (channel pattern `pk_new`, its peaks over the noise) is
/// another mode than `s` (`pk_s`):
/// - within half a line `df_hz`: never;
/// - within `far` (the clustering tolerance or a line): only with another channel pattern
///   (documented draw 4060: 47.63 Hz 505× the floor in one channel and 48.11 Hz 20× in
///   another, a line apart, are two modes);
/// - farther: unless it is a shadow, within the half-power half-width `ζf` of either, with
///   one pattern, and a tenth ([`SHADOW`]) as strong (documented draw 4058: a 1419.1 Hz
///   pole beside a 1408.6 Hz mode 497× the floor, where the noise model's relative part
///   leaves a misfit; two screw lateral modes 1.4 % apart of the README's synthetic data,
///   362.6 and 367.5 Hz with one pattern and of like strength, are two modes).
pub(crate) fn distinct_from(
    (s, pk_s): (Complex64, &[f64]),
    (new, pk_new): (Complex64, &[f64]),
    far: f64,
    df_hz: f64,
) -> bool {
    let (f_s, f_new) = (pole_freq_hz(s), pole_freq_hz(new));
    let gap = (f_s - f_new).abs();
    let alike = pattern_mac(pk_s, pk_new) >= MAC_ONE;
    if gap <= 0.5 * df_hz {
        return false;
    }
    if gap <= far {
        return !alike;
    }
    let half_width = (pole_damping(s) * f_s).max(pole_damping(new) * f_new);
    let peak = |p: &[f64]| p.iter().copied().fold(0.0, f64::max);
    let (a, b) = (peak(pk_s), peak(pk_new));
    let shadow = gap <= half_width && alike && a.min(b) < SHADOW * a.max(b);
    !shadow
}

/// The result of [`augment`].
pub(crate) struct Augmented {
    /// Final poles of the sub-band (refined if `refined`).
    pub poles: Vec<Complex64>,
    /// Which of them were added here.
    pub added: Vec<bool>,
    /// Which of them are not the sub-band's modes: the caller's guests (modes outside the
    /// sub-band) and the helpers above the data's band.
    pub guest: Vec<bool>,
    /// The poles were replaced by their variable-projection refinement.
    pub refined: bool,
    /// The refinement of the diagram's poles is a better result than they are: it left no
    /// misfit window in the core (noise-free data), or moved a pole more than
    /// ±[`HALF_WIDTH`] onto a mode the diagram had missed (documented draw 1039 of
    /// `tests/identify_realistic.rs`: a stray 107.4 Hz pole at ζ 0.0005 onto a 142.1 Hz mode
    /// 21× the floor); and it cut no pole's damping tenfold (poles run onto lines: the FRFs of
    /// a backlash in `tests/diagnose_levels.rs`). A mere gain of the cost is not enough: on
    /// the clean FRFs of `tests/diagnose_mac.rs` a 6 % gain bent a 748.6/766.6 Hz pair by
    /// 0.02 % and its residues by 8 %, where the diagram's values were right.
    pub refinement_is_result: bool,
}

/// What [`augment`] works within: the sub-band and the bounds of an addition.
pub(crate) struct Bounds<'a> {
    /// The sub-band `(lo, hi)` \[Hz\].
    pub band: (f64, f64),
    /// Its core \[Hz\], where misfits are looked for.
    pub core: (f64, f64),
    /// Largest damping ratio of a physical pole.
    pub max_damping: f64,
    /// The separation two modes need regardless of their patterns, at a frequency \[Hz\]
    /// ([`distinct_from`]'s `far`).
    pub min_sep: &'a dyn Fn(f64) -> f64,
    /// Least peak over the noise of an added mode in some channel.
    pub min_peak_over_noise: f64,
    /// The median damping ratio of the position's diagram modes that the lines resolve (0:
    /// none).
    pub zeta_typical: f64,
    /// For the sub-band at the data's top, the highest frequency a held helper pole above the
    /// band may have (None: no helpers).
    pub helpers_to: Option<f64>,
    /// The noise σ of channel `o` at a frequency \[Hz\].
    pub noise_at: &'a dyn Fn(usize, f64) -> f64,
}

/// Add poles to `poles` (the sub-band's LSCF modes) until the fit of `frfs` (weighted by
/// `1/σ`) is at the noise in the core of `bounds`, or nothing more can be added. `guests`:
/// modes known outside the band, held in the model (not the sub-band's modes).
pub(crate) fn augment(
    frfs: &[BandFrf],
    poles: &[Complex64],
    guests: &[Complex64],
    bounds: &Bounds<'_>,
) -> Augmented {
    let Bounds {
        band,
        core,
        max_damping,
        min_sep,
        min_peak_over_noise,
        zeta_typical,
        helpers_to,
        noise_at,
    } = *bounds;
    let in_band = |s: Complex64| physical_in(s, band, max_damping);
    // a pole above the data's band that stands for a mode beyond it (see `helpers_to`)
    let helper = |s: Complex64| {
        helpers_to.is_some_and(|top| {
            pole_freq_hz(s) > band.1 && physical_in(s, (band.1, top), max_damping)
        })
    };
    // the held poles (the caller's guests, the helpers) may lie outside the band; the others
    // in it
    let physical = |p: &[Complex64], held: &[bool]| {
        p.iter()
            .enumerate()
            .all(|(r, s)| held.get(r).copied().unwrap_or(false) || in_band(*s))
    };
    let omega_max = TAU * band.1 * 2.0;
    let df = frfs
        .iter()
        .filter(|f| f.omega.len() > 1)
        .map(|f| (f.omega[f.omega.len() - 1] - f.omega[0]) / TAU / (f.omega.len() - 1) as f64)
        .fold(0.0, f64::max);
    // the damping of the sub-band's own diagram modes that the lines resolve, else of the
    // position's, else of its own unresolved ones: one stray diagram pole on a line (ζ
    // 0.0004) otherwise capped every addition at ADDED_DAMPING_MIN (measured: null FRF draw
    // 1013 of the diagnosis trials, a 143.0/144.7 Hz pair at 1.5 % refused in 106-212 Hz, and
    // a spurious 159.8 Hz pole at 0.23 % taken); the beam's modes, all narrower than a line,
    // keep their own
    let zeta_added_max = if poles.is_empty() {
        ADDED_DAMPING_ALONE
    } else {
        let mut resolved: Vec<f64> = poles
            .iter()
            .filter(|s| resolves(**s, df))
            .map(|s| pole_damping(*s))
            .collect();
        let typical = if !resolved.is_empty() {
            super::noise::median(&mut resolved)
        } else if zeta_typical > 0.0 {
            zeta_typical
        } else {
            let mut z: Vec<f64> = poles.iter().map(|s| pole_damping(*s)).collect();
            super::noise::median(&mut z)
        };
        (ADDED_DAMPING_FACTOR * typical).max(ADDED_DAMPING_MIN)
    };
    let mut cur = poles.to_vec();
    cur.extend_from_slice(guests);
    let mut added = vec![false; cur.len()];
    // the guests (the caller's, then the helpers) are held: the sub-band's lines hardly see
    // them
    let mut guest: Vec<bool> = (0..cur.len()).map(|r| r >= poles.len()).collect();
    let fixed = |held: &[bool], n: usize| -> Vec<bool> {
        (0..n)
            .map(|r| held.get(r).copied().unwrap_or(false))
            .collect()
    };
    let mut refined = false;
    let mut refinement_is_result = false;
    let cost = |p: &[Complex64]| lsfd::lsfd(frfs, p).map(|f| f.cost);
    let Some(e2) = residuals(frfs, &cur) else {
        return Augmented {
            poles: cur,
            added,
            guest,
            refined,
            refinement_is_result,
        };
    };
    // a model with one pole more (the last) is kept if the new pole is physical, distinct,
    // resolved, narrow, moved from where it was proposed, lowers the cost by more than
    // MIN_GAIN below `c0` and stands above the noise: its cost, else None
    let acceptable =
        |p: &[Complex64], held: &[bool], proposed: Complex64, c0: f64| -> Option<f64> {
            let new = *p.last()?;
            let f_new = pole_freq_hz(new);
            // an added mode must be resolved by the lines (half-power band ≥ one line) and
            // not much wider than the modes of the diagram (a broad pole that soaks up a
            // misfit of the residual terms is no mode)
            let resolved = resolves(new, df);
            let narrow = pole_damping(new) <= zeta_added_max;
            // a pole still where it was proposed (on a line, at the start damping) was fitted
            // by its residue alone: no refinement found a pole there, and a residue at any
            // frequency lowers the cost of a misfit window (measured: null FRF draw 1022 of
            // the diagnosis trials, poles at 149.0 and 161.5 Hz with ζ 0.0050 beside a true
            // pair at 142.4/144.1 Hz, 4 % and 12 % off)
            let moved = (new - proposed).norm() > 1e-6 * proposed.norm();
            // a real mode elsewhere in the sub-band (missed by LSCF) is as welcome; the poles
            // stay in the band, but for a helper above the data's top (`helpers_to`): poles
            // outside every sub-band also soaked up the residual terms' misfit of noise-free
            // data, e.g. the 2-DOF accelerances of `tests/identify_uff.rs`, and then a spurious
            // mode came inside
            let n = p.len() - 1;
            let placed = physical(&p[..n], held) && (in_band(new) || helper(new));
            if !(placed && resolved && narrow && moved) {
                return None;
            }
            // one fit gives the cost and the channel patterns
            let fit = lsfd::lsfd(frfs, p)?;
            let pk = patterns_of(&fit, frfs, p, noise_at);
            let distinct =
                (0..n).all(|r| distinct_from((p[r], &pk[r]), (new, &pk[n]), min_sep(f_new), df));
            if !distinct {
                return None;
            }
            let c1 = fit.cost;
            let top = pk[n].iter().copied().fold(0.0, f64::max);
            (c0 - c1 > MIN_GAIN && top >= min_peak_over_noise).then_some(c1)
        };
    // a refinement of `trial` with `mask` held; where it runs poles other than the new one
    // (the last) out of the band, again with those held too: a stray diagram pole (on a line
    // at the sub-band's edge, ζ 0.0004) that the new pole frees runs off to 6 Hz, and the new
    // mode was refused as unphysical (measured: null FRF draw 1013 of the diagnosis trials,
    // a 144.1 Hz mode 11× the noise)
    let refine_holding_leavers = |trial: &[Complex64], mut mask: Vec<bool>| {
        let (p, _) = lsfd::refine_some(frfs, trial, &mask, omega_max, 30)?;
        let n = p.len();
        let leavers: Vec<usize> = (0..n - 1).filter(|&r| !mask[r] && !in_band(p[r])).collect();
        if leavers.is_empty() {
            return Some(p);
        }
        for r in leavers {
            mask[r] = true;
        }
        lsfd::refine_some(frfs, trial, &mask, omega_max, 30).map(|(p, _)| p)
    };
    let mut exclude: Vec<(f64, f64)> = Vec::new();
    let mut mis = misfits(frfs, &e2, core, &exclude);
    let mut tries = 0;
    let mut base_cost: Option<f64> = None;
    while let Some(w) = mis.first().copied() {
        if tries >= MAX_TRIES {
            break;
        }
        // the current poles at their best (so that a gain is the new pole's, not a
        // refinement's); the refinement may itself mend the misfit (a stray LSCF pole that
        // moves onto a mode the diagram missed), so the windows are looked at again after it
        if base_cost.is_none() {
            base_cost = cost(&cur);
            if !cur.is_empty() {
                if let Some((p, _)) =
                    lsfd::refine_some(frfs, &cur, &fixed(&guest, cur.len()), omega_max, 40)
                {
                    if physical(&p, &guest) && p.len() == cur.len() {
                        // a pole that left its window for another mode (beyond ±HALF_WIDTH)
                        let moved_on = cur.iter().zip(&p).any(|(a, b)| {
                            (pole_freq_hz(*b) / pole_freq_hz(*a) - 1.0).abs() > HALF_WIDTH
                        });
                        // a diagram pole whose damping the refinement cut tenfold ran onto a
                        // line (a residue's fit, not a mode's: a backlash's FRFs)
                        let collapsed = (0..poles.len())
                            .any(|r| pole_damping(p[r]) < 0.1 * pole_damping(cur[r]));
                        cur = p;
                        refined = true;
                        base_cost = cost(&cur);
                        let Some(e2) = residuals(frfs, &cur) else {
                            break;
                        };
                        mis = misfits(frfs, &e2, core, &exclude);
                        refinement_is_result = !collapsed && (moved_on || mis.is_empty());
                        continue;
                    }
                }
            }
        }
        tries += 1;
        let Some(c0) = base_cost else { break };
        // the start damping: the median of the model's poles, the held guests and helpers
        // included (modes of the same structure)
        let zeta0 = {
            let mut z: Vec<f64> = cur.iter().map(|s| pole_damping(*s)).collect();
            super::noise::median(&mut z).clamp(0.005, 0.05)
        };
        let zeta0 = if cur.is_empty() { 0.015 } else { zeta0 };
        // the new pole, first fitted on its window alone (with the poles there), so that it
        // does not run to the sub-band's largest misfit elsewhere
        let proposed = pole_from(w.peak_hz, zeta0);
        let mut start = proposed;
        let half = 0.5 * (w.to_hz - w.from_hz);
        let (wa, wb) = (w.from_hz - half, w.to_hz + half);
        let local_frfs = restrict(frfs, wa, wb);
        let mut local: Vec<Complex64> = cur
            .iter()
            .copied()
            .filter(|s| (wa..=wb).contains(&pole_freq_hz(*s)))
            .collect();
        local.push(start);
        if let Some((p, _)) = lsfd::refine(&local_frfs, &local, omega_max, 40) {
            let s = *p.last().unwrap();
            if (wa..=wb).contains(&pole_freq_hz(s))
                && pole_damping(s) > 0.0
                && pole_damping(s) < max_damping
            {
                start = s;
            }
        }
        let mut trial = cur.clone();
        trial.push(start);
        // the candidate model: every pole refined (the new one free to settle), else the new
        // one held at its window's fit while the others settle around it (where the misfit
        // of another window still dominates the cost, the free refinement runs the new pole
        // there; measured: documented draw 2021, 33.2 Hz found on its window, sent to
        // 36.1 Hz at ζ 0.66 by the tail of an 89.5 Hz mode the sub-band lacked yet)
        let mut held_new = fixed(&guest, trial.len());
        if let Some(h) = held_new.last_mut() {
            *h = true;
        }
        let mut best: Option<(Vec<Complex64>, f64)> = None;
        for mask in [fixed(&guest, trial.len()), held_new] {
            let Some(p) = refine_holding_leavers(&trial, mask) else {
                continue;
            };
            if let Some(c1) = acceptable(&p, &guest, proposed, c0) {
                if best.as_ref().is_none_or(|b| c1 < b.1) {
                    best = Some((p, c1));
                }
            }
        }
        if let Some((p, c1)) = best {
            // a helper above the band is held from now on and not the sub-band's mode
            let beyond = p.last().is_some_and(|s| !in_band(*s));
            cur = p;
            added.push(true);
            guest.push(beyond);
            refined = true;
            base_cost = Some(c1);
            // the model changed: windows refused before may now take a mode
            exclude.clear();
        } else {
            exclude.push((w.from_hz, w.to_hz));
        }
        let Some(e2) = residuals(frfs, &cur) else {
            break;
        };
        mis = misfits(frfs, &e2, core, &exclude);
    }
    Augmented {
        poles: cur,
        added,
        guest,
        refined,
        refinement_is_result,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A window where one channel of three stands out (an excess of 30 over its 17–18 values,
    /// `z` ≈ 7) is a misfit, though the sum over all channels is not (`z` ≤ 4.2 < [`Z_MIN`]).
    #[test]
    fn one_channel_alone_makes_a_window_misfit() {
        let omega: Vec<f64> = (0..201).map(|k| TAU * (100.0 + 0.5 * k as f64)).collect();
        let frf = BandFrf {
            omega: omega.clone(),
            h: vec![Complex64::new(0.0, 0.0); omega.len()],
            w: vec![1.0; omega.len()],
            order: 0,
        };
        let frfs = vec![frf.clone(), frf.clone(), frf];
        let mut e2 = vec![vec![1.0; omega.len()]; 3];
        for v in &mut e2[1][96..105] {
            *v = 1.0 + 30.0 / 9.0; // lines 148–152 Hz
        }
        let mis = misfits(&frfs, &e2, (110.0, 190.0), &[]);
        assert_eq!(mis.len(), 1, "{mis:?}");
        assert!((148.0..=152.0).contains(&mis[0].peak_hz));
        assert_eq!(mis[0].worst.0, 1);
        // the same excess spread over the three channels is no misfit (z ≤ 4.2 in the sum,
        // an excess of 10 in each)
        let mut spread = vec![vec![1.0; omega.len()]; 3];
        for e in &mut spread {
            for v in &mut e[96..105] {
                *v = 1.0 + 30.0 / 27.0;
            }
        }
        assert!(misfits(&frfs, &spread, (110.0, 190.0), &[]).is_empty());
    }

    #[test]
    fn the_pattern_mac_is_one_for_parallel_and_zero_for_disjoint_patterns() {
        assert!((pattern_mac(&[2.0, 4.0, 0.0], &[1.0, 2.0, 0.0]) - 1.0).abs() < 1e-12);
        assert_eq!(pattern_mac(&[1.0, 0.0, 0.0], &[0.0, 3.0, 0.0]), 0.0);
        // cos² of the angle between the vectors
        assert!((pattern_mac(&[1.0, 0.0], &[1.0, 1.0]) - 0.5).abs() < 1e-12);
        assert_eq!(pattern_mac(&[0.0, 0.0], &[1.0, 1.0]), 0.0);
    }

    /// Each branch of `distinct_from` at 0.5 Hz lines, 1.5 % damping.
    #[test]
    fn two_poles_are_two_modes_by_their_distance_and_pattern() {
        let (df, far) = (0.5, 0.5);
        let at = |f: f64| pole_from(f, 0.015);
        let (a, b) = ([500.0, 1.0, 0.0], [1.0, 20.0, 3.0]);
        // half a line: one, whatever the patterns
        assert!(!distinct_from((at(48.0), &a), (at(48.2), &b), far, df));
        // within a line: two only with different patterns (documented draw 4060)
        assert!(distinct_from((at(47.63), &a), (at(48.11), &b), far, df));
        assert!(!distinct_from((at(47.63), &a), (at(48.11), &a), far, df));
        // beyond it, within ζf = 21 Hz at 1409 Hz: a weak pole of the same pattern is a
        // shadow (documented draw 4058) …
        let weak = [3.7, 0.1, 1.0];
        let strong = [66.9, 2.9, 1.5];
        assert!(!distinct_from(
            (at(1408.9), &strong),
            (at(1419.1), &weak),
            far,
            df
        ));
        // … one of like strength is another mode (two screw lateral modes 1.4 % apart) …
        assert!(distinct_from(
            (at(362.6), &strong),
            (at(367.5), &strong),
            far,
            df
        ));
        // … and so is a weak one in other channels
        assert!(distinct_from(
            (at(1408.9), &strong),
            (at(1419.1), &[0.1, 5.0, 0.0]),
            far,
            df
        ));
        // beyond ζf, a shadow's pattern does not matter
        assert!(distinct_from(
            (at(1000.0), &strong),
            (at(1030.0), &weak),
            far,
            df
        ));
    }
}
