//! The dynamic coupling: Rapier integrates the drive's rigid bodies (the table, and the motor
//! rotor on its revolute joint), feeddrive the flexible screw and the elements between them.
//! The scheme, its accuracy and its stability are described in [`crate::sim`] § Dynamic
//! coupling.

use super::drive::{FeedDrive, SimError};
use super::embed::{Coupling, RapierLink};
use crate::urdf::rapier::{pose_from_rapier, vec_from_rapier, vec_to_rapier, RapierHandles};
use nalgebra::{Isometry3, Point3, Vector3, Vector6};
use rapier3d_f64::prelude::{ImpulseJointSet, RigidBody, RigidBodyHandle, RigidBodySet};

/// The dynamic coupling's state between the two syncs of a step.
#[derive(Debug, Clone)]
pub(super) struct DynamicState {
    /// The motor rotor is a dynamic body (with `coupling-compliance`; else it turns with the
    /// screw and is kinematic).
    motor_dynamic: bool,
    /// The table has all six coordinates (`guideway-compliance`) and no Rapier joint; else it
    /// keeps its prismatic joint and only its axial coordinate is the drive's.
    table_free: bool,
    /// What [`FeedDrive::sync_to_rapier`] set, for [`FeedDrive::sync_from_rapier`].
    pending: Option<Pending>,
    /// The drive's step count at the last [`FeedDrive::sync_from_rapier`] (or the attach).
    synced_at: u64,
}

/// The velocities set on one body for one step (world axes, linear at the centre of mass).
#[derive(Debug, Clone, Copy)]
struct BodyStep {
    /// Drift velocities.
    v_d: Vector3<f64>,
    w_d: Vector3<f64>,
    /// The solution's velocities at the end of the step.
    v_end: Vector3<f64>,
    w_end: Vector3<f64>,
}

#[derive(Debug, Clone, Copy)]
struct Pending {
    h: f64,
    /// Drive steps since the last read-back (one expected).
    steps: u64,
    table: BodyStep,
    motor: Option<BodyStep>,
}

impl DynamicState {
    /// Whether Rapier integrates body `h` (the table, the rotor when it is dynamic).
    pub(super) fn integrates(&self, l: &RapierLink, h: RigidBodyHandle) -> bool {
        h == l.table || (self.motor_dynamic && h == l.motor)
    }
}

/// Set the drift velocities that carry `b` from its pose to `target` over `h`.
fn drift(b: &mut RigidBody, target: &Isometry3<f64>, h: f64) -> (Vector3<f64>, Vector3<f64>) {
    let now = pose_from_rapier(b.position());
    let com = Point3::from(vec_from_rapier(&b.local_center_of_mass()));
    let v = ((target * com) - (now * com)) / h;
    let w = (target.rotation * now.rotation.inverse()).scaled_axis() / h;
    b.set_linvel(vec_to_rapier(&v), true);
    b.set_angvel(vec_to_rapier(&w), true);
    (v, w)
}

/// Make a body free of everything Rapier would add beyond its contacts and joints.
fn free_of_rapier_loads(b: &mut RigidBody) {
    b.set_gravity_scale(0.0, true);
    b.set_linear_damping(0.0);
    b.set_angular_damping(0.0);
    b.enable_gyroscopic_forces(false);
    b.set_allow_fast_rotation(true);
    b.activation_mut().sleeping = false;
    b.set_linvel(vec_to_rapier(&Vector3::zeros()), true);
    b.set_angvel(vec_to_rapier(&Vector3::zeros()), true);
}

