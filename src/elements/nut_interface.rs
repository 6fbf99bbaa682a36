//! Screw–nut interface: ball-by-ball contact springs (paper 000 §3.3, after Okwudire & Altintas,
//! J. Mech. Des. 131 (2009) 071002).
//!
//! Each contact point `i` sits on the ball circle (radius `R`) at screw angle `φ_i` and axial
//! position `x_i = x_t + a_s − p·φ_i` (`p = lead/2π`, `a_s` the ball set's offset), i.e. on the
//! helix. With `e_r = (0, cos φ, sin φ)`, `e_t = (0, −sin φ, cos φ)` and the helix angle
//! `tan α = p / R`, the unit vector normal to the helix in the thread surface is
//! `b = cos α e_x + sin α e_t`, and the contact normal of a ball on flank `s = ±1` with contact
//! angle `β` (measured from the radial direction) is
//!
//! ```text
//! n_i = s·sin β · b + cos β · e_r.
//! ```
//!
//! The ball is a massless spring along `n_i` (paper 000 §3.3): its deflection is
//! `δ_i = n_i · (u_nut(P_i) − u_screw(P_i))`, with the nut point moving with the table
//! (`t + ψ × r`) and the screw point with the screw section at `x_i` (`u + θ × r`, from the
//! beam's shape functions, so the nut may sit anywhere along the elements: the moving nut of
//! paper 002). The force law is linear, `f_i = k δ_i + c δ̇_i`. Summed over the balls this gives
//! the full interface matrix coupling axial, torsional, lateral and tilting motion; the
//! axial-torsional coupling through the lead falls out of it: for the screw's own helical motion
//! `u = p θ` every `δ_i` vanishes, and the axial–torsional entry equals `−p` times the axial one.
//!
//! With `nut-lateral-stiffness` off, each ball keeps only its axial–torsional action
//! `δ_i = s sin β cos α (t_x − u_x(x_i) − p θ_x(x_i) + p ψ_x)`: the classic one-dimensional
//! nut spring, distributed over the balls. That is exactly the part of the full `δ_i` carried by
//! the axial translation and rotation (`(r × n)_x = R s sin β sin α = n_x p`, with
//! `tan α = p/R`); the rest, `δ_i^lat`, comes from the lateral translations and the tilts.
//!
//! **Lateral strength** `λ ≥ 0` ([`crate::model::NutSpec::lateral_strength`]): with the effect
//! on, each ball's deflection is `δ_i = δ_i^ax + √λ·δ_i^lat`, so the interface matrix
//! `Σ k b bᵀ` keeps its axial–torsional block, its lateral and tilting block scales with `λ`
//! and the cross terms with `√λ`; it stays a sum of `k b bᵀ` (positive semi-definite) for every
//! `λ`. `λ = 1` is the full interface above, `λ = 0` the effect off: a continuous knob that
//! equals the baseline at 0 (what `diagnose` fits as the effect's strength).

use super::{Context, Element, Tangent};
use crate::coords::{combine, table_point_rows, SparseRow};
use crate::model::{DriveModel, Effect};
use crate::screw::ScrewError;
use nalgebra::{DMatrix, DVector, Vector3};

/// One contact point of the interface, in the nut frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// Screw angle φ \[rad\].
    pub phi: f64,
    /// Axial offset from the nut centre \[m\].
    pub axial: f64,
    /// Loaded flank (±1).
    pub flank: f64,
}

/// The ball-by-ball interface.
#[derive(Debug, Clone, PartialEq)]
pub struct NutInterface {
    /// Contact points.
    pub contacts: Vec<Contact>,
    /// Stiffness per contact along its normal [N/m].
    pub k_ball: f64,
    /// Damping per contact along its normal [N·s/m].
    pub c_ball: f64,
    /// Contact angle β from the radial direction \[rad\].
    pub contact_angle: f64,
    /// Ball-circle radius R \[m\].
    pub radius: f64,
    /// `p = lead/2π` [m/rad].
    pub lead_per_rad: f64,
    /// Strength `λ` of the lateral and tilting part of each ball's deflection (module docs): 0
    /// with `nut-lateral-stiffness` off (axial–torsional only), the model's
    /// `nut.lateral_strength` with it on (1: full 3D contact normals).
    pub lateral: f64,
}

