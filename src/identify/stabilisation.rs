//! The stabilisation diagram: LSCF poles at increasing model orders, checked for stability
//! against the previous order, and clustered into modes.
//!
//! A pole is **physical** if `0 < ζ < ζ_max` and its natural frequency lies in the band. A
//! physical pole at order `n` is compared with the nearest physical pole of the previous order
//! (the PolyMAX criteria, Peeters et al. 2004 §3):
//!
//! * frequency within `freq_tol` (relative), else **new**;
//! * damping within `damping_tol` (relative);
//! * shape vector ([`Lscf::poles_and_shapes`]) with MAC ≥ `min_mac`.
//!
//! It is **stable** (`s`) when all three hold, **vector-stable** (`v`) when frequency and shape
//! hold but the damping moved more. With one channel there is no shape to compare, and a pole
//! is judged on frequency and damping.
//!
//! Modes are made of `s` poles, and of `v` poles narrower than a third of the line spacing
//! (`2ζf < 0.3 Δf`). The data do not resolve the damping of such a pole: it drifts by tens of
//! percent between orders while frequency and shape stay put (the measured free–free beam of
//! `tests/data/uff`, ζ ≈ 0.02 % at 1 Hz lines). Elsewhere `v` poles stay out. On the realistic
//! draws of `realistic.rs` (50 seeds), letting every `v` pole in found 94.4 % of the modes
//! ≥ 4× the floor, `s` poles only 96.3 %, this rule 96.1 %.
//!
//! Physical modes keep their place and shape as the order grows, while poles that only fit
//! noise wander, change shape or come out unstable (negative damping: a property of the LSCF
//! estimator noted by Guillaume et al. 2003 and Peeters et al. 2004, which is why its diagrams
//! are clear).
//!
//! **Clustering.** Starting from the highest order, each such pole not yet taken seeds a
//! cluster that collects, at every other order, the nearest stable pole within
//! `cluster_tol` in frequency (each pole joins at most one cluster). A cluster with at least
//! `min_stable` members is a mode; its estimate is the median of its members' frequencies
//! and damping ratios (of its `s` members where it has a few).

use super::lscf::{pole_damping, pole_freq_hz, Lscf};
use super::IdentifyError;
use num_complex::Complex64;
use serde::Serialize;

/// How a pole of the diagram compares with the previous order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum PoleStatus {
    /// Physical, but not stable in frequency.
    New,
    /// Stable in frequency only (the literature's `f`).
    StableFrequency,
    /// Stable in frequency and damping, not in shape (`d`).
    StableDamping,
    /// Stable in frequency and shape, not in damping (`v`).
    StableVector,
    /// Stable in frequency, damping and shape (`s`); for a pole narrower than the line
    /// spacing, in frequency and shape.
    Stable,
}

/// One physical pole of the stabilisation diagram.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DiagramPole {
    /// Model order.
    pub order: usize,
    /// Natural frequency \[Hz\].
    pub freq_hz: f64,
    /// Damping ratio [-].
    pub damping_ratio: f64,
    /// Stability against the previous order.
    pub status: PoleStatus,
    /// MAC of its shape vector with the previous order's nearest pole (0 for a new pole; not
    /// a number where it says nothing: one channel, or a shape the numerators could not give).
    pub mac: f64,
}

/// The stabilisation diagram of one band.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StabilisationDiagram {
    /// Band start \[Hz\].
    pub from_hz: f64,
    /// Band end \[Hz\].
    pub to_hz: f64,
    /// Orders computed, ascending.
    pub orders: Vec<usize>,
    /// Physical poles of every order.
    pub poles: Vec<DiagramPole>,
    /// The tolerances the statuses were judged by.
    pub tolerances: Tolerances,
}

/// The stability tolerances of a diagram (see the module doc).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Tolerances {
    /// Relative frequency change between orders.
    pub freq_tol: f64,
    /// Relative damping change between orders.
    pub damping_tol: f64,
    /// Least MAC of the shape vectors between orders.
    pub min_mac: f64,
}

/// Tolerances of the stabilisation check and the clustering.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct StabilityRules {
    pub freq_tol: f64,
    pub damping_tol: f64,
    /// Least MAC of the shape vectors between orders.
    pub min_mac: f64,
    /// Line spacing of the data \[Hz\]: a pole narrower than it (`2ζf` below it) has a
    /// damping the data do not resolve, and joins a mode when vector-stable.
    pub line_spacing_hz: f64,
    pub max_damping: f64,
    pub cluster_tol: f64,
    pub min_stable: usize,
}

impl StabilityRules {
    /// The tolerances a diagram records.
    pub fn tolerances(&self) -> Tolerances {
        Tolerances {
            freq_tol: self.freq_tol,
            damping_tol: self.damping_tol,
            min_mac: self.min_mac,
        }
    }
}

/// A cluster of stable poles: one mode.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Cluster {
    pub freq_hz: f64,
    pub damping_ratio: f64,
    /// Number of stable poles in the cluster.
    pub count: usize,
}