impl FeedDrive {
    /// Attach the drive to the caller's Rapier world with Rapier integrating its rigid bodies
    /// (the dynamic coupling, [`crate::sim`] § Dynamic coupling): the table becomes a free
    /// dynamic body held by the drive's guideway and nut elements (with `guideway-compliance`;
    /// without it the table keeps its prismatic joint), the motor rotor a dynamic body on its
    /// revolute joint (with `coupling-compliance`; without it it turns with the screw), the
    /// flexible screw a kinematic body that follows the drive. Other joints of the drive are
    /// removed. The drive must be at rest, the bodies inserted with the table at its start
    /// position (`RapierOptions::table_position`), the base body fixed.
    ///
    /// Per step: [`FeedDrive::step`], [`FeedDrive::sync_to_rapier`], the pipeline step,
    /// [`FeedDrive::sync_from_rapier`].
    pub fn attach_to_rapier_dynamic(
        &mut self,
        handles: &RapierHandles,
        bodies: &mut RigidBodySet,
        joints: &mut ImpulseJointSet,
    ) -> Result<(), SimError> {
        let cols = self.body_cols;
        let m = self.linear.model();
        if cols.table[0].is_none() {
            return Err(SimError::Coupling(
                "the table's axial motion is not a coordinate of its own in this model".to_string(),
            ));
        }
        let table_free = cols.table.iter().all(Option::is_some);
        let motor_dynamic = cols.motor.is_some();
        if self.v.amax() != 0.0 || self.time() != 0.0 {
            return Err(SimError::Coupling(format!(
                "attach the drive at rest, before its first step (t = {} s)",
                self.time()
            )));
        }
        let mut keep = Vec::new();
        if motor_dynamic {
            keep.push(m.motor.joint.clone());
        }
        if !table_free {
            keep.push(m.table.joint.clone());
        }
        for name in &keep {
            if !handles.joints.contains_key(name) {
                return Err(SimError::Coupling(format!(
                    "joint `{name}` is not among the Rapier handles: the dynamic coupling keeps it"
                )));
            }
        }
        let link = self.link_to(
            handles,
            bodies,
            Coupling::Dynamic(Box::new(DynamicState {
                motor_dynamic,
                table_free,
                pending: None,
                synced_at: self.steps,
            })),
        )?;
        if bodies[link.base].is_dynamic() {
            return Err(SimError::Coupling(format!(
                "the base body of link `{}` is dynamic: the dynamic coupling needs a fixed frame",
                m.base_link
            )));
        }
        for (name, j) in &handles.joints {
            if !keep.contains(name) {
                joints.remove(*j, true);
            }
        }
        let mut kinematic = vec![link.screw];
        if !motor_dynamic {
            kinematic.push(link.motor);
        }
        for h in kinematic {
            bodies[h].set_body_type(
                rapier3d_f64::prelude::RigidBodyType::KinematicPositionBased,
                true,
            );
        }
        let mut dynamic = vec![link.table];
        if motor_dynamic {
            dynamic.push(link.motor);
        }
        for h in dynamic {
            let b = &mut bodies[h];
            b.set_body_type(rapier3d_f64::prelude::RigidBodyType::Dynamic, true);
            free_of_rapier_loads(b);
        }
        // Rapier shares contact and joint impulses by its masses: the table body gets the
        // model's table mass (with the payload the model carries), in the table frame (the
        // body's frame); its colliders have zero density
        let tm = m.table_mass();
        let inertia = rapier3d_f64::math::Matrix::from_cols(
            vec_to_rapier(&tm.inertia.column(0).into_owned()),
            vec_to_rapier(&tm.inertia.column(1).into_owned()),
            vec_to_rapier(&tm.inertia.column(2).into_owned()),
        );
        bodies[link.table].set_additional_mass_properties(
            rapier3d_f64::prelude::MassProperties::with_inertia_matrix(
                vec_to_rapier(&tm.com),
                tm.mass,
                inertia,
            ),
            true,
        );
        self.rapier = Some(link);
        self.update_gravity();
        Ok(())
    }

    /// Set the drift velocities of the dynamic bodies towards `poses` (the solution now) and
    /// remember them with the solution's end velocities.
    pub(super) fn push_drift(
        &mut self,
        bodies: &mut RigidBodySet,
        poses: &[(RigidBodyHandle, Isometry3<f64>); 3],
    ) {
        let h = self.step_size();
        let (psi_dot, t_dot, theta_dot) = {
            let v6 = self.table_velocity_local();
            (
                Vector3::new(v6[3], v6[4], v6[5]),
                Vector3::new(v6[0], v6[1], v6[2]),
                self.motor_velocity(),
            )
        };
        let Some(l) = self.rapier.as_ref() else {
            return;
        };
        let Coupling::Dynamic(d) = &l.coupling else {
            return;
        };
        let fr = l.frame0_rotation();
        let end =
            |b: &RigidBody, target: &Isometry3<f64>, w_end: Vector3<f64>, lin: Vector3<f64>| {
                let com = target * Point3::from(vec_from_rapier(&b.local_center_of_mass()));
                lin + w_end.cross(&(com.coords - target.translation.vector))
            };
        let Some(tb) = bodies.get_mut(l.table) else {
            return;
        };
        let (v_d, w_d) = drift(tb, &poses[2].1, h);
        let w_end = fr * psi_dot;
        let table = BodyStep {
            v_d,
            w_d,
            v_end: end(tb, &poses[2].1, w_end, fr * t_dot),
            w_end,
        };
        let motor = if d.motor_dynamic {
            bodies.get_mut(l.motor).map(|mb| {
                let (v_d, w_d) = drift(mb, &poses[0].1, h);
                let w_end = l.axis_world() * theta_dot;
                BodyStep {
                    v_d,
                    w_d,
                    v_end: end(mb, &poses[0].1, w_end, Vector3::zeros()),
                    w_end,
                }
            })
        } else {
            None
        };
        let steps = self.steps;
        if let Some(Coupling::Dynamic(d)) = self.rapier.as_mut().map(|l| &mut l.coupling) {
            d.pending = Some(Pending {
                h,
                steps: steps - d.synced_at,
                table,
                motor,
            });
        }
    }

