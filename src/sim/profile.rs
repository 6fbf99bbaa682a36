//! [`MoveProfile`]: a point-to-point feed move (trapezoidal velocity, or jerk-limited), the
//! set-point of a [`super::Servo`].
//!
//! The jerk-limited profile is the trapezoidal one filtered by a moving average of length
//! `T_j = a_max / j_max` (FIR-filter smoothing; Biagiotti & Melchiorri, "Trajectory Planning
//! for Automatic Machines and Robots", Springer 2008, ch. 4, trajectories by dynamic filters):
//!
//! ```text
//! x_j(t) = (1/T_j) ∫_{t−T_j}^{t} x_trap(s) ds,  v_j(t) = (x_trap(t) − x_trap(t − T_j)) / T_j,
//! a_j(t) = (v_trap(t) − v_trap(t − T_j)) / T_j
//! ```
//!
//! so `|v| ≤ v_max`, `|a| ≤ a_max` and `|jerk| ≤ a_max / T_j = j_max`, the move lasts `T_j`
//! longer, and position, velocity and acceleration are continuous. Everything is in closed form.

/// Position \[m\], velocity [m/s] and acceleration [m/s²] of a set-point at one time.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MotionPoint {
    /// Position \[m\].
    pub position: f64,
    /// Velocity [m/s].
    pub velocity: f64,
    /// Acceleration [m/s²].
    pub acceleration: f64,
}

impl MotionPoint {
    /// At rest at `position` \[m\].
    #[must_use]
    pub fn at_rest(position: f64) -> Self {
        MotionPoint {
            position,
            velocity: 0.0,
            acceleration: 0.0,
        }
    }
}

/// A parameter of a move that cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("move profile: `{parameter}` = {value}: expected {expected}")]
pub struct ProfileError {
    /// The parameter (`start`, `end`, `v_max`, `a_max`, `jerk`).
    pub parameter: &'static str,
    /// Its value.
    pub value: f64,
    /// What it must be.
    pub expected: &'static str,
}

/// A rest-to-rest move from `start` to `end` along the table axis; see the module docs.
#[derive(Debug, Clone, PartialEq)]
pub struct MoveProfile {
    start: f64,
    /// +1 or −1.
    dir: f64,
    /// |end − start| \[m\].
    distance: f64,
    /// Acceleration of the trapezoid [m/s²].
    a: f64,
    /// Peak velocity of the trapezoid (v_max, or less for a short, triangular move) [m/s].
    v_peak: f64,
    /// Acceleration time of the trapezoid \[s\].
    t_acc: f64,
    /// Constant-velocity time of the trapezoid \[s\].
    t_const: f64,
    /// Moving-average length (0: trapezoidal) \[s\].
    t_jerk: f64,
}

fn check(parameter: &'static str, value: f64, positive: bool) -> Result<(), ProfileError> {
    let ok = value.is_finite() && (!positive || value > 0.0);
    if ok {
        Ok(())
    } else {
        Err(ProfileError {
            parameter,
            value,
            expected: if positive {
                "a finite number > 0"
            } else {
                "a finite number"
            },
        })
    }
}

impl MoveProfile {
    /// Trapezoidal velocity: constant acceleration `a_max` [m/s²] up to `v_max` [m/s], cruise,
    /// constant deceleration (a triangle if the move is too short to reach `v_max`).
    pub fn trapezoidal(start: f64, end: f64, v_max: f64, a_max: f64) -> Result<Self, ProfileError> {
        check("start", start, false)?;
        check("end", end, false)?;
        check("v_max", v_max, true)?;
        check("a_max", a_max, true)?;
        let distance = (end - start).abs();
        let (t_acc, t_const, v_peak) = if distance >= v_max * v_max / a_max {
            (
                v_max / a_max,
                (distance - v_max * v_max / a_max) / v_max,
                v_max,
            )
        } else {
            let t = (distance / a_max).sqrt();
            (t, 0.0, a_max * t)
        };
        Ok(MoveProfile {
            start,
            dir: if end >= start { 1.0 } else { -1.0 },
            distance,
            a: a_max,
            v_peak,
            t_acc,
            t_const,
            t_jerk: 0.0,
        })
    }

