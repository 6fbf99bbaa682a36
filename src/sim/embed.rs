//! The drive in the caller's Rapier world: kinematic bodies that follow the drive's solution
//! (on a fixed or a moving frame), and the loads the world puts back on the table; the pose
//! maps between the drive's coordinates and its bodies, shared with the dynamic coupling
//! ([`super::dynamic`]).

use super::contact::table_contacts;
use super::drive::{FeedDrive, SimError};
use super::dynamic::DynamicState;
use super::wrench::Wrench;
use crate::urdf::rapier::{pose_from_rapier, pose_to_rapier, vec_from_rapier, RapierHandles};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3, Vector6};
use rapier3d_f64::prelude::{
    ColliderHandle, ColliderSet, ImpulseJointSet, NarrowPhase, RigidBodyHandle, RigidBodySet,
    RigidBodyType,
};

/// Handles and attach-time poses of the drive's Rapier bodies.
#[derive(Debug, Clone)]
pub(super) struct RapierLink {
    pub(super) motor: RigidBodyHandle,
    pub(super) screw: RigidBodyHandle,
    pub(super) table: RigidBodyHandle,
    pub(super) base: RigidBodyHandle,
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
    /// Velocities (linear at the centre of mass, angular) of the bodies hanging on the table by
    /// joints at the last joint-load read ([`super::joint_load`]).
    pub(super) joint_prev: Vec<(RigidBodyHandle, Vector3<f64>, Vector3<f64>)>,
    /// Who integrates the drive's bodies.
    pub(super) coupling: Coupling,
}

/// Who integrates the drive's rigid bodies in the caller's world.
#[derive(Debug, Clone)]
pub(super) enum Coupling {
    /// The drive; its bodies are kinematic and follow the solution.
    Kinematic,
    /// Rapier, with the drive's forces as velocity increments ([`super::dynamic`]).
    Dynamic(Box<DynamicState>),
}

impl RapierLink {
    /// World pose of the table body for table coordinates `t6` (translation of the nut centre
    /// and small rotation about it, in the frame's axes), the frame carried by `carry`. The
    /// table body's origin is the nut centre (its URDF frame).
    pub(super) fn table_pose(&self, carry: &Isometry3<f64>, t6: &Vector6<f64>) -> Isometry3<f64> {
        let fr = self.frame0.rotation;
        let t = fr * Vector3::new(t6[0], t6[1], t6[2]);
        let psi = fr * Vector3::new(t6[3], t6[4], t6[5]);
        carry
            * Isometry3::from_parts(
                Translation3::from(self.table0.translation.vector + t),
                UnitQuaternion::from_scaled_axis(psi) * self.table0.rotation,
            )
    }

    /// The table coordinates of a table-body pose (fixed frame): the inverse of
    /// [`RapierLink::table_pose`].
    pub(super) fn table_coords(&self, pose: &Isometry3<f64>) -> Vector6<f64> {
        let inv = self.frame0.rotation.inverse();
        let t = inv * (pose.translation.vector - self.table0.translation.vector);
        let psi = inv * (pose.rotation * self.table0.rotation.inverse()).scaled_axis();
        Vector6::new(t.x, t.y, t.z, psi.x, psi.y, psi.z)
    }

    /// The screw axis in the world (fixed frame).
    pub(super) fn axis_world(&self) -> Vector3<f64> {
        self.frame0.rotation * Vector3::x()
    }

    /// The base body's pose at attach (world).
    pub(super) fn base0_pose(&self) -> Isometry3<f64> {
        self.base0
    }

    /// The drive frame's orientation at attach (world).
    pub(super) fn frame0_rotation(&self) -> UnitQuaternion<f64> {
        self.frame0.rotation
    }

    /// World pose of a body turned by `angle` about the screw axis from its pose at attach
    /// `at0` (the motor rotor, the screw), the frame carried by `carry`.
    pub(super) fn turned(
        &self,
        carry: &Isometry3<f64>,
        at0: &Isometry3<f64>,
        angle: f64,
    ) -> Isometry3<f64> {
        let about =
            UnitQuaternion::from_axis_angle(&(self.frame0.rotation * Vector3::x_axis()), angle);
        carry * Isometry3::from_parts(at0.translation, about * at0.rotation)
    }

