//! Gravity along the screw (issue 11): a drive holds the weight of its moving parts along its
//! axis, whatever the axis' direction.
//!
//! Reference: the static balance of a ball screw (any machine-design text, e.g. Shigley's
//! Mechanical Engineering Design, 10th ed., §8-2 "The mechanics of power screws", Eq. 8-1 with
//! friction zero: the torque to hold a load `F` on a screw of lead `l` is `T = F·l/(2π)`). With
//! the table's weight component along the axis, `F = m_t·g·sin θ` (θ the axis' inclination above
//! the horizontal), the servo's integrator settles at `T = m_t·g·sin θ · lead/(2π)`: 0.6245 N·m
//! for the default drive's 20 kg table and 20 mm lead standing vertical (the issue's
//! "m·g·p = 0.62 N·m", with `p = lead/(2π)` as in DESIGN.md § Conventions); 0 horizontal.
//! The screw's own axial weight goes to the thrust bearing, not to the motor.
//!
//! The drives run without a Rapier world, so the drive frame is the world's: the axis is x and
//! gravity is turned instead (`SimOptions::gravity`); the last test puts a drive standing
//! vertical into a Rapier world instead.

use feeddrive::model::{samples, DriveModel, Effect, MassProperties, PayloadSpec};
use feeddrive::sim::{FeedDrive, MotionPoint, RapierWorld, Servo, SimOptions};
use feeddrive::urdf::{self, UrdfOptions};
use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};

const G: f64 = 9.81;
const DT: f64 = 2.5e-5;
const X0: f64 = 0.2;

/// `m·g·sin θ·lead/(2π)` [N·m] (Shigley Eq. 8-1, friction zero).
fn holding_torque(m: f64, theta: f64, lead: f64) -> f64 {
    m * G * theta.sin() * lead / std::f64::consts::TAU
}

/// Gravity for an axis inclined by `theta` above the horizontal (axis = x, z up).
fn gravity(theta: f64) -> Vector3<f64> {
    -G * Vector3::new(theta.sin(), 0.0, theta.cos())
}

/// Hold the drive at `X0` under its servo for `t_end`; the motor torque averaged over the
/// last 50 ms and the motor-side position error at the end.
fn hold(model: &DriveModel, opts: &SimOptions, t_end: f64) -> (f64, f64) {
    let mut drive = FeedDrive::new(model, X0, opts).unwrap();
    let mut servo = Servo::from_model(model).unwrap();
    let n = (t_end / DT).round() as usize;
    let (mut sum, mut k) = (0.0, 0);
    for i in 0..n {
        servo
            .step(&mut drive, &MotionPoint::at_rest(X0), DT)
            .unwrap();
        if i >= n - (0.05 / DT) as usize {
            sum += servo.torque();
            k += 1;
        }
    }
    let p = model.screw.lead / std::f64::consts::TAU;
    let err = p * drive.output("motor.angle").unwrap();
    (sum / k as f64, err)
}

#[test]
fn vertical_horizontal_and_inclined_axes_hold_their_table_weight() {
    let model = samples::default_drive();
    let m_t = model.table_mass().mass;
    assert!((m_t - 20.0).abs() < 1e-9, "default table: 20 kg (Table 1)");
    let lead = model.screw.lead;
    for (name, theta) in [
        ("vertical", std::f64::consts::FRAC_PI_2),
        ("horizontal", 0.0),
        ("inclined 30°", 30f64.to_radians()),
        (
            "hanging (thrust bearing on top)",
            -std::f64::consts::FRAC_PI_2,
        ),
    ] {
        let opts = SimOptions {
            gravity: gravity(theta),
            ..Default::default()
        };
        let want = holding_torque(m_t, theta, lead);
        let drive = FeedDrive::new(&model, X0, &opts).unwrap();
        assert!((drive.gravity_along_axis() + G * theta.sin()).abs() < 1e-12);
        assert!((drive.holding_torque() - want).abs() < 1e-12);
        let (torque, err) = hold(&model, &opts, 0.5);
        eprintln!("{name}: holding torque {torque:.6} N·m, closed form {want:.6} N·m, position error {err:e} m");
        assert!(
            (torque - want).abs() <= 1e-4 * holding_torque(m_t, 1.0, lead).abs(),
            "{name}: {torque} vs {want}"
        );
        // the integrator holds the motor side where it was told (semi-closed loop)
        assert!(err.abs() < 1e-9, "{name}: {err}");
    }
    let v = holding_torque(m_t, std::f64::consts::FRAC_PI_2, lead);
    assert!((v - 0.6245).abs() < 1e-4, "{v}");
}

