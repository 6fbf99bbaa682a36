//! The drive embedded in a caller's Rapier world: contact loads fed back into the drive, a
//! drive on a moving base, and the drive's reaction on its base — each against a closed form
//! from the linear model (static stiffness) or Newton's laws.

use feeddrive::linear::LinearSystem;
mod common;
use common::cube;
use feeddrive::model::{samples, DriveModel, Effect, MassProperties, PayloadSpec};
use feeddrive::sim::{FeedDrive, RapierWorld, SimError, SimOptions};
use feeddrive::urdf::{self, UrdfOptions};
use nalgebra::{DMatrix, DVector, Isometry3, Matrix3, Vector3};
use rapier3d_f64::prelude::*;

const DT: f64 = 5e-5;
/// Motor held by a position loop (torque = −K_θ θ − C_θ θ̇) so that the drive has a static
/// axial stiffness; the loop adds K_θ at the motor angle to the static stiffness.
const K_THETA: f64 = 1000.0;
const C_THETA: f64 = 0.9;

fn hold_motor(d: &mut FeedDrive) {
    let th = d.output("motor.angle").unwrap();
    let w = d.output("motor.angvel").unwrap();
    d.set_input("motor.torque", -K_THETA * th - C_THETA * w)
        .unwrap();
}

/// Static response `c_outᵀ (K + K_θ t_m t_mᵀ)⁻¹ f` of the linear model (reduced coordinates).
fn static_response(sys: &LinearSystem, f: &DVector<f64>, out: &str) -> f64 {
    let tm = sys.reduce_row(&vec![(sys.coords.motor(), 1.0)]);
    let k: DMatrix<f64> = &sys.k + &tm * tm.transpose() * K_THETA;
    let x = k.lu().solve(f).unwrap();
    let ch = feeddrive::linear::Channel::parse(out).unwrap();
    sys.reduce_row(&ch.row(sys).unwrap()).dot(&x)
}

fn load_of(sys: &LinearSystem, loads: &[(&str, f64)]) -> DVector<f64> {
    let mut f = DVector::zeros(sys.n_coords());
    for (name, v) in loads {
        let ch = feeddrive::linear::Channel::parse(name).unwrap();
        f += sys.reduce_row(&ch.row(sys).unwrap()) * *v;
    }
    f
}

struct Scene {
    w: RapierWorld,
    drive: FeedDrive,
}

fn scene(model: &DriveModel, x0: f64, gravity: Vector3<f64>, opts: &SimOptions) -> Scene {
    let loaded = urdf::load(samples::default_drive_path(), &UrdfOptions::default()).unwrap();
    let mut w = RapierWorld::new(DT, 4);
    w.gravity = Vector::new(gravity.x, gravity.y, gravity.z);
    let h = w.insert_drive(&loaded, &Isometry3::identity(), x0).unwrap();
    let mut drive = FeedDrive::new(model, x0, opts).unwrap();
    drive
        .attach_to_rapier(&h, &mut w.bodies, &mut w.impulse_joints)
        .unwrap();
    Scene { w, drive }
}

/// One co-simulated step in the documented order: drive step, sync, pipeline, contacts.
fn cosim_step(s: &mut Scene) -> Result<Wrench, SimError> {
    hold_motor(&mut s.drive);
    s.drive.step(DT)?;
    s.drive.sync_to_rapier(&mut s.w.bodies);
    s.w.step();
    s.drive
        .read_contacts(&s.w.narrow_phase, &s.w.bodies, &s.w.colliders, DT)
}
use feeddrive::sim::Wrench;

/// Table plate top (URDF: 0.03 m plate centred 0.06 m above the nut centre).
const TOP: f64 = 0.075;

#[test]
fn resting_workpiece_sinks_the_table_by_its_weight_over_the_vertical_stiffness() {
    let model = samples::default_drive();
    let x0 = 0.2;
    let g = 9.81;
    let m = 5.0;
    let mut s = scene(
        &model,
        x0,
        Vector3::new(0.0, 0.0, -g),
        &SimOptions::default(),
    );
    let wp = cube(&mut s.w, Vector3::new(x0, 0.0, TOP + 0.03), 0.03, m);
    let n = 4000;
    let (mut z_mean, mut fz_mean, mut count) = (0.0, 0.0, 0.0);
    for k in 0..n {
        let w = cosim_step(&mut s).unwrap();
        if k >= n - 1000 {
            z_mean += s.drive.output("table.disp.z").unwrap();
            fz_mean += w.force.z;
            count += 1.0;
        }
    }
    z_mean /= count;
    fz_mean /= count;
    // closed form: the weight m·g down the nut centre's vertical through the linear model's
    // static stiffness (guideway, nut, screw, bearings; motor held)
    let sys = s.drive.system().clone();
    let expected = static_response(
        &sys,
        &load_of(&sys, &[("table.force.z", -m * g)]),
        "table.disp.z",
    );
    println!(
        "table z {z_mean:e} m, closed form {expected:e} m (k_z = {:e} N/m), contact F_z {fz_mean} N vs −m g = {}",
        m * g / expected.abs(),
        -m * g
    );
    assert!(expected < 0.0);
    assert!((fz_mean + m * g).abs() < 0.01 * m * g, "{fz_mean}");
    assert!(
        (z_mean / expected - 1.0).abs() < 0.01,
        "{z_mean:e} vs {expected:e}"
    );
    // the contact's work is booked as input work: at rest under the weight the drive stores
    // V = ½ F δ (a linear spring), the input work is what is stored plus what the dampers took,
    // and the balance closes
    let e = s.drive.energy();
    let v_expected = 0.5 * m * g * expected.abs();
    println!(
        "W = {:e} J, V = {:e} J vs ½ m g δ = {v_expected:e} J, D = {:e} J",
        e.input_work, e.potential, e.dissipated
    );
    assert!((e.potential / v_expected - 1.0).abs() < 0.02);
    assert!(e.input_work > e.potential && e.dissipated > 0.0);
    assert!(e.balance_error().abs() < 1e-6 * e.input_work);
    // the workpiece stays on the table
    let p = s.w.bodies[wp].translation();
    assert!((p.z - (TOP + 0.03)).abs() < 1e-3, "{}", p.z);
}

