//! Loads that reach the table through joints: bodies of the caller's world hanging on the
//! table by Rapier joints (a weld, a spindle on its revolute joint, a chain of them).
//!
//! Rapier's joint impulses are no load measurement (they hold the last solver iteration's
//! impulse only: a 1 kg body on a weld reads 9.81 N with 1 iteration and 2.45 N with 4,
//! `../shared/CRATES.md`). The load is taken from the hanging bodies' own dynamics instead:
//! Newton and Euler for the set of dynamic bodies connected to the table through joints (and
//! to nothing else), `F = Σ m_i (g − a_i)` at their centres of mass and
//! `τ_i = −(I_i α_i + ω_i × I_i ω_i)` about them, with `a_i`, `α_i` from their Rapier
//! velocities over the step (world inertia `I_i`).

use super::drive::{FeedDrive, SimError};
use super::embed::Coupling;
use super::wrench::Wrench;
use crate::urdf::rapier::vec_from_rapier;
use nalgebra::{Matrix3, Point3, Quaternion, UnitQuaternion, Vector3};
use rapier3d_f64::prelude::{ImpulseJointSet, RigidBodyHandle, RigidBodySet};

/// The dynamic bodies connected to `table` through joints, not through `table` itself or a
/// non-dynamic body.
pub(super) fn hanging(
    table: RigidBodyHandle,
    bodies: &RigidBodySet,
    joints: &ImpulseJointSet,
) -> Vec<RigidBodyHandle> {
    let mut found: Vec<RigidBodyHandle> = Vec::new();
    let mut stack = vec![table];
    while let Some(b) = stack.pop() {
        for (h1, h2, _, _) in joints.attached_joints(b) {
            let other = if h1 == b { h2 } else { h1 };
            if other == table || found.contains(&other) {
                continue;
            }
            if bodies.get(other).is_some_and(|o| o.is_dynamic()) {
                found.push(other);
                stack.push(other);
            }
        }
    }
    found
}

impl FeedDrive {
    /// The motor torque that holds still the drive's moving parts and the bodies hanging on
    /// its table by `joints` (their weight along the axis, `−(Σ m_i g)·x̂ · p`), from the
    /// static balance [N·m]: [`FeedDrive::holding_torque`] plus the hanging bodies' share.
    #[must_use]
    pub fn holding_torque_with(&self, bodies: &RigidBodySet, joints: &ImpulseJointSet) -> f64 {
        let own = self.holding_torque();
        let Some(l) = &self.rapier else { return own };
        let m: f64 = hanging(l.table, bodies, joints)
            .iter()
            .map(|&h| bodies[h].mass())
            .sum();
        let g_axis = (self.frame().rotation.inverse() * self.opts.gravity).x;
        own - m * g_axis * self.linear.model().screw.lead_per_rad()
    }

    /// Read the load that the bodies hanging on the table by joints (`joints`: the caller's
    /// impulse joints) put on it over the last pipeline step of length `dt` (module doc:
    /// Newton–Euler of those bodies, not Rapier's joint impulses). Returns it in world
    /// coordinates about the nut centre.
    ///
    /// With the kinematic coupling the load is fed back to the drive in its next step (one
    /// step late, like [`FeedDrive::read_contacts`]): the hanging bodies' inertia is then an
    /// explicit added mass, so the run ends with [`SimError::AddedMass`] when their mass
    /// exceeds [`SimOptions::added_mass_limit`](super::SimOptions) of the table mass. With the
    /// dynamic coupling Rapier solves the joints with the table in the same step and has
    /// already applied the load: the call only returns it. The first read after attach sees
    /// the bodies at rest (their weight).
    pub fn read_joint_loads(
        &mut self,
        bodies: &RigidBodySet,
        joints: &ImpulseJointSet,
        dt: f64,
    ) -> Result<Wrench, SimError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(SimError::BadStep { dt });
        }
        let Some(l) = &self.rapier else {
            return Err(SimError::NotAttached("read_joint_loads"));
        };
        let frame = self.frame();
        let t6 = self.table6;
        let nut = (frame * Point3::new(self.x0 + t6[0], t6[1], t6[2])).coords;
        let g = self.opts.gravity;
        let mut w = Wrench::zero_at(nut);
        let mut now = Vec::new();
        let mut mass = 0.0;
        for h in hanging(l.table, bodies, joints) {
            let b = &bodies[h];
            let v = vec_from_rapier(&b.linvel());
            let om = vec_from_rapier(&b.angvel());
            let (a, alpha) = l
                .joint_prev
                .iter()
                .find(|(p, _, _)| *p == h)
                .map_or((Vector3::zeros(), Vector3::zeros()), |(_, v0, w0)| {
                    ((v - v0) / dt, (om - w0) / dt)
                });
            let r = crate::urdf::rapier::pose_from_rapier(b.position()).rotation;
            let mp = b.mass_properties().local_mprops;
            let i_local = Matrix3::from_diagonal(&vec_from_rapier(&mp.principal_inertia()));
            let q = mp.principal_inertia_local_frame;
            let rot = r * UnitQuaternion::from_quaternion(Quaternion::new(q.w, q.x, q.y, q.z));
            let i_w = rot.to_rotation_matrix() * i_local * rot.to_rotation_matrix().transpose();
            w = w.plus(&Wrench {
                force: (g - a) * b.mass(),
                torque: -(i_w * alpha + om.cross(&(i_w * om))),
                point: vec_from_rapier(&b.center_of_mass()),
            });
            mass += b.mass();
            now.push((h, v, om));
        }
        if !w.is_finite() {
            return Err(SimError::NonFinite { t: self.time() });
        }
        let kinematic = matches!(l.coupling, Coupling::Kinematic);
        if let Some(l) = self.rapier.as_mut() {
            l.joint_prev = now;
        }
        if kinematic {
            let table_mass = self.linear.model().table_mass().mass;
            if mass > self.opts.added_mass_limit * table_mass {
                return Err(SimError::AddedMass {
                    t: self.time(),
                    mass,
                    compensated: 0.0,
                    uncompensated: mass,
                    limit: self.opts.added_mass_limit,
                    table_mass,
                });
            }
            self.joint_load = self.wrench_to_local(&w);
        }
        Ok(w)
    }
}
