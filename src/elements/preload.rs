//! Preloaded double nut with Hertzian ball contacts (effect `nut-preload`, paper 001,
//! "Analysis of axial contact force and deformation").
//!
//! # Force law
//!
//! Two nuts, A and B, load opposite flanks (flank `+1` and `−1` of the
//! [`NutInterface`] contacts). Every contact is a Hertz point contact along its normal, which
//! only pushes (paper 001, "Relationship between axial contact force and deformation": the
//! approach grows as the contact force to the power 2/3):
//!
//! ```text
//! Q = c_h·p^{3/2}  (p > 0),   Q = 0  (p ≤ 0)      contact force [N], c_h [N/m^{3/2}]
//! k = dQ/dp = 1.5·c_h·p^{1/2} = 1.5·c_h^{2/3}·Q^{1/3}                     [N/m]
//! ```
//!
//! with `p` the contact's approach. The nut's kinematics give the relative motion `δ_i` of nut
//! and screw along the outward contact normal (positive opens the contact), so
//! `p_i = δ₀ − δ_i`, `δ₀` the approach at rest. At rest each nut carries the axial preload
//! `F = F_p + F_r` (paper 001, "The working table is in a static state"; `F_r` the residual
//! preload, below), shared by its `N` contacts: `Q₀ = F / (N·a)`, `a = |n_x| = sin β cos α`, and
//! `δ₀ = (Q₀/c_h)^{2/3}`. The local force is the change of the contact force from that rest
//! state, work-conjugate to `δ_i`:
//!
//! ```text
//! f_i = Q₀ − max(0, c_h·p_i^{3/2} − c·φ(p_i)·δ̇_i)   (c: contact damping [N·s/m], while in contact)
//! ```
//!
//! (`φ`: the contact damping's ramp over the first tenth of the rest approach `δ₀`,
//! [`super::contact_damping`]: the force stays continuous when a lifted-off contact closes
//! again; around the rest state, `p > 0.1·δ₀`, `φ = 1`.)
//!
//! The rest forces are internal (nut A ⇄ spacer ⇄ nut B, and around the ring of balls) and are
//! not applied to the drive: at `d = 0` the drive is unloaded.
//!
//! For a rigid screw section and an axial nut deflection `δ` this is paper 001's double-nut law
//! (Eq. 12, both nuts loaded; Fig. 6): with `C = N·a^{5/2}·c_h` and `δ_a0 = δ₀/a`,
//!
//! ```text
//! F(δ) = C (δ_a0 + δ)^{3/2} − C (δ_a0 − δ)^{3/2}     |δ| ≤ δ_a0   (F_A − F_B)
//! F(δ) = C (δ_a0 + δ)^{3/2}                           δ > δ_a0     (nut B unloaded)
//! K(0) = 2·1.5·C^{2/3}·F^{1/3} = 2·N·a²·1.5·c_h^{2/3}·Q₀^{1/3}
//! ```
//!
//! **Lift-off**: nut B unloads at `δ = δ_a0`, where `F = C (2δ_a0)^{3/2} = 2^{3/2}·F` exactly
//! (`≈ 2.83 F`, for two equal nuts and the 3/2 law; the catalogue rule "preload ≈ 1/3 of the
//! maximum axial load"). Beyond it the stiffness is the single nut's, `1.5 C^{2/3} F_thrust^{1/3}`;
//! it is continuous at lift-off (nut B's stiffness goes to zero as `p^{1/2}`), where it is
//! `√2/2` of the stiffness at rest.
//!
//! # Residual preload
//!
//! Paper 001 ("Vibration tests", Figs. 15 and 17): "even if no preload is exerted … there are
//! still a few preloads in the double-nut because of the machining and assembling"; with zero
//! preload the Hertz stiffness at rest is zero, which explains the model's error at low preload.
//! The residual preload `F_r` \[N\] adds to the nominal `F_p`.
//!
//! # Contact constant `c_h`: calibrated to the ball stiffness
//!
//! `c_h` is computed from the model's ball stiffness `k_b` (`nut.ball_stiffness`) at a
//! reference preload `F_ref` \[N\], `c_h = (k_ref/1.5)^{3/2} / Q_ref^{1/2}` with
//! `Q_ref = F_ref/(N·a)`, so that at `F = F_ref` the double nut has exactly the stiffness of the
//! linear interface (`nut-preload` off) in every axial and torsional direction: switching the
//! effect on at the reference preload leaves the linear model unchanged, and the effect adds
//! only the dependence on preload (`K ∝ F^{1/3}`). Why not Hertz geometry (ball radius,
//! contact angle, conformity, elastic moduli): the model's contact points are representative
//! points (paper 000 Table 1 lists 7 points 90° apart, not the real ball count), the groove
//! conformity is not given, and a geometric `c_h` would contradict the calibrated Table 1
//! stiffness. If the model's ball sets load one flank only (as the default drive's), nut B is
//! the mirror image (the same points on the other flank) and each contact gets half the ball
//! stiffness (`k_ref = k_b/2`) and damping, since each point now holds two contacts; if both
//! flanks are given, `k_ref = k_b`. The mirrored pair also cancels the single-flank interface's
//! axial–radial cross terms, as in a symmetric double nut, so with `nut-lateral-stiffness` on
//! the lateral modes differ from the linear interface's even at the reference preload.
//!
//! `ElementSet::from_model` inserts this element **instead of** the linear interface when
//! `nut-preload` is on. The `thrust-torque` element keeps computing its thrust from the linear
//! interface's ball stiffness (exact at the reference preload only).

