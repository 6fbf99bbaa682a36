//! An X–Y table (paper 004) built by a machine simulation that owns the Rapier world and adds
//! two feeddrive drives to it: the Y drive mounted on the X drive's table, a workpiece resting
//! on the Y (top) table with contact and friction, and a servo-controlled feed of both axes
//! (X 30 mm at 3 cm/s, Y 10 mm at 1 cm/s: paper 004's screws 1 and 2).
//!
//! The call pattern (see [`Machine::step`]):
//! 1. the X servo steps the X drive (its table load: the Y axis' remainder from the last step);
//! 2. the Y drive's frame follows the X table ([`Mount::move_base`]);
//! 3. the Y servo steps the Y drive;
//! 4. the Y axis' load on the X table for the next step ([`Mount::load_carrier`]);
//! 5. both drives hand their state to their bodies ([`FeedDrive::sync_to_rapier`]), the caller
//!    steps the pipeline, the X drive reads back its table and motor rotor, which Rapier
//!    integrates (dynamic coupling: [`FeedDrive::attach_to_rapier_dynamic`],
//!    [`FeedDrive::sync_from_rapier`]), and the Y drive — on a moving base, so with the
//!    kinematic coupling — reads the workpiece's contact on its table
//!    ([`FeedDrive::read_contacts`]).
//!
//! Stability of the two-way coupling: the Y axis' rigid mass (screw, table, workpiece) and its
//! saddle and motor are in the X model as payload ([`FeedDrive::mounted_mass`]), the workpiece in
//! the Y model as payload (`urdf/feed_drive_y_axis.urdf`, compensated in the contact feedback),
//! so that only remainders travel one step late (`feeddrive::sim` § stacked axes).
//!
//! Writes `out/embed_in_machine/time_series.csv`, `axes.svg` (commanded vs actual, tracking
//! error, elastic part of both axes), `workpiece.svg` (workpiece relative to the Y table,
//! contact force, the Y axis' load on the X table, vibration energy), `path.svg` (the Y table
//! in the plane) and `summary.csv`, and prints the summary table.
//!
//! `cargo run --release --example embed_in_machine`

use feeddrive::linear::{ElasticLagTable, LinearDrive, LinearOptions};
use feeddrive::model::{samples, DriveModel, Effect, PayloadSpec};
use feeddrive::report::{self, Panel, TimeSeries, XySeries};
use feeddrive::sim::{
    in_table_frame, reflected_inertia, FeedDrive, MotionPoint, Mount, MoveProfile, RapierWorld,
    Servo, SimOptions, Wrench, MOUNT_FILTER_HZ,
};
use feeddrive::urdf::{self, UrdfDrive, UrdfOptions};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rapier3d_f64::prelude::*;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

type AnyError = Box<dyn std::error::Error + Send + Sync>;

/// Step of the drives and of the Rapier world [s]: a fifth of the servo's 125 µs sample time.
const DT: f64 = 2.5e-5;
/// Rapier solver iterations (substeps) for the workpiece's contact.
const SUBSTEPS: usize = 4;
/// X: start, stroke, feed, start time of its move.
const X0: f64 = 0.15;
const X_STROKE: f64 = 0.03;
const X_FEED: f64 = 0.03;
const X_T0: f64 = 0.02;
/// Y: start, stroke, feed, start time (while X cruises, so that each axis' transients show
/// separately).
const Y0: f64 = 0.20;
const Y_STROKE: f64 = 0.01;
const Y_FEED: f64 = 0.01;
const Y_T0: f64 = 0.30;
const A_MAX: f64 = 1.0;
const JERK: f64 = 100.0;
/// Time simulated after both commands have stopped [s].
const SETTLE: f64 = 0.2;
/// The Y saddle's underside (0.06 m below the Y screw axis: its plate, URDF `base` collision
/// box) sits on the X table's top (0.075 m above the X screw axis).
const MOUNT_HEIGHT: f64 = 0.075 + 0.06;
/// The workpiece: the Y model's payload block (300 × 200 × 50 mm, 10 kg, centre 0.1 m above the
/// Y nut centre).
const WP_HALF: [f64; 3] = [0.15, 0.10, 0.025];
const WP_MASS: f64 = 10.0;
const WP_Z: f64 = 0.1;
const WP_FRICTION: f64 = 0.6;
/// Natural frequency of Rapier's contact regularisation [Hz], damping ratio 1.
const CONTACT_HZ: f64 = 1000.0;
/// Record every n-th step (0.25 ms).
const RECORD_EVERY: usize = 10;
const SETTLED: f64 = 1e-6;

