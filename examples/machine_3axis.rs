//! A three-axis machine from one machine URDF (`urdf/machine_3axis.urdf`): an X–Y cross table
//! with a clamped workpiece and a vertical Z slide with a spindle and tool, every axis a
//! ball-screw drive declared on the machine's own prismatic joint, all in one Rapier f64 world
//! ([`MachineSim`]). The three servos run a helical contour: one turn of a 20 mm radius circle
//! in X–Y at 5 cm/s (3 m/min) while Z descends 5 mm.
//!
//! Checked against closed forms while it runs (printed at the end):
//! * the radial contour error of a circle under P position loops of equal gain `K_v`:
//!   `Δr = −v²/(2 R K_v²)` (to first order; e.g. Koren, "Computer Control of Manufacturing
//!   Systems", McGraw-Hill 1983, ch. 10: the steady-state contour error of a circle);
//! * the Z axis' holding torque at rest, `(m_slide + m_spindle + m_tool)·g·lead/(2π)`
//!   (Shigley Eq. 8-1, friction zero).
//!
//! Writes to `out/machine_3axis/`: `contour.svg` (radial contour error and Z error),
//! `tracking.svg` (X, Y, Z tracking errors), `z_holding.svg` (Z motor torque vs the holding
//! torque), `energy.svg` (the drives' vibration and motion energy), `path.svg` (the X–Y path),
//! `time_series.csv` and `summary.csv`.
//!
//! `cargo run --release --example machine_3axis`

use feeddrive::report::{self, Panel, TimeSeries, XyOptions, XySeries};
use feeddrive::sim::{MachineOptions, MachineSim, MotionPoint, MoveProfile};
use feeddrive::urdf::{load_machine, UrdfOptions};
use indicatif::{ProgressBar, ProgressStyle};
use std::fmt::Write as _;
use std::path::Path;

type AnyError = Box<dyn std::error::Error + Send + Sync>;

/// Circle radius [m], feed along the path [m/s], path acceleration and jerk limits.
const R: f64 = 0.02;
const FEED: f64 = 0.05;
const A_MAX: f64 = 1.0;
const JERK: f64 = 100.0;
/// Z descent over the turn [m].
const Z_DEPTH: f64 = 0.005;
/// Start of the move, time after it [s].
const T0: f64 = 0.3;
const SETTLE: f64 = 0.2;
/// Record every n-th step (0.25 ms).
const RECORD_EVERY: usize = 10;
const G: f64 = 9.81;
/// Magnification of the radial error in `path.svg`.
const CONTOUR_GAIN: f64 = 200.0;

/// The helix as set-points of the three joints (X, Y, Z) from the path's arc length `s` with
/// its rate and acceleration; starts at the joint values `q0`.
fn helix(p: &MotionPoint, q0: [f64; 3], length: f64) -> [MotionPoint; 3] {
    let (s, v, a) = (p.position, p.velocity, p.acceleration);
    let phi = s / R;
    let (sn, cs) = phi.sin_cos();
    [
        MotionPoint {
            position: q0[0] + R * sn,
            velocity: cs * v,
            acceleration: -sn / R * v * v + cs * a,
        },
        MotionPoint {
            position: q0[1] + R * (1.0 - cs),
            velocity: sn * v,
            acceleration: cs / R * v * v + sn * a,
        },
        MotionPoint {
            position: q0[2] - Z_DEPTH * s / length,
            velocity: -Z_DEPTH * v / length,
            acceleration: -Z_DEPTH * a / length,
        },
    ]
}

#[derive(Clone, Copy, Default)]
struct Row {
    t: f64,
    cmd: [f64; 3],
    act: [f64; 3],
    contour: f64,
    z_torque: f64,
    /// Sums over the three drives: T + V, input work, dissipated, the world's work, balance
    /// error [J].
    energy: [f64; 5],
}

/// The three drives' energy terms summed (see [`Row::energy`]).
fn energy(sim: &MachineSim) -> [f64; 5] {
    let mut e = [0.0; 5];
    for a in &sim.axes {
        let r = a.drive.energy();
        for (k, v) in [
            r.kinetic + r.potential,
            r.input_work,
            r.dissipated,
            r.world_work,
            r.balance_error(),
        ]
        .into_iter()
        .enumerate()
        {
            e[k] += v;
        }
    }
    e
}