use super::contact_damping::{damping_ramp, DAMPING_RAMP};
use super::parameter::{check, ParameterError};
use super::{Context, Element, NutInterface, Tangent};
use crate::coords::SparseRow;
use crate::model::{Effect, PreloadSpec, Range};
use crate::screw::ScrewError;

/// Hertz constant `c_h` [N/m^{3/2}] of a contact whose stiffness is `k_ref` [N/m] under the
/// normal load `q_ref` \[N\]: from `k = 1.5·c_h^{2/3}·Q^{1/3}`, `c_h = (k_ref/1.5)^{3/2}/q_ref^{1/2}`.
#[must_use]
pub fn hertz_constant(k_ref: f64, q_ref: f64) -> f64 {
    (k_ref / 1.5).powf(1.5) / q_ref.sqrt()
}

/// The preloaded double nut (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct PreloadedNut {
    /// The contacts of both nuts (A: flank `+1`, B: flank `−1`) and their kinematics; its
    /// `k_ball`, `c_ball` are the linear interface's values the contacts are calibrated to.
    pub nut: NutInterface,
    /// Nominal preload of each nut `F_p` \[N\].
    pub preload: f64,
    /// Residual preload `F_r` \[N\].
    pub residual: f64,
    /// Reference preload `F_ref` \[N\] at which the contacts have the ball stiffness.
    pub reference: f64,
    /// Whether nut B was made as the mirror image of a one-flank ball set.
    pub mirrored: bool,
    hertz: Vec<f64>,
    approach: Vec<f64>,
    rest_load: Vec<f64>,
    damping: f64,
}

