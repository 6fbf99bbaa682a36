//! An X–Y table in one Rapier world (a short version of `examples/embed_in_machine.rs`): the
//! Y drive mounted on the X table through a [`Mount`], a workpiece resting on the Y table with
//! friction, a servo-controlled move of both axes. Checked against what nobody here wrote:
//! Newton's second law (the Y axis on its carrier, the workpiece on its table), the linear
//! model's static stiffness (the X axis' elastic lag with the Y axis as payload), and the
//! decay of a damped system's energy once the inputs stop (no energy pumped by the lagged
//! coupling).

use feeddrive::linear::{LinearDrive, LinearOptions};
use feeddrive::model::{samples, DriveModel, Effect, PayloadSpec};
use feeddrive::sim::{
    in_table_frame, FeedDrive, MotionPoint, Mount, MoveProfile, RapierWorld, Servo, SimOptions,
    MOUNT_FILTER_HZ,
};
use feeddrive::urdf::{self, rapier::vec_from_rapier, UrdfDrive, UrdfOptions};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rapier3d_f64::prelude::*;

const DT: f64 = 2.5e-5;
const X0: f64 = 0.15;
const Y0: f64 = 0.20;
const WP_MASS: f64 = 10.0;
const G: f64 = 9.81;

struct Machine {
    w: RapierWorld,
    x: FeedDrive,
    y: FeedDrive,
    sx: Servo,
    sy: Servo,
    mount: Mount,
    wp: RigidBodyHandle,
    x_model: DriveModel,
}

fn servo_for(m: &DriveModel) -> Servo {
    // velocity gain scaled with the reflected inertia (the same loop crossover as the default)
    let j = |m: &DriveModel| {
        let s = &m.screw;
        m.motor.inertia
            + s.density * std::f64::consts::PI * s.nominal_diameter.powi(4) / 32.0 * s.length
            + m.table_mass().mass * s.lead_per_rad().powi(2)
    };
    let mut spec = m.servo.clone().unwrap();
    spec.velocity_gain *= j(m) / j(&samples::default_drive());
    Servo::new(&spec, m.screw.lead).unwrap()
}

fn machine(filter_hz: f64) -> Machine {
    let xu = urdf::load(samples::default_drive_path(), &UrdfOptions::default()).unwrap();
    let yu: UrdfDrive = urdf::load(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("urdf/feed_drive_y_axis.urdf"),
        &UrdfOptions::default(),
    )
    .unwrap();
    let x_table = Isometry3::translation(X0, 0.0, 0.0);
    let y_frame = Isometry3::from_parts(
        Translation3::new(X0, -Y0, 0.135),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2),
    );
    let y_opts = SimOptions {
        compensate_payload: true,
        ..Default::default()
    };
    let mut y = FeedDrive::new(&yu.model, Y0, &y_opts).unwrap();
    let rigid = y.rigid_mass();
    let mut x_model = xu.model.clone();
    x_model.payload = Some(PayloadSpec {
        mass: in_table_frame(&y.mounted_mass(&yu).unwrap(), &y_frame, &x_table),
    });
    x_model.effects.enable(Effect::PayloadMass);
    let mut x = FeedDrive::new(&x_model, X0, &SimOptions::default()).unwrap();
    let mut w = RapierWorld::new(DT, 4);
    w.params.friction_model = FrictionModel::Coulomb;
    // a stiff contact (Rapier's default, 30 Hz with damping ratio 10, lets the block creep in)
    w.set_contact_stiffness(1000.0, 1.0);
    let mut ins =
        |u: &UrdfDrive, pose: &Isometry3<f64>, x_t: f64| w.insert_drive(u, pose, x_t).unwrap();
    let hx = ins(&xu, &Isometry3::identity(), X0);
    let hy = ins(&yu, &y_frame, Y0);
    x.attach_to_rapier(&hx, &mut w.bodies, &mut w.impulse_joints)
        .unwrap();
    y.attach_to_rapier(&hy, &mut w.bodies, &mut w.impulse_joints)
        .unwrap();
    let mount = Mount::new(&x, &y_frame, rigid, filter_hz).unwrap();
    mount.move_base(&x, &mut y).unwrap();
    // the Y model's payload block (300 × 200 × 50 mm, centre 0.1 m above the nut centre)
    let pose = y.table_pose().unwrap() * Translation3::new(0.0, 0.0, 0.1);
    let wp = w.bodies.insert(
        RigidBodyBuilder::dynamic()
            .pose(urdf::rapier::pose_to_rapier(&pose))
            .can_sleep(false)
            .build(),
    );
    w.colliders.insert_with_parent(
        ColliderBuilder::cuboid(0.15, 0.1, 0.025)
            .density(WP_MASS / (0.3 * 0.2 * 0.05))
            .friction(0.6)
            .build(),
        wp,
        &mut w.bodies,
    );
    Machine {
        sx: servo_for(&x_model),
        sy: servo_for(&yu.model),
        w,
        x,
        y,
        mount,
        wp,
        x_model,
    }
}