#[test]
fn a_body_pushing_the_table_along_x_gives_the_static_axial_deflection() {
    let model = samples::default_drive();
    let x0 = 0.2;
    let f = 200.0;
    let mut s = scene(&model, x0, Vector3::zeros(), &SimOptions::default());
    // a 1 kg block against the table plate's +x face (plate: ±0.1 m in x, z 0.045–0.075 m),
    // pushed along −x by a constant force (no gravity in this world)
    let zc = 0.06;
    let pusher = cube(&mut s.w, Vector3::new(x0 + 0.1 + 0.01, 0.0, zc), 0.01, 1.0);
    s.w.bodies[pusher].add_force(Vector::new(-f, 0.0, 0.0), true);
    let n = 4000;
    let (mut x_mean, mut count) = (0.0, 0.0);
    let mut last = None;
    for k in 0..n {
        let w = cosim_step(&mut s).unwrap();
        if k >= n - 1000 {
            x_mean += s.drive.output("table.disp.x").unwrap();
            count += 1.0;
            last = Some(w);
        }
    }
    x_mean /= count;
    let w = last.unwrap();
    // closed form: the force −F x̂ at the contact face's centre (x0 + 0.1, 0, z_c): a pitch
    // moment τ_y = −z_c F about the nut centre comes with it
    let sys = s.drive.system().clone();
    let load = load_of(&sys, &[("table.force.x", -f), ("table.torque.y", -zc * f)]);
    let expected = static_response(&sys, &load, "table.disp.x");
    let k_axial = 1.0
        / static_response(
            &sys,
            &load_of(&sys, &[("table.force.x", 1.0)]),
            "table.disp.x",
        );
    println!(
        "table x {x_mean:e} m, closed form {expected:e} m; F/k_axial = {:e} m (k_axial {k_axial:e} N/m); contact {:?}, torque {:?}",
        -f / k_axial,
        w.force,
        w.torque
    );
    assert!((w.force.x + f).abs() < 0.01 * f, "{:?}", w.force);
    assert!(
        (w.torque.y + zc * f).abs() < 0.05 * zc * f,
        "{:?}",
        w.torque
    );
    assert!(
        (x_mean / expected - 1.0).abs() < 0.01,
        "{x_mean:e} vs {expected:e}"
    );
}

/// A workpiece heavier than half the table, not in the model, would make the lagged exchange
/// unstable: the run stops with a clear error. In the model as payload with compensation, the
/// same body rides on the table, and only the difference is fed back (the weight is part of
/// the static equilibrium the drive's deflections are measured from).
#[test]
fn heavy_workpiece_needs_the_payload_in_the_model() {
    let x0 = 0.2;
    let m = 30.0;
    let half = 0.05;
    let g = Vector3::new(0.0, 0.0, -9.81);
    let model = samples::default_drive();
    let mut s = scene(&model, x0, g, &SimOptions::default());
    cube(&mut s.w, Vector3::new(x0, 0.0, TOP + half), half, m);
    let err = (0..50).find_map(|_| cosim_step(&mut s).err());
    assert!(matches!(err, Some(SimError::AddedMass { .. })), "{err:?}");
    println!("{}", err.unwrap());

    let mut heavy = samples::default_drive();
    let i = m * (2.0 * half) * (2.0 * half) / 6.0;
    heavy.payload = Some(PayloadSpec {
        mass: MassProperties {
            mass: m,
            com: Vector3::new(0.0, 0.0, TOP + half),
            inertia: Matrix3::identity() * i,
        },
    });
    heavy.effects.enable(Effect::PayloadMass);
    let opts = SimOptions {
        compensate_payload: true,
        ..Default::default()
    };
    let mut s = scene(&heavy, x0, g, &opts);
    let wp = cube(&mut s.w, Vector3::new(x0, 0.0, TOP + half), half, m);
    let sys = s.drive.system().clone();
    let sag = static_response(
        &sys,
        &load_of(&sys, &[("table.force.z", -m * 9.81)]),
        "table.disp.z",
    );
    let mut zmax: f64 = 0.0;
    for _ in 0..3000 {
        cosim_step(&mut s).unwrap();
        zmax = zmax.max(s.drive.output("table.disp.z").unwrap().abs());
    }
    println!("compensated: max |table z| {zmax:e} m vs the weight's sag {sag:e} m");
    assert!(zmax < 0.05 * sag.abs());
    let p = s.w.bodies[wp].translation();
    assert!((p.z - (TOP + half)).abs() < 1e-3, "{}", p.z);
}