impl PreloadedNut {
    /// A double nut from the contacts of `nut` (mirrored to the other flank if they all load one
    /// flank), nominal preload `preload` ≥ 0, residual preload `residual` ≥ 0 and reference
    /// preload `reference` > 0 \[N\].
    pub fn new(
        nut: NutInterface,
        preload: f64,
        residual: f64,
        reference: f64,
    ) -> Result<Self, ParameterError> {
        const E: &str = "nut_preload";
        check(E, "preload", preload, Range::NonNegative)?;
        check(E, "residual_preload", residual, Range::NonNegative)?;
        check(E, "reference_preload", reference, Range::Positive)?;
        check(E, "ball_stiffness", nut.k_ball, Range::Positive)?;
        check(E, "ball_damping", nut.c_ball, Range::NonNegative)?;
        if nut.contacts.is_empty() {
            return Err(ParameterError {
                element: E,
                parameter: "contacts",
                value: 0.0,
                expected: "at least one contact point".into(),
            });
        }
        let mut nut = nut;
        let has = |s: f64| nut.contacts.iter().any(|c| c.flank == s);
        let mirrored = !(has(1.0) && has(-1.0));
        if mirrored {
            let other: Vec<_> = nut
                .contacts
                .iter()
                .map(|c| super::nut_interface::Contact {
                    flank: -c.flank,
                    ..*c
                })
                .collect();
            nut.contacts.extend(other);
        }
        let share = if mirrored { 0.5 } else { 1.0 };
        let k_ref = share * nut.k_ball;
        let f = preload + residual;
        // Σ a over the contacts of each nut
        let sum_a = |s: f64| -> f64 {
            nut.contacts
                .iter()
                .filter(|c| c.flank == s)
                .map(|c| nut.normal(c).x.abs())
                .sum()
        };
        let (sa, sb) = (sum_a(1.0), sum_a(-1.0));
        let (mut hertz, mut approach, mut rest_load) = (vec![], vec![], vec![]);
        for c in &nut.contacts {
            let sum = if c.flank > 0.0 { sa } else { sb };
            let ch = hertz_constant(k_ref, reference / sum);
            let q0 = f / sum;
            hertz.push(ch);
            rest_load.push(q0);
            approach.push((q0 / ch).powf(2.0 / 3.0));
        }
        Ok(PreloadedNut {
            damping: share * nut.c_ball,
            nut,
            preload,
            residual,
            reference,
            mirrored,
            hertz,
            approach,
            rest_load,
        })
    }

    /// From a model's spec, on the contacts of `nut` (the model's interface).
    pub fn from_spec(nut: NutInterface, s: &PreloadSpec) -> Result<Self, ParameterError> {
        PreloadedNut::new(nut, s.preload, s.residual_preload, s.reference_preload)
    }

    /// Preload each nut carries at rest, `F_p + F_r` \[N\].
    #[must_use]
    pub fn effective_preload(&self) -> f64 {
        self.preload + self.residual
    }

    /// Hertz constant `c_h` of each contact [N/m^{3/2}].
    #[must_use]
    pub fn hertz(&self) -> &[f64] {
        &self.hertz
    }

    /// Approach `δ₀` of each contact at rest \[m\].
    #[must_use]
    pub fn approach(&self) -> &[f64] {
        &self.approach
    }

    /// Contact force `Q₀` of each contact at rest \[N\].
    #[must_use]
    pub fn rest_load(&self) -> &[f64] {
        &self.rest_load
    }

    /// Damping of each contact while it is loaded [N·s/m].
    #[must_use]
    pub fn contact_damping(&self) -> f64 {
        self.damping
    }

    /// Absolute contact force `Q_i ≥ 0` \[N\] of contact `i` at local deflection `δ_i` and rate
    /// `δ̇_i` (zero once the contact has lifted off).
    #[must_use]
    pub fn contact_force(&self, i: usize, d: f64, v: f64) -> f64 {
        let p = self.approach[i] - d;
        if p <= 0.0 {
            0.0
        } else {
            let phi = damping_ramp(p, DAMPING_RAMP * self.approach[i]).0;
            (self.hertz[i] * p.powf(1.5) - self.damping * phi * v).max(0.0)
        }
    }

    /// Axial thrust at which the less loaded nut lifts off, for each direction, the smaller
    /// \[N\]: `2^{3/2}·(F_p + F_r)` for two equal nuts (see the module docs).
    #[must_use]
    pub fn lift_off_thrust(&self) -> f64 {
        let nut_data = |s: f64| {
            let idx: Vec<usize> = (0..self.nut.contacts.len())
                .filter(|&i| self.nut.contacts[i].flank == s)
                .collect();
            let a = self.nut.normal(&self.nut.contacts[idx[0]]).x.abs();
            (
                idx.len() as f64,
                a,
                self.hertz[idx[0]],
                self.approach[idx[0]],
            )
        };
        let (na, aa, ca, da) = nut_data(1.0);
        let (nb, ab, cb, db) = nut_data(-1.0);
        // loading X until Y's approach is used up: X's approach grows by a_X·(δ_Y/a_Y)
        let f_ab = na * aa * ca * (da + aa * db / ab).powf(1.5);
        let f_ba = nb * ab * cb * (db + ab * da / aa).powf(1.5);
        f_ab.min(f_ba)
    }