struct Sample {
    t: f64,
    x_elastic: f64,
    x_acc: f64,
    x_vel: f64,
    x_table_acc: f64,
    reaction_x: f64,
    remainder_x: f64,
    contact: Vector3<f64>,
    slip: Vector3<f64>,
    energy: f64,
}

const T0: f64 = 0.01;

/// Move X 2 mm at 3 cm/s and Y 1 mm at 1 cm/s from T0 and settle for 0.15 s; the samples of
/// every step, or the first error with the samples so far.
fn run(m: &mut Machine) -> (Vec<Sample>, Option<String>) {
    let p = m.x_model.screw.lead_per_rad();
    let t0 = T0;
    let px = MoveProfile::jerk_limited(X0, X0 + 0.002, 0.03, 1.0, 100.0).unwrap();
    let py = MoveProfile::jerk_limited(Y0, Y0 + 0.001, 0.01, 1.0, 100.0).unwrap();
    let at = |pr: &MoveProfile, start: f64, t: f64| {
        if t < t0 {
            MotionPoint::at_rest(start)
        } else {
            pr.at(t - t0)
        }
    };
    let t_end = t0 + px.duration().max(py.duration());
    let n = ((t_end + 0.15) / DT) as usize;
    let wp0 = {
        let p = vec_from_rapier(&m.w.bodies[m.wp].translation());
        m.y.table_pose().unwrap().inverse_transform_point(&p.into())
    };
    let mut rows = Vec::with_capacity(n);
    for _ in 0..n {
        let t = m.x.time();
        let step = |m: &mut Machine| -> Result<_, Box<dyn std::error::Error>> {
            m.sx.step(&mut m.x, &at(&px, X0, t), DT)?;
            m.mount.move_base(&m.x, &mut m.y)?;
            m.sy.step(&mut m.y, &at(&py, Y0, t), DT)?;
            let (remainder, _) = m.mount.load_carrier(&m.y, &mut m.x, DT)?;
            m.x.sync_to_rapier(&mut m.w.bodies);
            m.y.sync_to_rapier(&mut m.w.bodies);
            m.w.step();
            let c =
                m.y.read_contacts(&m.w.narrow_phase, &m.w.bodies, &m.w.colliders, DT)?;
            Ok((remainder, c))
        };
        let (remainder, c) = match step(m) {
            Ok(v) => v,
            Err(e) => return (rows, Some(e.to_string())),
        };
        let table = m.y.table_pose().unwrap();
        let wp = vec_from_rapier(&m.w.bodies[m.wp].translation());
        let rel = table.inverse_transform_point(&wp.into()) - wp0;
        let (ex, ey) = (m.x.energy(), m.y.energy());
        rows.push(Sample {
            t: m.x.time(),
            x_elastic: p * m.x.output("motor.angle").unwrap() - m.x.output("table.disp.x").unwrap(),
            x_acc: p * m.x.output("motor.angaccel").unwrap(),
            x_vel: p * m.x.output("motor.angvel").unwrap(),
            x_table_acc: m.x.table_acceleration().x,
            reaction_x: m.y.base_reaction().force.x,
            remainder_x: remainder.force.x,
            contact: c.force,
            slip: table.rotation * rel,
            energy: ex.kinetic + ex.potential + ey.kinetic + ey.potential,
        });
    }
    (rows, None)
}