fn y_axis_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("urdf/feed_drive_y_axis.urdf")
}

/// The model's servo with the velocity gain retuned to its reflected inertia
/// ([`Servo::retuned_for`]), so that the velocity-loop crossover stays the default tuning's
/// (`urdf/feed_drive.urdf`, servo comment: 0.17 N·m·s/rad on 4.58e-4 kg·m², 59 Hz) when the
/// table carries more.
fn servo_for(model: &DriveModel) -> Result<Servo, AnyError> {
    let default = samples::default_drive();
    let kp = default
        .servo
        .as_ref()
        .ok_or("the default drive has no servo")?
        .velocity_gain;
    let crossover_hz = kp / (std::f64::consts::TAU * reflected_inertia(&default));
    Ok(Servo::retuned_for(model, crossover_hz)?)
}

/// A move that starts at `t0`.
struct Axis {
    profile: MoveProfile,
    t0: f64,
    start: f64,
}

impl Axis {
    fn at(&self, t: f64) -> MotionPoint {
        if t < self.t0 {
            MotionPoint::at_rest(self.start)
        } else {
            self.profile.at(t - self.t0)
        }
    }
    fn end_time(&self) -> f64 {
        self.t0 + self.profile.duration()
    }
}

/// The machine: its Rapier world, the two drives and their servos, the mount and the
/// workpiece.
struct Machine {
    world: RapierWorld,
    x: FeedDrive,
    y: FeedDrive,
    sx: Servo,
    sy: Servo,
    mount: Mount,
    workpiece: RigidBodyHandle,
    /// Workpiece centre in the Y table frame at the start.
    wp0: Vector3<f64>,
    x_model: DriveModel,
    y_model: DriveModel,
}

/// What one step gave.
struct StepOut {
    contact: Wrench,
    /// The Y axis' remainder load on the X table, filtered (what X gets) and unfiltered.
    on_x: Wrench,
    on_x_raw: Wrench,
}

