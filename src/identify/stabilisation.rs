//! The stabilisation diagram: LSCF poles at increasing model orders, checked for stability
//! against the previous order, and clustered into modes.
//!
//! A pole is **physical** if `0 < ζ < ζ_max` and its natural frequency lies in the band. A
//! physical pole at order `n` is **stable** if the previous order has a physical pole within
//! `freq_tol` (relative) in frequency and `damping_tol` (relative) in damping. Physical modes
//! keep their place as the order grows, while poles that only fit noise wander or come out
//! unstable (negative damping: a property of the LSCF estimator noted by Guillaume et al.
//! 2003 and Peeters et al. 2004, which is why its diagrams are clear).
//!
//! **Clustering.** Starting from the highest order, each stable pole not yet taken seeds a
//! cluster that collects, at every other order, the nearest stable pole within
//! `cluster_tol` in frequency (each pole joins at most one cluster). A cluster with at least
//! `min_stable` members is a mode; its estimate is the median of its members' frequencies
//! and damping ratios.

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
    /// Stable in frequency, not in damping.
    StableFrequency,
    /// Stable in frequency and damping.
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
}

/// Tolerances of the stabilisation check and the clustering.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct StabilityRules {
    pub freq_tol: f64,
    pub damping_tol: f64,
    pub max_damping: f64,
    pub cluster_tol: f64,
    pub min_stable: usize,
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
    let mut prev: Vec<(f64, f64)> = Vec::new();
    for &n in orders {
        let s: Vec<Complex64> = lscf.poles(n)?;
        let phys: Vec<(f64, f64)> = s
            .iter()
            .map(|&p| (pole_freq_hz(p), pole_damping(p)))
            .filter(|&(f, z)| z > 0.0 && z < rules.max_damping && f >= band.0 && f <= band.1)
            .collect();
        for &(f, z) in &phys {
            let near = prev
                .iter()
                .filter(|(fp, _)| ((f - fp) / fp).abs() < rules.freq_tol)
                .min_by(|a, b| (a.0 - f).abs().total_cmp(&(b.0 - f).abs()));
            let status = match near {
                None => PoleStatus::New,
                Some(&(_, zp)) if ((z - zp) / zp).abs() < rules.damping_tol => PoleStatus::Stable,
                Some(_) => PoleStatus::StableFrequency,
            };
            poles.push(DiagramPole {
                order: n,
                freq_hz: f,
                damping_ratio: z,
                status,
            });
        }
        prev = phys;
    }
    Ok(StabilisationDiagram {
        from_hz: band.0,
        to_hz: band.1,
        orders: orders.to_vec(),
        poles,
    })
}

/// Cluster the stable poles of `d` into modes, ascending in frequency.
pub(crate) fn cluster(d: &StabilisationDiagram, rules: &StabilityRules) -> Vec<Cluster> {
    let stable: Vec<&DiagramPole> = d
        .poles
        .iter()
        .filter(|p| p.status == PoleStatus::Stable)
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
            let mut f: Vec<f64> = members.iter().map(|&i| stable[i].freq_hz).collect();
            let mut z: Vec<f64> = members.iter().map(|&i| stable[i].damping_ratio).collect();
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
        }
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
        };
        let rules = StabilityRules {
            freq_tol: 0.01,
            damping_tol: 0.05,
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
