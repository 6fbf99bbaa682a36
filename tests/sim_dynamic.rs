//! The dynamic coupling: Rapier integrates the drive's table and motor rotor, feeddrive the
//! flexible screw and the elements. Checked against the drive run alone (same scheme, no
//! Rapier), for every substep count, and with a heavy body resting on the table.

mod common;

use feeddrive::model::samples;
use feeddrive::sim::{FeedDrive, RapierWorld, SimOptions};
use feeddrive::urdf::{self, RapierHandles, UrdfOptions};
use nalgebra::Isometry3;

const DT: f64 = 5e-5;

fn world(x0: f64, substeps: usize) -> (RapierWorld, RapierHandles, FeedDrive) {
    let loaded = urdf::load(samples::default_drive_path(), &UrdfOptions::default()).unwrap();
    let mut w = RapierWorld::new(DT, substeps);
    let h = w.insert_drive(&loaded, &Isometry3::identity(), x0).unwrap();
    let mut drive = FeedDrive::new(&loaded.model, x0, &SimOptions::default()).unwrap();
    drive
        .attach_to_rapier_dynamic(&h, &mut w.bodies, &mut w.impulse_joints)
        .unwrap();
    (w, h, drive)
}

/// A torque with content up to ~1 kHz: three sines switched on at t = 0.
fn torque(t: f64) -> f64 {
    use std::f64::consts::TAU;
    0.3 * (TAU * 173.0 * t).sin() + 0.2 * (TAU * 291.0 * t).sin() + 0.1 * (TAU * 887.0 * t).sin()
}

#[test]
fn rapier_integrates_the_bodies_onto_the_implicit_solution_at_any_substep_count() {
    let x0 = 0.2;
    let n_steps = 20_000; // 1 s
    let mut alone = FeedDrive::new(&samples::default_drive(), x0, &SimOptions::default()).unwrap();
    let mut reference = Vec::with_capacity(n_steps);
    for k in 0..n_steps {
        alone
            .set_input("motor.torque", torque((k + 1) as f64 * DT))
            .unwrap();
        alone.step(DT).unwrap();
        reference.push([
            alone.output("motor.angle").unwrap(),
            alone.output("table.disp.x").unwrap(),
            alone.output("table.disp.y").unwrap(),
        ]);
    }
    for substeps in [1, 4, 8] {
        let (mut w, h, mut drive) = world(x0, substeps);
        let table = h.body("table").unwrap();
        let mut worst = [0.0f64; 3];
        let mut scale = [0.0f64; 3];
        for (k, r) in reference.iter().enumerate() {
            drive
                .set_input("motor.torque", torque((k + 1) as f64 * DT))
                .unwrap();
            drive.step(DT).unwrap();
            drive.sync_to_rapier(&mut w.bodies);
            w.step();
            drive.sync_from_rapier(&mut w.bodies, DT).unwrap();
            let got = [
                drive.output("motor.angle").unwrap(),
                drive.output("table.disp.x").unwrap(),
                drive.output("table.disp.y").unwrap(),
            ];
            for i in 0..3 {
                worst[i] = worst[i].max((got[i] - r[i]).abs());
                scale[i] = scale[i].max(r[i].abs());
            }
        }
        let e = drive.energy();
        let tx = w.bodies[table].translation().x;
        println!(
            "{substeps} substeps: worst |Δ| {worst:?} of {scale:?} (motor angle, table x, \
             table y); balance {:e} J of {:e} J input, world work {:e} J",
            e.balance_error(),
            e.input_work,
            e.world_work
        );
        // Rapier's pose is the drive's
        assert!((tx - drive.table_position()).abs() < 1e-12);
        // the run equals the implicit scheme alone: measured 2.6e-9 (1 substep: Rapier's
        // linearised rotation, (ω h)³/12 per step) to 5e-11 of the motor's travel, 2e-9 to
        // 4e-11 of the table's axial motion, 4e-8 to 1e-9 of its lateral vibration
        for i in 0..3 {
            let tol = if i == 2 { 1e-6 } else { 1e-8 };
            assert!(
                worst[i] <= tol * scale[i],
                "{i}: {} of {}",
                worst[i],
                scale[i]
            );
        }
        // the energy balance over 1 s holds to round-off, and the world did (next to) no work
        assert!(e.balance_error().abs() < 1e-9 * e.input_work, "{e:?}");
        assert!(e.world_work.abs() < 1e-8 * e.input_work, "{e:?}");
    }
}

