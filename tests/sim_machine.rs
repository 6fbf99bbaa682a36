//! The whole three-axis machine from one machine URDF in one Rapier f64 world (issue 11):
//! `urdf/machine_3axis.urdf` with its three drives, the spindle as a Rapier body on its own
//! joint on the Z slide.
//!
//! References: the static balance of a ball screw (Shigley's Mechanical Engineering Design,
//! 10th ed., Eq. 8-1, friction zero: `T = F·lead/(2π)`) with `F` the weight the Z screw holds —
//! the Z slide's URDF mass plus the spindle and tool hanging on it by a joint (Newton: at rest
//! a joint passes on the full weight of what hangs on it); the carrier's payload is the carried
//! axis' rigid mass (mass conservation: the sum of the URDF inertials it carries plus the
//! generated screw and motor rotor).

use feeddrive::sim::{MachineOptions, MachineSim, MotionPoint};
use feeddrive::urdf::{load_machine, UrdfOptions};
use std::path::Path;

const G: f64 = 9.81;

fn machine() -> MachineSim {
    let m = load_machine(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("urdf/machine_3axis.urdf"),
        &UrdfOptions::default(),
    )
    .unwrap();
    MachineSim::new(&m, &MachineOptions::default()).unwrap()
}

#[test]
fn the_machine_holds_still_and_the_z_axis_holds_its_slide_and_spindle() {
    let mut sim = machine();
    let order: Vec<&str> = sim.axes.iter().map(|a| a.joint.joint.as_str()).collect();
    eprintln!("axes: {order:?}");
    let (ix, iy, iz) = (
        sim.axis_index("x_axis").unwrap(),
        sim.axis_index("y_axis").unwrap(),
        sim.axis_index("z_axis").unwrap(),
    );
    assert!(ix < iy, "the carrier X before the carried Y");
    assert_eq!(sim.axes[iy].carrier, Some(ix));
    // X carries the Y axis: its saddle (30 kg) plus Y's table with the workpiece (30 kg), Y's
    // generated screw (ρ π d²/4 L = 1.4796 kg) and motor rotor (1.5 kg)
    let y = &sim.axes[iy].model;
    let screw = y.screw.density * std::f64::consts::PI / 4.0 * 0.02f64.powi(2) * 0.6;
    let x_total = sim.axes[ix].model.table_mass().mass;
    eprintln!("X table with payload {x_total} kg");
    assert!(
        (x_total - (30.0 + 30.0 + screw + 1.5)).abs() < 1e-6,
        "{x_total}"
    );
    let start = sim.start.clone();
    let cmds: Vec<MotionPoint> = start.iter().map(|&q| MotionPoint::at_rest(q)).collect();
    let n = (0.4 / sim.dt()).round() as usize;
    let mut tz = 0.0;
    let mut k = 0;
    for i in 0..n {
        sim.step(&cmds).unwrap();
        if i >= n - 2000 {
            tz += sim.axes[iz].servo.torque();
            k += 1;
        }
    }
    tz /= k as f64;
    let p = sim.axes[iz].model.screw.lead / std::f64::consts::TAU;
    let want = (15.0 + 3.0 + 0.5) * G * p;
    eprintln!(
        "Z holding torque {tz:.6} N·m, closed form {want:.6} N·m; X {:.3e}, Y {:.3e} N·m; spindle load {:?}",
        sim.axes[ix].servo.torque(),
        sim.axes[iy].servo.torque(),
        sim.axes[iz].joint_load.force
    );
    assert!((tz - want).abs() < 1e-3 * want, "{tz} vs {want}");
    for i in [ix, iy] {
        assert!(sim.axes[i].servo.torque().abs() < 1e-3 * want);
    }
    // the spindle's weight reaches the Z table through its joint
    let f = sim.axes[iz].joint_load.force;
    assert!((f.z + 3.5 * G).abs() < 1e-3 * 3.5 * G, "{f:?}");
    for (a, q) in sim.axes.iter().zip(&start) {
        assert!((a.joint_value() - q).abs() < 1e-5, "{}", a.joint.joint);
    }
}
