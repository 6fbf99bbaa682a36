//! Natural frequencies, damping ratios and mode shapes, with each mode's dominant motion.
//!
//! 1. Undamped real modes of `(K_s, M)` (`K_s` the symmetric part of `K`), mass-normalised:
//!    `q = Φ η`.
//! 2. Damped modes from the first-order form in modal coordinates,
//!    `ż = A z`, `A = [[0, I], [−ΦᵀKΦ, −ΦᵀCΦ]]`: exact for non-proportional damping and for the
//!    non-symmetric stiffness of a follower torque. Each complex eigenvalue `s` gives the
//!    natural frequency `|s|/2π` and damping ratio `−Re s/|s|` (the convention of ADAMS/Vibration
//!    and of paper 000, Eq. 5). Rigid-body (mechanism) modes, `|s|/2π < 0.5 Hz`, are not listed.
//! 3. The dominant motion of a mode is read from the kinetic-energy share of each body and
//!    direction of its physical shape `T Φ v`: see [`DIRECTIONS`].

use super::assembly::{LinearError, LinearSystem};
use crate::coords::DriveCoords;
use crate::linalg::generalized_symmetric_eigen;
use crate::screw::ScrewMesh;
use faer::linalg::solvers::{PartialPivLu, Solve};
use faer::{Mat, MatRef};
use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
use serde::Serialize;
use std::collections::BTreeMap;

/// Motion directions a mode's kinetic energy is summed over, each the sum of body parts:
///
/// | direction | parts |
/// |---|---|
/// | `axial` | screw axial, table x |
/// | `torsional` | motor rotation, screw torsion |
/// | `lateral-y` | screw lateral y, table y |
/// | `lateral-z` | screw lateral z, table z |
/// | `tilting` | screw bending rotations, table pitch |
/// | `yaw` | table yaw (about the vertical) |
/// | `rocking` | table roll (about the screw axis) |
///
/// The dominant motion ([`Mode::dominant`]) is the largest direction, with two readings of
/// the axial–torsional chain (the nut pushes the table on the screw axis, below its centre of
/// mass, so the table pitches with its axial motion):
///
/// * `axial-torsional`: the rotation (motor + screw torsion) and the axial chain (table x +
///   screw axial + table pitch) each hold at least a fifth of the kinetic energy and together
///   at least 60 % — the motor turning against the table's inertia through the lead, e.g. the
///   default drive's 271–308 Hz mode;
/// * `axial`: otherwise, when the axial chain is the largest group and table x + screw axial
///   alone hold at least a quarter (a table axial mode with its pitch, e.g. 486–556 Hz).
pub const DIRECTIONS: [&str; 7] = [
    "axial",
    "torsional",
    "lateral-y",
    "lateral-z",
    "tilting",
    "rocking",
    "yaw",
];

/// Every label [`Mode::dominant`] takes: the [`DIRECTIONS`] and `axial-torsional`.
pub const DOMINANT_LABELS: [&str; 8] = [
    "axial-torsional",
    "axial",
    "torsional",
    "lateral-y",
    "lateral-z",
    "tilting",
    "yaw",
    "rocking",
];

const PARTS: [(&str, usize); 12] = [
    ("motor.rotation", 1),
    ("screw.axial", 0),
    ("screw.torsion", 1),
    ("screw.lateral-y", 2),
    ("screw.lateral-z", 3),
    ("screw.tilting", 4),
    ("table.x", 0),
    ("table.y", 2),
    ("table.z", 3),
    ("table.roll", 5),
    ("table.pitch", 4),
    ("table.yaw", 6),
];