impl Machine {
    fn new() -> Result<Self, AnyError> {
        let x_urdf = urdf::load(samples::default_drive_path(), &UrdfOptions::default())?;
        let y_urdf: UrdfDrive = urdf::load(y_axis_path(), &UrdfOptions::default())?;
        // poses: X at the world origin; Y turned 90° about z (its axis along world y), its
        // frame on the X table with its table above the X table's nut centre
        let x_frame = Isometry3::identity();
        let x_table = Isometry3::translation(X0, 0.0, 0.0);
        let y_frame = Isometry3::from_parts(
            Translation3::new(X0, -Y0, MOUNT_HEIGHT),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2),
        );
        // the Y drive first: its mass is the X drive's payload
        let y_model = y_urdf.model.clone();
        let y_opts = SimOptions {
            compensate_payload: true,
            ..Default::default()
        };
        let mut y = FeedDrive::new(&y_model, Y0, &y_opts)?;
        let rigid_y = y.rigid_mass();
        let mut x_model = x_urdf.model.clone();
        x_model.payload = Some(PayloadSpec {
            mass: in_table_frame(&y.mounted_mass(&y_urdf)?, &y_frame, &x_table),
        });
        x_model.effects.enable(Effect::PayloadMass);
        let mut x = FeedDrive::new(&x_model, X0, &SimOptions::default())?;
        // the caller's world; both drives in it (one collision group: the Y saddle sits on
        // the X table without contact, the drives act on each other through the mount)
        let mut world = RapierWorld::new(DT, SUBSTEPS);
        // friction per contact point: the drive reads the friction impulses per point
        // (Rapier's default `Simplified` model solves friction per manifold and leaves them 0)
        world.params.friction_model = FrictionModel::Coulomb;
        // a stiff contact: Rapier's default regularisation (30 Hz, damping ratio 10, for games
        // at 60 Hz steps) lets a resting body creep into the table (85 µm in 1.5 s measured
        // here); at 1 kHz it settles at g/ω² = 0.25 µm
        world.set_contact_stiffness(CONTACT_HZ, 1.0);
        let hx = world.insert_drive(&x_urdf, &x_frame, X0)?;
        let hy = world.insert_drive(&y_urdf, &y_frame, Y0)?;
        // X on the fixed bed: Rapier integrates its table and motor rotor (dynamic coupling);
        // Y rides on the X table, a moving base: its bodies follow its solution (kinematic)
        x.attach_to_rapier_dynamic(&hx, &mut world.bodies, &mut world.impulse_joints)?;
        y.attach_to_rapier(&hy, &mut world.bodies, &mut world.impulse_joints)?;
        let mount = Mount::new(&x, &y_frame, rigid_y, MOUNT_FILTER_HZ)?;
        mount.move_base(&x, &mut y)?;
        // the workpiece: a dynamic block resting on the Y table, with friction
        let y_table = y.table_pose().ok_or("Y not attached")?;
        let wp0 = Vector3::new(0.0, 0.0, WP_Z);
        let wp_pose = y_table * Translation3::from(wp0);
        let workpiece = world.bodies.insert(
            RigidBodyBuilder::dynamic()
                .pose(urdf::rapier::pose_to_rapier(&wp_pose))
                .can_sleep(false)
                .build(),
        );
        let vol = 8.0 * WP_HALF[0] * WP_HALF[1] * WP_HALF[2];
        world.colliders.insert_with_parent(
            ColliderBuilder::cuboid(WP_HALF[0], WP_HALF[1], WP_HALF[2])
                .density(WP_MASS / vol)
                .friction(WP_FRICTION)
                .build(),
            workpiece,
            &mut world.bodies,
        );
        Ok(Machine {
            world,
            sx: servo_for(&x_model)?,
            sy: servo_for(&y_model)?,
            x,
            y,
            mount,
            workpiece,
            wp0,
            x_model,
            y_model,
        })
    }

    /// One step of the machine with the set-points at the current time.
    fn step(&mut self, cx: &MotionPoint, cy: &MotionPoint) -> Result<StepOut, AnyError> {
        self.sx.step(&mut self.x, cx, DT)?;
        self.mount.move_base(&self.x, &mut self.y)?;
        self.sy.step(&mut self.y, cy, DT)?;
        let (on_x_raw, on_x) = self.mount.load_carrier(&self.y, &mut self.x, DT)?;
        self.x.sync_to_rapier(&mut self.world.bodies);
        self.y.sync_to_rapier(&mut self.world.bodies);
        self.world.step();
        self.x.sync_from_rapier(&mut self.world.bodies, DT)?;
        let contact = self.y.read_contacts(
            &self.world.narrow_phase,
            &self.world.bodies,
            &self.world.colliders,
            DT,
        )?;
        Ok(StepOut {
            contact,
            on_x,
            on_x_raw,
        })
    }

    /// The workpiece's displacement relative to the Y table since the start, in world axes.
    fn workpiece_slip(&self) -> Result<Vector3<f64>, AnyError> {
        let table = self.y.table_pose().ok_or("Y not attached")?;
        let p = urdf::rapier::vec_from_rapier(&self.world.bodies[self.workpiece].translation());
        let rel = table.inverse_transform_point(&p.into()).coords;
        Ok(table.rotation * (rel - self.wp0))
    }

    /// Vibration and motion energy of both drives `T + V` (relative to their frames) [J].
    fn energy(&self) -> f64 {
        let (ex, ey) = (self.x.energy(), self.y.energy());
        ex.kinetic + ex.potential + ey.kinetic + ey.potential
    }
}

/// Quasi-static lag `(m·a + c·v)/k` of the linear model along a stroke.
fn lag_table(model: &DriveModel, start: f64, stroke: f64) -> Result<ElasticLagTable, AnyError> {
    Ok(LinearDrive::new(model, &LinearOptions::default())?
        .elastic_lag_table(start, start + stroke)?)
}

/// One recorded sample.
#[derive(Clone, Copy, Default)]
struct Row {
    t: f64,
    x_cmd: f64,
    x_table: f64,
    x_motor: f64,
    x_qs: f64,
    y_cmd: f64,
    y_table: f64,
    y_motor: f64,
    y_qs: f64,
    slip: [f64; 3],
    contact: [f64; 3],
    on_x: [f64; 3],
    x_lateral: f64,
    energy: f64,
}

/// Largest |f| over the rows.
fn max_abs(rows: &[Row], f: impl Fn(&Row) -> f64) -> f64 {
    rows.iter().map(|r| f(r).abs()).fold(0.0, f64::max)
}

