//! Thrust-induced torque at the nut (paper 001, "Force transmission analysis"): when the nut
//! transmits an axial thrust `F`, a torque `T_n ∝ F` acts between nut and screw.
//!
//! A frictionless ball-by-ball interface ([`super::NutInterface`]) already carries the
//! kinematic part `p·F` (tangential components of the contact forces, `T_n = F·R·tan α`). This
//! element adds the part a frictionless contact model lacks, `T = c·F` with `c` \[m\] a fitted or
//! measured coefficient (e.g. rolling friction, `F·R·(tan(α+ρ) − tan α)`): the torque acts on
//! the screw section at the nut centre about +x and its reaction on the table about −x. It has no
//! potential: its tangent is not symmetric, which is why paper 001 could not use a symmetric
//! eigen-analysis. The linear model handles it with a state-space eigen-solve.
//!
//! Local coordinates: the ball deflections `δ_i` of the interface, then the twist
//! `φ = θ_x(x_t) − ψ_x`. Force: `f_i = 0`, `f_φ = −c·F` with `F = Σ k n_{i,x} δ_i` the axial
//! force the balls carry (generalised force on the drive `−Bᵀf`: `+c·F` on θ_x, `−c·F` on ψ_x).

use super::{Context, Element, NutInterface, Tangent};
use crate::coords::{combine, SparseRow};
use crate::model::Effect;
use crate::screw::ScrewError;
use nalgebra::DMatrix;

/// Thrust-induced torque.
#[derive(Debug, Clone, PartialEq)]
pub struct ThrustTorque {
    /// The interface whose thrust drives the torque.
    pub nut: NutInterface,
    /// Torque per unit thrust `c` \[m\].
    pub coefficient: f64,
}

impl ThrustTorque {
    /// Torque `c·F` driven by the thrust of `nut`.
    #[must_use]
    pub fn new(nut: NutInterface, coefficient: f64) -> Self {
        ThrustTorque { nut, coefficient }
    }
    fn axial_weights(&self) -> Vec<f64> {
        self.nut
            .contacts
            .iter()
            .map(|c| self.nut.k_ball * self.nut.normal(c).x)
            .collect()
    }
}

impl Element for ThrustTorque {
    fn name(&self) -> &str {
        "thrust_torque"
    }
    fn moves_with_table(&self) -> bool {
        true
    }
    fn effect(&self) -> Effect {
        Effect::ThrustTorque
    }
    fn n_local(&self) -> usize {
        self.nut.contacts.len() + 1
    }
    fn kinematics(&self, ctx: &Context) -> Result<Vec<SparseRow>, ScrewError> {
        let mut rows = self.nut.kinematics(ctx)?;
        let [_, _, _, tx, _, _] = ctx.screw_section_rows(ctx.x_t)?;
        let psi = vec![(ctx.coords.table(3), 1.0)];
        rows.push(combine(&[(&tx, 1.0), (&psi, -1.0)]));
        Ok(rows)
    }
    fn force(&self, d: &[f64], _v: &[f64]) -> Vec<f64> {
        let n = self.nut.contacts.len();
        let thrust: f64 = self.axial_weights().iter().zip(d).map(|(w, d)| w * d).sum();
        let mut f = vec![0.0; n + 1];
        f[n] = -self.coefficient * thrust;
        f
    }
    fn tangent(&self, _d: &[f64], _v: &[f64]) -> Tangent {
        let n = self.nut.contacts.len();
        let mut k = DMatrix::zeros(n + 1, n + 1);
        for (i, w) in self.axial_weights().into_iter().enumerate() {
            k[(n, i)] = -self.coefficient * w;
        }
        Tangent {
            k,
            c: DMatrix::zeros(n + 1, n + 1),
        }
    }
    fn potential(&self, _d: &[f64]) -> Option<f64> {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::elements::testing::check_tangent;
    use crate::model::samples::default_drive;

    #[test]
    fn torque_is_coefficient_times_thrust() {
        let nut = NutInterface::from_model(&default_drive());
        let kax = nut.axial_stiffness();
        let tt = ThrustTorque::new(nut.clone(), 2e-4);
        let n = nut.contacts.len();
        // every ball deflected by the axial share of a 1 µm axial nut displacement
        let d: Vec<f64> = nut
            .contacts
            .iter()
            .map(|c| nut.normal(c).x * 1e-6)
            .chain([0.0])
            .collect();
        let f = tt.force(&d, &vec![0.0; n + 1]);
        // F = k_ax · 1 µm; T = c·F
        assert!((f[n] + 2e-4 * kax * 1e-6).abs() < 1e-12 * kax);
        assert!(check_tangent(&tt, &d, &vec![0.0; n + 1], 1e-9) < 1e-9);
    }
}
