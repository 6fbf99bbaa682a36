//! The drive in the caller's Rapier world: kinematic bodies that follow the drive's solution
//! (on a fixed or a moving frame), and the loads the world puts back on the table.

use super::contact::table_contacts;
use super::drive::{FeedDrive, SimError};
use super::wrench::Wrench;
use crate::urdf::rapier::{pose_from_rapier, pose_to_rapier, vec_from_rapier, RapierHandles};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use rapier3d_f64::prelude::{
    ColliderHandle, ColliderSet, ImpulseJointSet, NarrowPhase, RigidBodyHandle, RigidBodySet,
    RigidBodyType,
};

/// Handles and attach-time poses of the drive's Rapier bodies.
#[derive(Debug, Clone)]
pub(super) struct RapierLink {
    motor: RigidBodyHandle,
    screw: RigidBodyHandle,
    table: RigidBodyHandle,
    base: RigidBodyHandle,
    motor0: Isometry3<f64>,
    screw0: Isometry3<f64>,
    table0: Isometry3<f64>,
    base0: Isometry3<f64>,
    /// The drive frame in the world at attach time.
    frame0: Isometry3<f64>,
    table_colliders: Vec<ColliderHandle>,
    /// World pose of the base body now (None: where it was at attach, fixed).
    base_pose: Option<Isometry3<f64>>,
    /// Velocities of the dynamic bodies that touched the table at the last contact read.
    prev_vel: Vec<(RigidBodyHandle, Vector3<f64>)>,
}

/// The motion of a drive's frame (bed) carried by another body, e.g. the table of the axis
/// below ([`FeedDrive::set_base_motion`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaseMotion {
    /// World pose of the drive's base body now (the body of its URDF root link).
    pub pose: Isometry3<f64>,
    /// World acceleration of the frame [m/s²] (the carrier's acceleration at the mount).
    pub acceleration: Vector3<f64>,
}

impl FeedDrive {
    /// Make the drive's Rapier bodies (motor rotor, screw, table) kinematic and let them
    /// follow this drive; their joints are removed (the drive's elements replace them). The
    /// bodies must have been inserted with the table at this drive's start position
    /// (`RapierOptions::table_position`).
    pub fn attach_to_rapier(
        &mut self,
        handles: &RapierHandles,
        bodies: &mut RigidBodySet,
        joints: &mut ImpulseJointSet,
    ) -> Result<(), SimError> {
        let m = self.linear.model();
        let get = |l: &str| {
            handles
                .body(l)
                .ok_or_else(|| SimError::MissingBody(l.to_string()))
        };
        let (motor, screw, table, base) = (
            get(&m.motor.link)?,
            get(&m.screw_link)?,
            get(&m.table.link)?,
            get(&m.base_link)?,
        );
        for j in handles.joints.values() {
            joints.remove(*j, true);
        }
        let pose = |h: RigidBodyHandle| pose_from_rapier(bodies[h].position());
        let (motor0, screw0, table0, base0) = (pose(motor), pose(screw), pose(table), pose(base));
        // the table frame's origin is the nut centre on the screw axis, at x0 from the origin
        let fr = base0.rotation;
        let origin0 = table0.translation.vector - fr * Vector3::new(self.x0, 0.0, 0.0);
        let table_colliders = handles
            .colliders
            .iter()
            .filter(|(l, _)| handles.body(l) == Some(table))
            .map(|(_, c)| *c)
            .collect();
        self.rapier = Some(RapierLink {
            motor,
            screw,
            table,
            base,
            motor0,
            screw0,
            table0,
            base0,
            frame0: Isometry3::from_parts(Translation3::from(origin0), fr),
            table_colliders,
            base_pose: None,
            prev_vel: Vec::new(),
        });
        for h in [motor, screw, table] {
            bodies[h].set_body_type(RigidBodyType::KinematicPositionBased, true);
        }
        self.sync_to_rapier(bodies);
        Ok(())
    }

    /// The drive frame (screw axis = x, origin at the thrust bearing) in the world now: where
    /// it was at attach, moved with the base (identity without a Rapier world).
    #[must_use]
    pub fn frame(&self) -> Isometry3<f64> {
        match &self.rapier {
            None => Isometry3::identity(),
            Some(l) => self.carry(l) * l.frame0,
        }
    }

    /// The rigid motion of the base since attach.
    fn carry(&self, l: &RapierLink) -> Isometry3<f64> {
        match l.base_pose {
            Some(p) => p * l.base0.inverse(),
            None => Isometry3::identity(),
        }
    }

