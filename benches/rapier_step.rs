//! Cost of one bare Rapier step (rapier3d-f64 0.36, no forces from feeddrive's elements) for the
//! default drive (`urdf/feed_drive.urdf`), gravity −z, dt = 50 µs, 1 and 4 substeps
//! (`num_solver_iterations`):
//!
//! * `merged`: links joined by fixed joints are one body (what `insert_into_rapier` builds):
//!   3 dynamic bodies + the fixed frame, 3 impulse joints;
//! * `unmerged`: one dynamic body per moving link (`RapierOptions::merge_fixed = false`):
//!   9 dynamic bodies + the frame, 9 impulse joints (6 of them fixed joints).
//!
//! It checks the claim that a step with 3 dynamic bodies costs about a third of one with
//! 8. Run: `cargo bench --features bench --bench rapier_step`.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use feeddrive::model::samples;
use feeddrive::urdf::{self, RapierOptions, UrdfDrive, UrdfOptions};
use nalgebra::Isometry3;
use rapier3d_f64::prelude::*;

/// A Rapier world holding the drive.
struct Scene {
    bodies: RigidBodySet,
    colliders: ColliderSet,
    joints: ImpulseJointSet,
    multibody: MultibodyJointSet,
    soft: SoftBodySet,
    islands: IslandManager,
    broad: DefaultBroadPhase,
    narrow: NarrowPhase,
    ccd: CCDSolver,
    pipeline: PhysicsPipeline,
    params: IntegrationParameters,
}

impl Scene {
    fn new(d: &UrdfDrive, merge_fixed: bool, substeps: usize) -> Scene {
        let mut bodies = RigidBodySet::new();
        let mut colliders = ColliderSet::new();
        let mut joints = ImpulseJointSet::new();
        let opts = RapierOptions {
            merge_fixed,
            ..Default::default()
        };
        d.insert_into_rapier_with(
            &mut bodies,
            &mut colliders,
            &mut joints,
            &Isometry3::identity(),
            &opts,
        )
        .expect("the default drive builds");
        Scene {
            bodies,
            colliders,
            joints,
            multibody: MultibodyJointSet::new(),
            soft: SoftBodySet::new(),
            islands: IslandManager::new(),
            broad: DefaultBroadPhase::new(),
            narrow: NarrowPhase::new(),
            ccd: CCDSolver::new(),
            pipeline: PhysicsPipeline::new(),
            params: IntegrationParameters {
                dt: 5e-5,
                num_solver_iterations: substeps,
                ..Default::default()
            },
        }
    }

    fn step(&mut self) {
        self.pipeline.step(
            Vector::new(0.0, 0.0, -9.81),
            &self.params,
            &mut self.islands,
            &mut self.broad,
            &mut self.narrow,
            &mut self.bodies,
            &mut self.colliders,
            &mut self.joints,
            &mut self.multibody,
            &mut self.soft,
            &mut self.ccd,
            &(),
            &(),
        );
    }
}

fn rapier_step(c: &mut Criterion) {
    let d = urdf::load(samples::default_drive_path(), &UrdfOptions::default())
        .expect("the default drive loads");
    let mut g = c.benchmark_group("rapier_step");
    for substeps in [1, 4] {
        for (name, merge) in [("merged", true), ("unmerged", false)] {
            let mut s = Scene::new(&d, merge, substeps);
            let dynamic = s.bodies.iter().filter(|(_, b)| b.is_dynamic()).count();
            let id = BenchmarkId::new(
                format!("{name}_{dynamic}_dynamic_bodies"),
                format!("{substeps}_substeps"),
            );
            // settle the broad phase and the solver's caches first
            for _ in 0..100 {
                s.step();
            }
            g.bench_function(id, |b| b.iter(|| s.step()));
        }
    }
    g.finish();
}

criterion_group!(benches, rapier_step);
criterion_main!(benches);
