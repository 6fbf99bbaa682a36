//! Lost motion in the nut (effect `backlash`, paper 002 §4: "ball-screw backlash").
//!
//! # Force law
//!
//! A dead band of total axial width `w` \[m\]: nut and screw move freely relative to each other
//! while the nut's axial deflection is inside `±w/2`, and the interface stiffness acts outside.
//! It is written ball by ball, as a **wrapper of the [`NutInterface`]** (same contacts, same
//! kinematics `δ_i = n_i·(u_nut − u_screw)`): ball `i` has a clearance of `h_i = |n_{i,x}|·w/2`
//! along its normal, the normal deflection that an axial relative motion of `w/2` produces, so
//! that a purely axial motion engages every ball at exactly `±w/2`:
//!
//! ```text
//! e_i = |δ_i| − h_i                       penetration beyond the clearance [m]
//! Q_i = max(0, k e_i + c sgn(δ_i) δ̇_i)    contact force, only while e_i > 0 (pushes, never pulls)
//! f_i = sgn(δ_i) Q_i                      (f_i = 0 inside the band)
//! ```
//!
//! with `k`, `c` the interface's ball stiffness [N/m] and damping [N·s/m]. For `w = 0` it is the
//! linear interface (at `δ̇ = 0`, and for any `δ̇` while the balls are pressed).
//!
//! # Why a wrapper
//!
//! Lost motion lives in the ball–groove clearance, i.e. along the contact normals; clearance on
//! every ball also frees the nut's lateral and tilting restraint inside the band, which a
//! separate axial dead-band spring in series with the interface could not do (it would also
//! need the interface's axial action removed while keeping its lateral one, and the two are one
//! and the same ball springs). `ElementSet::from_model` inserts the wrapper **instead of** the
//! plain interface when `backlash` is on. Like the interface it wraps, each ball is a
//! two-sided spring (it stands for both flanks of a nut without preload); a preloaded double nut
//! has no lost motion, so `backlash` with `nut-preload` is rejected by
//! [`DriveModel::validate`](crate::model::DriveModel::validate).
//!
//! # Linear model
//!
//! At `d = 0` every ball is inside its clearance: the tangent is zero. The linear model then has
//! no nut at all — the table is connected to the screw by nothing but the guideway (a
//! rigid-body or guideway-limited table mode appears, and the nut's lateral restraint of the
//! screw is gone). That is the honest linearisation: vibrations smaller than the band are not
//! transmitted. The behaviour of a loaded nut (pressed against one flank) is a time-domain
//! result. The `thrust-torque` element keeps its own linear thrust, unaware of the band.

use super::parameter::{check, ParameterError};
use super::{Context, Element, NutInterface, Tangent};
use crate::coords::SparseRow;
use crate::model::{Effect, Range};
use crate::screw::ScrewError;

/// The nut interface with an axial dead band (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Backlash {
    /// The wrapped interface (contacts, stiffness, damping, kinematics).
    pub nut: NutInterface,
    /// Total axial dead band `w` \[m\].
    pub width: f64,
    /// Clearance of each ball along its normal, `h_i = |n_{i,x}|·w/2` \[m\].
    clearance: Vec<f64>,
}

impl Backlash {
    /// Wrap `nut` with a dead band of total axial width `width` \[m\] (≥ 0).
    pub fn new(nut: NutInterface, width: f64) -> Result<Self, ParameterError> {
        check("backlash", "width", width, Range::NonNegative)?;
        let clearance = nut
            .contacts
            .iter()
            .map(|c| nut.normal(c).x.abs() * 0.5 * width)
            .collect();
        Ok(Backlash {
            nut,
            width,
            clearance,
        })
    }

    /// Clearance of each ball along its normal \[m\].
    #[must_use]
    pub fn clearance(&self) -> &[f64] {
        &self.clearance
    }

    /// `(f_i, ∂f_i/∂δ_i, ∂f_i/∂δ̇_i)` of ball `i`.
    fn ball(&self, i: usize, d: f64, v: f64) -> (f64, f64, f64) {
        let e = d.abs() - self.clearance[i];
        if e <= 0.0 {
            return (0.0, 0.0, 0.0);
        }
        let s = d.signum();
        let q = self.nut.k_ball * e + self.nut.c_ball * s * v;
        if q <= 0.0 {
            (0.0, 0.0, 0.0)
        } else {
            (s * q, self.nut.k_ball, self.nut.c_ball)
        }
    }
}

impl Element for Backlash {
    fn name(&self) -> &str {
        "nut_backlash"
    }
    fn effect(&self) -> Effect {
        Effect::Backlash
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
    fn potential(&self, d: &[f64]) -> Option<f64> {
        Some(
            d.iter()
                .zip(&self.clearance)
                .map(|(d, h)| 0.5 * self.nut.k_ball * (d.abs() - h).max(0.0).powi(2))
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
        for bad in [-1e-6, f64::NAN, f64::INFINITY] {
            let e = Backlash::new(nut.clone(), bad).unwrap_err();
            assert_eq!((e.element, e.parameter), ("backlash", "width"));
            assert!(e.expected.contains("≥ 0"), "{e}");
        }
        assert!(Backlash::new(nut, 0.0).is_ok());
    }
}
