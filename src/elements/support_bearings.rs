//! Screw support bearings (paper 000 §2 and Table 1).
//!
//! * Thrust bearing (motor end): axial `k_a`, radial `k_r` (y and z) and tilting `k_t` (about y
//!   and z) springs from the screw section at its position to the frame. Local coordinates
//!   `d = [u_x, u_y, u_z, θ_y, θ_z]` of the screw section; `f = diag(k_a, k_r, k_r, k_t, k_t) d
//!   + diag(c…) ḋ`.
//! * Radial bearing (far end): radial springs only, `d = [u_y, u_z]`; axially free so the screw
//!   can expand thermally (paper 000 §2).

use super::springs::DiagonalSprings;
use super::{Context, Element, Tangent};
use crate::coords::SparseRow;
use crate::model::{Effect, RadialBearingSpec, ThrustBearingSpec};
use crate::screw::ScrewError;

/// Thrust bearing: axial, radial and tilting stiffness at the motor end.
#[derive(Debug, Clone, PartialEq)]
pub struct ThrustBearing {
    /// Axial position on the screw \[m\].
    pub position: f64,
    /// Spring law on `[u_x, u_y, u_z, θ_y, θ_z]`.
    pub law: DiagonalSprings,
}

impl ThrustBearing {
    /// From the model's spec.
    #[must_use]
    pub fn from_spec(s: &ThrustBearingSpec) -> Self {
        ThrustBearing {
            position: s.position,
            law: DiagonalSprings {
                k: vec![
                    s.axial_stiffness,
                    s.radial_stiffness,
                    s.radial_stiffness,
                    s.tilting_stiffness,
                    s.tilting_stiffness,
                ],
                c: vec![
                    s.axial_damping,
                    s.radial_damping,
                    s.radial_damping,
                    s.tilting_damping,
                    s.tilting_damping,
                ],
            },
        }
    }
}

impl Element for ThrustBearing {
    fn name(&self) -> &str {
        "thrust_bearing"
    }
    fn effect(&self) -> Effect {
        Effect::BearingCompliance
    }
    fn n_local(&self) -> usize {
        5
    }
    fn kinematics(&self, ctx: &Context) -> Result<Vec<SparseRow>, ScrewError> {
        let [ux, uy, uz, _tx, ty, tz] = ctx.screw_section_rows(self.position)?;
        Ok(vec![ux, uy, uz, ty, tz])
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

/// Radial (floating) bearing: lateral stiffness only.
#[derive(Debug, Clone, PartialEq)]
pub struct RadialBearing {
    /// Axial position on the screw \[m\].
    pub position: f64,
    /// Spring law on `[u_y, u_z]`.
    pub law: DiagonalSprings,
}

impl RadialBearing {
    /// From the model's spec.
    #[must_use]
    pub fn from_spec(s: &RadialBearingSpec) -> Self {
        RadialBearing {
            position: s.position,
            law: DiagonalSprings {
                k: vec![s.radial_stiffness; 2],
                c: vec![s.radial_damping; 2],
            },
        }
    }
}

impl Element for RadialBearing {
    fn name(&self) -> &str {
        "radial_bearing"
    }
    fn effect(&self) -> Effect {
        Effect::BearingCompliance
    }
    fn n_local(&self) -> usize {
        2
    }
    fn kinematics(&self, ctx: &Context) -> Result<Vec<SparseRow>, ScrewError> {
        let [_ux, uy, uz, ..] = ctx.screw_section_rows(self.position)?;
        Ok(vec![uy, uz])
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::elements::testing::check_tangent;

    #[test]
    fn tangent_matches_force_law() {
        let tb = ThrustBearing::from_spec(&ThrustBearingSpec {
            position: 0.0,
            axial_stiffness: 1.13e8,
            radial_stiffness: 1.0e8,
            tilting_stiffness: 6000.0,
            axial_damping: 10.0,
            radial_damping: 20.0,
            tilting_damping: 0.1,
        });
        let d = [1e-6, -2e-6, 3e-7, 1e-5, -1e-5];
        let v = [1e-3, 2e-3, -1e-3, 0.1, 0.2];
        assert!(check_tangent(&tb, &d, &v, 1e-9) < 1e-9);
        // f = k d along the axis: 1.13e8 N/m · 1 µm = 113 N (+ damping 10 · 1e-3)
        assert!((tb.force(&d, &v)[0] - (113.0 + 0.01)).abs() < 1e-9);
    }
}