impl NutInterface {
    /// Contacts of the model's ball sets.
    #[must_use]
    pub fn from_model(m: &DriveModel) -> Self {
        let p = m.screw.lead_per_rad();
        let mut contacts = Vec::new();
        for set in &m.nut.ball_sets {
            for j in 0..set.count {
                let phi = if set.count == 1 {
                    0.5 * (set.phi_start + set.phi_end)
                } else {
                    set.phi_start
                        + (set.phi_end - set.phi_start) * j as f64 / (set.count - 1) as f64
                };
                contacts.push(Contact {
                    phi,
                    axial: set.axial_offset - p * phi,
                    flank: f64::from(set.flank),
                });
            }
        }
        NutInterface {
            contacts,
            k_ball: m.nut.ball_stiffness,
            c_ball: m.nut.ball_damping,
            contact_angle: m.nut.contact_angle,
            radius: m.nut.ball_circle_radius,
            lead_per_rad: p,
            lateral: if m.has(Effect::NutLateralStiffness) {
                m.nut.lateral_strength
            } else {
                0.0
            },
        }
    }

    /// Helix angle used by the kinematics, `atan(p/R)`: exact consistency with the lead keeps
    /// the screw's helical motion free of interface strain.
    #[must_use]
    pub fn helix_angle(&self) -> f64 {
        (self.lead_per_rad / self.radius).atan()
    }

    /// Unit contact normal of contact `c` in screw axes.
    #[must_use]
    pub fn normal(&self, c: &Contact) -> Vector3<f64> {
        let (a, b) = (self.helix_angle(), self.contact_angle);
        let (s, co) = c.phi.sin_cos();
        let e_r = Vector3::new(0.0, co, s);
        let e_t = Vector3::new(0.0, -s, co);
        let bn = Vector3::x() * a.cos() + e_t * a.sin();
        bn * (c.flank * b.sin()) + e_r * b.cos()
    }

    /// Position of contact `c` relative to the nut centre \[m\].
    #[must_use]
    pub fn point(&self, c: &Contact) -> Vector3<f64> {
        let (s, co) = c.phi.sin_cos();
        Vector3::new(c.axial, self.radius * co, self.radius * s)
    }

    /// Total axial stiffness of the interface for a rigid screw section and rigid nut
    /// (`Σ k (n·e_x)²`) [N/m].
    #[must_use]
    pub fn axial_stiffness(&self) -> f64 {
        self.contacts
            .iter()
            .map(|c| self.k_ball * self.normal(c).x.powi(2))
            .sum()
    }

    /// Rows of `δ` in terms of the 12 coordinates of a rigid screw section at the nut centre
    /// (`[u, θ]`, first six) and the rigid nut (`[t, ψ]`, last six): the interface matrix of
    /// the literature is `Σ k bᵢ bᵢᵀ` of these rows.
    #[must_use]
    pub fn rigid_section_rows(&self) -> Vec<[f64; 12]> {
        self.contacts
            .iter()
            .map(|c| {
                let n = self.normal(c);
                let r = self.point(c);
                let mut row = [0.0; 12];
                // δ = n·(t + ψ×r − u − θ×r);  n·(ψ×r) = ψ·(r×n). The axial parts (k = 0)
                // are the axial–torsional action; the lateral and tilting ones carry √λ
                let rxn = r.cross(&n);
                let s = self.lateral.sqrt();
                for k in 0..3 {
                    let w = if k == 0 { 1.0 } else { s };
                    row[6 + k] = w * n[k];
                    row[9 + k] = w * rxn[k];
                    row[k] = -w * n[k];
                    row[3 + k] = -w * rxn[k];
                }
                row
            })
            .collect()
    }

    /// The 12×12 interface stiffness matrix for a rigid screw section at the nut centre and a
    /// rigid nut, coordinates `[u_x u_y u_z θ_x θ_y θ_z | t_x t_y t_z ψ_x ψ_y ψ_z]`.
    #[must_use]
    pub fn rigid_section_matrix(&self) -> DMatrix<f64> {
        let mut k = DMatrix::zeros(12, 12);
        for row in self.rigid_section_rows() {
            let b = DVector::from_row_slice(&row);
            k += &b * b.transpose() * self.k_ball;
        }
        k
    }
}