    /// `(f_i, ∂f_i/∂δ_i, ∂f_i/∂δ̇_i)` of contact `i`.
    fn ball(&self, i: usize, d: f64, v: f64) -> (f64, f64, f64) {
        let p = self.approach[i] - d;
        if p <= 0.0 {
            return (self.rest_load[i], 0.0, 0.0);
        }
        let (phi, dphi) = damping_ramp(p, DAMPING_RAMP * self.approach[i]);
        let c = self.damping * phi;
        let q = self.hertz[i] * p.powf(1.5) - c * v;
        if q <= 0.0 {
            (self.rest_load[i], 0.0, 0.0)
        } else {
            (
                self.rest_load[i] - q,
                1.5 * self.hertz[i] * p.sqrt() - self.damping * dphi * v,
                c,
            )
        }
    }
}

impl Element for PreloadedNut {
    fn name(&self) -> &str {
        "nut_preload"
    }
    fn effect(&self) -> Effect {
        Effect::NutPreload
    }
    fn is_linear(&self) -> bool {
        false
    }
    fn moves_with_table(&self) -> bool {
        true
    }
    fn n_local(&self) -> usize {
        self.nut.contacts.len()
    }
    fn kinematics(&self, ctx: &Context) -> Result<Vec<SparseRow>, ScrewError> {
        self.nut.kinematics(ctx)
    }
    fn force(&self, d: &[f64], v: &[f64]) -> Vec<f64> {
        (0..d.len()).map(|i| self.ball(i, d[i], v[i]).0).collect()
    }
    fn tangent(&self, d: &[f64], v: &[f64]) -> Tangent {
        Tangent::diagonal(d.len(), |i| {
            let (_, k, c) = self.ball(i, d[i], v[i]);
            (k, c)
        })
    }
    /// `Σ_i Q₀ δ_i + (2/5) c_h (max(p_i, 0)^{5/2} − δ₀^{5/2})` \[J\], zero at rest.
    fn potential(&self, d: &[f64]) -> Option<f64> {
        Some(
            (0..d.len())
                .map(|i| {
                    let (ch, d0) = (self.hertz[i], self.approach[i]);
                    let p = (d0 - d[i]).max(0.0);
                    self.rest_load[i] * d[i] + 0.4 * ch * (p.powf(2.5) - d0.powf(2.5))
                })
                .sum(),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::samples::default_drive;

    #[test]
    fn new_captures_errors() {
        let nut = NutInterface::from_model(&default_drive());
        let cases = [
            ((-1.0, 0.0, 500.0), "preload"),
            ((100.0, -5.0, 500.0), "residual_preload"),
            ((100.0, 0.0, 0.0), "reference_preload"),
            ((f64::NAN, 0.0, 500.0), "preload"),
        ];
        for ((p, r, f), field) in cases {
            let e = PreloadedNut::new(nut.clone(), p, r, f).unwrap_err();
            assert_eq!((e.element, e.parameter), ("nut_preload", field), "{e}");
        }
        let mut soft = nut.clone();
        soft.k_ball = 0.0;
        let e = PreloadedNut::new(soft, 100.0, 0.0, 500.0).unwrap_err();
        assert_eq!(e.parameter, "ball_stiffness");
        let mut empty = nut.clone();
        empty.contacts.clear();
        let e = PreloadedNut::new(empty, 100.0, 0.0, 500.0).unwrap_err();
        assert_eq!(e.parameter, "contacts");
        // zero preload is allowed (zero stiffness at rest, paper 001)
        assert!(PreloadedNut::new(nut, 0.0, 0.0, 500.0).is_ok());
    }

    /// `c_h` from `k = 1.5 c_h^{2/3} Q^{1/3}`: the stiffness at the reference load comes back.
    #[test]
    fn hertz_constant_inverts_the_stiffness() {
        let ch = hertz_constant(6.85e7, 120.0);
        let k = 1.5 * ch.powf(2.0 / 3.0) * 120f64.powf(1.0 / 3.0);
        assert!((k / 6.85e7 - 1.0).abs() < 1e-13);
    }
}
