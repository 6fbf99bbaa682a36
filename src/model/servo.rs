//! [`ServoSpec`]: the parameters of the drive's cascade position controller (position P,
//! velocity PI, current loop as a first-order low-pass), read by [`crate::sim::Servo`].
//!
//! The servo belongs to the time-domain path only. The linear analysis (`modes`, `frf`) is the
//! **open-loop** mechanics: a servo in the model file changes none of its output.

use serde::{Deserialize, Serialize};

/// Which measurement closes the position loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PositionFeedback {
    /// Semi-closed loop: the motor encoder, `x = x_start + p·θ_motor` (the elastic deformation
    /// between motor and table is not seen by the controller). File value `motor-encoder`.
    MotorEncoder,
    /// Closed loop: a linear scale on the table, `x = x_start + table.disp.x`. File value
    /// `linear-scale`.
    LinearScale,
}

impl PositionFeedback {
    /// The name used in model files (`motor-encoder`, `linear-scale`).
    #[must_use]
    pub fn id(self) -> &'static str {
        match self {
            PositionFeedback::MotorEncoder => "motor-encoder",
            PositionFeedback::LinearScale => "linear-scale",
        }
    }

    /// Parse a file value (`motor-encoder`, `linear-scale`).
    #[must_use]
    pub fn from_id(id: &str) -> Option<Self> {
        match id.trim() {
            "motor-encoder" => Some(PositionFeedback::MotorEncoder),
            "linear-scale" => Some(PositionFeedback::LinearScale),
            _ => None,
        }
    }
}

/// Cascade servo of the feed drive: a digital position and velocity controller sampled every
/// `sample_time` with a zero-order hold on its torque command, and the current loop modelled
/// as a first-order low-pass of bandwidth `current_bandwidth_hz` on that command.
///
/// ```text
/// ω_cmd = (K_v·(x_cmd − x) + k_ff·v_cmd) / p                      position loop  [rad/s]
/// T_cmd = K_p·(e_ω + (1/T_n)·∫e_ω dt),  e_ω = ω_cmd − ω_motor     velocity loop  [N·m]
///         limited to ±torque_limit (integrator clamped: anti-windup)
/// τ_c·dT/dt + T = T_cmd,  τ_c = 1/(2π f_c)                        current loop
/// ```
///
/// with `p = lead/2π`. The position loop runs in table units (metres): `K_v` is the industrial
/// "Kv factor" (1 1/s = 0.06 (m/min)/mm). The velocity loop always uses the motor's speed.
///
/// Not part of the linear analysis: modes and FRFs stay those of the open-loop mechanics.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ServoSpec {
    /// Position loop gain `K_v` \[1/s\], > 0: the following error at a constant feed `v` is
    /// `(1 − k_ff)·v / K_v`.
    pub position_gain: f64,
    /// Velocity loop proportional gain `K_p` [N·m·s/rad], > 0 (motor torque per motor speed
    /// error).
    pub velocity_gain: f64,
    /// Velocity loop integral (reset) time `T_n` \[s\], > 0; `None`: a proportional velocity
    /// loop.
    pub velocity_integral_time: Option<f64>,
    /// Bandwidth of the current (torque) loop `f_c` \[Hz\], > 0: a first-order low-pass with
    /// time constant `1/(2π f_c)`.
    pub current_bandwidth_hz: f64,
    /// Largest motor torque magnitude [N·m], > 0.
    pub torque_limit: f64,
    /// Sample time of the position and velocity loops \[s\], > 0 (the torque command is held
    /// between samples).
    pub sample_time: f64,
    /// Velocity feed-forward gain `k_ff` \[-\], in \[0, 1\] (0: none, 1: full).
    pub velocity_feedforward: f64,
    /// Which measurement closes the position loop.
    pub position_feedback: PositionFeedback,
}

impl ServoSpec {
    /// Time constant of the current loop `τ_c = 1/(2π f_c)` \[s\].
    #[must_use]
    pub fn current_time_constant(&self) -> f64 {
        1.0 / (std::f64::consts::TAU * self.current_bandwidth_hz)
    }
}