fn main() -> Result<(), AnyError> {
    let wall = std::time::Instant::now();
    let out = Path::new("out/embed_in_machine");
    let mut m = Machine::new()?;
    let ax = Axis {
        profile: MoveProfile::jerk_limited(X0, X0 + X_STROKE, X_FEED, A_MAX, JERK)?,
        t0: X_T0,
        start: X0,
    };
    let ay = Axis {
        profile: MoveProfile::jerk_limited(Y0, Y0 + Y_STROKE, Y_FEED, A_MAX, JERK)?,
        t0: Y_T0,
        start: Y0,
    };
    let lag_x = lag_table(&m.x_model, X0, X_STROKE)?;
    let lag_y = lag_table(&m.y_model, Y0, Y_STROKE)?;
    let (px, py) = (
        m.x_model.screw.lead_per_rad(),
        m.y_model.screw.lead_per_rad(),
    );
    let t_cmd_end = ax.end_time().max(ay.end_time());
    let n = ((t_cmd_end + SETTLE) / DT).ceil() as usize;
    let mut rows = Vec::with_capacity(n / RECORD_EVERY + 2);
    let (mut worst_x_elastic_err, mut worst_y_elastic_err) = (0.0_f64, 0.0_f64);
    let (mut last_unsettled_x, mut last_unsettled_y) = (0.0, 0.0);
    let mut fz_rest = (0.0, 0usize);
    let mut e_peak = 0.0_f64;
    let mut e_at_cmd_end = None;
    let mut max_friction_use = 0.0_f64;
    let (mut x_acc_max, mut y_acc_max) = (0.0_f64, 0.0_f64);
    let mut raw_y_max = 0.0_f64;
    // progress in simulated steps (drawn only on a terminal)
    let bar = indicatif::ProgressBar::new(n as u64).with_style(
        indicatif::ProgressStyle::with_template("{bar:40} {percent} % of the steps, {elapsed}")?,
    );
    for k in 0..n {
        if k % 1000 == 999 {
            bar.inc(1000);
        }
        let t_now = m.x.time();
        let s = m.step(&ax.at(t_now), &ay.at(t_now))?;
        let t = m.x.time();
        let (cx, cy) = (ax.at(t), ay.at(t));
        let x_table = m.x.table_position();
        let x_motor = X0 + px * m.x.output("motor.angle")?;
        let x_qs = lag_x.lag(
            x_table,
            px * m.x.output("motor.angaccel")?,
            px * m.x.output("motor.angvel")?,
        );
        let y_table = m.y.table_position();
        let y_motor = Y0 + py * m.y.output("motor.angle")?;
        let y_qs = lag_y.lag(
            y_table,
            py * m.y.output("motor.angaccel")?,
            py * m.y.output("motor.angvel")?,
        );
        raw_y_max = raw_y_max.max(s.on_x_raw.force.y.abs());
        x_acc_max = x_acc_max.max((px * m.x.output("motor.angaccel")?).abs());
        y_acc_max = y_acc_max.max((py * m.y.output("motor.angaccel")?).abs());
        worst_x_elastic_err = worst_x_elastic_err.max((x_motor - x_table - x_qs).abs());
        worst_y_elastic_err = worst_y_elastic_err.max((y_motor - y_table - y_qs).abs());
        if (x_table - (X0 + X_STROKE)).abs() > SETTLED {
            last_unsettled_x = t;
        }
        if (y_table - (Y0 + Y_STROKE)).abs() > SETTLED {
            last_unsettled_y = t;
        }
        let f = s.contact.force;
        if t > 0.01 && t < X_T0 {
            fz_rest = (fz_rest.0 + f.z, fz_rest.1 + 1);
        }
        if f.z.abs() > 1.0 {
            max_friction_use = max_friction_use.max(f.xy().norm() / f.z.abs());
        }
        let e = m.energy();
        e_peak = e_peak.max(e);
        if e_at_cmd_end.is_none() && t >= t_cmd_end {
            e_at_cmd_end = Some(e);
        }
        if k % RECORD_EVERY == 0 || k + 1 == n {
            let slip = m.workpiece_slip()?;
            rows.push(Row {
                t,
                x_cmd: cx.position,
                x_table,
                x_motor,
                x_qs,
                y_cmd: cy.position,
                y_table,
                y_motor,
                y_qs,
                slip: [slip.x, slip.y, slip.z],
                contact: [f.x, f.y, f.z],
                on_x: [s.on_x.force.x, s.on_x.force.y, s.on_x.force.z],
                x_lateral: m.x.output("table.disp.y")?,
                energy: e,
            });
        }
    }
    bar.finish_and_clear();
    let e_end = m.energy();
    write_outputs(out, &rows)?;

    // ---- summary ----------------------------------------------------------------------------
    let g = 9.81;
    let (sx, sy) = (m.sx.spec().clone(), m.sy.spec().clone());
    let payload_x = m.x_model.payload.as_ref().map_or(0.0, |p| p.mass.mass);
    println!(
        "X–Y table: X = default drive carrying {payload_x:.2} kg (Y saddle, motor, screw, table, \
         workpiece) as payload; Y = urdf/feed_drive_y_axis.urdf (15 kg saddle, 10 kg workpiece \
         as payload) turned 90° on the X table; Y's rigid mass {:.2} kg fed forward, the rest \
         fed back one step late ({:.2} of the X moving mass)",
        m.mount.rigid().mass,
        (m.y_model.table_mass().mass) / m.x_model.table_mass().mass
    );
    println!(
        "servos: K_v = {} 1/s, velocity gain X {:.3} / Y {:.3} N·m·s/rad (59 Hz crossover), \
         T_s = {} s; dt = {DT} s, Rapier {SUBSTEPS} substeps\n",
        sx.position_gain, sx.velocity_gain, sy.velocity_gain, sx.sample_time
    );
    let mut table = String::from(
        "| axis | stroke [mm] | feed [cm/s] | v/K_v [µm] | max cmd − table [µm] | max elastic [µm] | max quasi-static [µm] | worst elastic − quasi-static [µm] | end error [µm] | settling to 1 µm [ms] |\n|---|---|---|---|---|---|---|---|---|---|\n",
    );
    let mut csv = String::from("quantity,value,unit\n");
    let axes = [
        (
            "X",
            X_STROKE,
            X_FEED,
            sx.position_gain,
            max_abs(&rows, |r| r.x_cmd - r.x_table),
            max_abs(&rows, |r| r.x_motor - r.x_table),
            max_abs(&rows, |r| r.x_qs),
            worst_x_elastic_err,
            X0 + X_STROKE - m.x.table_position(),
            last_unsettled_x - ax.end_time(),
        ),
        (
            "Y",
            Y_STROKE,
            Y_FEED,
            sy.position_gain,
            max_abs(&rows, |r| r.y_cmd - r.y_table),
            max_abs(&rows, |r| r.y_motor - r.y_table),
            max_abs(&rows, |r| r.y_qs),
            worst_y_elastic_err,
            Y0 + Y_STROKE - m.y.table_position(),
            last_unsettled_y - ay.end_time(),
        ),
    ];
    for (name, stroke, feed, kv, err, el, qs, el_err, end, settle) in axes {
        writeln!(
            table,
            "| {name} | {:.0} | {:.0} | {:.0} | {:.2} | {:.4} | {:.4} | {:.4} | {:.1e} | {:.1} |",
            stroke * 1e3,
            feed * 100.0,
            feed / kv * 1e6,
            err * 1e6,
            el * 1e6,
            qs * 1e6,
            el_err * 1e6,
            end * 1e6,
            settle * 1e3
        )?;
        for (q, v, u) in [
            ("max_tracking_error", err, "m"),
            ("max_elastic", el, "m"),
            ("max_elastic_quasi_static", qs, "m"),
            ("worst_elastic_minus_quasi_static", el_err, "m"),
            ("end_error", end, "m"),
            ("settling_to_1um", settle, "s"),
        ] {
            writeln!(csv, "{name}_{q},{v:e},{u}")?;
        }
    }
    print!("{table}");
    let bare = lag_table(&samples::default_drive(), X0, X_STROKE)?;
    println!(
        "quasi-static lag per m/s² (m/k of the linear model): X with the Y axis as payload \
         {:.3e} m, bare X table {:.3e} m, Y {:.3e} m; peak motor-side accelerations X {x_acc_max:.3} \
         m/s², Y {y_acc_max:.3} m/s²",
        lag_x.nodes[0].per_acceleration,
        bare.nodes[0].per_acceleration,
        lag_y.nodes[0].per_acceleration
    );
    let slip_h = max_abs(&rows, |r| r.slip[0].hypot(r.slip[1]));
    let slip_z = max_abs(&rows, |r| r.slip[2]);
    let fz_mean = fz_rest.0 / fz_rest.1.max(1) as f64;
    let on_x_y = max_abs(&rows, |r| r.on_x[1]);
    let on_x_x = max_abs(&rows, |r| r.on_x[0]);
    let lateral = max_abs(&rows, |r| r.x_lateral);
    let e_cmd_end = e_at_cmd_end.unwrap_or(e_end);
    let others = [
        ("workpiece_max_horizontal_slip", slip_h, "m"),
        ("workpiece_max_vertical_displacement", slip_z, "m"),
        ("contact_normal_force_at_rest", fz_mean, "N"),
        ("workpiece_weight", WP_MASS * g, "N"),
        ("max_friction_utilisation", max_friction_use, "1"),
        ("max_load_on_x_along_y", on_x_y, "N"),
        ("max_load_on_x_along_x", on_x_x, "N"),
        ("max_unfiltered_remainder_along_y", raw_y_max, "N"),
        ("max_x_table_lateral_deflection", lateral, "m"),
        ("energy_peak", e_peak, "J"),
        ("energy_at_command_end", e_cmd_end, "J"),
        ("energy_at_run_end", e_end, "J"),
    ];
    for (q, v, u) in others {
        writeln!(csv, "{q},{v:e},{u}")?;
    }
    report::write_atomic(&out.join("summary.csv"), csv.as_bytes())?;
    println!(
        "\nworkpiece on the Y table: max slip {:.3} µm horizontal, {:.3} µm vertical (contact \
         compliance, g/ω² = {:.3} µm at {CONTACT_HZ} Hz); contact force at rest {fz_mean:.2} N vs −m g = {:.2} N; max friction use \
         |F_t|/F_n = {max_friction_use:.3} (μ = {WP_FRICTION} on the workpiece, Rapier's default 0.5 on the table collider, averaged: 0.55)",
        slip_h * 1e6,
        slip_z * 1e6,
        g / (std::f64::consts::TAU * CONTACT_HZ).powi(2) * 1e6,
        -WP_MASS * g
    );
    println!(
        "Y axis on the X table (remainder after the fed-forward rigid mass, {MOUNT_FILTER_HZ} Hz \
         low-pass): max {on_x_y:.2} N along Y (unfiltered {raw_y_max:.2} N), {on_x_x:.3} N along \
         X; X table lateral deflection max {:.4} µm",
        lateral * 1e6
    );
    // T + V is measured from the static equilibrium: a settled drive reads 0 up to round-off
    // (a few 1e-9 J either side), which is shown as such rather than as a negative energy
    let energy = |e: f64| {
        if e.abs() < 1e-6 * e_peak {
            format!("0 (|E| < {:.0e} J)", 1e-6 * e_peak)
        } else {
            format!("{:.3} mJ", e * 1e3)
        }
    };
    println!(
        "vibration and motion energy of both drives: peak {}, at the end of the commands {}, \
         {SETTLE} s later {} (decaying: the coupling is stable)",
        energy(e_peak),
        energy(e_cmd_end),
        energy(e_end),
    );
    println!(
        "\n{:.2} s simulated ({n} steps of two drives, a workpiece, Rapier) in {:.1} s wall time; \
         files in {}",
        m.x.time(),
        wall.elapsed().as_secs_f64(),
        out.display()
    );
    Ok(())
}