    /// Move the drive's frame with the body that carries it: the base body follows `pose`
    /// (made kinematic at the next [`FeedDrive::sync_to_rapier`]), every drive body's pose
    /// composes with it, and the frame's acceleration loads the drive's relative coordinates
    /// ([`FeedDrive::set_base_acceleration`], here given in world axes).
    pub fn set_base_motion(&mut self, m: &BaseMotion) -> Result<(), SimError> {
        let fin = m
            .pose
            .to_homogeneous()
            .iter()
            .chain(m.acceleration.iter())
            .all(|x| x.is_finite());
        if !fin {
            return Err(SimError::BadLoad {
                what: "base motion",
                value: format!("{m:?}"),
            });
        }
        let Some(l) = self.rapier.as_mut() else {
            return Err(SimError::NotAttached("set_base_motion"));
        };
        l.base_pose = Some(m.pose);
        let rot = self.frame().rotation;
        self.set_base_acceleration(rot.inverse() * m.acceleration)
    }

    /// World poses of the motor, screw and table bodies for the current state.
    fn body_poses(&self, l: &RapierLink) -> [(RigidBodyHandle, Isometry3<f64>); 3] {
        let fr = l.frame0.rotation;
        let about_x =
            |angle: f64| UnitQuaternion::from_axis_angle(&(fr * Vector3::x_axis()), angle);
        let motor = Isometry3::from_parts(
            l.motor0.translation,
            about_x(self.motor_angle) * l.motor0.rotation,
        );
        let screw = Isometry3::from_parts(
            l.screw0.translation,
            about_x(self.screw_angle) * l.screw0.rotation,
        );
        let t6 = &self.table6;
        let t = fr * Vector3::new(t6[0], t6[1], t6[2]);
        let psi = fr * Vector3::new(t6[3], t6[4], t6[5]);
        let table = Isometry3::from_parts(
            Translation3::from(l.table0.translation.vector + t),
            UnitQuaternion::from_scaled_axis(psi) * l.table0.rotation,
        );
        let c = self.carry(l);
        [
            (l.motor, c * motor),
            (l.screw, c * screw),
            (l.table, c * table),
        ]
    }

    /// World pose of the table body now (None without a Rapier world).
    #[must_use]
    pub fn table_pose(&self) -> Option<Isometry3<f64>> {
        self.rapier.as_ref().map(|l| self.body_poses(l)[2].1)
    }

    /// The table's absolute acceleration in world axes (translation at the nut centre) [m/s²].
    #[must_use]
    pub fn table_acceleration(&self) -> Vector3<f64> {
        let a = self.table_acceleration_local();
        self.frame().rotation * Vector3::new(a[0], a[1], a[2])
    }

    /// Set the kinematic targets of the drive's Rapier bodies (and of the base body on a
    /// moving base) to the current state (call after [`FeedDrive::step`] and before the
    /// pipeline step).
    pub fn sync_to_rapier(&self, bodies: &mut RigidBodySet) {
        let Some(l) = &self.rapier else { return };
        if let Some(p) = l.base_pose {
            if let Some(b) = bodies.get_mut(l.base) {
                if b.body_type() != RigidBodyType::KinematicPositionBased {
                    b.set_body_type(RigidBodyType::KinematicPositionBased, true);
                }
                b.set_next_kinematic_position(pose_to_rapier(&p));
            }
        }
        for (h, p) in self.body_poses(l) {
            if let Some(b) = bodies.get_mut(h) {
                b.set_next_kinematic_position(pose_to_rapier(&p));
            }
        }
    }

    /// Set a load on the table given in world coordinates (e.g. the reaction of a drive
    /// mounted on this table, [`FeedDrive::base_reaction`]); it is referred to the nut centre
    /// in the drive's axes and reached at the end of the next step, like the input channels.
    pub fn set_table_load(&mut self, w: &Wrench) -> Result<(), SimError> {
        if !w.is_finite() {
            return Err(SimError::BadLoad {
                what: "table load",
                value: format!("{w:?}"),
            });
        }
        let l = self.wrench_to_local(w);
        self.set_table_load_local(l.fixed_rows::<3>(0).into(), l.fixed_rows::<3>(3).into())
    }

    /// The load the drive exerts on its frame now, in world coordinates about the frame origin
    /// (see [`FeedDrive::base_reaction_local`]).
    #[must_use]
    pub fn base_reaction(&self) -> Wrench {
        let (f, t) = self.base_reaction_local();
        let frame = self.frame();
        Wrench {
            force: frame.rotation * f,
            torque: frame.rotation * t,
            point: frame.translation.vector,
        }
    }