/// Compute the diagram for orders `orders` (ascending) of `lscf`.
pub(crate) fn diagram(
    lscf: &Lscf,
    orders: &[usize],
    band: (f64, f64),
    rules: &StabilityRules,
) -> Result<StabilisationDiagram, IdentifyError> {
    let mut poles = Vec::new();
    let mut prev: Vec<(f64, f64, Vec<Complex64>)> = Vec::new();
    for &n in orders {
        let phys: Vec<(f64, f64, Vec<Complex64>)> = lscf
            .poles_and_shapes(n)?
            .into_iter()
            .map(|(p, v)| (pole_freq_hz(p), pole_damping(p), v))
            .filter(|(f, z, _)| *z > 0.0 && *z < rules.max_damping && *f >= band.0 && *f <= band.1)
            .collect();
        for (f, z, v) in &phys {
            let (status, mac) = status(rules, (*f, *z, v), &prev);
            poles.push(DiagramPole {
                order: n,
                freq_hz: *f,
                damping_ratio: *z,
                status,
                mac,
            });
        }
        prev = phys;
    }
    Ok(StabilisationDiagram {
        from_hz: band.0,
        to_hz: band.1,
        orders: orders.to_vec(),
        poles,
        tolerances: rules.tolerances(),
    })
}

/// The status of a pole `(f, ζ, shape)` against the physical poles `prev` of the previous
/// order, and the MAC with the nearest of them.
fn status(
    rules: &StabilityRules,
    (f, z, v): (f64, f64, &[Complex64]),
    prev: &[(f64, f64, Vec<Complex64>)],
) -> (PoleStatus, f64) {
    let near = prev
        .iter()
        .filter(|(fp, _, _)| ((f - fp) / fp).abs() < rules.freq_tol)
        .min_by(|a, b| (a.0 - f).abs().total_cmp(&(b.0 - f).abs()));
    let Some((_, zp, vp)) = near else {
        return (PoleStatus::New, 0.0);
    };
    let damping = ((z - zp) / zp).abs() < rules.damping_tol;
    // a shape that the numerators could not give (zero: a singular triangle at a high order)
    // is no evidence for or against the pole: judged on frequency and damping alone
    let known = |x: &[Complex64]| x.iter().any(|c| c.norm_sqr() > 0.0);
    // with one channel every shape is the same (MAC 1): no evidence, so no `v` status
    let mac = if v.len() < 2 || !(known(v) && known(vp)) {
        f64::NAN
    } else {
        super::mac(v, vp)
    };
    (classify(damping, mac, rules.min_mac), mac)
}

/// The class of a pole stable in frequency: `damping` whether its damping is stable, `mac`
/// the MAC of its shape with the previous order's (not a number: no shape to compare, judged
/// on damping alone), `min_mac` the least MAC of a stable shape. Shared by the selection and
/// the diagram's markers, which differ in their tolerances only.
pub(crate) fn classify(damping: bool, mac: f64, min_mac: f64) -> PoleStatus {
    if mac.is_nan() {
        return if damping {
            PoleStatus::Stable
        } else {
            PoleStatus::StableFrequency
        };
    }
    match (damping, mac >= min_mac) {
        (true, true) => PoleStatus::Stable,
        (false, true) => PoleStatus::StableVector,
        (true, false) => PoleStatus::StableDamping,
        (false, false) => PoleStatus::StableFrequency,
    }
}

/// A vector-stable pole joins a mode when its half-power bandwidth `2ζf` is below this
/// fraction of the line spacing (its damping not resolved by the data). Measured on 50
/// realistic draws (modes ≥ 4× the floor found): fraction 0 (no `v` pole) 96.3 %, 0.3 96.1 %,
/// 0.5 95.9 %, 1 95.3 %; the beam's narrowest-resolved mode (958 Hz) is at 0.25.
const UNRESOLVED: f64 = 0.3;

/// A mode's frequency and damping are the medians of its fully stable (`s`) poles when it has
/// at least this many, else of all its poles: vector-stable poles carry the drifting damping
/// (on two modes 2 % apart, `tests/identify_lscf.rs`, the median of all gave 3.8 % damping
/// error, of the `s` poles 3.2 %).
const MIN_FULLY_STABLE: usize = 3;