fn write_outputs(out: &Path, rows: &[Row]) -> Result<(), AnyError> {
    let mut csv = String::from(
        "time_s,x_command_m,x_table_m,x_motor_side_m,x_elastic_quasi_static_m,y_command_m,\
         y_table_m,y_motor_side_m,y_elastic_quasi_static_m,workpiece_slip_x_m,\
         workpiece_slip_y_m,workpiece_slip_z_m,contact_force_x_n,contact_force_y_n,\
         contact_force_z_n,load_on_x_table_x_n,load_on_x_table_y_n,load_on_x_table_z_n,\
         x_table_lateral_m,energy_j\n",
    );
    for r in rows {
        writeln!(
            csv,
            "{:.6},{:.12},{:.12},{:.12},{:.6e},{:.12},{:.12},{:.12},{:.6e},{:.6e},{:.6e},{:.6e},\
             {:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e}",
            r.t,
            r.x_cmd,
            r.x_table,
            r.x_motor,
            r.x_qs,
            r.y_cmd,
            r.y_table,
            r.y_motor,
            r.y_qs,
            r.slip[0],
            r.slip[1],
            r.slip[2],
            r.contact[0],
            r.contact[1],
            r.contact[2],
            r.on_x[0],
            r.on_x[1],
            r.on_x[2],
            r.x_lateral,
            r.energy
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
    let panels = [
        Panel {
            y_label: "X position [mm]".into(),
            series: vec![
                s("X command", col(&|r| r.x_cmd * 1e3), true),
                s("X table", col(&|r| r.x_table * 1e3), false),
            ],
        },
        Panel {
            y_label: "Y position [mm]".into(),
            series: vec![
                s("Y command", col(&|r| r.y_cmd * 1e3), true),
                s("Y table", col(&|r| r.y_table * 1e3), false),
            ],
        },
        Panel {
            y_label: "tracking error [µm]".into(),
            series: vec![
                s(
                    "X command − table",
                    col(&|r| (r.x_cmd - r.x_table) * 1e6),
                    false,
                ),
                s(
                    "Y command − table",
                    col(&|r| (r.y_cmd - r.y_table) * 1e6),
                    false,
                ),
            ],
        },
        Panel {
            y_label: "elastic part [µm]".into(),
            series: vec![
                s(
                    "X motor side − table",
                    col(&|r| (r.x_motor - r.x_table) * 1e6),
                    false,
                ),
                s("X quasi-static (m·a + c·v)/k", col(&|r| r.x_qs * 1e6), true),
                s(
                    "Y motor side − table",
                    col(&|r| (r.y_motor - r.y_table) * 1e6),
                    false,
                ),
                s("Y quasi-static (m·a + c·v)/k", col(&|r| r.y_qs * 1e6), true),
            ],
        },
    ];
    report::time_series_svg(
        &out.join("axes.svg"),
        &format!(
            "X–Y table: X {:.0} mm at {:.0} cm/s, Y {:.0} mm at {:.0} cm/s (semi-closed loops)",
            X_STROKE * 1e3,
            X_FEED * 100.0,
            Y_STROKE * 1e3,
            Y_FEED * 100.0
        ),
        &t,
        &panels,
    )?;
    let panels = [
        Panel {
            y_label: "workpiece − Y table [µm]".into(),
            series: vec![
                s("along X", col(&|r| r.slip[0] * 1e6), false),
                s("along Y", col(&|r| r.slip[1] * 1e6), false),
                s("vertical", col(&|r| r.slip[2] * 1e6), true),
            ],
        },
        Panel {
            y_label: "contact on Y table, vertical [N]".into(),
            series: vec![s("F_z", col(&|r| r.contact[2]), false)],
        },
        Panel {
            y_label: "contact on Y table, friction [N]".into(),
            series: vec![
                s("F_x (along X)", col(&|r| r.contact[0]), false),
                s("F_y (along Y)", col(&|r| r.contact[1]), false),
            ],
        },
        Panel {
            y_label: "Y axis' load on X table [N]".into(),
            series: vec![
                s("along X", col(&|r| r.on_x[0]), false),
                s("along Y", col(&|r| r.on_x[1]), false),
                s("vertical", col(&|r| r.on_x[2]), true),
            ],
        },
        Panel {
            y_label: "T + V of both drives [mJ]".into(),
            series: vec![s("energy", col(&|r| r.energy * 1e3), false)],
        },
    ];
    report::time_series_svg(
        &out.join("workpiece.svg"),
        "X–Y table: workpiece on the Y table (contact, friction) and the coupling of the axes",
        &t,
        &panels,
    )?;
    let pts = |f: &dyn Fn(&Row) -> (f64, f64)| rows.iter().map(f).collect::<Vec<_>>();
    report::xy_svg_with(
        &out.join("path.svg"),
        "X–Y table: path of the Y table in the plane",
        "X [mm]",
        "Y [mm]",
        &[
            XySeries {
                label: "command".into(),
                points: pts(&|r| (r.x_cmd * 1e3, r.y_cmd * 1e3)),
                dashed: true,
                markers: false,
            },
            XySeries {
                label: "tables".into(),
                points: pts(&|r| (r.x_table * 1e3, r.y_table * 1e3)),
                dashed: false,
                markers: false,
            },
        ],
        &report::XyOptions {
            equal_aspect: true,
            ..Default::default()
        },
    )?;
    Ok(())
}
