//! Torsional coupling between motor rotor and screw (paper 000 Table 1: 6500 N·m/rad):
//! `d = θ_m − θ_x(x_c)`, `f = k_c d + c_c ḋ`.

use super::springs::DiagonalSprings;
use super::{Context, Element, Tangent};
use crate::coords::{combine, SparseRow};
use crate::model::{CouplingSpec, Effect};
use crate::screw::ScrewError;

/// Torsional coupling.
#[derive(Debug, Clone, PartialEq)]
pub struct Coupling {
    /// Axial position of the screw end it grips \[m\].
    pub position: f64,
    /// Spring law on the twist `θ_m − θ_x`.
    pub law: DiagonalSprings,
}

impl Coupling {
    /// From the model's spec, gripping the screw at `position`.
    #[must_use]
    pub fn from_spec(s: &CouplingSpec, position: f64) -> Self {
        Coupling {
            position,
            law: DiagonalSprings {
                k: vec![s.torsional_stiffness],
                c: vec![s.torsional_damping],
            },
        }
    }
}

impl Element for Coupling {
    fn name(&self) -> &str {
        "coupling"
    }
    fn effect(&self) -> Effect {
        Effect::CouplingCompliance
    }
    fn n_local(&self) -> usize {
        1
    }
    fn kinematics(&self, ctx: &Context) -> Result<Vec<SparseRow>, ScrewError> {
        let [_, _, _, tx, _, _] = ctx.screw_section_rows(self.position)?;
        let motor = vec![(ctx.coords.motor(), 1.0)];
        Ok(vec![combine(&[(&motor, 1.0), (&tx, -1.0)])])
    }
    fn force(&self, d: &[f64], v: &[f64]) -> Vec<f64> {
        self.law.force(d, v)
    }
    fn tangent(&self, _d: &[f64], _v: &[f64]) -> Tangent {
        self.law.tangent()
    }
    fn potential(&self, d: &[f64]) -> Option<f64> {
        Some(self.law.potential(d))
    }
}
