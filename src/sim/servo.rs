//! [`Servo`]: the cascade position controller of a feed drive (position P → velocity PI with
//! anti-windup at the torque limit → current loop as a first-order low-pass → motor torque),
//! sampled every `sample_time` with a zero-order hold, with the parameters of a
//! [`ServoSpec`] (the `<servo>` element of the model file).
//!
//! The controller laws are in [`ServoSpec`]'s docs. Per controller sample `k` (time `t_k`):
//!
//! ```text
//! ω_cmd = (K_v·(x_cmd − x) + k_ff·v_cmd) / p,   e_ω = ω_cmd − ω_motor
//! I_k   = I_{k−1} + K_p·T_s/T_n·e_ω            (backward rectangle; held while the output is
//!                                              saturated in the direction of e_ω: clamping
//!                                              anti-windup, Åström & Hägglund, "Advanced PID
//!                                              Control", ISA 2006, §3.5; |I| ≤ T_max)
//! T_cmd = clamp(K_p·e_ω + I_k, ±T_max)          held until t_{k+1}
//! ```
//!
//! and the current loop advances exactly for the held command over any step `h`:
//! `T ← T_cmd + (T − T_cmd)·e^{−h/τ_c}` (the step response `1 − e^{−t/τ_c}` of a first-order
//! low-pass). The velocity is the motor's (`motor.angvel`, an ideal speed measurement).
//!
//! [`Servo::step`] does one time step of a [`FeedDrive`]: it reads the feedback (`motor.angle`,
//! `motor.angvel`, or `table.disp.x` with a linear scale), samples the controller when a sample
//! is due, advances the current loop and sets `motor.torque`. The drive takes inputs as
//! piecewise linear in time, so the torque over a step goes linearly from its value at the
//! start to the current loop's value at the end (a step of `τ_c/5` or less keeps that close to
//! the exponential). Use a drive step that divides the sample time: samples fall on the first
//! step boundary at or after each sample instant.
//!
//! ```
//! use feeddrive::sim::{FeedDrive, MoveProfile, Servo, SimOptions};
//! let model = feeddrive::model::samples::default_drive();
//! let mut drive = FeedDrive::new(&model, 0.2, &SimOptions::default()).unwrap();
//! let mut servo = Servo::from_model(&model).unwrap();
//! // 0.1 mm at up to 2 cm/s, 0.5 m/s², jerk 100 m/s³
//! let profile = MoveProfile::jerk_limited(0.2, 0.2001, 0.02, 0.5, 100.0).unwrap();
//! let dt = servo.sample_time() / 5.0;
//! while drive.time() < 0.3 {
//!     let cmd = profile.at(drive.time());
//!     servo.step(&mut drive, &cmd, dt).unwrap();
//! }
//! // the move takes 33 ms; 0.3 s after its start the table is at the target within 1 µm
//! assert!((profile.duration() - 0.0333).abs() < 1e-4);
//! assert!((drive.table_position() - 0.2001).abs() < 1e-6);
//! ```

use super::{FeedDrive, MotionPoint, SimError};
use crate::model::{DriveModel, ModelError, PositionFeedback, ServoSpec};

/// Why the servo cannot run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ServoError {
    /// The model has no servo.
    #[error("the model has no servo; expected a <servo …/> element in <feed_drive> (model field `servo`)")]
    NoServo,
    /// A servo parameter is out of range.
    #[error(transparent)]
    Spec(#[from] ModelError),
    /// The lead is not usable.
    #[error("lead {lead} m/rev: expected a finite number > 0")]
    BadLead {
        /// The lead [m/rev].
        lead: f64,
    },
    /// Time, step or input values that cannot be used.
    #[error("servo at t = {t} s: {problem}")]
    BadInput {
        /// Time \[s\].
        t: f64,
        /// What is wrong, with the values.
        problem: String,
    },
    /// The drive stopped.
    #[error(transparent)]
    Sim(#[from] SimError),
}

/// The measurements the controller reads at a sample.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Feedback {
    /// Measured table position \[m\] (motor encoder × p, or linear scale).
    pub position: f64,
    /// Motor angular velocity [rad/s].
    pub motor_velocity: f64,
}