fn main() -> Result<(), AnyError> {
    let wall = std::time::Instant::now();
    let out = Path::new("out/machine_3axis");
    std::fs::create_dir_all(out)?;
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("urdf/machine_3axis.urdf");
    let machine = load_machine(&file, &UrdfOptions::default())?;
    let mut sim = MachineSim::new(&machine, &MachineOptions::default())?;
    let idx = ["x_axis", "y_axis", "z_axis"].map(|j| sim.axis_index(j).expect("an axis"));
    let q0 = idx.map(|i| sim.start[i]);
    let length = std::f64::consts::TAU * R;
    let profile = MoveProfile::jerk_limited(0.0, length, FEED, A_MAX, JERK)?;
    let t_end = T0 + profile.duration() + SETTLE;
    let dt = sim.dt();
    let n = (t_end / dt).ceil() as usize;
    let bar = ProgressBar::new(n as u64);
    if let Ok(style) = ProgressStyle::with_template(
        "{bar:40} {percent:>3}% simulated {msg} ({elapsed} of ~{duration})",
    ) {
        bar.set_style(style);
    }
    let z = &sim.axes[idx[2]];
    let p_z = z.model.screw.lead_per_rad();
    // what the Z screw holds: its table (slide) and the spindle with the tool on its joint
    let spindle_mass: f64 = ["spindle", "tool"]
        .iter()
        .filter_map(|l| machine.robot.links.iter().find(|k| k.name == *l))
        .map(|l| l.inertial.mass.value)
        .sum();
    let z_hold = (z.model.table_mass().mass + spindle_mass) * G * p_z;
    let kv = z.servo.spec().position_gain;
    let mut rows = Vec::with_capacity(n / RECORD_EVERY + 2);
    let at = |t: f64| {
        let pt = if t < T0 {
            MotionPoint::at_rest(0.0)
        } else {
            profile.at(t - T0)
        };
        helix(&pt, q0, length)
    };
    let (mut z_rest, mut z_rest_n) = (0.0, 0usize);
    let mut e_peak = 0.0_f64;
    let mut cruise_contour = (f64::INFINITY, f64::NEG_INFINITY);
    // the cruise at full feed: from ten position-loop time constants after the acceleration
    // (v/a + a/j) to the braking
    let t_acc = FEED / A_MAX + A_MAX / JERK;
    let (t_cruise0, t_cruise1) = (T0 + t_acc + 10.0 / kv, T0 + profile.duration() - t_acc);
    for k in 0..n {
        let t_now = sim.time();
        let cmds = at(t_now);
        sim.step(&cmds)?;
        let t = sim.time();
        let cmd = at(t);
        let act = idx.map(|i| sim.axes[i].joint_value());
        // radial contour error in X–Y about the circle's centre (q0x, q0y + R)
        let r = (act[0] - q0[0]).hypot(act[1] - q0[1] - R);
        let contour = r - R;
        let z_torque = sim.axes[idx[2]].servo.torque();
        if t > T0 - 0.1 && t < T0 {
            z_rest += z_torque;
            z_rest_n += 1;
        }
        if t > t_cruise0 && t < t_cruise1 {
            cruise_contour.0 = cruise_contour.0.min(contour);
            cruise_contour.1 = cruise_contour.1.max(contour);
        }
        let energy = energy(&sim);
        e_peak = e_peak.max(energy[0]);
        if k % RECORD_EVERY == 0 || k + 1 == n {
            rows.push(Row {
                t,
                cmd: cmd.map(|c| c.position),
                act,
                contour,
                z_torque,
                energy,
            });
        }
        if k % 2000 == 0 {
            bar.set_position(k as u64);
            bar.set_message(format!("{t:.2} of {t_end:.2} s"));
        }
    }
    bar.finish_and_clear();
    let z_rest = z_rest / z_rest_n.max(1) as f64;
    let dr = -FEED * FEED / (2.0 * R * kv * kv);
    write_outputs(out, &rows, z_hold, dr)?;

    let mut csv = String::from("quantity,value,unit\n");
    let max_abs = |f: &dyn Fn(&Row) -> f64| rows.iter().map(|r| f(r).abs()).fold(0.0, f64::max);
    let items = [
        ("contour_error_cruise_min", cruise_contour.0, "m"),
        ("contour_error_cruise_max", cruise_contour.1, "m"),
        ("contour_error_closed_form", dr, "m"),
        ("contour_error_max_abs", max_abs(&|r| r.contour), "m"),
        (
            "x_tracking_error_max",
            max_abs(&|r| r.cmd[0] - r.act[0]),
            "m",
        ),
        (
            "y_tracking_error_max",
            max_abs(&|r| r.cmd[1] - r.act[1]),
            "m",
        ),
        (
            "z_tracking_error_max",
            max_abs(&|r| r.cmd[2] - r.act[2]),
            "m",
        ),
        ("z_holding_torque_at_rest", z_rest, "N·m"),
        ("z_holding_torque_closed_form", z_hold, "N·m"),
        ("drive_energy_peak", e_peak, "J"),
        ("drive_energy_end", sim.drive_energy(), "J"),
        (
            "input_work_end",
            rows.last().map_or(0.0, |r| r.energy[1]),
            "J",
        ),
        ("energy_balance_error_max", max_abs(&|r| r.energy[4]), "J"),
    ];
    for (q, v, u) in items {
        writeln!(csv, "{q},{v:e},{u}")?;
    }
    report::write_atomic(&out.join("summary.csv"), csv.as_bytes())?;
    println!(
        "machine {}: axes {} (Y carried by X: {:.2} kg on the X table as payload)",
        file.display(),
        sim.axes
            .iter()
            .map(|a| format!(
                "{} ({})",
                a.joint.joint,
                if a.carrier.is_some() {
                    "kinematic, mounted"
                } else {
                    "dynamic"
                }
            ))
            .collect::<Vec<_>>()
            .join(", "),
        sim.axes[idx[0]]
            .model
            .payload
            .as_ref()
            .map_or(0.0, |p| p.mass.mass)
    );
    println!(
        "helix: R = {:.0} mm at {:.0} cm/s, Z −{:.0} mm; K_v = {kv} 1/s",
        R * 1e3,
        FEED * 100.0,
        Z_DEPTH * 1e3
    );
    println!(
        "radial contour error while cruising: {:.2} … {:.2} µm; closed form −v²/(2 R K_v²) = {:.2} µm",
        cruise_contour.0 * 1e6,
        cruise_contour.1 * 1e6,
        dr * 1e6
    );
    println!(
        "Z holding torque at rest {z_rest:.5} N·m; closed form (m_slide + m_spindle + m_tool)·g·p = {z_hold:.5} N·m ({:+.3} %)",
        (z_rest / z_hold - 1.0) * 100.0
    );
    println!(
        "max tracking errors X {:.1} µm, Y {:.1} µm, Z {:.2} µm (v/K_v = {:.0} µm at full feed)",
        max_abs(&|r| r.cmd[0] - r.act[0]) * 1e6,
        max_abs(&|r| r.cmd[1] - r.act[1]) * 1e6,
        max_abs(&|r| r.cmd[2] - r.act[2]) * 1e6,
        FEED / kv * 1e6
    );
    println!(
        "drives' energy: peak T + V {:.1} mJ, input work at the end {:.1} mJ, largest balance error {:.1e} J",
        e_peak * 1e3,
        rows.last().map_or(0.0, |r| r.energy[1]) * 1e3,
        max_abs(&|r| r.energy[4])
    );
    println!(
        "{t_end:.2} s simulated ({n} steps of three drives and the spindle in one Rapier world) \
         in {:.1} s wall time; files in {}",
        wall.elapsed().as_secs_f64(),
        out.display()
    );
    Ok(())
}

