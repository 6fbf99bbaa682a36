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
//! e_i = |δ_i| − h_i                              penetration beyond the clearance [m]
//! Q_i = max(0, k e_i + c φ(e_i) sgn(δ_i) δ̇_i)    contact force, only while e_i > 0 (pushes, never pulls)
//! f_i = sgn(δ_i) Q_i                             (f_i = 0 inside the band)
//! ```
//!
//! with `k`, `c` the interface's ball stiffness [N/m] and damping [N·s/m], and `φ` the contact
//! damping's ramp: a cubic step `3r² − 2r³`, `r = e_i/e_r`, from 0 at first touch to 1 at a
//! penetration `e_r = 0.1·h_i` ([`super::contact_damping`]; the damping ramp of ADAMS' `IMPACT`
//! function). Without it the force would jump by `c·δ̇` when a ball engages: a discontinuous
//! residual, on which the time-domain drive's Newton iteration stalled under random excitation
//! through the band (measured: no convergence at t = 22 ms, 0.3 N·m rms, h = 0.1 ms, with and
//! without a full-Newton line search; with the ramp it converges). For `w = 0` it is the linear
//! interface (at `δ̇ = 0`, and for any `δ̇` while the balls are pressed).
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

use super::contact_damping::{damping_ramp, DAMPING_RAMP};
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
        let (phi, dphi) = damping_ramp(e, DAMPING_RAMP * self.clearance[i]);
        let c = self.nut.c_ball;
        let q = self.nut.k_ball * e + c * phi * s * v;
        if q <= 0.0 {
            (0.0, 0.0, 0.0)
        } else {
            (s * q, self.nut.k_ball + c * dphi * s * v, c * phi)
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

    /// The force is continuous where a ball engages, whatever its velocity (the damping ramps
    /// up from zero), and has the full `k e + c δ̇` beyond the ramp; the tangent is the
    /// derivative of that law (central differences).
    #[test]
    fn contact_force_is_continuous_at_engagement() {
        let e = Backlash::new(NutInterface::from_model(&default_drive()), 4e-6).unwrap();
        let (k, c) = (e.nut.k_ball, e.nut.c_ball);
        let h = e.clearance()[0];
        let v = 0.01;
        // first touch: the force tends to zero with the penetration
        let (f, _, _) = e.ball(0, h * (1.0 + 1e-9), v);
        assert!(f.abs() < 1e-9 * c * v + k * h * 2e-9, "{f}");
        // beyond the ramp: the full Kelvin–Voigt law
        let d = h * (1.0 + 2.0 * DAMPING_RAMP);
        let (f, kt, ct) = e.ball(0, d, v);
        assert!((f - (k * (d - h) + c * v)).abs() < 1e-12 * f.abs());
        assert_eq!((kt, ct), (k, c));
        // inside the ramp: the tangent is the law's derivative
        let d = h * (1.0 + 0.5 * DAMPING_RAMP);
        let (_, kt, ct) = e.ball(0, d, v);
        let (dd, dv) = (1e-6 * h * DAMPING_RAMP, 1e-6 * v);
        let kd = (e.ball(0, d + dd, v).0 - e.ball(0, d - dd, v).0) / (2.0 * dd);
        let cd = (e.ball(0, d, v + dv).0 - e.ball(0, d, v - dv).0) / (2.0 * dv);
        assert!((kt - kd).abs() < 1e-6 * kd.abs(), "{kt} vs {kd}");
        assert!((ct - cd).abs() < 1e-6 * cd.abs(), "{ct} vs {cd}");
        assert!(ct > 0.0 && ct < c);
    }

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