/// The cascade servo; see the module docs.
#[derive(Debug, Clone)]
pub struct Servo {
    spec: ServoSpec,
    /// `lead / 2π` [m/rad].
    p: f64,
    tau: f64,
    /// Integrator of the velocity loop, as a torque [N·m].
    integral: f64,
    /// Held torque command [N·m].
    command: f64,
    /// Current-loop output: the motor torque [N·m].
    torque: f64,
    /// Time of the next sample (`None` before the first).
    next_sample: Option<f64>,
    saturated: bool,
}

/// The rigid inertia the motor sees [kg·m²]: `J_motor + J_screw + m_table p²` (rotor, the
/// screw's polar inertia `ρ π d⁴ L / 32` with its nominal diameter, the table with its payload
/// through `p = lead/(2π)`).
#[must_use]
pub fn reflected_inertia(model: &DriveModel) -> f64 {
    let s = &model.screw;
    let j_screw = s.density * std::f64::consts::PI * s.nominal_diameter.powi(4) / 32.0 * s.length;
    model.motor.inertia + j_screw + model.table_mass().mass * s.lead_per_rad().powi(2)
}

impl Servo {
    /// A servo with `spec` on a screw of `lead` [m/rev], at rest (zero torque, empty
    /// integrator).
    pub fn new(spec: &ServoSpec, lead: f64) -> Result<Self, ServoError> {
        spec.validate()?;
        if !(lead.is_finite() && lead > 0.0) {
            return Err(ServoError::BadLead { lead });
        }
        Ok(Servo {
            spec: spec.clone(),
            p: lead / std::f64::consts::TAU,
            tau: spec.current_time_constant(),
            integral: 0.0,
            command: 0.0,
            torque: 0.0,
            next_sample: None,
            saturated: false,
        })
    }

    /// The servo of a model (its `servo` and `screw.lead`).
    pub fn from_model(model: &DriveModel) -> Result<Self, ServoError> {
        let spec = model.servo.as_ref().ok_or(ServoError::NoServo)?;
        Self::new(spec, model.screw.lead)
    }

    /// The servo of a model with its velocity gain retuned for the model's moving mass: `K_p`
    /// set so that the velocity-loop crossover `K_p / J` is `crossover_hz`, with `J` the
    /// reflected inertia at the motor ([`reflected_inertia`]); the position gain, integral time
    /// and the rest stay. A table that carries more (a stacked axis, a payload) keeps the
    /// servo's bandwidth this way. The default drive's servo is tuned for 59 Hz
    /// (`urdf/feed_drive.urdf`, servo comment: 0.17 N·m·s/rad on 4.58e-4 kg·m²).
    pub fn retuned_for(model: &DriveModel, crossover_hz: f64) -> Result<Self, ServoError> {
        if !(crossover_hz.is_finite() && crossover_hz > 0.0) {
            return Err(ServoError::BadInput {
                t: 0.0,
                problem: format!(
                    "velocity-loop crossover {crossover_hz} Hz; expected a finite frequency > 0"
                ),
            });
        }
        let mut spec = model.servo.clone().ok_or(ServoError::NoServo)?;
        spec.velocity_gain = std::f64::consts::TAU * crossover_hz * reflected_inertia(model);
        Self::new(&spec, model.screw.lead)
    }

    /// Start as if the servo had been holding `torque` [N·m] before t = 0 (its integrator, held
    /// command and current loop at that torque): a vertical axis that holds its weight from
    /// the start ([`FeedDrive::holding_torque`]) instead of dropping until the integrator has
    /// caught up. `|torque|` must not exceed the torque limit.
    pub fn hold(&mut self, torque: f64) -> Result<(), ServoError> {
        if !(torque.is_finite() && torque.abs() <= self.spec.torque_limit) {
            return Err(ServoError::BadInput {
                t: 0.0,
                problem: format!(
                    "holding torque {torque} N·m; expected a finite torque within the limit ±{} N·m",
                    self.spec.torque_limit
                ),
            });
        }
        self.integral = torque;
        self.command = torque;
        self.torque = torque;
        Ok(())
    }

