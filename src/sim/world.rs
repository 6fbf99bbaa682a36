//! [`RapierWorld`]: the Rapier sets and pipeline a machine simulation owns, in one struct with
//! a `step`: what an example or a small application needs around `PhysicsPipeline::step`
//! (rapier3d-f64 0.36: thirteen arguments). A larger simulation keeps its own sets; the drive
//! only needs `&mut RigidBodySet` (and the joint set once, to attach).

use crate::urdf::{RapierHandles, RapierOptions, UrdfDrive, UrdfError};
use nalgebra::Isometry3;
use rapier3d_f64::prelude::*;

/// A Rapier world: sets, pipeline, parameters and gravity.
pub struct RapierWorld {
    /// Rigid bodies.
    pub bodies: RigidBodySet,
    /// Colliders.
    pub colliders: ColliderSet,
    /// Impulse joints.
    pub impulse_joints: ImpulseJointSet,
    /// Multibody joints.
    pub multibody_joints: MultibodyJointSet,
    /// Soft bodies (unused by feeddrive).
    pub soft_bodies: SoftBodySet,
    /// Islands.
    pub islands: IslandManager,
    /// Broad phase.
    pub broad_phase: DefaultBroadPhase,
    /// Narrow phase (contacts).
    pub narrow_phase: NarrowPhase,
    /// Continuous collision detection.
    pub ccd: CCDSolver,
    /// The pipeline.
    pub pipeline: PhysicsPipeline,
    /// Step and solver settings.
    pub params: IntegrationParameters,
    /// Gravity [m/s²] (default: 9.81 along −z).
    pub gravity: Vector,
}

impl RapierWorld {
    /// An empty world with step `dt` \[s\] and `substeps` solver iterations.
    #[must_use]
    pub fn new(dt: f64, substeps: usize) -> Self {
        RapierWorld {
            bodies: RigidBodySet::new(),
            colliders: ColliderSet::new(),
            impulse_joints: ImpulseJointSet::new(),
            multibody_joints: MultibodyJointSet::new(),
            soft_bodies: SoftBodySet::new(),
            islands: IslandManager::new(),
            broad_phase: DefaultBroadPhase::new(),
            narrow_phase: NarrowPhase::new(),
            ccd: CCDSolver::new(),
            pipeline: PhysicsPipeline::new(),
            params: IntegrationParameters {
                dt,
                num_solver_iterations: substeps,
                ..Default::default()
            },
            gravity: Vector::new(0.0, 0.0, -9.81),
        }
    }

    /// Insert a drive's bodies, colliders and joints into this world's sets, its frame at
    /// `frame_pose`, the table at `table_position` \[m\] (what [`UrdfDrive::insert_into_rapier_with`]
    /// does for a caller's own sets).
    pub fn insert_drive(
        &mut self,
        drive: &UrdfDrive,
        frame_pose: &Isometry3<f64>,
        table_position: f64,
    ) -> Result<RapierHandles, UrdfError> {
        drive.insert_into_rapier_with(
            &mut self.bodies,
            &mut self.colliders,
            &mut self.impulse_joints,
            frame_pose,
            &RapierOptions {
                table_position: Some(table_position),
                ..Default::default()
            },
        )
    }

    /// A stiff contact regularisation: Rapier's contact and static-contact springs at
    /// `natural_frequency_hz` with damping ratio `damping_ratio` (both contact kinds). Rapier's
    /// default (30 Hz, damping ratio 10) is made for games at 60 Hz steps and lets a body
    /// resting on a table creep into it (85 µm in 1.5 s measured for a 10 kg workpiece); at
    /// 1 kHz with damping ratio 1 it settles at `g/ω²` = 0.25 µm.
    pub fn set_contact_stiffness(&mut self, natural_frequency_hz: f64, damping_ratio: f64) {
        let spring = SpringCoefficients {
            natural_frequency: natural_frequency_hz,
            damping_ratio,
        };
        self.params.contact_softness = spring;
        self.params.static_contact_softness = spring;
    }

    /// One pipeline step.
    pub fn step(&mut self) {
        self.pipeline.step(
            self.gravity,
            &self.params,
            &mut self.islands,
            &mut self.broad_phase,
            &mut self.narrow_phase,
            &mut self.bodies,
            &mut self.colliders,
            &mut self.impulse_joints,
            &mut self.multibody_joints,
            &mut self.soft_bodies,
            &mut self.ccd,
            &(),
            &(),
        );
    }
}