/// Cluster the stable poles of `d` into modes, ascending in frequency.
pub(crate) fn cluster(d: &StabilisationDiagram, rules: &StabilityRules) -> Vec<Cluster> {
    let stable: Vec<&DiagramPole> = d
        .poles
        .iter()
        .filter(|p| {
            p.status == PoleStatus::Stable
                || (p.status == PoleStatus::StableVector
                    && 2.0 * p.damping_ratio * p.freq_hz < UNRESOLVED * rules.line_spacing_hz)
        })
        .collect();
    let mut taken = vec![false; stable.len()];
    let mut order_desc: Vec<usize> = (0..stable.len()).collect();
    order_desc.sort_by(|&a, &b| {
        stable[b]
            .order
            .cmp(&stable[a].order)
            .then(stable[a].freq_hz.total_cmp(&stable[b].freq_hz))
    });
    let mut out = Vec::new();
    for &seed in &order_desc {
        if taken[seed] {
            continue;
        }
        let f0 = stable[seed].freq_hz;
        taken[seed] = true;
        let mut members = vec![seed];
        for &n in &d.orders {
            if n == stable[seed].order {
                continue;
            }
            let best = (0..stable.len())
                .filter(|&i| !taken[i] && stable[i].order == n)
                .filter(|&i| ((stable[i].freq_hz - f0) / f0).abs() < rules.cluster_tol)
                .min_by(|&a, &b| {
                    (stable[a].freq_hz - f0)
                        .abs()
                        .total_cmp(&(stable[b].freq_hz - f0).abs())
                });
            if let Some(i) = best {
                taken[i] = true;
                members.push(i);
            }
        }
        if members.len() >= rules.min_stable {
            // the estimate from the fully stable members where there are a few, else all
            let full: Vec<usize> = members
                .iter()
                .copied()
                .filter(|&i| stable[i].status == PoleStatus::Stable)
                .collect();
            let est = if full.len() >= MIN_FULLY_STABLE {
                &full
            } else {
                &members
            };
            let mut f: Vec<f64> = est.iter().map(|&i| stable[i].freq_hz).collect();
            let mut z: Vec<f64> = est.iter().map(|&i| stable[i].damping_ratio).collect();
            out.push(Cluster {
                freq_hz: super::noise::median(&mut f),
                damping_ratio: super::noise::median(&mut z),
                count: members.len(),
            });
        }
    }
    out.sort_by(|a, b| a.freq_hz.total_cmp(&b.freq_hz));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(order: usize, f: f64, z: f64) -> DiagramPole {
        DiagramPole {
            order,
            freq_hz: f,
            damping_ratio: z,
            status: PoleStatus::Stable,
            mac: 1.0,
        }
    }

    /// The four stability classes of the literature (Peeters et al. 2004): frequency within
    /// 0.5 % decides "new"; then damping within 5 % and MAC ≥ 0.98 give s / v / d / f.
    #[test]
    fn status_by_frequency_damping_and_shape() {
        let rules = StabilityRules {
            freq_tol: 0.005,
            damping_tol: 0.05,
            min_mac: 0.98,
            line_spacing_hz: 0.25,
            max_damping: 0.2,
            cluster_tol: 0.005,
            min_stable: 3,
        };
        let c = |re: f64, im: f64| Complex64::new(re, im);
        let shape = vec![c(1.0, 0.0), c(0.5, 0.0)];
        let prev = vec![(100.0, 0.01, shape.clone())];
        let turned = vec![c(0.5, 0.0), c(-1.0, 0.0)]; // orthogonal: MAC 0
        let cases = [
            ((100.2, 0.0102, shape.clone()), PoleStatus::Stable),
            ((100.2, 0.0102, turned.clone()), PoleStatus::StableDamping),
            ((100.2, 0.013, shape.clone()), PoleStatus::StableVector),
            ((100.2, 0.013, turned.clone()), PoleStatus::StableFrequency),
            ((100.6, 0.01, shape.clone()), PoleStatus::New),
        ];
        for ((f, z, v), want) in cases {
            let (got, mac) = status(&rules, (f, z, &v), &prev);
            assert_eq!(got, want, "{f} {z} {v:?} (MAC {mac})");
        }
        // the same shape times any complex factor is the same shape
        let scaled: Vec<Complex64> = shape.iter().map(|x| x * c(-0.3, 2.0)).collect();
        let (got, mac) = status(&rules, (100.2, 0.0102, &scaled), &prev);
        assert_eq!(got, PoleStatus::Stable);
        assert!((mac - 1.0).abs() < 1e-12);
    }

    #[test]
    fn clusters_two_close_modes_and_drops_a_stray_pole() {
        let mut poles = Vec::new();
        for n in 4..12 {
            poles.push(p(n, 100.0 + 0.01 * n as f64, 0.01));
            poles.push(p(n, 102.0 - 0.01 * n as f64, 0.02));
        }
        poles.push(p(11, 150.0, 0.05));
        let d = StabilisationDiagram {
            from_hz: 50.0,
            to_hz: 200.0,
            orders: (4..12).collect(),
            poles,
            tolerances: Tolerances {
                freq_tol: 0.01,
                damping_tol: 0.05,
                min_mac: 0.98,
            },
        };
        let rules = StabilityRules {
            freq_tol: 0.01,
            damping_tol: 0.05,
            min_mac: 0.98,
            line_spacing_hz: 0.25,
            max_damping: 0.2,
            cluster_tol: 0.005,
            min_stable: 4,
        };
        let c = cluster(&d, &rules);
        assert_eq!(c.len(), 2, "{c:?}");
        assert_eq!(c[0].count, 8);
        assert!((c[0].freq_hz - 100.075).abs() < 1e-9);
        assert!((c[1].damping_ratio - 0.02).abs() < 1e-15);
    }
}
