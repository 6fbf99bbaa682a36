//! Loads through joints reach the drive (issue 11): a body welded to the table of a vertical
//! axis adds its weight to the holding torque, `ΔT = m·g·lead/(2π)` (Shigley's Mechanical
//! Engineering Design, 10th ed., Eq. 8-1 with friction zero: the torque that holds a load `F`
//! on a screw of lead `l` is `F·l/(2π)`), under both couplings; `read_joint_loads` reports the
//! load (Newton on the welded body, not Rapier's last-iteration joint impulse).
//!
//! Tolerance 0.1 % of the total: at rest the welded body's acceleration is zero and the load is
//! its weight exactly; what is left is the servo integrator's settling after 0.6 s (the slowest
//! closed-loop pole ≈ 1/(K_v) = 20 ms: e^(−30)) and Rapier's weld compliance, which sags the
//! body by µm but carries its weight in full once at rest.

use feeddrive::model::samples;
use feeddrive::sim::{FeedDrive, MotionPoint, RapierWorld, Servo, SimOptions};
use feeddrive::urdf::rapier::pose_to_rapier;
use feeddrive::urdf::{self, UrdfOptions};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rapier3d_f64::prelude::*;

const G: f64 = 9.81;
const DT: f64 = 2.5e-5;
const X0: f64 = 0.2;
const M_WELD: f64 = 5.0;

/// The vertical default drive with a 5 kg block welded on its table, held by its servo for
/// `t_end`; (mean motor torque over the last 50 ms, last joint-load read).
fn hold_with_weld(dynamic: bool, weld: bool, t_end: f64) -> (f64, Vector3<f64>) {
    let loaded = urdf::load(samples::default_drive_path(), &UrdfOptions::default()).unwrap();
    let mut world = RapierWorld::new(DT, 4);
    let up = Isometry3::from_parts(
        Translation3::new(0.0, 0.0, 1.0),
        UnitQuaternion::from_axis_angle(&Vector3::y_axis(), -std::f64::consts::FRAC_PI_2),
    );
    let handles = world.insert_drive(&loaded, &up, X0).unwrap();
    let mut drive = FeedDrive::new(&loaded.model, X0, &SimOptions::default()).unwrap();
    if dynamic {
        drive
            .attach_to_rapier_dynamic(&handles, &mut world.bodies, &mut world.impulse_joints)
            .unwrap();
    } else {
        drive
            .attach_to_rapier(&handles, &mut world.bodies, &mut world.impulse_joints)
            .unwrap();
    }
    let table = handles.body("table").unwrap();
    if weld {
        // a 10 cm cube beside the table (0.15 m off the screw axis), welded where it is
        let table_pose = drive.table_pose().unwrap();
        let at = table_pose * Translation3::new(0.0, 0.0, 0.15);
        let block = world.bodies.insert(
            RigidBodyBuilder::dynamic()
                .pose(pose_to_rapier(&at))
                .can_sleep(false)
                .build(),
        );
        world.colliders.insert_with_parent(
            ColliderBuilder::cuboid(0.05, 0.05, 0.05)
                .density(M_WELD / 1e-3)
                .collision_groups(InteractionGroups::none())
                .build(),
            block,
            &mut world.bodies,
        );
        let rel = table_pose.inverse() * at;
        world.impulse_joints.insert(
            table,
            block,
            FixedJointBuilder::new()
                .local_frame1(pose_to_rapier(&rel))
                .local_frame2(pose_to_rapier(&Isometry3::identity())),
            true,
        );
        assert!((world.bodies[block].mass() - M_WELD).abs() < 1e-9);
    }
    let mut servo = Servo::from_model(&loaded.model).unwrap();
    let n = (t_end / DT).round() as usize;
    let (mut sum, mut k) = (0.0, 0);
    let mut load = Vector3::zeros();
    for i in 0..n {
        servo
            .step(&mut drive, &MotionPoint::at_rest(X0), DT)
            .unwrap();
        drive.sync_to_rapier(&mut world.bodies);
        world.step();
        drive.sync_from_rapier(&mut world.bodies, DT).unwrap();
        load = drive
            .read_joint_loads(&world.bodies, &world.impulse_joints, DT)
            .unwrap()
            .force;
        if i >= n - (0.05 / DT) as usize {
            sum += servo.torque();
            k += 1;
        }
    }
    (sum / k as f64, load)
}

fn p() -> f64 {
    samples::default_drive().screw.lead / std::f64::consts::TAU
}

#[test]
fn a_welded_body_adds_its_weight_under_the_kinematic_coupling() {
    let (bare, none) = hold_with_weld(false, false, 0.6);
    assert_eq!(none, Vector3::zeros());
    let (torque, load) = hold_with_weld(false, true, 0.6);
    let want = (20.0 + M_WELD) * G * p();
    eprintln!(
        "kinematic: bare {bare:.6} N·m (20 kg: {:.6}), welded {torque:.6} N·m (25 kg: {want:.6}), \
         joint load {load:?}",
        20.0 * G * p()
    );
    assert!((bare - 20.0 * G * p()).abs() < 1e-3 * bare);
    assert!((torque - want).abs() < 1e-3 * want, "{torque} vs {want}");
    assert!((load - Vector3::new(0.0, 0.0, -M_WELD * G)).norm() < 1e-3 * M_WELD * G);
}

#[test]
fn a_welded_body_adds_its_weight_under_the_dynamic_coupling() {
    let (torque, load) = hold_with_weld(true, true, 0.6);
    let want = (20.0 + M_WELD) * G * p();
    eprintln!("dynamic: welded {torque:.6} N·m (25 kg: {want:.6}), joint load {load:?}");
    assert!((torque - want).abs() < 1e-3 * want, "{torque} vs {want}");
    assert!((load - Vector3::new(0.0, 0.0, -M_WELD * G)).norm() < 1e-3 * M_WELD * G);
}