/// A drive whose frame accelerates at a constant `a` (no Rapier): in the frame, the moving
/// parts feel the inertial load −M r a; at rest relative to the frame the table's deflection
/// is the static response to it, and the drive pushes on its frame with −m_total a (Newton's
/// second law for the moving parts, m_total = screw + table from the model). The momentum form
/// of the reaction and the sum of the ground-side element forces agree at every instant.
#[test]
fn accelerated_base_gives_the_quasi_static_deflection_and_newtons_reaction() {
    let model = samples::default_drive();
    let mut d = FeedDrive::new(&model, 0.2, &SimOptions::default()).unwrap();
    let a = Vector3::new(2.0, 1.0, -1.5);
    let ramp = 0.01;
    let n = 6000;
    let mut worst_forms: f64 = 0.0;
    for k in 0..n {
        let t = (k + 1) as f64 * DT;
        let s = (t / ramp).min(1.0);
        // smooth ramp (half cosine) into the constant acceleration
        let f = 0.5 * (1.0 - (std::f64::consts::PI * s).cos());
        d.set_base_acceleration(a * f).unwrap();
        hold_motor(&mut d);
        d.step(DT).unwrap();
        if k % 500 == 250 {
            let (fm, tm) = d.base_reaction_local();
            let (fe, te) = d.base_reaction_from_elements().unwrap();
            let scale = fm.norm().max(1e-9);
            worst_forms = worst_forms
                .max((fm - fe).norm() / scale)
                .max((tm - te).norm() / scale);
        }
    }
    println!(
        "momentum vs element forms of the reaction: worst relative difference {worst_forms:e}"
    );
    assert!(worst_forms < 1e-6);
    // masses from the model: screw ρ π d²/4 L (the section's mass diameter), table (+payload)
    let s = &model.screw;
    let m_screw = s.density * std::f64::consts::PI * s.nominal_diameter.powi(2) / 4.0 * s.length;
    let m_total = m_screw + model.table_mass().mass;
    let rm = d.rigid_mass();
    println!(
        "rigid mass {} kg vs screw {m_screw} + table {} kg",
        rm.mass,
        model.table_mass().mass
    );
    assert!((rm.mass / m_total - 1.0).abs() < 1e-9);
    let (f, t) = d.base_reaction_local();
    println!("reaction {f:?} N vs −m a = {:?}", -a * m_total);
    assert!((f + a * m_total).norm() < 2e-3 * m_total * a.norm());
    // torque about the frame origin: −c × m a with c the drive's centre of mass
    let t_expected = -rm.com.cross(&(a * m_total));
    assert!(
        (t - t_expected).norm() < 2e-3 * t_expected.norm(),
        "{t:?} vs {t_expected:?}"
    );
    // the table's deflection relative to the frame: static response to −M r a
    let sys = d.system().clone();
    let c = sys.coords;
    let mut r = DMatrix::zeros(c.len(), 3);
    r[(c.table(0), 0)] = 1.0;
    r[(c.table(1), 1)] = 1.0;
    r[(c.table(2), 2)] = 1.0;
    let mesh_n = (c.table(0) - c.screw_start()) / 6;
    for node in 0..mesh_n {
        for l in 0..3 {
            r[(c.screw(node, l), l)] = 1.0;
        }
    }
    let mr = d.linear().mass_product(&sys.t, &r);
    let load = -(mr * DVector::from_column_slice(a.as_slice()));
    for (axis, name) in ["x", "y", "z"].iter().enumerate() {
        let ch = format!("table.disp.{name}");
        let expected = static_response(&sys, &load, &ch);
        let got = d.output(&ch).unwrap();
        println!("table {name}: {got:e} m, closed form {expected:e} m");
        assert!(
            (got / expected - 1.0).abs() < 0.01,
            "{name}: {got:e} vs {expected:e}"
        );
        let _ = axis;
    }
    // the simple estimate along the axis, m a / k_axial, is near it (the screw's own inertia
    // loads the thrust bearing directly, not through the nut)
    let k_axial = 1.0
        / static_response(
            &sys,
            &load_of(&sys, &[("table.force.x", 1.0)]),
            "table.disp.x",
        );
    println!(
        "m_table a / k_axial = {:e} m",
        -model.table_mass().mass * a.x / k_axial
    );
}
