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
use nalgebra::Vector3;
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

/// Newton for the stacked axis: with the X saddle held, the Y table (30 kg with the clamped
/// workpiece) accelerating along y pushes on the X saddle with `−m·a_c` (Newton's second and
/// third laws for the Y axis' moving parts, `a_c` the table's centre-of-mass acceleration; the
/// screw's axial mass moves only by its µm deflection and its rotation gives a torque, not a
/// force). The screw's axial vibration on its thrust bearing is part of the moving parts'
/// momentum along the axis and is added from its axial acceleration along its length (without
/// it the axial residual is 0.57 N); its lateral vibration is not (the lateral residual is
/// below 0.07 N without it). The remainder the mount feeds back
/// (before its low-pass) is that force, within 1 % of its peak.
#[test]
fn the_stacked_axis_pushes_on_its_carrier_with_m_times_a() {
    let mut sim = machine();
    let (ix, iy) = (
        sim.axis_index("x_axis").unwrap(),
        sim.axis_index("y_axis").unwrap(),
    );
    let start = sim.start.clone();
    let (amp, w) = (0.01, std::f64::consts::TAU * 2.0);
    let m_y = sim.axes[iy].model.table_mass().mass;
    let sc = &sim.axes[iy].model.screw;
    let screw = sc.density * std::f64::consts::PI / 4.0 * sc.nominal_diameter.powi(2) * sc.length;
    assert!((m_y - 30.0).abs() < 1e-9);
    let n = (0.6 / sim.dt()).round() as usize;
    let (mut worst, mut peak) = (0.0_f64, 0.0_f64);
    let mut worst_v = Vector3::zeros();
    for k in 0..n {
        let t = k as f64 * sim.dt();
        let cmds: Vec<MotionPoint> = start
            .iter()
            .enumerate()
            .map(|(i, &q)| {
                if i == iy {
                    MotionPoint {
                        position: q + amp * (w * t).sin(),
                        velocity: amp * w * (w * t).cos(),
                        acceleration: -amp * w * w * (w * t).sin(),
                    }
                } else {
                    MotionPoint::at_rest(q)
                }
            })
            .collect();
        sim.step(&cmds).unwrap();
        if k < n / 3 {
            continue; // the start
        }
        let y = &sim.axes[iy];
        // the acceleration of the Y table's centre of mass in world axes (its frame's x axis
        // is world y): the nut centre's plus α × c (the table pitches a little as it
        // accelerates; the ω² terms of µrad vibrations are negligible)
        let rot = y.drive.frame().rotation;
        let a6 = y.drive.table_acceleration_local();
        let com = y.model.table_mass().com;
        let alpha = Vector3::new(a6[3], a6[4], a6[5]);
        let a = rot * (Vector3::new(a6[0], a6[1], a6[2]) + alpha.cross(&com));
        // the screw's axial momentum rate ∫ ρA a_x(s) ds (Simpson, 12 panels): it vibrates
        // axially on its thrust bearing
        let (len, m_s) = (y.model.screw.length, screw);
        let mut a_x = 0.0;
        for i in 0..=12 {
            let x = len * i as f64 / 12.0;
            let wgt = if i == 0 || i == 12 {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            a_x += wgt * y.drive.output(&format!("screw.accel.x@{x}")).unwrap();
        }
        let a_s = rot * Vector3::new(a_x * len / 36.0, 0.0, 0.0);
        let f = y.mount_load.0.force;
        let newton = -m_y * a - (m_s / len) * a_s;
        if (f - newton).norm() > worst {
            worst_v = f - newton;
        }
        worst = worst.max((f - newton).norm());
        peak = peak.max(newton.norm());
    }
    eprintln!(
        "stacked Y on X: peak m·a {peak:.3} N, largest |F_mount − (−m a)| {worst:.4} N ({worst_v:?}); X saddle lateral at end {:e} m",
        sim.axes[ix].drive.output("table.disp.y").unwrap()
    );
    assert!(peak > 0.5 * m_y * amp * w * w, "{peak}");
    assert!(worst < 0.01 * peak, "{worst} vs {peak}");
}

/// A drive whose frame moves by a joint that is no drive (here: a drive on the spindle's
/// continuous joint's child) is refused with a message naming the drive and the link; initial
/// joint values are taken (clamped into the limits) and a misspelt joint name is refused.
#[test]
fn unsupported_layouts_and_initial_values() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("urdf/machine_3axis.urdf");
    let text = std::fs::read_to_string(&path).unwrap();
    // a slide on the spindle, driven: its frame turns with the spindle
    let t = text.replace(
        "</robot>",
        &("<link name=\"slide\"><inertial><mass value=\"1\"/><inertia ixx=\"1e-3\" ixy=\"0\" \
         ixz=\"0\" iyy=\"1e-3\" iyz=\"0\" izz=\"1e-3\"/></inertial></link>\
         <joint name=\"w_axis\" type=\"prismatic\"><parent link=\"tool\"/><child link=\"slide\"/>\
         <axis xyz=\"1 0 0\"/><limit lower=\"-0.1\" upper=\"0.1\" effort=\"1\" velocity=\"1\"/></joint>\
         <feed_drive joint=\"w_axis\">"
            .to_string()
            + &text[text.find("<feed_drive joint=\"x_axis\">").unwrap() + 27
                ..text.find("</feed_drive>").unwrap()]
            + "</feed_drive></robot>"),
    );
    let m = feeddrive::urdf::load_machine_from_str(
        &t,
        Path::new("machine.urdf"),
        path.parent().unwrap(),
        &UrdfOptions::default(),
    )
    .unwrap();
    let e = MachineSim::new(&m, &MachineOptions::default())
        .err()
        .expect("refused")
        .to_string();
    eprintln!("{e}");
    assert!(
        e.contains("w_axis") && e.contains("tool") && e.contains("no drive"),
        "{e}"
    );
    // initial values
    let m = load_machine(&path, &UrdfOptions::default()).unwrap();
    let opts = MachineOptions {
        initial: vec![("x_axis".into(), 0.05), ("z_axis".into(), 5.0)],
        ..Default::default()
    };
    let sim = MachineSim::new(&m, &opts).unwrap();
    let q: Vec<f64> = ["x_axis", "z_axis"]
        .iter()
        .map(|j| sim.axis(j).unwrap().joint_value())
        .collect();
    assert!(
        (q[0] - 0.05).abs() < 1e-12 && (q[1] - 0.1).abs() < 1e-12,
        "{q:?}"
    );
    let bad = MachineOptions {
        initial: vec![("x_axes".into(), 0.0)],
        ..Default::default()
    };
    let e = MachineSim::new(&m, &bad)
        .err()
        .expect("refused")
        .to_string();
    assert!(e.contains("x_axes"), "{e}");
}