    /// The parameters.
    #[must_use]
    pub fn spec(&self) -> &ServoSpec {
        &self.spec
    }

    /// Controller sample time \[s\].
    #[must_use]
    pub fn sample_time(&self) -> f64 {
        self.spec.sample_time
    }

    /// Motor torque now (current-loop output) [N·m].
    #[must_use]
    pub fn torque(&self) -> f64 {
        self.torque
    }

    /// Torque command held since the last sample [N·m] (within ±`torque_limit`).
    #[must_use]
    pub fn command(&self) -> f64 {
        self.command
    }

    /// The velocity integrator as a torque [N·m].
    #[must_use]
    pub fn integral(&self) -> f64 {
        self.integral
    }

    /// Was the torque command limited at the last sample?
    #[must_use]
    pub fn saturated(&self) -> bool {
        self.saturated
    }

    /// Controller at time `t` \[s\]: if a sample is due (the first call, or `t` at or past the
    /// next sample instant), compute a new torque command from the set-point and the
    /// measurements and hold it; otherwise keep the held one. Returns the held command [N·m].
    ///
    /// Errors if a value is not finite, time runs backwards, or a whole sample period was
    /// skipped.
    pub fn update(
        &mut self,
        setpoint: &MotionPoint,
        feedback: &Feedback,
        t: f64,
    ) -> Result<f64, ServoError> {
        let ts = self.spec.sample_time;
        let bad = |problem: String| Err(ServoError::BadInput { t, problem });
        let values = [
            ("set-point position", setpoint.position),
            ("set-point velocity", setpoint.velocity),
            ("measured position", feedback.position),
            ("measured motor velocity", feedback.motor_velocity),
            ("time", t),
        ];
        if let Some((what, v)) = values.iter().find(|(_, v)| !v.is_finite()) {
            return bad(format!("{what} is {v}; expected a finite number"));
        }
        let eps = 1e-9 * ts;
        match self.next_sample {
            Some(next) if t < next - eps => {
                if t < next - ts - eps {
                    return bad(format!(
                        "time runs backwards (the last sample was at {} s)",
                        next - ts
                    ));
                }
                return Ok(self.command);
            }
            Some(next) if t > next + ts + eps => {
                return bad(format!(
                    "the sample due at {next} s and the next one were skipped; expected calls \
                     at least every sample time {ts} s"
                ));
            }
            Some(next) => self.next_sample = Some(next + ts),
            None => self.next_sample = Some(t + ts),
        }
        let s = &self.spec;
        let kp = s.velocity_gain;
        let t_max = s.torque_limit;
        let w_cmd = (s.position_gain * (setpoint.position - feedback.position)
            + s.velocity_feedforward * setpoint.velocity)
            / self.p;
        let e_w = w_cmd - feedback.motor_velocity;
        let u = match s.velocity_integral_time {
            Some(tn) => {
                let tried = self.integral + kp * ts / tn * e_w;
                let u = kp * e_w + tried;
                // clamping: no integration that drives a saturated output further out
                if u.abs() > t_max && u.signum() == e_w.signum() {
                    kp * e_w + self.integral
                } else {
                    self.integral = tried.clamp(-t_max, t_max);
                    kp * e_w + self.integral
                }
            }
            None => kp * e_w,
        };
        self.saturated = u.abs() > t_max;
        self.command = u.clamp(-t_max, t_max);
        Ok(self.command)
    }

    /// Advance the current loop by `h` \[s\] with the held command; returns the motor torque at
    /// the end [N·m] (exact for the held command).
    pub fn advance_current_loop(&mut self, h: f64) -> f64 {
        let decay = (-h.max(0.0) / self.tau).exp();
        self.torque = self.command + (self.torque - self.command) * decay;
        self.torque
    }