fn write_outputs(out: &Path, rows: &[Row], z_hold: f64, dr: f64) -> Result<(), AnyError> {
    let mut csv = String::from(
        "time_s,x_command_m,y_command_m,z_command_m,x_m,y_m,z_m,contour_error_m,\
         z_motor_torque_nm,drive_energy_j,input_work_j,dissipated_j,world_work_j,\
         energy_balance_error_j\n",
    );
    for r in rows {
        writeln!(
            csv,
            "{:.6},{:.12},{:.12},{:.12},{:.12},{:.12},{:.12},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},\
             {:.6e},{:.6e}",
            r.t,
            r.cmd[0],
            r.cmd[1],
            r.cmd[2],
            r.act[0],
            r.act[1],
            r.act[2],
            r.contour,
            r.z_torque,
            r.energy[0],
            r.energy[1],
            r.energy[2],
            r.energy[3],
            r.energy[4]
        )?;
    }
    report::write_atomic(&out.join("time_series.csv"), csv.as_bytes())?;
    let t: Vec<f64> = rows.iter().map(|r| r.t).collect();
    let col = |f: &dyn Fn(&Row) -> f64| rows.iter().map(f).collect::<Vec<f64>>();
    let s = |label: &str, y: Vec<f64>, dashed: bool| TimeSeries {
        label: label.into(),
        y,
        dashed,
    };
    report::time_series_svg(
        &out.join("contour.svg"),
        "Helix: contour error",
        &t,
        &[
            Panel {
                y_label: "radial contour error [µm]".into(),
                series: vec![
                    s("simulated r − R", col(&|r| r.contour * 1e6), false),
                    s("−v²/(2 R K_v²)", col(&|_| dr * 1e6), true),
                ],
            },
            Panel {
                y_label: "Z error [µm]".into(),
                series: vec![s(
                    "Z command − Z",
                    col(&|r| (r.cmd[2] - r.act[2]) * 1e6),
                    false,
                )],
            },
        ],
    )?;
    report::time_series_svg(
        &out.join("tracking.svg"),
        "Helix: axis tracking errors (command − table)",
        &t,
        &[
            Panel {
                y_label: "X [µm]".into(),
                series: vec![s("X", col(&|r| (r.cmd[0] - r.act[0]) * 1e6), false)],
            },
            Panel {
                y_label: "Y [µm]".into(),
                series: vec![s("Y", col(&|r| (r.cmd[1] - r.act[1]) * 1e6), false)],
            },
            Panel {
                y_label: "Z [µm]".into(),
                series: vec![s("Z", col(&|r| (r.cmd[2] - r.act[2]) * 1e6), false)],
            },
        ],
    )?;
    report::time_series_svg(
        &out.join("z_holding.svg"),
        "Vertical Z axis: motor torque",
        &t,
        &[Panel {
            y_label: "Z motor torque [N·m]".into(),
            series: vec![
                s("simulated", col(&|r| r.z_torque), false),
                s("holding torque m·g·lead/(2π)", col(&|_| z_hold), true),
            ],
        }],
    )?;
    report::time_series_svg(
        &out.join("energy.svg"),
        "Drives: energy balance (sums over the three drives)",
        &t,
        &[
            Panel {
                y_label: "energy [mJ]".into(),
                series: vec![
                    s(
                        "T + V (relative to the frames)",
                        col(&|r| r.energy[0] * 1e3),
                        false,
                    ),
                    s(
                        "input work (motors, loads, gravity)",
                        col(&|r| r.energy[1] * 1e3),
                        false,
                    ),
                    s("dissipated", col(&|r| r.energy[2] * 1e3), false),
                    s(
                        "work of the Rapier world",
                        col(&|r| r.energy[3] * 1e3),
                        true,
                    ),
                ],
            },
            Panel {
                y_label: "balance error [nJ]".into(),
                series: vec![s("T + V + D − W − P", col(&|r| r.energy[4] * 1e9), false)],
            },
        ],
    )?;
    // the circle test's picture: the radial error magnified about the nominal circle
    let (cx, cy) = (rows[0].cmd[0], rows[0].cmd[1] + R);
    let magnified = |x: f64, y: f64, gain: f64| {
        let (dx, dy) = (x - cx, y - cy);
        let r = dx.hypot(dy).max(1e-12);
        let k = (R + gain * (r - R)) / r;
        (dx * k * 1e3, dy * k * 1e3)
    };
    let moving: Vec<&Row> = rows
        .iter()
        .filter(|r| (r.cmd[0] - rows[0].cmd[0]).hypot(r.cmd[1] - rows[0].cmd[1]) > 1e-9)
        .collect();
    let nominal: Vec<(f64, f64)> = (0..=360)
        .map(|k| {
            let a = f64::from(k).to_radians();
            (R * a.cos() * 1e3, R * a.sin() * 1e3)
        })
        .collect();
    let cmd_dr = dr * CONTOUR_GAIN;
    report::xy_svg_with(
        &out.join("path.svg"),
        &format!("Helix in X–Y: radial error magnified ×{CONTOUR_GAIN:.0} about the 20 mm circle"),
        "X − centre [mm]",
        "Y − centre [mm]",
        &[
            XySeries {
                label: "nominal circle".into(),
                points: nominal.clone(),
                dashed: true,
                markers: false,
            },
            XySeries {
                label: format!("closed form −v²/(2RK_v²) ×{CONTOUR_GAIN:.0}"),
                points: nominal
                    .iter()
                    .map(|(x, y)| {
                        let k = (R + cmd_dr) / R;
                        (x * k, y * k)
                    })
                    .collect(),
                dashed: true,
                markers: false,
            },
            XySeries {
                label: "table path (moving)".into(),
                points: moving
                    .iter()
                    .map(|r| magnified(r.act[0], r.act[1], CONTOUR_GAIN))
                    .collect(),
                dashed: false,
                markers: false,
            },
        ],
        &XyOptions {
            equal_aspect: true,
            ..Default::default()
        },
    )?;
    Ok(())
}