/// Bad use of the dynamic coupling gets an error, not a silent mismatch.
#[test]
fn dynamic_coupling_refuses_a_mismatched_step_a_moving_base_and_a_late_attach() {
    use feeddrive::sim::{BaseMotion, SimError};
    let (mut w, _h, mut drive) = world(0.2, 4);
    drive.set_input("motor.torque", 0.1).unwrap();
    drive.step(DT).unwrap();
    drive.sync_to_rapier(&mut w.bodies);
    w.step();
    let err = drive.sync_from_rapier(&mut w.bodies, 2.0 * DT).unwrap_err();
    assert!(matches!(err, SimError::StepMismatch { .. }), "{err}");
    println!("{err}");
    // two drive steps before one pipeline step: refused, not silently averaged
    let (mut w3, h3, mut d3) = world(0.2, 4);
    for _ in 0..2 {
        d3.set_input("motor.torque", 0.1).unwrap();
        d3.step(DT).unwrap();
    }
    d3.sync_to_rapier(&mut w3.bodies);
    w3.step();
    let e3 = d3.sync_from_rapier(&mut w3.bodies, DT).unwrap_err();
    assert!(matches!(e3, SimError::Coupling(_)), "{e3}");
    println!("{e3}");
    // Rapier's table carries the model's table mass (it shares contact impulses by it)
    let tm = samples::default_drive().table_mass().mass;
    let rm = w3.bodies[h3.body("table").unwrap()].mass();
    assert!((rm / tm - 1.0).abs() < 1e-12, "{rm} vs {tm}");
    let err = drive
        .set_base_motion(&BaseMotion {
            pose: Isometry3::identity(),
            acceleration: nalgebra::Vector3::zeros(),
        })
        .unwrap_err();
    assert!(matches!(err, SimError::Coupling(_)), "{err}");
    println!("{err}");
    // attaching a drive that has already moved
    let loaded = urdf::load(samples::default_drive_path(), &UrdfOptions::default()).unwrap();
    let mut w2 = RapierWorld::new(DT, 4);
    let h2 = w2
        .insert_drive(&loaded, &Isometry3::identity(), 0.2)
        .unwrap();
    let err = drive
        .attach_to_rapier_dynamic(&h2, &mut w2.bodies, &mut w2.impulse_joints)
        .unwrap_err();
    assert!(matches!(err, SimError::Coupling(_)), "{err}");
    println!("{err}");
}

/// Table plate top above the nut centre (URDF: 0.03 m plate centred 0.06 m above it).
const TOP: f64 = 0.075;

/// The modes [Hz] of a model at `x` below 1 kHz with more than 30 % of their kinetic energy
/// in the axial–torsional chain (motor, screw axial and torsion, table axial), ascending.
fn chain_modes_hz(model: &feeddrive::model::DriveModel, x: f64) -> Vec<f64> {
    use feeddrive::linear::{LinearDrive, LinearOptions, AXIAL_TORSIONAL_CHAIN};
    LinearDrive::new(model, &LinearOptions::default())
        .unwrap()
        .at(x)
        .unwrap()
        .modes_below(1000.0)
        .unwrap()
        .modes
        .iter()
        .filter(|m| m.share(&AXIAL_TORSIONAL_CHAIN) > 0.3)
        .map(|m| m.freq_hz)
        .collect()
}