    /// The measurements of `drive` this servo uses: position from the motor encoder
    /// (`x_start + p·motor.angle`) or the linear scale (`table.disp.x`), as set in the spec,
    /// and `motor.angvel`.
    pub fn feedback(&self, drive: &FeedDrive) -> Result<Feedback, ServoError> {
        let disp = drive.output("table.disp.x")?;
        let position = match self.spec.position_feedback {
            PositionFeedback::MotorEncoder => {
                let start = drive.table_position() - disp;
                start + self.p * drive.output("motor.angle")?
            }
            PositionFeedback::LinearScale => drive.table_position(),
        };
        Ok(Feedback {
            position,
            motor_velocity: drive.output("motor.angvel")?,
        })
    }

    /// One step `dt` \[s\] of `drive` under this servo with the set-point `setpoint` at the
    /// drive's current time: feedback, controller (if a sample is due), current loop,
    /// `motor.torque`, drive step. Returns the motor torque at the end of the step [N·m].
    ///
    /// `dt` must not exceed the sample time.
    pub fn step(
        &mut self,
        drive: &mut FeedDrive,
        setpoint: &MotionPoint,
        dt: f64,
    ) -> Result<f64, ServoError> {
        let t = drive.time();
        let ts = self.spec.sample_time;
        if !(dt.is_finite() && dt > 0.0 && dt <= ts * (1.0 + 1e-9)) {
            return Err(ServoError::BadInput {
                t,
                problem: format!(
                    "drive step {dt} s; expected a step > 0 and at most the sample time {ts} s"
                ),
            });
        }
        let fb = self.feedback(drive)?;
        self.update(setpoint, &fb, t)?;
        let torque = self.advance_current_loop(dt);
        drive.set_input("motor.torque", torque)?;
        drive.step(dt)?;
        Ok(torque)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::samples;

    fn servo() -> Servo {
        Servo::from_model(&samples::default_drive()).unwrap()
    }

    #[test]
    fn new_captures_errors() {
        let mut model = samples::default_drive();
        let spec = model.servo.clone().unwrap();
        assert!(matches!(
            Servo::new(&spec, 0.0),
            Err(ServoError::BadLead { .. })
        ));
        let mut bad = spec.clone();
        bad.torque_limit = 0.0;
        match Servo::new(&bad, 0.02) {
            Err(ServoError::Spec(e)) => assert_eq!(e.fields(), ["servo.torque_limit"]),
            other => panic!("{other:?}"),
        }
        model.servo = None;
        let e = Servo::from_model(&model).unwrap_err();
        assert!(e.to_string().contains("<servo …/>"), "{e}");
    }

    #[test]
    fn update_captures_errors() {
        let ts = servo().sample_time();
        let rest = MotionPoint::at_rest(0.2);
        let fb = Feedback {
            position: 0.2,
            motor_velocity: 0.0,
        };
        let mut s = servo();
        let e = s
            .update(
                &MotionPoint {
                    velocity: f64::NAN,
                    ..rest
                },
                &fb,
                0.0,
            )
            .unwrap_err();
        assert!(e.to_string().contains("set-point velocity is NaN"), "{e}");
        s.update(&rest, &fb, 1.0).unwrap();
        let e = s.update(&rest, &fb, 1.0 - 2.0 * ts).unwrap_err();
        assert!(e.to_string().contains("time runs backwards"), "{e}");
        let e = s.update(&rest, &fb, 1.0 + 3.0 * ts).unwrap_err();
        assert!(e.to_string().contains("were skipped"), "{e}");
        // on time: fine, and at rest on target the command is zero
        assert_eq!(s.update(&rest, &fb, 1.0 + ts).unwrap(), 0.0);
    }

    #[test]
    fn step_rejects_a_step_longer_than_the_sample_time() {
        let model = samples::default_drive();
        let mut drive = FeedDrive::new(&model, 0.2, &crate::sim::SimOptions::default()).unwrap();
        let mut s = servo();
        let rest = MotionPoint::at_rest(0.2);
        for dt in [2.0 * s.sample_time(), 0.0, f64::NAN] {
            let e = s.step(&mut drive, &rest, dt).unwrap_err();
            assert!(e.to_string().contains("at most the sample time"), "{e}");
        }
        assert_eq!(drive.time(), 0.0);
    }
}