    /// Read what the caller's world did to the table during the last pipeline step of length
    /// `dt` (the contact impulses on the table's colliders, from `narrow`) and apply it to the
    /// table in the next [`FeedDrive::step`]. Returns the contact load (world, about the nut
    /// centre; before any payload compensation).
    ///
    /// The exchange is lagged by one step (the contact force of step k loads the drive in step
    /// k + 1), an explicit coupling: a body that rides on the table is seen with its inertia
    /// one step late (explicit added mass), which is unstable once that mass approaches the
    /// table's. The cure is the model: put the resting body into the model as payload
    /// (`payload-mass`), set [`SimOptions::compensate_payload`](super::SimOptions), and the
    /// drive feeds back `F_contact + Σ m_i (a_i − g)` over the dynamic bodies touching the
    /// table (`a_i` from their Rapier velocities over the step, at their centres of mass) —
    /// for a payload that is those bodies, only what the rest of the world does to them (a tool
    /// force, another contact), with no table acceleration in it and so no added mass. Their
    /// inertia about their own centres of mass is not compensated. (Measured: compensating
    /// with the table's acceleration instead, `F + M_p (a_table − g)`, diverges for a 30 kg
    /// body on the 20 kg table: Rapier's soft contact does not pass the table's
    /// high-frequency vibration on to the body, so that term is an uncancelled lagged force.)
    /// The run ends with [`SimError::AddedMass`] when the uncompensated mass of the dynamic
    /// bodies touching the table (their mass minus the model's payload when compensating)
    /// exceeds [`SimOptions::added_mass_limit`](super::SimOptions) of the table mass. Bodies
    /// resting on those bodies are not counted. Contacts with the motor rotor, the screw and
    /// the frame are not fed back.
    ///
    /// Friction is read from the per-point friction impulses, which Rapier stores only with
    /// `IntegrationParameters::friction_model = FrictionModel::Coulomb`; with its default
    /// (`Simplified`: friction solved per manifold) they stay zero and only the normal forces
    /// reach the drive.
    pub fn read_contacts(
        &mut self,
        narrow: &NarrowPhase,
        bodies: &RigidBodySet,
        colliders: &ColliderSet,
        dt: f64,
    ) -> Result<Wrench, SimError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(SimError::BadStep { dt });
        }
        let Some(l) = &self.rapier else {
            return Err(SimError::NotAttached("read_contacts"));
        };
        let frame = self.frame();
        let t6 = self.table6;
        let nut = (frame * Point3::new(self.x0 + t6[0], t6[1], t6[2])).coords;
        let tc = table_contacts(narrow, bodies, colliders, &l.table_colliders, nut, dt);
        if !tc.wrench.is_finite() {
            return Err(SimError::NonFinite { t: self.time() });
        }
        let mut local = self.wrench_to_local(&tc.wrench);
        let model = self.linear.model();
        let payload = match (&model.payload, model.has(crate::model::Effect::PayloadMass)) {
            (Some(p), true) if self.opts.compensate_payload => Some(p.mass),
            _ => None,
        };
        let compensated = payload.map_or(0.0, |p| p.mass);
        // velocities of the touching bodies now, for their accelerations at the next read
        let vel_now: Vec<(RigidBodyHandle, Vector3<f64>)> = tc
            .touching
            .iter()
            .filter_map(|&h| bodies.get(h).map(|b| (h, vec_from_rapier(&b.linvel()))))
            .collect();
        if payload.is_some() {
            // the touching bodies' gravito-inertial load m (a − g) at their centres of mass,
            // a from Rapier's own velocities: what the contact transmits to accelerate them
            let g = self.opts.gravity;
            let mut comp = Wrench::zero_at(nut);
            let prev = &self.rapier.as_ref().expect("attached").prev_vel;
            for &(h, v) in &vel_now {
                let b = &bodies[h];
                let a = prev
                    .iter()
                    .find(|(p, _)| *p == h)
                    .map_or(Vector3::zeros(), |(_, v0)| (v - v0) / dt);
                let f = (a - g) * b.mass();
                comp = comp.plus(&Wrench {
                    force: f,
                    torque: Vector3::zeros(),
                    point: vec_from_rapier(&b.center_of_mass()),
                });
            }
            local += self.wrench_to_local(&comp);
        }
        if let Some(l) = self.rapier.as_mut() {
            l.prev_vel = vel_now;
        }
        let table_mass = model.table_mass().mass;
        let unc = (tc.dynamic_mass - compensated).abs();
        if tc.dynamic_mass > 0.0 && unc > self.opts.added_mass_limit * table_mass {
            return Err(SimError::AddedMass {
                t: self.time(),
                mass: tc.dynamic_mass,
                compensated,
                uncompensated: unc,
                limit: self.opts.added_mass_limit,
                table_mass,
            });
        }
        self.contact_load = local;
        Ok(tc.wrench)
    }
}