#[test]
fn xy_table_is_stable_and_obeys_newton_and_the_static_stiffness() {
    let mut m = machine(MOUNT_FILTER_HZ);
    let y_frame0 = m.y.frame();
    let (rows, err) = run(&mut m);
    assert!(err.is_none(), "{err:?}");
    let t0 = T0;
    // the Y frame rode on the X table: it moved the X stroke along world x
    let moved = m.y.frame().translation.vector - y_frame0.translation.vector;
    assert!((moved.x - 0.002).abs() < 2e-6, "{moved:?}");

    // 1. no energy pumped by the lagged coupling: after the commands stop, the damped system's
    // energy T + V (both drives, relative to their frames) falls from its peak by orders of
    // magnitude, and keeps falling over the last 50 ms
    let e_peak = rows.iter().map(|r| r.energy).fold(0.0, f64::max);
    let win = |a: f64, b: f64| {
        rows.iter()
            .filter(|r| r.t >= a && r.t < b)
            .map(|r| r.energy.abs())
            .fold(0.0, f64::max)
    };
    let t_last = rows.last().unwrap().t;
    let (e1, e2) = (
        win(t_last - 0.05, t_last - 0.025),
        win(t_last - 0.025, t_last + 1.0),
    );
    println!("energy: peak {e_peak:e} J, last windows {e1:e}, {e2:e} J");
    assert!(e2 < 1e-4 * e_peak && e2 <= e1, "{e_peak:e} {e1:e} {e2:e}");

    // 2. Newton for the Y axis carried by X: its moving parts (screw, table, workpiece: masses
    // from the model, ρ π d²/4 L for the screw) push on its frame with −m a_X along X, and the
    // remainder fed back (rigid part in X's payload) holds almost none of it
    let ym = &m.y.linear().model().clone();
    let s = &ym.screw;
    let m_y = s.density * std::f64::consts::PI * s.nominal_diameter.powi(2) / 4.0 * s.length
        + ym.table_mass().mass;
    let a_max = rows.iter().map(|r| r.x_table_acc.abs()).fold(0.0, f64::max);
    let worst_newton = rows
        .iter()
        .map(|r| (r.reaction_x + m_y * r.x_table_acc).abs())
        .fold(0.0, f64::max);
    let worst_rem = rows.iter().map(|r| r.remainder_x.abs()).fold(0.0, f64::max);
    println!(
        "Y on X along x: m_Y = {m_y:.3} kg, max |a_X| {a_max:.3} m/s², worst |F + m a| {worst_newton:.4} N, worst remainder {worst_rem:.4} N (m a = {:.3} N)",
        m_y * a_max
    );
    assert!(a_max > 0.5);
    assert!(worst_newton < 0.03 * m_y * a_max);
    assert!(worst_rem < 0.03 * m_y * a_max);

    // 3. the X axis' elastic lag is the quasi-static (m a + c v)/k of the linear model with the
    // whole Y axis as payload (static solve), not that of the bare 20 kg table
    let lag = LinearDrive::new(&m.x_model, &LinearOptions::default())
        .unwrap()
        .elastic_lag(X0 + 0.001)
        .unwrap();
    let bare = LinearDrive::new(&samples::default_drive(), &LinearOptions::default())
        .unwrap()
        .elastic_lag(X0 + 0.001)
        .unwrap();
    let qs_max = rows
        .iter()
        .map(|r| lag.lag(r.x_acc, r.x_vel).abs())
        .fold(0.0, f64::max);
    let el_max = rows.iter().map(|r| r.x_elastic.abs()).fold(0.0, f64::max);
    let worst = rows
        .iter()
        .map(|r| (r.x_elastic - lag.lag(r.x_acc, r.x_vel)).abs())
        .fold(0.0, f64::max);
    let bare_max = rows
        .iter()
        .map(|r| bare.lag(r.x_acc, r.x_vel).abs())
        .fold(0.0, f64::max);
    println!(
        "X elastic lag: max {el_max:e} m, quasi-static {qs_max:e} m (bare table {bare_max:e} m), worst difference {worst:e} m"
    );
    assert!(worst < 0.05 * qs_max, "{worst:e} vs {qs_max:e}");
    assert!(el_max > 1.5 * bare_max);

    // 4. the workpiece: its weight on the table at rest, Newton along X while the X table
    // accelerates (the table pushes it with m a; it pushes back with −m a), no slip
    let rest: Vec<_> = rows.iter().filter(|r| r.t > 0.005 && r.t < t0).collect();
    let fz = rest.iter().map(|r| r.contact.z).sum::<f64>() / rest.len() as f64;
    println!("contact at rest F_z {fz} N vs −m g = {}", -WP_MASS * G);
    assert!((fz + WP_MASS * G).abs() < 0.005 * WP_MASS * G);
    let acc: Vec<_> = rows
        .iter()
        .filter(|r| r.x_table_acc > 0.6 * a_max)
        .collect();
    let fx = acc.iter().map(|r| r.contact.x).sum::<f64>() / acc.len() as f64;
    let ma = WP_MASS * acc.iter().map(|r| r.x_table_acc).sum::<f64>() / acc.len() as f64;
    println!(
        "contact along X while X accelerates: {fx} N vs −m a = {} N ({} samples)",
        -ma,
        acc.len()
    );
    assert!((fx + ma).abs() < 0.05 * ma.abs(), "{fx} vs {}", -ma);
    let slip = rows
        .iter()
        .map(|r| r.slip.x.hypot(r.slip.y))
        .fold(0.0, f64::max);
    let sink = rows.iter().map(|r| r.slip.z.abs()).fold(0.0, f64::max);
    // vertical: the contact's regularisation spring, g/ω² at 1 kHz = 0.25 µm
    let g_over_w2 = G / (std::f64::consts::TAU * 1000.0).powi(2);
    println!(
        "workpiece on the Y table: max horizontal displacement {slip:e} m, vertical {sink:e} m (g/ω² = {g_over_w2:e} m)"
    );
    assert!(slip < 2e-6);
    assert!(sink < 2.0 * g_over_w2);
}