/// The dominant-motion label of a mode from its kinetic-energy shares per part (in the order of
/// `PARTS`), see [`DIRECTIONS`].
fn dominant_of(parts: &[f64; 12]) -> &'static str {
    let mut dirs = [0.0f64; 7];
    for (i, (_, d)) in PARTS.iter().enumerate() {
        dirs[*d] += parts[i];
    }
    let rotation = parts[0] + parts[2]; // motor.rotation, screw.torsion
    let axial = parts[1] + parts[6]; // screw.axial, table.x
    let chain = axial + parts[10]; // + table.pitch
    if rotation.min(chain) >= 0.2 && rotation + chain >= 0.6 {
        return "axial-torsional";
    }
    let (first, largest) = dirs.iter().enumerate().fold(
        (0, f64::NEG_INFINITY),
        |(k, a), (i, &v)| {
            if v > a {
                (i, v)
            } else {
                (k, a)
            }
        },
    );
    if chain >= largest && axial >= 0.25 {
        return "axial";
    }
    DIRECTIONS[first]
}

/// Sub-blocks of the screw mass matrix per motion type (axial, lateral y, lateral z, torsion,
/// bending rotations), for the energy shares.
#[derive(Debug)]
pub(crate) struct MassGroups {
    groups: Vec<(Vec<usize>, DMatrix<f64>)>,
}

pub(crate) fn mass_groups(mesh: &ScrewMesh, m_s: &DMatrix<f64>) -> MassGroups {
    let sets: [&[usize]; 5] = [&[0], &[3], &[1], &[2], &[4, 5]];
    let groups = sets
        .iter()
        .map(|locals| {
            let idx: Vec<usize> = (0..mesh.n_nodes())
                .flat_map(|n| locals.iter().map(move |&l| ScrewMesh::dof(n, l)))
                .collect();
            let sub = DMatrix::from_fn(idx.len(), idx.len(), |i, j| m_s[(idx[i], idx[j])]);
            (idx, sub)
        })
        .collect();
    MassGroups { groups }
}

/// One damped mode.
#[derive(Debug, Clone, Serialize)]
pub struct Mode {
    /// Natural frequency `|s|/2π` \[Hz\].
    pub freq_hz: f64,
    /// Damping ratio `−Re s / |s|` [-].
    pub damping_ratio: f64,
    /// Damped frequency `Im s / 2π` \[Hz\].
    pub damped_freq_hz: f64,
    /// Dominant motion, one of [`DOMINANT_LABELS`] (the rule: [`DIRECTIONS`]).
    pub dominant: String,
    /// Kinetic-energy share per direction (sums to 1).
    pub directions: BTreeMap<String, f64>,
    /// Kinetic-energy share per body part (`motor.rotation`, `screw.axial`, `table.x`, …).
    pub parts: BTreeMap<String, f64>,
    /// Complex shape in reduced coordinates (not serialised).
    #[serde(skip)]
    pub shape: DVector<Complex64>,
    /// Index of this mode's eigenvalue in the state-space solution.
    #[serde(skip)]
    pub(crate) index: usize,
}

/// The body parts of the axial–torsional chain (motor rotor, table along the axis, screw
/// axial motion and torsion), for [`Mode::share`].
pub const AXIAL_TORSIONAL_CHAIN: [&str; 4] =
    ["motor.rotation", "table.x", "screw.axial", "screw.torsion"];

impl Mode {
    /// The kinetic-energy share of the listed body parts (keys of [`Mode::parts`], e.g.
    /// [`AXIAL_TORSIONAL_CHAIN`]); unknown keys count zero.
    #[must_use]
    pub fn share(&self, parts: &[&str]) -> f64 {
        parts.iter().filter_map(|p| self.parts.get(*p)).sum()
    }
}

