//! The damping of a contact that opens and closes (a ball in a backlash band, a preloaded nut's
//! flank lifting off): Kelvin–Voigt damping `c·δ̇` switched on with the contact would make the
//! force jump by `c·δ̇` at first touch. It is ramped up with the penetration instead, by the
//! cubic step of ADAMS' `IMPACT` function (MSC ADAMS/Solver, `IMPACT` and `STEP`): `φ = 0` at
//! first touch, `1` from the penetration `e_r` on, so that the force is continuous where the
//! contact engages (a discontinuous residual stalls the time-domain drive's Newton iteration,
//! see [`super::backlash`]).

/// Penetration over which the damping ramps up, as a fraction of the contact's reference
/// depth (a ball's clearance in the backlash band, the approach at rest of a preloaded contact).
pub const DAMPING_RAMP: f64 = 0.1;

/// `(φ(e), dφ/de)`: the cubic step `3r² − 2r³`, `r = e/e_r`, for a penetration `e ≥ 0`; 1 beyond
/// `e_r` (and for `e_r = 0`: no ramp).
#[must_use]
pub fn damping_ramp(e: f64, e_r: f64) -> (f64, f64) {
    if e >= e_r {
        return (1.0, 0.0);
    }
    let r = e / e_r;
    (r * r * (3.0 - 2.0 * r), 6.0 * r * (1.0 - r) / e_r)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The ramp is C¹: 0 with zero slope at first touch, 1 with zero slope at `e_r`, and its
    /// derivative is the derivative (central differences).
    #[test]
    fn ramp_is_a_smooth_step() {
        let er = 2e-7;
        assert_eq!(damping_ramp(0.0, er), (0.0, 0.0));
        assert_eq!(damping_ramp(er, er), (1.0, 0.0));
        assert_eq!(damping_ramp(1e-9, 0.0), (1.0, 0.0));
        let (phi, _) = damping_ramp(er * (1.0 - 1e-9), er);
        assert!((phi - 1.0).abs() < 1e-12);
        assert!((damping_ramp(0.5 * er, er).0 - 0.5).abs() < 1e-15);
        for r in [0.1, 0.3, 0.7, 0.9] {
            let e = r * er;
            let de = 1e-6 * er;
            let num = (damping_ramp(e + de, er).0 - damping_ramp(e - de, er).0) / (2.0 * de);
            let (_, d) = damping_ramp(e, er);
            assert!((d - num).abs() < 1e-6 * d, "{r}: {d} vs {num}");
        }
    }
}