/// The same scene with the remainder fed back unfiltered (a corner far above every mode): the
/// lagged exchange pumps energy into the carried table's lateral mode and the run ends with an
/// error (or the energy grows far above that of the motion) — the reason for the filter.
#[test]
fn unfiltered_remainder_makes_the_lagged_coupling_unstable() {
    let mut m = machine(1e9);
    let (rows, err) = run(&mut m);
    let e_peak_motion = {
        // the motion's kinetic energy: X's moving mass at its 3 cm/s
        0.5 * m.x_model.table_mass().mass * 0.03f64.powi(2)
    };
    let e_max = rows.iter().map(|r| r.energy).fold(0.0, f64::max);
    println!(
        "unfiltered: {} steps, error {err:?}, max energy {e_max:e} J (motion {e_peak_motion:e} J)",
        rows.len()
    );
    assert!(err.is_some() || e_max > 100.0 * e_peak_motion);
}

/// Bad input to a mount: a carrier not in a Rapier world, a filter corner that is no
/// frequency, a step that is no step — each a typed error naming what is wrong.
#[test]
fn mount_rejects_bad_input() {
    let model = samples::default_drive();
    let alone = FeedDrive::new(&model, X0, &SimOptions::default()).unwrap();
    let rigid = alone.rigid_mass();
    let e = Mount::new(&alone, &Isometry3::identity(), rigid, 20.0).unwrap_err();
    assert!(matches!(e, feeddrive::sim::SimError::NotAttached(_)), "{e}");
    let mut m = machine(MOUNT_FILTER_HZ);
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let e = Mount::new(&m.x, &Isometry3::identity(), rigid, bad).unwrap_err();
        assert!(e.to_string().contains("filter corner"), "{e}");
    }
    let e = m.mount.load_carrier(&m.y, &mut m.x, 0.0).unwrap_err();
    assert!(matches!(e, feeddrive::sim::SimError::BadStep { .. }), "{e}");
}