    /// Jerk-limited: the trapezoid of [`MoveProfile::trapezoidal`] smoothed by a moving average
    /// of length `a_max / jerk` (`jerk` [m/s³] > 0); see the module docs.
    pub fn jerk_limited(
        start: f64,
        end: f64,
        v_max: f64,
        a_max: f64,
        jerk: f64,
    ) -> Result<Self, ProfileError> {
        check("jerk", jerk, true)?;
        let mut p = Self::trapezoidal(start, end, v_max, a_max)?;
        p.t_jerk = a_max / jerk;
        Ok(p)
    }

    /// Total duration of the move \[s\] (at rest at `end` afterwards).
    #[must_use]
    pub fn duration(&self) -> f64 {
        2.0 * self.t_acc + self.t_const + self.t_jerk
    }

    /// Peak velocity actually reached [m/s] (`v_max` unless the move is short).
    #[must_use]
    pub fn peak_velocity(&self) -> f64 {
        self.v_peak
    }

    /// The time window `(from, to)` \[s\] of the first phase at constant acceleration `a_max`
    /// (empty, `from ≥ to`, if the smoothing is longer than the acceleration phase).
    #[must_use]
    pub fn constant_acceleration_phase(&self) -> (f64, f64) {
        (self.t_jerk, self.t_acc)
    }

    fn trap_end(&self) -> f64 {
        2.0 * self.t_acc + self.t_const
    }

    /// Trapezoid: (distance, velocity, acceleration) at `t`, unsigned.
    fn trap(&self, t: f64) -> (f64, f64, f64) {
        let (a, ta, tc, d) = (self.a, self.t_acc, self.t_const, self.distance);
        let tt = self.trap_end();
        if t <= 0.0 {
            (0.0, 0.0, 0.0)
        } else if t <= ta {
            (0.5 * a * t * t, a * t, a)
        } else if t <= ta + tc {
            (0.5 * a * ta * ta + self.v_peak * (t - ta), self.v_peak, 0.0)
        } else if t < tt {
            let r = tt - t;
            (d - 0.5 * a * r * r, a * r, -a)
        } else {
            (d, 0.0, 0.0)
        }
    }

    /// `∫_0^t x_trap(s) ds` (unsigned).
    fn trap_integral(&self, t: f64) -> f64 {
        let (a, ta, tc, d) = (self.a, self.t_acc, self.t_const, self.distance);
        let tt = self.trap_end();
        let x_a = 0.5 * a * ta * ta;
        let i_acc = |t: f64| a * t * t * t / 6.0;
        let i_const = |t: f64| i_acc(ta) + x_a * (t - ta) + 0.5 * self.v_peak * (t - ta).powi(2);
        let tac = ta + tc;
        let i_dec = |t: f64| {
            i_const(tac) + d * (t - tac) - a / 6.0 * ((tt - tac).powi(3) - (tt - t).powi(3))
        };
        if t <= 0.0 {
            0.0
        } else if t <= ta {
            i_acc(t)
        } else if t <= tac {
            i_const(t)
        } else if t < tt {
            i_dec(t)
        } else {
            i_dec(tt) + d * (t - tt)
        }
    }