    /// The motor angle of a motor-rotor pose (fixed frame), the turn chosen nearest `near`:
    /// the inverse of [`RapierLink::turned`].
    pub(super) fn motor_angle(&self, pose: &Isometry3<f64>, near: f64) -> f64 {
        let rel = pose.rotation * self.motor0.rotation.inverse();
        let phi = rel.scaled_axis().dot(&self.axis_world());
        let tau = std::f64::consts::TAU;
        let d = phi - near;
        near + (d - tau * (d / tau).round())
    }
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
    /// (`RapierOptions::table_position`). See [`FeedDrive::attach_to_rapier_dynamic`] for the
    /// coupling in which Rapier integrates the table and the motor rotor.
    pub fn attach_to_rapier(
        &mut self,
        handles: &RapierHandles,
        bodies: &mut RigidBodySet,
        joints: &mut ImpulseJointSet,
    ) -> Result<(), SimError> {
        let link = self.link_to(handles, bodies, Coupling::Kinematic)?;
        for j in handles.joints.values() {
            joints.remove(*j, true);
        }
        for h in [link.motor, link.screw, link.table] {
            bodies[h].set_body_type(RigidBodyType::KinematicPositionBased, true);
        }
        self.rapier = Some(link);
        self.update_gravity();
        self.sync_to_rapier(bodies);
        Ok(())
    }

    /// The link to the drive's Rapier bodies as they are now (poses at attach).
    pub(super) fn link_to(
        &self,
        handles: &RapierHandles,
        bodies: &RigidBodySet,
        coupling: Coupling,
    ) -> Result<RapierLink, SimError> {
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
        Ok(RapierLink {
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
            joint_prev: Vec::new(),
            coupling,
        })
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
        if matches!(l.coupling, Coupling::Dynamic(_)) {
            return Err(SimError::Coupling(
                "a moving base needs the kinematic coupling (attach_to_rapier): with the \
                 dynamic one the frame is fixed"
                    .to_string(),
            ));
        }
        l.base_pose = Some(m.pose);
        self.update_gravity();
        let rot = self.frame().rotation;
        self.set_base_acceleration(rot.inverse() * m.acceleration)
    }

    /// World poses of the motor, screw and table bodies for the current state.
    pub(super) fn body_poses(&self, l: &RapierLink) -> [(RigidBodyHandle, Isometry3<f64>); 3] {
        let c = self.carry(l);
        [
            (l.motor, l.turned(&c, &l.motor0, self.motor_angle)),
            (l.screw, l.turned(&c, &l.screw0, self.screw_angle)),
            (l.table, l.table_pose(&c, &self.table6)),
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

    /// Hand the drive's state to its Rapier bodies (call after [`FeedDrive::step`] and before
    /// the pipeline step): kinematic bodies get their targets (and the base body on a moving
    /// base); with the dynamic coupling the table and the motor rotor get the velocities that
    /// carry them to the drive's solution over the step ([`crate::sim`] § Dynamic coupling).
    pub fn sync_to_rapier(&mut self, bodies: &mut RigidBodySet) {
        let Some(l) = &self.rapier else { return };
        if let Some(p) = l.base_pose {
            if let Some(b) = bodies.get_mut(l.base) {
                if b.body_type() != RigidBodyType::KinematicPositionBased {
                    b.set_body_type(RigidBodyType::KinematicPositionBased, true);
                }
                b.set_next_kinematic_position(pose_to_rapier(&p));
            }
        }
        let poses = self.body_poses(l);
        let dynamic = match &l.coupling {
            Coupling::Kinematic => None,
            Coupling::Dynamic(d) => Some(d),
        };
        for (h, p) in poses {
            if dynamic.is_some_and(|d| d.integrates(l, h)) {
                continue;
            }
            if let Some(b) = bodies.get_mut(h) {
                b.set_next_kinematic_position(pose_to_rapier(&p));
            }
        }
        if dynamic.is_some() {
            self.push_drift(bodies, &poses);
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
    /// With the dynamic coupling ([`FeedDrive::attach_to_rapier_dynamic`]) Rapier has already
    /// applied that load to the table it integrates: the call only returns it (nothing is fed
    /// back, no added-mass limit).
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
        if matches!(l.coupling, Coupling::Dynamic(_)) {
            // Rapier has already applied it to the table, which it integrates
            return Ok(tc.wrench);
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
