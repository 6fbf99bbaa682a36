//! One co-simulated step of the default drive (drive step + kinematic sync + Rapier pipeline
//! step) against a bare Rapier step of the same bodies and joints with no plugin, measured in
//! the same run (issue 3 target: ≤ 1.5×, and ≥ 100 000 steps/s).

use criterion::{criterion_group, criterion_main, Criterion};
use feeddrive::model::samples;
use feeddrive::sim::{FeedDrive, RapierWorld, SimOptions};
use feeddrive::urdf::{self, RapierOptions, UrdfOptions};
use nalgebra::Isometry3;

fn world(h_out: &mut Option<feeddrive::urdf::rapier::RapierHandles>) -> RapierWorld {
    let loaded = urdf::load(samples::default_drive_path(), &UrdfOptions::default()).unwrap();
    let mut w = RapierWorld::new(5e-5, 1);
    let opts = RapierOptions {
        table_position: Some(0.2),
        ..Default::default()
    };
    let h = loaded
        .insert_into_rapier_with(
            &mut w.bodies,
            &mut w.colliders,
            &mut w.impulse_joints,
            &Isometry3::identity(),
            &opts,
        )
        .unwrap();
    *h_out = Some(h);
    w
}

fn bench(c: &mut Criterion) {
    let mut h = None;
    let mut bare = world(&mut h);
    for _ in 0..100 {
        bare.step();
    }
    c.bench_function(
        "bare Rapier step (same bodies and joints, no plugin)",
        |b| b.iter(|| bare.step()),
    );
    let model = samples::default_drive();
    let mut w = world(&mut h);
    let mut drive = FeedDrive::new(&model, 0.2, &SimOptions::default()).unwrap();
    drive
        .attach_to_rapier(h.as_ref().unwrap(), &mut w.bodies, &mut w.impulse_joints)
        .unwrap();
    let mut k = 0u64;
    c.bench_function("co-simulated step (drive + sync + Rapier)", |b| {
        b.iter(|| {
            k += 1;
            // a torque pulse and, 1000 steps later, the opposite one: the table moves back and
            // forth by 35 µm instead of drifting to the end of the travel
            let torque = match k % 2000 {
                0..10 => 0.2,
                1000..1010 => -0.2,
                _ => 0.0,
            };
            drive.set_input("motor.torque", torque).unwrap();
            drive.step(5e-5).unwrap();
            drive.sync_to_rapier(&mut w.bodies);
            w.step();
        })
    });
    let mut d2 = FeedDrive::new(&model, 0.2, &SimOptions::default()).unwrap();
    c.bench_function("drive step alone", |b| b.iter(|| d2.step(5e-5).unwrap()));
}

criterion_group!(benches, bench);
criterion_main!(benches);