/// A 30 kg block resting on the 20 kg table (the kinematic coupling's lagged contact feedback
/// stops with `AddedMass` for it, `tests/sim_embed.rs`): Rapier shares the table's momentum
/// with the block in its own contact solve, the run is stable without the block in the model,
/// and the axial–torsional mode rings at the frequency of the linear model that carries the
/// block as payload (an independent computation: mass matrix, no contacts).
#[test]
fn a_heavy_body_on_the_table_takes_part_in_its_dynamics_through_rapier_contact() {
    use feeddrive::model::{Effect, MassProperties, PayloadSpec};
    use nalgebra::{Matrix3, Vector3};
    use rapier3d_f64::prelude::*;
    let (x0, m, half) = (0.2, 30.0, 0.05);
    let (mut w, _h, mut drive) = world(x0, 4);
    w.params.friction_model = FrictionModel::Coulomb;
    w.set_contact_stiffness(1000.0, 1.0);
    let block = common::cube(&mut w, Vector3::new(x0, 0.0, TOP + half), half, m);
    let fs = 1.0 / DT;
    let settle = 2000;
    let ring = 3000;
    let mut acc = Vec::with_capacity(ring);
    for k in 0..settle + ring {
        // a 1 ms torque pulse once the block has settled
        let pulse = k >= settle && k < settle + 20;
        drive
            .set_input("motor.torque", if pulse { 0.5 } else { 0.0 })
            .unwrap();
        drive.step(DT).unwrap();
        drive.sync_to_rapier(&mut w.bodies);
        w.step();
        drive.sync_from_rapier(&mut w.bodies, DT).unwrap();
        if k >= settle + 40 {
            acc.push(drive.output("table.accel.x").unwrap());
        }
    }
    let e = drive.energy();
    println!(
        "balance {:e}, input {:e}, world {:e}",
        e.balance_error(),
        e.input_work,
        e.world_work
    );
    assert!(e.balance_error().abs() <= 1e-6 * (e.input_work.abs() + e.world_work.abs()));
    // the block stayed on the table and moved with it
    let p = w.bodies[block].translation();
    assert!((p.z - (TOP + half)).abs() < 1e-4, "block z {}", p.z);
    // the ring-down's modes (matrix pencil)
    let exps = feeddrive::excite::matrix_pencil(&acc, fs, 12, 1e-7).unwrap();
    let mut heavy = samples::default_drive();
    let i = m * (2.0 * half).powi(2) / 6.0;
    heavy.payload = Some(PayloadSpec {
        mass: MassProperties {
            mass: m,
            com: Vector3::new(0.0, 0.0, TOP + half),
            inertia: Matrix3::identity() * i,
        },
    });
    heavy.effects.enable(Effect::PayloadMass);
    for x in &exps {
        println!(
            "identified {:.2} Hz ζ {:.4} amplitude {:e}",
            x.freq_hz(),
            x.damping_ratio(),
            x.amplitude
        );
    }
    // the modes of the axial–torsional chain, with the block as payload and without
    let (heavy_hz, light_hz) = (
        chain_modes_hz(&heavy, x0),
        chain_modes_hz(&samples::default_drive(), x0),
    );
    println!("linear, block as payload: {heavy_hz:.2?} Hz; without: {light_hz:.2?} Hz");
    assert_eq!(heavy_hz.len(), 2);
    let rings: Vec<f64> = exps
        .iter()
        .filter(|x| x.amplitude.abs() > 1.0 && x.damping_ratio() < 0.2)
        .map(|x| x.freq_hz())
        .collect();
    assert_eq!(rings.len(), 2, "{rings:?}");
    // measured against the payload model: 172.30 vs 173.30 Hz, 427.84 vs 429.78 Hz (the
    // scheme's Tustin warp is −0.15 % at 430 Hz; the rest is the coupling's and the contact's)
    for (f, f_lin) in rings.iter().zip(&heavy_hz) {
        assert!((f / f_lin - 1.0).abs() < 0.01, "{f} Hz vs {f_lin} Hz");
    }
    for (f, f_lin) in rings.iter().zip(&light_hz) {
        assert!(
            (f / f_lin - 1.0).abs() > 0.1,
            "{f} Hz vs {f_lin} Hz without the block"
        );
    }
}

/// A servo-controlled feed move, 30 mm at 3 cm/s (paper 004), with Rapier integrating the
/// table and the motor rotor: the nut moves along the screw (the reduced basis is rebuilt every
/// millimetre), the rotor turns one and a half times on its revolute joint (20 mm lead) (its angle is read
/// back across ±π), and the run equals the drive run alone.
#[test]
fn a_feed_move_with_rapier_integrating_the_bodies_equals_the_drive_alone() {
    use feeddrive::sim::{MoveProfile, Servo};
    let (x0, stroke) = (0.1, 0.03);
    let model = samples::default_drive();
    let profile = MoveProfile::jerk_limited(x0, x0 + stroke, 0.03, 1.0, 100.0).unwrap();
    let t_end = profile.duration() + 0.05;
    let mut alone = FeedDrive::new(&model, x0, &SimOptions::default()).unwrap();
    let mut servo = Servo::from_model(&model).unwrap();
    let mut reference = Vec::new();
    while alone.time() < t_end {
        let sp = profile.at(alone.time());
        servo.step(&mut alone, &sp, DT).unwrap();
        reference.push((alone.table_position(), alone.output("motor.angle").unwrap()));
    }
    let (mut w, h, mut drive) = world(x0, 4);
    let mut servo = Servo::from_model(&model).unwrap();
    let motor = h.body("motor_rotor").unwrap();
    let table = h.body("table").unwrap();
    let (mut worst_x, mut worst_angle) = (0.0f64, 0.0f64);
    for &(x_ref, angle_ref) in &reference {
        let sp = profile.at(drive.time());
        servo.step(&mut drive, &sp, DT).unwrap();
        drive.sync_to_rapier(&mut w.bodies);
        w.step();
        drive.sync_from_rapier(&mut w.bodies, DT).unwrap();
        worst_x = worst_x.max((drive.table_position() - x_ref).abs());
        worst_angle = worst_angle.max((drive.output("motor.angle").unwrap() - angle_ref).abs());
    }
    let angle = drive.output("motor.angle").unwrap();
    let e = drive.energy();
    println!(
        "table at {:.6} m (Rapier {:.6} m), motor {angle:.3} rad; worst |Δx| {worst_x:e} m, \
         |Δθ| {worst_angle:e} rad; balance {:e} J, input {:e} J, world {:e} J",
        drive.table_position(),
        w.bodies[table].translation().x,
        e.balance_error(),
        e.input_work,
        e.world_work
    );
    assert!(angle > 1.4 * std::f64::consts::TAU, "{angle} rad");
    assert!((drive.table_position() - (x0 + stroke)).abs() < 1e-4);
    assert!((w.bodies[table].translation().x - drive.table_position()).abs() < 1e-12);
    // Rapier's rotor pose is the drive's angle (mod 2π)
    let r = w.bodies[motor].rotation();
    let rapier_angle = 2.0 * r.x.atan2(r.w);
    let d = (rapier_angle - angle).rem_euclid(std::f64::consts::TAU);
    assert!(
        d.min(std::f64::consts::TAU - d) < 1e-9,
        "{rapier_angle} vs {angle}"
    );
    // equal to the drive alone (measured 7e-13 m, 2.2e-10 rad: the rotor's linearised rotation
    // in Rapier, (ω h)³/12 per step, and round-off)
    assert!(worst_x < 1e-10, "{worst_x} m");
    assert!(worst_angle < 1e-8, "{worst_angle} rad");
    assert!(e.balance_error().abs() < 1e-6 * e.input_work.abs().max(e.world_work.abs()));
}

