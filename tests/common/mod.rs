//! Scaffolding shared by the integration tests that put bodies into a Rapier world.

use feeddrive::sim::RapierWorld;
use nalgebra::Vector3;
use rapier3d_f64::prelude::*;

/// A dynamic cube of half-width `half` [m] and mass `mass` [kg] centred at `centre`, friction
/// 0.8, never asleep.
pub fn cube(w: &mut RapierWorld, centre: Vector3<f64>, half: f64, mass: f64) -> RigidBodyHandle {
    let b = w.bodies.insert(
        RigidBodyBuilder::dynamic()
            .translation(Vector::new(centre.x, centre.y, centre.z))
            .can_sleep(false)
            .build(),
    );
    let vol = (2.0 * half).powi(3);
    w.colliders.insert_with_parent(
        ColliderBuilder::cuboid(half, half, half)
            .density(mass / vol)
            .friction(0.8)
            .build(),
        b,
        &mut w.bodies,
    );
    b
}
