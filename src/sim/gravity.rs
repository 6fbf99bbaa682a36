//! Gravity along the screw: the weight of the drive's moving parts in the direction of the
//! screw axis.
//!
//! The drive's coordinates are deflections from the static equilibrium of its modelled masses.
//! Across the axis that equilibrium exists (the guideways and bearings carry the weight, and its
//! constant sag is left out of the coordinates); along the axis it does not: the table's weight
//! component `m_t g sin θ` (θ: the axis' inclination above the horizontal) passes through the
//! nut into the screw, turns it with the torque `m_t g sin θ · p` (`p = lead/(2π)`, DESIGN.md
//! § Conventions) against the motor, and pushes the screw's own weight component onto the
//! thrust bearing. That component is therefore a load of the drive: with gravity `g` in the
//! caller's world ([`SimOptions::gravity`](super::SimOptions)) and the drive frame's rotation
//! `R`, its axial part `g_x = (Rᵀ g)·x̂` loads every moving part with its weight along the axis,
//! `f_g = Tᵀ M r_x g_x` — the load of a base acceleration `−g_x x̂` (Einstein's equivalence,
//! the same `−Tᵀ M r a` as [`FeedDrive::set_base_acceleration`]).
//!
//! A vertical axis holding still then needs the motor torque `(m_table + m_payload) g p` (plus
//! friction), an inclined one `sin θ` of it, a horizontal one none (`tests/sim_gravity.rs`).

use super::drive::FeedDrive;
use nalgebra::Vector3;

impl FeedDrive {
    /// The component of gravity along the screw axis in the drive frame now [m/s²] (negative:
    /// pulling the table towards the thrust bearing). From [`SimOptions::gravity`](super::SimOptions)
    /// and the frame's orientation in the world ([`FeedDrive::frame`]; the world's axes without a
    /// Rapier world).
    #[must_use]
    pub fn gravity_along_axis(&self) -> f64 {
        self.gravity_axial
    }

    /// Recompute [`FeedDrive::gravity_along_axis`] from the frame's orientation now (at attach
    /// and whenever the base moves).
    pub(super) fn update_gravity(&mut self) {
        let g = self.frame().rotation.inverse() * self.opts.gravity;
        self.gravity_axial = if g.x.is_finite() { g.x } else { 0.0 };
    }

    /// The frame acceleration that loads the drive like the base acceleration and gravity
    /// along the axis together, in the drive frame [m/s²]: `a_base − g_x x̂`.
    pub(super) fn effective_base_acceleration(&self) -> Vector3<f64> {
        self.base_accel - Vector3::new(self.gravity_axial, 0.0, 0.0)
    }

    /// The motor torque that holds the drive still against gravity along the axis, from the
    /// rigid-body balance of the moving parts [N·m]: `−m_t g_x p`, with `m_t` the table's mass
    /// (payload included) and `p = lead/(2π)` (the screw's axial weight goes to the thrust
    /// bearing, not to the motor). Friction is not included.
    #[must_use]
    pub fn holding_torque(&self) -> f64 {
        let m = self.linear().model();
        let p = m.screw.lead / std::f64::consts::TAU;
        -m.table_mass().mass * self.gravity_axial * p
    }
}