/// Without `guideway-compliance` the table has only its axial coordinate: it keeps its
/// prismatic joint in Rapier, which holds the rest. Without `coupling-compliance` the rotor
/// turns with the screw: it stays kinematic, and its joint goes. Both runs equal the drive
/// alone.
#[test]
fn a_rigid_guideway_keeps_the_prismatic_joint_and_a_rigid_coupling_a_kinematic_rotor() {
    use feeddrive::model::Effect;
    let x0 = 0.2;
    for (off, kept_expected, motor_dynamic) in [
        (
            Effect::GuidewayCompliance,
            vec!["motor_joint", "table_joint"],
            true,
        ),
        (Effect::CouplingCompliance, vec![], false),
    ] {
        let mut model = samples::default_drive();
        model.effects.disable(off);
        let loaded = urdf::load(samples::default_drive_path(), &UrdfOptions::default()).unwrap();
        let mut w = RapierWorld::new(DT, 4);
        let h = w.insert_drive(&loaded, &Isometry3::identity(), x0).unwrap();
        let mut drive = FeedDrive::new(&model, x0, &SimOptions::default()).unwrap();
        drive
            .attach_to_rapier_dynamic(&h, &mut w.bodies, &mut w.impulse_joints)
            .unwrap();
        let mut kept: Vec<&str> = h
            .joints
            .iter()
            .filter(|(_, j)| w.impulse_joints.get(**j).is_some())
            .map(|(n, _)| n.as_str())
            .collect();
        kept.sort_unstable();
        assert_eq!(kept, kept_expected, "{off:?}");
        let motor = h.body("motor_rotor").unwrap();
        assert_eq!(w.bodies[motor].is_dynamic(), motor_dynamic);
        assert!(w.bodies[h.body("table").unwrap()].is_dynamic());
        let mut alone = FeedDrive::new(&model, x0, &SimOptions::default()).unwrap();
        let (mut worst, mut scale) = (0.0f64, 0.0f64);
        for k in 0..4000 {
            let t = torque((k + 1) as f64 * DT);
            for d in [&mut alone, &mut drive] {
                d.set_input("motor.torque", t).unwrap();
                d.step(DT).unwrap();
            }
            drive.sync_to_rapier(&mut w.bodies);
            w.step();
            drive.sync_from_rapier(&mut w.bodies, DT).unwrap();
            let (a, b) = (
                alone.output("table.disp.x").unwrap(),
                drive.output("table.disp.x").unwrap(),
            );
            worst = worst.max((a - b).abs());
            scale = scale.max(a.abs());
        }
        println!("{off:?} off: worst |Δx| {worst:e} of {scale:e} m");
        assert!(worst < 1e-8 * scale, "{off:?}: {worst} of {scale}");
        // Rapier moved the table there (its joint did not pull it elsewhere)
        let tx = w.bodies[h.body("table").unwrap()].translation().x;
        assert!((tx - drive.table_position()).abs() < 1e-12, "{tx}");
        assert!((drive.table_position() - x0).abs() > 0.5 * scale);
        let e = drive.energy();
        assert!(e.balance_error().abs() < 1e-9 * e.input_work, "{e:?}");
    }
}
