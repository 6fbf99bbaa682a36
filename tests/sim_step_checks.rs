//! The finite check of every time step stays on the linear fast path: a load that overflows
//! the state (IEEE 754: a result beyond ±1.8e308 is ±inf, and inf − inf or 0·inf is NaN) ends
//! the run with [`SimError::NonFinite`] at the step where it happens, instead of an inf or NaN
//! state travelling on.

use feeddrive::model::samples::default_drive;
use feeddrive::sim::{FeedDrive, SimError, SimOptions};

#[test]
fn an_overflowing_load_ends_the_run_at_its_first_step() {
    let mut d = FeedDrive::new(&default_drive(), 0.2, &SimOptions::default()).unwrap();
    // a finite input (accepted by set_input) whose response overflows: the iteration matrix'
    // inverse times 1e308 N·m is beyond the largest double
    d.set_input("motor.torque", 1e308).unwrap();
    match d.step(5e-5) {
        Err(SimError::NonFinite { t }) => assert_eq!(t, 5e-5),
        other => panic!("expected NonFinite at the first step, got {other:?}"),
    }
}

#[test]
fn a_finite_load_runs_on() {
    // the same drive with an ordinary torque: the check does not fire on a finite state
    let mut d = FeedDrive::new(&default_drive(), 0.2, &SimOptions::default()).unwrap();
    d.set_input("motor.torque", 0.1).unwrap();
    for _ in 0..100 {
        d.step(5e-5).unwrap();
    }
    assert!(d.output("motor.angle").unwrap() > 0.0);
}