/// The modal model at one position: modes for listing, and the state-space eigen-decomposition
/// for FRFs.
#[derive(Debug, Clone)]
pub struct ModalAnalysis {
    /// Table position \[m\].
    pub x_t: f64,
    /// Damped modes with `0.5 Hz ≤ |s|/2π ≤ max_hz`, ascending frequency, one per conjugate
    /// pair (overdamped, real eigenvalues are not listed).
    pub modes: Vec<Mode>,
    /// Undamped natural frequencies of all reduced coordinates \[Hz\] (rigid modes ≈ 0).
    pub undamped_hz: Vec<f64>,
    /// Real mass-normalised modes (columns), reduced coordinates.
    pub(crate) phi: DMatrix<f64>,
    /// State-space eigenvalues.
    pub(crate) s: Vec<Complex64>,
    /// Right eigenvectors (2n × 2n, unit columns) of the balanced form, state `[Ω η; η̇]`.
    pub(crate) v: DMatrix<Complex64>,
    /// The balancing `Ω = diag(d)`.
    pub(crate) d: Vec<f64>,
    /// LU factors of `V`, or None if `V` is ill-conditioned (then FRFs are solved directly).
    pub(crate) lu: Option<PartialPivLu<Complex64>>,
    /// Modal stiffness and damping, `ΦᵀKΦ`, `ΦᵀCΦ`.
    pub(crate) k_eta: DMatrix<f64>,
    pub(crate) c_eta: DMatrix<f64>,
}

impl ModalAnalysis {
    /// Whether FRFs use partial fractions (`true`) or fall back to a direct solve per line
    /// (`false`: the state-space eigenvectors are too ill-conditioned to invert).
    #[must_use]
    pub fn has_partial_fractions(&self) -> bool {
        self.lu.is_some()
    }
}

fn to_faer(a: &DMatrix<f64>) -> Mat<f64> {
    MatRef::from_column_major_slice(a.as_slice(), a.nrows(), a.ncols()).to_owned()
}

impl LinearSystem {
    /// Undamped natural frequencies \[Hz\] of `(K_c, M)` (`K_c` the conservative stiffness),
    /// ascending, rigid-body modes included (≈ 0). Cheaper than [`LinearSystem::modes`].
    pub fn undamped_hz(&self) -> Result<Vec<f64>, LinearError> {
        let shift = (2.0 * std::f64::consts::PI).powi(2);
        let re =
            generalized_symmetric_eigen(&self.k_conservative, &self.m, shift).map_err(|e| {
                LinearError::Eigen {
                    x_t: self.x_t,
                    message: e.to_string(),
                }
            })?;
        Ok((0..self.n_coords()).map(|i| re.freq_hz(i)).collect())
    }

    /// All modes at this position.
    pub fn modes(&self) -> Result<ModalAnalysis, LinearError> {
        self.modes_below(f64::INFINITY)
    }

