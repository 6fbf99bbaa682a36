//! Energy bookkeeping of the time-domain drive (paper 002: input work, kinetic, potential,
//! dissipated): with damping off, T + V = W to 1e-6 over 1 s of simulated time; with damping on,
//! T + V + D = W; and a step outside the usable range is an error, not garbage.

use feeddrive::model::{samples::default_drive, DriveModel};
use feeddrive::sim::{FeedDrive, SimError, SimOptions};

fn undamped() -> DriveModel {
    let mut m = default_drive();
    m.screw.structural_damping_s = 0.0;
    m.motor.damping = 0.0;
    m.thrust_bearing.axial_damping = 0.0;
    m.thrust_bearing.radial_damping = 0.0;
    m.thrust_bearing.tilting_damping = 0.0;
    m.radial_bearing.radial_damping = 0.0;
    m.coupling.torsional_damping = 0.0;
    m.nut.ball_damping = 0.0;
    m.guideway.lateral_damping = 0.0;
    m.guideway.vertical_damping = 0.0;
    m.guideway.axial_damping = 0.0;
    m
}

fn run(model: &DriveModel, dt: f64, seconds: f64) -> feeddrive::sim::EnergyReport {
    let mut d = FeedDrive::new(model, 0.2, &SimOptions::default()).unwrap();
    let steps = (seconds / dt).round() as usize;
    for k in 0..steps {
        let t = k as f64 * dt;
        // a torque pulse and a lateral force pulse on the table, then free vibration
        let pulse = if t < 5e-4 {
            (std::f64::consts::PI * t / 5e-4).sin()
        } else {
            0.0
        };
        d.set_input("motor.torque", 0.5 * pulse).unwrap();
        d.set_input("table.force.y", 200.0 * pulse).unwrap();
        d.step(dt).unwrap();
    }
    d.energy()
}

#[test]
fn undamped_energy_balance_holds_to_1e_6_over_one_second() {
    let e = run(&undamped(), 5e-5, 1.0);
    assert!(e.input_work > 0.0);
    assert_eq!(e.dissipated, 0.0);
    let rel = e.balance_error().abs() / e.input_work;
    println!(
        "W = {:e} J, T = {:e}, V = {:e}, relative balance error {rel:e}",
        e.input_work, e.kinetic, e.potential
    );
    assert!(rel < 1e-6, "{rel:e}");
}

#[test]
fn damped_energy_balance_closes_with_dissipation() {
    let e = run(&default_drive(), 5e-5, 0.3);
    assert!(e.dissipated > 0.0 && e.dissipated < e.input_work);
    assert!(e.balance_error().abs() < 1e-6 * e.input_work);
}

#[test]
fn bad_steps_and_inputs_are_errors() {
    let mut d = FeedDrive::new(&default_drive(), 0.2, &SimOptions::default()).unwrap();
    assert!(matches!(d.step(0.0), Err(SimError::BadStep { .. })));
    assert!(matches!(d.step(f64::NAN), Err(SimError::BadStep { .. })));
    assert!(d.set_input("motor.angle", 1.0).is_err());
    assert!(d.set_input("motor.torque", f64::INFINITY).is_err());
    assert!(FeedDrive::new(&default_drive(), 0.5, &SimOptions::default()).is_err());
}

/// Driving the table out of its travel ends the run with an error naming the position.
#[test]
fn leaving_the_travel_is_an_error() {
    let mut model = default_drive();
    model.guideway.axial_damping = 0.0;
    let mut d = FeedDrive::new(&model, 0.345, &SimOptions::default()).unwrap();
    d.set_input("table.force.x", 200.0).unwrap();
    let mut err = None;
    for _ in 0..20_000 {
        if let Err(e) = d.step(5e-5) {
            err = Some(e);
            break;
        }
    }
    let e = err.expect("the table leaves the travel [0.05, 0.35] m");
    assert!(e.to_string().contains("outside the travel"), "{e}");
}

#[test]
fn the_balance_holds_over_the_whole_step_range_1e_6_to_5e_5_s() {
    // issue 3: stable and accurate from 1 µs to 50 µs; the same pulse at the smallest step
    // (20 ms of simulated time: 20 000 steps) and at 20 µs
    for dt in [1e-6, 2e-5] {
        let e = run(&undamped(), dt, 0.02);
        let rel = e.balance_error().abs() / e.input_work;
        println!("dt = {dt:e}: relative balance error {rel:e}");
        assert!(e.input_work > 0.0 && rel < 1e-6, "dt = {dt}: {rel:e}");
    }
}