    /// Read the dynamic bodies back after the pipeline step of length `dt` (dynamic coupling;
    /// without it this does nothing): their poses become the drive's body coordinates, their
    /// velocities the solution's end velocities plus what the world (contacts, joints) changed
    /// during the step — written to the bodies too — and the energy that change brought is
    /// booked as the world's work. The drive's next [`FeedDrive::step`] starts from there.
    pub fn sync_from_rapier(&mut self, bodies: &mut RigidBodySet, dt: f64) -> Result<(), SimError> {
        let Some(l) = self.rapier.as_ref() else {
            return Err(SimError::NotAttached("sync_from_rapier"));
        };
        let Coupling::Dynamic(d) = &l.coupling else {
            return Ok(());
        };
        let Some(p) = d.pending else {
            return Ok(());
        };
        let table_free = d.table_free;
        if !(dt.is_finite() && (dt - p.h).abs() <= 1e-12 * p.h) {
            return Err(SimError::StepMismatch {
                drive_dt: p.h,
                rapier_dt: dt,
            });
        }
        if p.steps != 1 {
            return Err(SimError::Coupling(format!(
                "{} drive steps between two pipeline steps: with the dynamic coupling the drive \
                 takes exactly one step (then sync_to_rapier) before each pipeline step",
                p.steps
            )));
        }
        let cols = self.body_cols;
        let n_table = if table_free { 6 } else { 1 };
        if cols.table[..n_table].iter().any(Option::is_none)
            || (p.motor.is_some() && cols.motor.is_none())
        {
            return Err(SimError::Coupling(
                "the drive's body coordinates changed since attach".to_string(),
            ));
        }
        let model = self.linear.model();
        let missing = |link: &str| SimError::MissingBody(link.to_string());
        if let Some(b) = bodies.get(l.base) {
            let moved = pose_from_rapier(b.position()).inverse() * l.base0_pose();
            if moved.translation.vector.norm() > 1e-12 || moved.rotation.angle() > 1e-12 {
                return Err(SimError::Coupling(format!(
                    "the base body of link `{}` moved: the dynamic coupling needs a fixed frame",
                    model.base_link
                )));
            }
        }
        let (v6_solution, rate_solution) = (self.table_velocity_local(), self.motor_velocity());
        let fr_inv = l.frame0_rotation().inverse();
        // the table: pose → coordinates; velocity: solution + the world's change
        let tb = bodies
            .get(l.table)
            .ok_or_else(|| missing(&model.table.link))?;
        let pose = pose_from_rapier(tb.position());
        let t6 = l.table_coords(&pose);
        let dv = vec_from_rapier(&tb.linvel()) - p.table.v_d;
        let dw = vec_from_rapier(&tb.angvel()) - p.table.w_d;
        // (fixed arrays: no allocation per step)
        let mut writes = [(l.table, p.table.v_end + dv, p.table.w_end + dw); 2];
        let mut n_writes = 1;
        let com = vec_from_rapier(&tb.center_of_mass());
        let dt_nut = fr_inv * (dv - dw.cross(&(com - pose.translation.vector)));
        let dpsi = fr_inv * dw;
        let dv6 = Vector6::new(dt_nut.x, dt_nut.y, dt_nut.z, dpsi.x, dpsi.y, dpsi.z);
        let v6 = v6_solution + dv6;
        let mut set = [(0, 0.0, 0.0); 7];
        let mut n_set = 0;
        for i in 0..n_table {
            if let Some(c) = cols.table[i] {
                set[n_set] = (c, t6[i], v6[i]);
                n_set += 1;
            }
        }
        // the motor rotor: angle (the turn nearest the solution's) and axial angular velocity
        if let (Some(mp), Some(c)) = (p.motor, cols.motor) {
            let mb = bodies
                .get(l.motor)
                .ok_or_else(|| missing(&model.motor.link))?;
            let angle = l.motor_angle(&pose_from_rapier(mb.position()), self.motor_angle);
            let dv = vec_from_rapier(&mb.linvel()) - mp.v_d;
            let dw = vec_from_rapier(&mb.angvel()) - mp.w_d;
            writes[n_writes] = (l.motor, mp.v_end + dv, mp.w_end + dw);
            n_writes += 1;
            let rate = rate_solution + l.axis_world().dot(&dw);
            set[n_set] = (c, angle, rate);
            n_set += 1;
        }
        // into the drive first (it may refuse a non-finite state), then into the bodies
        self.impose_body_state(&set[..n_set])?;
        for &(h, v, w) in &writes[..n_writes] {
            if let Some(b) = bodies.get_mut(h) {
                b.set_linvel(vec_to_rapier(&v), true);
                b.set_angvel(vec_to_rapier(&w), true);
            }
        }
        let steps = self.steps;
        if let Some(Coupling::Dynamic(d)) = self.rapier.as_mut().map(|l| &mut l.coupling) {
            d.pending = None;
            d.synced_at = steps;
        }
        Ok(())
    }
}