    /// Modes at this position; only those below `max_hz` are listed (and classified), but the
    /// FRFs of the returned analysis use every mode.
    pub fn modes_below(&self, max_hz: f64) -> Result<ModalAnalysis, LinearError> {
        let err = |message: String| LinearError::Eigen {
            x_t: self.x_t,
            message,
        };
        let n = self.n_coords();
        // basis: real modes of the conservative part; shift (2π·1 Hz)² for the drive's
        // rigid-body (mechanism) mode
        let shift = (2.0 * std::f64::consts::PI).powi(2);
        let re = generalized_symmetric_eigen(&self.k_conservative, &self.m, shift)
            .map_err(|e| err(e.to_string()))?;
        let undamped_hz: Vec<f64> = (0..n).map(|i| re.freq_hz(i)).collect();
        let phi = re.eigenvectors;
        let mut k_eta = phi.transpose() * &self.k * &phi;
        // rigid-body (mechanism) modes: K φ = 0 exactly in theory; clear the round-off
        // (|λ| ~ ε·λ_max) so a damped rigid mode gives s = 0 and s = −c exactly rather than a
        // nearly defective pair
        let lmax = re.eigenvalues.amax();
        for i in 0..n {
            if re.eigenvalues[i].abs() < 1e-12 * lmax {
                k_eta.column_mut(i).fill(0.0);
            }
        }
        let c_eta = phi.transpose() * &self.c * &phi;
        // balanced first-order form, state z = [Ω η; η̇] with Ω = diag(ω_k) (1 rad/s for
        // rigid modes): A = [[0, Ω], [−K_η Ω⁻¹, −C_η]]. Each mode's state vector then has
        // parts of the same size, which keeps the eigenvector matrix well conditioned.
        let d: Vec<f64> = (0..n)
            .map(|i| {
                let l = re.eigenvalues[i];
                if l.abs() < 1e-12 * lmax {
                    1.0
                } else {
                    l.abs().sqrt()
                }
            })
            .collect();
        let mut a = DMatrix::zeros(2 * n, 2 * n);
        for i in 0..n {
            a[(i, n + i)] = d[i];
            for j in 0..n {
                a[(n + i, j)] = -k_eta[(i, j)] / d[j];
                a[(n + i, n + j)] = -c_eta[(i, j)];
            }
        }
        faer::set_global_parallelism(faer::Par::Seq);
        let ev = to_faer(&a)
            .eigen()
            .map_err(|e| err(format!("state-space eigen-solver: {e:?}")))?;
        let sd = ev.S().column_vector();
        let u = ev.U();
        let s: Vec<Complex64> = (0..2 * n).map(|i| sd[i]).collect();
        let mut v = DMatrix::from_fn(2 * n, 2 * n, |i, j| u[(i, j)]);
        for mut col in v.column_iter_mut() {
            let norm = col.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
            if norm > 0.0 {
                col /= Complex64::new(norm, 0.0);
            }
        }
        let lu = factor_checked(&v);
        let mut modes = Vec::new();
        for (j, sj) in s.iter().enumerate() {
            let wn = sj.norm();
            let f = wn / (2.0 * std::f64::consts::PI);
            if sj.im <= 0.0 || f < 0.5 || f > max_hz {
                continue;
            }
            let eta_re = DVector::from_fn(n, |i, _| v[(i, j)].re / d[i]);
            let eta_im = DVector::from_fn(n, |i, _| v[(i, j)].im / d[i]);
            let (sr, si) = (&phi * eta_re, &phi * eta_im);
            let shape = DVector::from_fn(n, |i, _| Complex64::new(sr[i], si[i]));
            let (parts, directions, dominant) = self.classify(&shape);
            modes.push(Mode {
                freq_hz: wn / (2.0 * std::f64::consts::PI),
                damping_ratio: -sj.re / wn,
                damped_freq_hz: sj.im / (2.0 * std::f64::consts::PI),
                dominant,
                directions,
                parts,
                shape,
                index: j,
            });
        }
        modes.sort_by(|a, b| a.freq_hz.total_cmp(&b.freq_hz));
        Ok(ModalAnalysis {
            x_t: self.x_t,
            modes,
            undamped_hz,
            phi,
            s,
            v,
            d,
            lu,
            k_eta,
            c_eta,
        })
    }

    /// Kinetic-energy shares of a (complex) reduced shape.
    fn classify(
        &self,
        shape: &DVector<Complex64>,
    ) -> (BTreeMap<String, f64>, BTreeMap<String, f64>, String) {
        let c: &DriveCoords = &self.coords;
        let pr = &self.t * shape.map(|z| z.re);
        let pi = &self.t * shape.map(|z| z.im);
        let phys = DVector::from_fn(pr.len(), |i, _| Complex64::new(pr[i], pi[i]));
        let mut e = [0.0f64; 12];
        e[0] = self.motor_inertia * phys[c.motor()].norm_sqr();
        let s0 = c.screw_start();
        for (g, (idx, sub)) in self.groups.groups.iter().enumerate() {
            let x = DVector::from_fn(idx.len(), |i, _| phys[s0 + idx[i]]);
            let re = x.map(|z| z.re);
            let im = x.map(|z| z.im);
            e[1 + g] = (re.transpose() * sub * &re)[0] + (im.transpose() * sub * &im)[0];
        }
        // screw groups are axial, torsion, lateral-y, lateral-z, tilting → parts 1..=5
        let tm = &self.table_mass;
        let tab = [0usize, 1, 2, 3, 4, 5];
        let order = [6usize, 7, 8, 9, 10, 11]; // table.x y z roll pitch yaw
        for (k, &l) in tab.iter().enumerate() {
            e[order[k]] = tm[(l, l)] * phys[c.table(l)].norm_sqr();
        }
        let total: f64 = e.iter().sum::<f64>().max(1e-300);
        let mut parts = BTreeMap::new();
        let mut shares = [0.0f64; 12];
        let mut dirs = [0.0f64; 7];
        for (i, (name, d)) in PARTS.iter().enumerate() {
            shares[i] = e[i] / total;
            parts.insert((*name).to_string(), shares[i]);
            dirs[*d] += shares[i];
        }
        let mut directions = BTreeMap::new();
        for (i, d) in DIRECTIONS.iter().enumerate() {
            directions.insert((*d).to_string(), dirs[i]);
        }
        let dominant = dominant_of(&shares).to_string();
        (parts, directions, dominant)
    }
}