impl Element for NutInterface {
    fn name(&self) -> &str {
        "nut_interface"
    }
    fn moves_with_table(&self) -> bool {
        true
    }
    fn effect(&self) -> Effect {
        Effect::NutLateralStiffness
    }
    fn n_local(&self) -> usize {
        self.contacts.len()
    }
    fn kinematics(&self, ctx: &Context) -> Result<Vec<SparseRow>, ScrewError> {
        let mut rows = Vec::with_capacity(self.contacts.len());
        for c in &self.contacts {
            let x = ctx.x_t + c.axial;
            let [ux, uy, uz, tx, ty, tz] = ctx.screw_section_rows(x)?;
            let n = self.normal(c);
            let r = self.point(c);
            let table = table_point_rows(&ctx.coords, &r);
            // the axial–torsional part δ^ax (module docs)
            let a = n.x;
            let p = self.lead_per_rad;
            let tx_row = vec![(ctx.coords.table(0), 1.0)];
            let psi_x = vec![(ctx.coords.table(3), 1.0)];
            let axial = combine(&[(&tx_row, a), (&psi_x, a * p), (&ux, -a), (&tx, -a * p)]);
            if self.lateral > 0.0 {
                // the full δ: screw point u + θ × (0, r_y, r_z), nut point on the table
                let sx = combine(&[(&ux, 1.0), (&ty, r.z), (&tz, -r.y)]);
                let sy = combine(&[(&uy, 1.0), (&tx, -r.z)]);
                let sz = combine(&[(&uz, 1.0), (&tx, r.y)]);
                let full = combine(&[
                    (&table[0], n.x),
                    (&table[1], n.y),
                    (&table[2], n.z),
                    (&sx, -n.x),
                    (&sy, -n.y),
                    (&sz, -n.z),
                ]);
                if self.lateral == 1.0 {
                    rows.push(full);
                } else {
                    // δ^ax + √λ (δ − δ^ax)
                    let s = self.lateral.sqrt();
                    rows.push(combine(&[(&axial, 1.0 - s), (&full, s)]));
                }
            } else {
                rows.push(axial);
            }
        }
        Ok(rows)
    }
    fn force(&self, d: &[f64], v: &[f64]) -> Vec<f64> {
        d.iter()
            .zip(v)
            .map(|(d, v)| self.k_ball * d + self.c_ball * v)
            .collect()
    }
    fn tangent(&self, _d: &[f64], _v: &[f64]) -> Tangent {
        let n = self.contacts.len();
        Tangent {
            k: DMatrix::identity(n, n) * self.k_ball,
            c: DMatrix::identity(n, n) * self.c_ball,
        }
    }
    fn potential(&self, d: &[f64]) -> Option<f64> {
        Some(0.5 * self.k_ball * d.iter().map(|d| d * d).sum::<f64>())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::samples::default_drive;

    fn rank(k: &DMatrix<f64>) -> usize {
        let e = nalgebra::SymmetricEigen::new(k.clone());
        let max = e.eigenvalues.amax();
        e.eigenvalues.iter().filter(|&&l| l > 1e-9 * max).count()
    }

    /// The interface matrix is symmetric and positive semi-definite (a sum of k·b·bᵀ), and its
    /// rank is what the ball set implies: 7 balls spread over 1.5 turns constrain five of the six
    /// relative motions of nut and screw section; the sixth, the helical screw motion u = p·θ,
    /// is free (that is what a screw does). Common rigid motions (6) are free as well.
    #[test]
    fn interface_matrix_symmetric_psd_with_expected_rank() {
        let nut = NutInterface::from_model(&default_drive());
        let k = nut.rigid_section_matrix();
        assert!((&k - k.transpose()).amax() <= 1e-12 * k.amax());
        let e = nalgebra::SymmetricEigen::new(k.clone());
        assert!(e.eigenvalues.min() > -1e-9 * e.eigenvalues.amax());
        assert_eq!(rank(&k), 5);
        // two balls only: rank 2
        let mut two = nut.clone();
        two.contacts.truncate(2);
        assert_eq!(rank(&two.rigid_section_matrix()), 2);
        // helical motion: with the nut held, the screw section turning by θ_x and moving
        // u_x = −p·θ_x strains no ball (δ = x_nut − u − p·θ, DESIGN.md conventions)
        let p = nut.lead_per_rad;
        let mut q = DVector::zeros(12);
        q[0] = -p * 1e-3;
        q[3] = 1e-3;
        assert!((&k * &q).amax() < 1e-9 * k.amax() * 1e-3);
    }

    /// Axial–torsional coupling: K[u_x, θ_x] = p · K[u_x, u_x] (first order in the helix angle;
    /// with tan α = p/R it is exact here), the classic lead coupling of a nut spring (paper 001,
    /// kinematic compatibility X_t = u·θ/2π + X_b − δ_a).
    #[test]
    fn axial_torsional_term_is_lead_times_axial() {
        let nut = NutInterface::from_model(&default_drive());
        let k = nut.rigid_section_matrix();
        let p = nut.lead_per_rad;
        assert!((k[(0, 3)] / (p * k[(0, 0)]) - 1.0).abs() < 1e-9);
        assert!((k[(6, 9)] / (p * k[(6, 6)]) - 1.0).abs() < 1e-9);
        // axial stiffness: 7 · 1.37e8 · sin²75° · cos²α with tan α = p/R (α = 17.66°)
        let a = (p / 0.010f64).atan();
        let expected = 7.0 * 1.37e8 * (75f64.to_radians().sin() * a.cos()).powi(2);
        assert!((k[(0, 0)] / expected - 1.0).abs() < 1e-12);
        assert!((nut.axial_stiffness() / expected - 1.0).abs() < 1e-12);
    }

    /// Rotating the ball set by a full turn (φ → φ + 2π, with the set's offset moved one lead
    /// along the axis so the balls stay on the same helix points) changes nothing.
    #[test]
    fn full_turn_of_the_ball_set_changes_nothing() {
        let m = default_drive();
        let mut turned = m.clone();
        for s in &mut turned.nut.ball_sets {
            s.phi_start += std::f64::consts::TAU;
            s.phi_end += std::f64::consts::TAU;
            s.axial_offset += m.screw.lead;
        }
        let a = NutInterface::from_model(&m).rigid_section_matrix();
        let b = NutInterface::from_model(&turned).rigid_section_matrix();
        assert!((&a - &b).amax() <= 1e-9 * a.amax());
    }

    /// Without lateral stiffness, the interface is the axial-torsional spring only: rank 1.
    #[test]
    fn axial_only_interface_has_rank_one() {
        let mut nut = NutInterface::from_model(&default_drive());
        let full_axial = nut.rigid_section_matrix()[(0, 0)];
        nut.lateral = 0.0;
        let k = nut.rigid_section_matrix();
        assert_eq!(rank(&k), 1);
        assert!((k[(0, 0)] / full_axial - 1.0).abs() < 1e-12);
        assert!(k[(1, 1)] == 0.0 && k[(4, 4)] == 0.0);
    }

    /// The lateral strength λ scales the lateral and tilting block of the interface matrix by
    /// λ and the cross terms by √λ, and keeps the axial–torsional block (module docs). Closed
    /// form for the lateral entry of a rigid section: `k_yy = λ Σ k n_y²` over the balls, with
    /// `n_y = −s sin β sin α sin φ + cos β cos φ` (the normal of the module docs).
    #[test]
    fn lateral_strength_scales_the_lateral_block_only() {
        let m = default_drive();
        let full = NutInterface::from_model(&m).rigid_section_matrix();
        for lambda in [0.0, 0.25, 0.5, 2.0] {
            let mut nut = NutInterface::from_model(&m);
            nut.lateral = lambda;
            let k = nut.rigid_section_matrix();
            let (a, b) = (nut.helix_angle(), nut.contact_angle);
            let k_yy: f64 = nut
                .contacts
                .iter()
                .map(|c| {
                    let ny = -c.flank * b.sin() * a.sin() * c.phi.sin() + b.cos() * c.phi.cos();
                    nut.k_ball * ny * ny
                })
                .sum();
            let scale = k_yy.abs().max(full.amax() * 1e-6);
            assert!(
                (k[(7, 7)] - lambda * k_yy).abs() <= 1e-12 * scale,
                "λ = {lambda}"
            );
            let lat = |i: usize| !matches!(i % 6, 0 | 3);
            for i in 0..12 {
                for j in 0..12 {
                    let expected = match (lat(i), lat(j)) {
                        (false, false) => full[(i, j)],
                        (true, true) => lambda * full[(i, j)],
                        _ => lambda.sqrt() * full[(i, j)],
                    };
                    assert!(
                        (k[(i, j)] - expected).abs() <= 1e-12 * full.amax(),
                        "λ = {lambda}, entry ({i}, {j}): {} vs {expected}",
                        k[(i, j)]
                    );
                }
            }
        }
    }

    /// The element's kinematic rows (what the linear and time-domain paths use) give the same
    /// interface as the rigid-section rows at every λ: the modes of the drive change
    /// continuously from the effect off (λ = 0) to the full interface (λ = 1).
    #[test]
    fn lateral_strength_is_continuous_between_off_and_full() {
        use crate::linear::{LinearDrive, LinearOptions};
        let freqs = |lambda: Option<f64>| -> Vec<f64> {
            let mut m = default_drive();
            match lambda {
                Some(l) => m.nut.lateral_strength = l,
                None => m.effects.disable(Effect::NutLateralStiffness),
            }
            let lin = LinearDrive::new(&m, &LinearOptions::default()).unwrap();
            let a = lin.at(0.2).unwrap().modes_below(1100.0).unwrap();
            a.modes.iter().map(|m| m.freq_hz).collect()
        };
        let off = freqs(None);
        let zero = freqs(Some(0.0));
        assert_eq!(off.len(), zero.len());
        for (a, b) in off.iter().zip(&zero) {
            assert!((a / b - 1.0).abs() < 1e-9, "{a} vs {b}");
        }
        let full = freqs(Some(1.0));
        let near = freqs(Some(1.0 - 1e-6));
        assert_eq!(full.len(), near.len());
        for (a, b) in full.iter().zip(&near) {
            assert!((a / b - 1.0).abs() < 1e-5, "{a} vs {b}");
        }
    }
}
