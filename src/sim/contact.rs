//! Contact loads on the drive's table, read from the caller's narrow phase after a pipeline step.
//!
//! Rapier stores, for every active contact point of a pair, the normal impulse `λ` and the two
//! friction impulses `(λ₁, λ₂)` the solver applied to the **first** collider's body during the
//! step (summed over the substeps). The normal one acts along `d = −n` (`n`: the manifold's
//! world normal, pointing from the first collider to the second); the friction ones along the
//! tangent basis the solver builds from `d` (`t₁ = d.orthonormal_vector()`, `t₂ = d × t₁`,
//! rapier3d 0.36 `compute_tangent_contact_directions`). The second body receives the opposite
//! impulse. Dividing the impulses of one step by the step gives the step-average force; its
//! moment is taken about the table's reference point with the contact points in world
//! coordinates.

use super::wrench::Wrench;
use crate::urdf::rapier::{pose_from_rapier, vec_from_rapier};
use nalgebra::{Point3, Vector3};
use rapier3d_f64::prelude::{
    ColliderHandle, ColliderSet, NarrowPhase, RigidBodyHandle, RigidBodySet,
};
use rapier3d_f64::utils::OrthonormalBasis;

/// What the caller's world did to the table during one step.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct TableContacts {
    /// Step-average contact load on the table (world frame).
    pub wrench: Wrench,
    /// Total mass of the dynamic bodies touching the table [kg].
    pub dynamic_mass: f64,
    /// The dynamic bodies touching the table.
    pub touching: Vec<RigidBodyHandle>,
}

/// Sum the contact impulses on `table_colliders` over the last pipeline step of length `dt`,
/// as a load about `point` (world).
pub(crate) fn table_contacts(
    narrow: &NarrowPhase,
    bodies: &RigidBodySet,
    colliders: &ColliderSet,
    table_colliders: &[ColliderHandle],
    point: Vector3<f64>,
    dt: f64,
) -> TableContacts {
    let mut force = Vector3::zeros();
    let mut torque = Vector3::zeros();
    let mut dynamic_mass = 0.0;
    let mut touching = Vec::new();
    let mut counted: Vec<ColliderHandle> = Vec::new();
    for &ch in table_colliders {
        for pair in narrow.contact_pairs_with(ch) {
            if !pair.has_any_active_contact() {
                continue;
            }
            let table_first = pair.collider1 == ch;
            let other = if table_first {
                pair.collider2
            } else {
                pair.collider1
            };
            if table_colliders.contains(&other) {
                continue;
            }
            let Some(own) = colliders.get(ch) else {
                continue;
            };
            let own_pose = pose_from_rapier(own.position());
            if !counted.contains(&other) {
                counted.push(other);
                if let Some(h) = colliders.get(other).and_then(|c| c.parent()) {
                    if let Some(b) = bodies.get(h) {
                        if b.is_dynamic() && !touching.contains(&h) {
                            dynamic_mass += b.mass();
                            touching.push(h);
                        }
                    }
                }
            }
            let sign = if table_first { 1.0 } else { -1.0 };
            for m in pair.solver_manifolds() {
                let d = -m.data.normal;
                let t1 = d.orthonormal_vector();
                let t2 = d.cross(t1);
                for p in &m.points {
                    let cd = &p.data;
                    if cd.impulse == 0.0
                        && cd.tangent_impulse.x == 0.0
                        && cd.tangent_impulse.y == 0.0
                    {
                        continue;
                    }
                    let j1 = d * cd.impulse + t1 * cd.tangent_impulse.x + t2 * cd.tangent_impulse.y;
                    let j = vec_from_rapier(&j1) * sign;
                    let local = if table_first { p.local_p1 } else { p.local_p2 };
                    let at = (own_pose * Point3::from(vec_from_rapier(&local))).coords;
                    force += j;
                    torque += (at - point).cross(&j);
                }
            }
        }
    }
    TableContacts {
        wrench: Wrench {
            force: force / dt,
            torque: torque / dt,
            point,
        },
        dynamic_mass,
        touching,
    }
}