#[test]
fn a_payload_adds_its_weight_to_the_holding_torque() {
    // a 10 kg block fixed on the table (payload-mass): (20 + 10) kg · g · p
    let mut model = samples::default_drive();
    model.payload = Some(PayloadSpec {
        mass: MassProperties {
            mass: 10.0,
            com: Vector3::new(0.0, 0.0, 0.1),
            inertia: Matrix3::from_diagonal(&Vector3::new(0.02, 0.02, 0.02)),
        },
    });
    model.effects.enable(Effect::PayloadMass);
    let opts = SimOptions {
        gravity: gravity(std::f64::consts::FRAC_PI_2),
        ..Default::default()
    };
    let (torque, _) = hold(&model, &opts, 0.5);
    let want = holding_torque(30.0, std::f64::consts::FRAC_PI_2, model.screw.lead);
    eprintln!("vertical with 10 kg payload: {torque:.6} N·m, closed form {want:.6} N·m");
    assert!((torque - want).abs() < 1e-4 * want, "{torque} vs {want}");
}

#[test]
fn a_drive_standing_vertical_in_a_rapier_world_feels_its_weight() {
    // the default drive's frame turned so that its screw axis points up (+z), Rapier's
    // gravity −z: the drive takes its axial gravity from the frame's pose in the world
    let loaded = urdf::load(samples::default_drive_path(), &UrdfOptions::default()).unwrap();
    let mut world = RapierWorld::new(DT, 1);
    let up = Isometry3::from_parts(
        Translation3::new(0.0, 0.0, 1.0),
        UnitQuaternion::from_axis_angle(&Vector3::y_axis(), -std::f64::consts::FRAC_PI_2),
    );
    assert!((up.rotation * Vector3::x() - Vector3::z()).norm() < 1e-12);
    let handles = world.insert_drive(&loaded, &up, X0).unwrap();
    let mut drive = FeedDrive::new(&loaded.model, X0, &SimOptions::default()).unwrap();
    assert_eq!(
        drive.gravity_along_axis(),
        0.0,
        "no frame yet: the world's x axis"
    );
    drive
        .attach_to_rapier(&handles, &mut world.bodies, &mut world.impulse_joints)
        .unwrap();
    assert!((drive.gravity_along_axis() + G).abs() < 1e-12);
    let want = holding_torque(20.0, std::f64::consts::FRAC_PI_2, loaded.model.screw.lead);
    assert!((drive.holding_torque() - want).abs() < 1e-12);
}

/// The static deflection of a vertical axis under its table's weight equals the linear
/// model's: with the motor side held by the PI servo (semi-closed loop), the table stands off
/// by `m_t·g·c_t`, `c_t` the linear model's static compliance of the table to an axial force
/// with the motor held (`LinearDrive::elastic_lag(..).compliance`: bearing, screw, coupling and
/// nut in series; paper 004 Eq. 11). The screw's own weight, which also compresses the thrust
/// bearing and the screw below the nut, is taken out of this comparison by a near-massless
/// screw (density 1/1000 of steel: 1.5 g), within 1 %; with the steel screw the table sags a
/// few per cent further (printed).
#[test]
fn static_deflection_of_a_vertical_axis_is_the_linear_models() {
    use feeddrive::linear::{LinearDrive, LinearOptions};
    let opts = SimOptions {
        gravity: gravity(std::f64::consts::FRAC_PI_2),
        ..Default::default()
    };
    let sag = |model: &DriveModel| {
        let mut drive = FeedDrive::new(model, X0, &opts).unwrap();
        let mut servo = Servo::from_model(model).unwrap();
        servo.hold(drive.holding_torque()).unwrap();
        for _ in 0..(0.5 / DT) as usize {
            servo
                .step(&mut drive, &MotionPoint::at_rest(X0), DT)
                .unwrap();
        }
        drive.output("table.disp.x").unwrap()
    };
    let mut light = samples::default_drive();
    light.screw.density /= 1000.0;
    let c_t = LinearDrive::new(&light, &LinearOptions::default())
        .unwrap()
        .elastic_lag(X0)
        .unwrap()
        .compliance;
    let want = -light.table_mass().mass * G * c_t;
    let got = sag(&light);
    let steel = sag(&samples::default_drive());
    eprintln!(
        "vertical sag: {got:e} m, linear model m·g·c_t = {want:e} m (k = {:e} N/m); with the steel screw {steel:e} m",
        1.0 / c_t
    );
    assert!((got - want).abs() < 0.01 * want.abs(), "{got} vs {want}");
    assert!(steel < got && steel > 1.1 * got, "{steel} vs {got}");
}