    /// Position, velocity and acceleration at time `t` \[s\] from the start of the move (at rest
    /// at `start` before 0, at `end` after [`MoveProfile::duration`]).
    #[must_use]
    pub fn at(&self, t: f64) -> MotionPoint {
        let (x, v, a) = if self.t_jerk > 0.0 {
            let tj = self.t_jerk;
            let (x1, v1, _) = self.trap(t);
            let (x0, v0, _) = self.trap(t - tj);
            let x = if t >= self.duration() {
                self.distance
            } else {
                (self.trap_integral(t) - self.trap_integral(t - tj)) / tj
            };
            (x, (x1 - x0) / tj, (v1 - v0) / tj)
        } else {
            self.trap(t)
        };
        MotionPoint {
            position: self.start + self.dir * x,
            velocity: self.dir * v,
            acceleration: self.dir * a,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn new_captures_errors() {
        let e = MoveProfile::trapezoidal(0.1, 0.2, 0.0, 1.0).unwrap_err();
        assert_eq!(e.parameter, "v_max");
        assert_eq!(
            e.to_string(),
            "move profile: `v_max` = 0: expected a finite number > 0"
        );
        assert_eq!(
            MoveProfile::trapezoidal(f64::NAN, 0.2, 0.1, 1.0)
                .unwrap_err()
                .parameter,
            "start"
        );
        assert_eq!(
            MoveProfile::trapezoidal(0.1, f64::INFINITY, 0.1, 1.0)
                .unwrap_err()
                .parameter,
            "end"
        );
        assert_eq!(
            MoveProfile::trapezoidal(0.1, 0.2, 0.1, -1.0)
                .unwrap_err()
                .parameter,
            "a_max"
        );
        assert_eq!(
            MoveProfile::jerk_limited(0.1, 0.2, 0.1, 1.0, 0.0)
                .unwrap_err()
                .parameter,
            "jerk"
        );
    }

    #[test]
    fn trapezoid_closed_form() {
        // 100 mm at 0.05 m/s, 0.5 m/s²: t_a = 0.1 s, cruise (0.1 − 0.005)/0.05 = 1.9 s
        let p = MoveProfile::trapezoidal(0.25, 0.15, 0.05, 0.5).unwrap();
        assert!((p.duration() - 2.1).abs() < 1e-12);
        let m = p.at(0.05);
        assert!((m.position - (0.25 - 0.5 * 0.5 * 0.05 * 0.05)).abs() < 1e-15);
        assert!((m.velocity + 0.025).abs() < 1e-15);
        assert_eq!(m.acceleration, -0.5);
        assert_eq!(p.at(1.0).velocity, -0.05);
        assert_eq!(p.at(3.0), MotionPoint::at_rest(0.15));
        // short move: a triangle, peak √(d·a)
        let p = MoveProfile::trapezoidal(0.0, 1e-3, 0.05, 0.5).unwrap();
        assert!((p.peak_velocity() - (1e-3f64 * 0.5).sqrt()).abs() < 1e-15);
    }

    #[test]
    fn jerk_limited_respects_its_limits_and_is_consistent() {
        let (v, a, j) = (0.03, 0.5, 50.0);
        let p = MoveProfile::jerk_limited(0.1, 0.13, v, a, j).unwrap();
        assert!((p.duration() - (2.0 * 0.06 + (0.03 - 0.0018) / 0.03 + 0.01)).abs() < 1e-12);
        let h = 1e-5;
        let n = (p.duration() / h) as usize + 10;
        let mut prev_a = 0.0;
        for k in 1..n {
            let t = k as f64 * h;
            let (m0, m, m1) = (p.at(t - h), p.at(t), p.at(t + h));
            assert!(m.velocity.abs() <= v * (1.0 + 1e-12));
            assert!(m.acceleration.abs() <= a * (1.0 + 1e-12));
            // jerk ≤ j (the acceleration is piecewise linear)
            assert!((m.acceleration - prev_a).abs() <= j * h * (1.0 + 1e-9));
            prev_a = m.acceleration;
            // velocity and acceleration are the derivatives of position and velocity
            let dx = (m1.position - m0.position) / (2.0 * h);
            assert!(
                (dx - m.velocity).abs() < 1e-7,
                "t = {t}: {dx} vs {}",
                m.velocity
            );
            let dv = (m1.velocity - m0.velocity) / (2.0 * h);
            assert!((dv - m.acceleration).abs() < 1e-3 * a + j * h);
        }
        assert!((p.at(p.duration()).position - 0.13).abs() < 1e-15);
        assert!((p.at(0.0).position - 0.1).abs() < 1e-15);
        let (t0, t1) = p.constant_acceleration_phase();
        assert!((p.at(0.5 * (t0 + t1)).acceleration - a).abs() < 1e-12);
    }
}