/// The LU factors of `V`, if `V` is well enough conditioned for a partial-fraction FRF: a
/// solve `V y = V x` on a fixed test vector must give back `x` to 1e-8 (forward error, so
/// near-singular `V` is caught).
fn factor_checked(v: &DMatrix<Complex64>) -> Option<PartialPivLu<Complex64>> {
    let n = v.nrows();
    let f = Mat::<Complex64>::from_fn(n, n, |i, j| v[(i, j)]);
    let lu = f.partial_piv_lu();
    let x = DVector::from_fn(n, |i, _| {
        Complex64::new(1.0 + (i as f64 * 0.37).sin(), (i as f64 * 0.61).cos())
    });
    let vx = v * &x;
    let y = lu.solve(Mat::<Complex64>::from_fn(n, 1, |i, _| vx[i]));
    let scale = x.iter().map(|z| z.norm()).fold(0.0, f64::max);
    let resid = (0..n)
        .map(|i| (y[(i, 0)] - x[i]).norm())
        .fold(0.0, f64::max);
    (resid.is_finite() && resid < 1e-8 * scale).then_some(lu)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shares(named: &[(&str, f64)]) -> [f64; 12] {
        let mut s = [0.0; 12];
        for (n, v) in named {
            s[PARTS.iter().position(|(p, _)| p == n).unwrap()] = *v;
        }
        s
    }

    /// The default drive's modes as `feeddrive modes` lists them (shares in %, rounded).
    #[test]
    fn labels_name_the_physics_of_the_default_drive() {
        let cases: [(&[(&str, f64)], &str); 8] = [
            // 307.5 Hz at 50 mm: the table pitches with the motor's rotation
            (
                &[
                    ("table.pitch", 0.64),
                    ("motor.rotation", 0.24),
                    ("screw.torsion", 0.08),
                ],
                "axial-torsional",
            ),
            // 271.3 Hz at 350 mm
            (
                &[
                    ("motor.rotation", 0.38),
                    ("table.pitch", 0.37),
                    ("table.x", 0.14),
                    ("screw.torsion", 0.08),
                ],
                "axial-torsional",
            ),
            // 508.3 Hz at 200 mm: table axial with its pitch
            (&[("table.pitch", 0.50), ("table.x", 0.43)], "axial"),
            // 1027.5 Hz at 350 mm: the rotor on the coupling against the screw
            (
                &[
                    ("screw.torsion", 0.65),
                    ("motor.rotation", 0.20),
                    ("screw.axial", 0.14),
                ],
                "torsional",
            ),
            (&[("table.yaw", 0.99)], "yaw"),
            (&[("table.roll", 0.54), ("table.y", 0.21)], "rocking"),
            (
                &[("screw.lateral-z", 0.9), ("screw.lateral-y", 0.1)],
                "lateral-z",
            ),
            (&[("screw.tilting", 0.7), ("table.pitch", 0.2)], "tilting"),
        ];
        for (named, label) in cases {
            assert_eq!(dominant_of(&shares(named)), label, "{named:?}");
        }
    }
}
