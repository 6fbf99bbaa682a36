//! The cascade servo (`sim::Servo`) against closed forms of control and mechanics textbooks.
//!
//! * Following error of a P position loop at a constant feed `v`: `e = v / K_v`, and
//!   `(1 − k_ff)·v / K_v` with velocity feed-forward (Groß, Hamann & Wiegärtner, "Electrical
//!   Feed Drives in Automation", Siemens/Publicis 2001, ch. on the position control loop; any
//!   servo text: a type-1 loop has a constant velocity error 1/K_v).
//! * Current loop as a first-order low-pass: step response `1 − e^{−t/τ}`, `τ = 1/(2π f_c)`.
//! * Static stiffness of the cascade to a load force: with a P velocity loop
//!   `Δx = F·p² / (K_p·K_v)`; with the integrator, zero at the measured point (the final-value
//!   theorem for a type-1 disturbance path) — and in a semi-closed loop the table then stands
//!   off by the mechanics' static compliance `F / k`.
//! * Torque limit: while saturated, a rigid inertia accelerates at `T_max / J` (Newton), and the
//!   clamping integrator does not move (Åström & Hägglund, "Advanced PID Control", §3.5).
//! * Elastic lag during acceleration (paper 004, Eq. 11): the table lags the motor-side
//!   position by the quasi-static deformation `(M·a + C·v)`-load over the drive's static
//!   compliance, i.e. `(m·a + c·v) / k_axial,total` — computed with `LinearDrive`, not typed in.

use feeddrive::linear::{Channel, LinearDrive, LinearOptions, LinearSystem};
use feeddrive::model::{samples, PositionFeedback, ServoSpec};
use feeddrive::sim::{FeedDrive, Feedback, MotionPoint, MoveProfile, Servo, SimOptions};
use nalgebra::{DMatrix, DVector};

/// Reflected inertia of the default drive at the motor [kg·m²] (README / urdf comment:
/// 1.815e-4 + 7.4e-5 + 20·p²); only a plant parameter of the rigid-inertia tests.
const J: f64 = 4.58e-4;
const LEAD: f64 = 0.02;

fn p() -> f64 {
    LEAD / std::f64::consts::TAU
}

fn spec() -> ServoSpec {
    samples::default_drive().servo.unwrap()
}

/// A rigid inertia `J` driven by the servo's torque, which the drive takes as linear over a
/// step: exact integration of `J θ̈ = T(t)` for linear `T`.
struct Rigid {
    theta: f64,
    omega: f64,
    torque: f64,
}

impl Rigid {
    fn new() -> Self {
        Rigid {
            theta: 0.0,
            omega: 0.0,
            torque: 0.0,
        }
    }
    fn step(&mut self, t1: f64, h: f64) {
        let t0 = self.torque;
        self.theta += self.omega * h + (2.0 * t0 + t1) * h * h / (6.0 * J);
        self.omega += (t0 + t1) * h / (2.0 * J);
        self.torque = t1;
    }
    fn feedback(&self) -> Feedback {
        Feedback {
            position: p() * self.theta,
            motor_velocity: self.omega,
        }
    }
}

/// Run the servo on the rigid inertia along `profile` for `t_end`; `probe(t, servo, plant)`
/// after every step.
fn run_rigid(
    spec: &ServoSpec,
    profile: &dyn Fn(f64) -> MotionPoint,
    t_end: f64,
    mut probe: impl FnMut(f64, &Servo, &Rigid),
) {
    let mut servo = Servo::new(spec, LEAD).unwrap();
    let mut plant = Rigid::new();
    let h = spec.sample_time / 5.0;
    let n = (t_end / h).round() as usize;
    for k in 0..n {
        let t = k as f64 * h;
        servo.update(&profile(t), &plant.feedback(), t).unwrap();
        let torque = servo.advance_current_loop(h);
        plant.step(torque, h);
        probe(t + h, &servo, &plant);
    }
}

#[test]
fn following_error_is_v_over_kv_on_a_rigid_inertia() {
    let v = 0.02;
    let profile = MoveProfile::trapezoidal(0.0, 0.05, v, 0.5).unwrap();
    for kff in [0.0, 0.5, 1.0] {
        let mut s = spec();
        s.velocity_feedforward = kff;
        let mut err = f64::NAN;
        run_rigid(&s, &|t| profile.at(t), 1.0, |t, _, plant| {
            err = profile.at(t).position - plant.feedback().position;
        });
        let expected = (1.0 - kff) * v / s.position_gain;
        eprintln!("k_ff = {kff}: e = {err:e} m, (1 − k_ff)·v/K_v = {expected:e} m");
        assert!(
            (err - expected).abs() < 1e-9 * v / s.position_gain,
            "k_ff = {kff}: following error {err} m, expected {expected} m"
        );
    }
}

#[test]
fn current_loop_is_a_first_order_low_pass() {
    let mut s = spec();
    s.velocity_integral_time = None;
    let tau = 1.0 / (std::f64::consts::TAU * s.current_bandwidth_hz);
    let mut servo = Servo::new(&s, LEAD).unwrap();
    let e = 1e-6;
    let cmd = servo
        .update(&MotionPoint::at_rest(e), &Feedback::default(), 0.0)
        .unwrap();
    // a P-P cascade: T = K_p·K_v·e / p
    let expected_cmd = s.velocity_gain * s.position_gain * e / p();
    assert!((cmd - expected_cmd).abs() < 1e-15 * expected_cmd);
    // zero-order hold: between samples the command is held whatever the inputs
    let held = servo
        .update(
            &MotionPoint::at_rest(1.0),
            &Feedback::default(),
            0.5 * s.sample_time,
        )
        .unwrap();
    assert_eq!(held, cmd);
    // step response, exact for any step size
    let mut t = 0.0;
    for (k, h) in [1e-6, 3e-5, 1e-4, 2.5e-6, 4e-4]
        .iter()
        .cycle()
        .take(40)
        .enumerate()
    {
        let torque = servo.advance_current_loop(*h);
        t += h;
        let exact = cmd * (1.0 - (-t / tau).exp());
        assert!(
            (torque - exact).abs() < 1e-12 * cmd,
            "step {k}, t = {t}: {torque} vs {exact}"
        );
    }
    // one time constant: 63.2 %
    let mut servo = Servo::new(&s, LEAD).unwrap();
    servo
        .update(&MotionPoint::at_rest(e), &Feedback::default(), 0.0)
        .unwrap();
    let at_tau = servo.advance_current_loop(tau) / cmd;
    assert!((at_tau - (1.0 - (-1.0f64).exp())).abs() < 1e-12, "{at_tau}");
}

#[test]
fn torque_limit_and_anti_windup_on_a_rigid_inertia() {
    // a 50 mm position step: the command saturates at once
    let s = spec();
    let t_max = s.torque_limit;
    let tau = 1.0 / (std::f64::consts::TAU * s.current_bandwidth_hz);
    let target = MotionPoint::at_rest(0.05);
    let mut sat_from = None;
    let mut sat_until = 0.0;
    let mut max_torque: f64 = 0.0;
    let mut max_integral: f64 = 0.0;
    let mut integral_while_saturated: f64 = 0.0;
    let mut omega_at = Vec::new();
    let mut last = (0.0, 0.0);
    run_rigid(&s, &|_| target, 1.0, |t, servo, plant| {
        max_torque = max_torque.max(servo.torque().abs());
        max_integral = max_integral.max(servo.integral().abs());
        if servo.saturated() && sat_until == 0.0 {
            sat_from.get_or_insert(t);
            integral_while_saturated = integral_while_saturated.max(servo.integral().abs());
            omega_at.push((t, plant.omega));
        } else if sat_from.is_some() && sat_until == 0.0 {
            sat_until = t;
        }
        last = (plant.feedback().position, plant.omega);
    });
    let t0 = sat_from.expect("the command saturates");
    eprintln!(
        "saturated from {t0} s to {sat_until} s; max |T| = {max_torque}, max |I| = {max_integral}"
    );
    assert!(sat_until - t0 > 0.01, "saturated for {} s", sat_until - t0);
    assert!(
        max_torque <= t_max * (1.0 + 1e-12),
        "max |T| = {max_torque}"
    );
    assert!(max_integral <= t_max, "max |I| = {max_integral}");
    // clamping: the integrator does not move while the output is saturated
    assert_eq!(integral_while_saturated, 0.0);
    // Newton: once the current loop has settled (20 τ), θ̈ = T_max / J
    let window: Vec<_> = omega_at
        .iter()
        .filter(|(t, _)| *t > t0 + 20.0 * tau && *t < sat_until - 1e-3)
        .collect();
    let (a, b) = (window[0], window[window.len() - 1]);
    let alpha = (b.1 - a.1) / (b.0 - a.0);
    assert!(
        (alpha - t_max / J).abs() < 1e-8 * t_max / J,
        "α = {alpha} rad/s², T_max/J = {}",
        t_max / J
    );
    // no wound-up integrator: the position settles at the target
    assert!((last.0 - 0.05).abs() < 1e-9, "end position {} m", last.0);
    assert!(last.1.abs() < 1e-6, "end speed {} rad/s", last.1);
}

// ------------------------------------------------------------------ the flexible drive

const DT: f64 = 2.5e-5;

/// Reduced row of an output or input channel.
fn row(sys: &LinearSystem, name: &str) -> DVector<f64> {
    let ch = Channel::parse(name).unwrap();
    sys.reduce_row(&ch.row(sys).unwrap())
}

/// Solve `K x + cᵀλ = rhs`, `c·x = value` (the motor angle prescribed; λ its torque).
fn with_motor_fixed(
    k: &DMatrix<f64>,
    c: &DVector<f64>,
    rhs: &DVector<f64>,
    value: f64,
) -> DVector<f64> {
    let n = k.nrows();
    let mut a = DMatrix::zeros(n + 1, n + 1);
    a.view_mut((0, 0), (n, n)).copy_from(k);
    a.view_mut((0, n), (n, 1)).copy_from(c);
    a.view_mut((n, 0), (1, n)).copy_from(&c.transpose());
    let mut b = DVector::zeros(n + 1);
    b.rows_mut(0, n).copy_from(rhs);
    b[n] = value;
    a.lu().solve(&b).unwrap().rows(0, n).into_owned()
}

/// Static compliance of the table to `table.force.x` with the motor held [m/N]: the series
/// axial and torsional compliance of the drive (paper 004, Eq. 11, `γγ₁/K_N + 1/K_Z`).
fn table_compliance(sys: &LinearSystem) -> f64 {
    let x = with_motor_fixed(
        &sys.k,
        &row(sys, "motor.angle"),
        &row(sys, "table.force.x"),
        0.0,
    );
    row(sys, "table.disp.x").dot(&x)
}

/// Run the default drive at `x0` under its servo (with `edit`), set-point `cmd(t)`, load
/// `table.force.x = load(t)`, for `t_end`; `probe(drive, servo)` after every step.
fn run_drive(
    x0: f64,
    edit: impl Fn(&mut ServoSpec),
    cmd: impl Fn(f64) -> MotionPoint,
    load: impl Fn(f64) -> f64,
    t_end: f64,
    mut probe: impl FnMut(&FeedDrive, &Servo),
) {
    let mut model = samples::default_drive();
    edit(model.servo.as_mut().unwrap());
    let mut drive = FeedDrive::new(&model, x0, &SimOptions::default()).unwrap();
    let mut servo = Servo::from_model(&model).unwrap();
    let n = (t_end / DT).round() as usize;
    for _ in 0..n {
        let t = drive.time();
        drive.set_input("table.force.x", load(t + DT)).unwrap();
        servo.step(&mut drive, &cmd(t), DT).unwrap();
        probe(&drive, &servo);
    }
}

#[test]
fn following_error_and_viscous_lag_on_the_flexible_drive() {
    // 2 cm/s (paper 004), semi-closed loop: the motor-side error is v/K_v; the table lags it
    // further by the guideway's viscous force over the static compliance
    let (x0, v) = (0.2, 0.02);
    let model = samples::default_drive();
    let kv = model.servo.as_ref().unwrap().position_gain;
    let profile = MoveProfile::jerk_limited(x0, x0 + 0.01, v, 0.5, 100.0).unwrap();
    let mut last = (0.0, 0.0, 0.0);
    run_drive(
        x0,
        |_| {},
        |t| profile.at(t),
        |_| 0.0,
        0.3,
        |d, _| {
            let c = profile.at(d.time()).position;
            let motor = x0 + p() * d.output("motor.angle").unwrap();
            last = (c - motor, c - d.table_position(), d.table_position());
        },
    );
    let (e_motor, e_table, x_end) = last;
    let sys = LinearDrive::new(&model, &LinearOptions::default())
        .unwrap()
        .at(x_end)
        .unwrap();
    let lag = model.guideway.axial_damping * v * table_compliance(&sys);
    eprintln!(
        "e_motor = {e_motor:e} m (v/Kv = {:e}), table − motor = {:e} m (c·v/k = {lag:e})",
        v / kv,
        e_table - e_motor
    );
    assert!((e_motor - v / kv).abs() < 1e-4 * v / kv, "{e_motor}");
    assert!(((e_table - e_motor) - lag).abs() < 0.02 * lag);
}

#[test]
fn constant_load_static_stiffness_of_the_cascade() {
    // 100 N on the table, held at 200 mm, ramped on over 10 ms
    let (x0, f) = (0.2, 100.0);
    let load = move |t: f64| f * (t / 0.01).min(1.0);
    let model = samples::default_drive();
    let s = model.servo.clone().unwrap();
    let sys = LinearDrive::new(&model, &LinearOptions::default())
        .unwrap()
        .at(x0)
        .unwrap();
    let c_t = table_compliance(&sys);
    let p_only = f * p() * p() / (s.velocity_gain * s.position_gain);
    eprintln!(
        "compliance {c_t:e} m/N (k = {:e} N/m); P-only offset {p_only:e} m",
        1.0 / c_t
    );
    let end = |edit: &dyn Fn(&mut ServoSpec)| {
        let mut out = (0.0, 0.0);
        run_drive(
            x0,
            edit,
            |_| MotionPoint::at_rest(x0),
            load,
            0.4,
            |d, _| {
                out = (
                    p() * d.output("motor.angle").unwrap(),
                    d.output("table.disp.x").unwrap(),
                );
            },
        );
        out
    };
    // P velocity loop, semi-closed: the motor side gives way by F·p²/(K_p·K_v)
    let (motor, table) = end(&|s| s.velocity_integral_time = None);
    eprintln!("P: motor {motor:e} m, table {table:e} m");
    assert!(
        (motor - p_only).abs() < 1e-3 * p_only,
        "{motor} vs {p_only}"
    );
    assert!((table - motor - f * c_t).abs() < 0.01 * f * c_t);
    // PI, semi-closed: the motor side is held; the table stands off by F/k
    let (motor, table) = end(&|_| {});
    eprintln!(
        "PI semi-closed: motor {motor:e} m, table {table:e} m (F/k = {:e})",
        f * c_t
    );
    assert!(motor.abs() < 1e-3 * p_only, "{motor}");
    assert!((table - f * c_t).abs() < 0.01 * f * c_t, "{table}");
    // PI, closed loop on a linear scale: the table is held; the motor winds back by F/k
    let (motor, table) = end(&|s| s.position_feedback = PositionFeedback::LinearScale);
    eprintln!("PI closed: motor {motor:e} m, table {table:e} m");
    assert!(table.abs() < 1e-3 * p_only, "{table}");
    assert!((motor + f * c_t).abs() < 0.01 * f * c_t, "{motor}");
}

#[test]
fn elastic_lag_during_acceleration_is_the_quasi_static_deformation() {
    // 2 m/s² up to 0.2 m/s, smoothed over 10 ms; constant acceleration from 10 to 100 ms
    let x0 = 0.1;
    let (v, a, jerk) = (0.2, 2.0, 200.0);
    let profile = MoveProfile::jerk_limited(x0, x0 + 0.05, v, a, jerk).unwrap();
    let (t_from, t_to) = profile.constant_acceleration_phase();
    let window = (t_from + 0.03, t_to);
    let model = samples::default_drive();
    let linear = LinearDrive::new(&model, &LinearOptions::default()).unwrap();
    // quasi-static: q = r·s + x with the motor side s = p·θ_m; K x = −(M r s̈ + C r ṡ)
    let sys = linear
        .at(x0 + 0.5 * a * (0.5 * (window.0 + window.1)).powi(2))
        .unwrap();
    let (motor, table) = (row(&sys, "motor.angle"), row(&sys, "table.disp.x"));
    let zero = DVector::zeros(sys.n_coords());
    let r = with_motor_fixed(&sys.k, &motor, &zero, 1.0 / p());
    assert!(
        (table.dot(&r) - 1.0).abs() < 1e-9,
        "rigid motion: x_t = p·θ"
    );
    let lag_per_acc = -table.dot(&with_motor_fixed(&sys.k, &motor, &-(&sys.m * &r), 0.0));
    let lag_per_vel = -table.dot(&with_motor_fixed(&sys.k, &motor, &-(&sys.c * &r), 0.0));
    // the simple form: m·a / k_total (+ c·v / k_total)
    let c_t = table_compliance(&sys);
    let m_t = model.table_mass().mass;
    let c_ax = model.guideway.axial_damping;
    eprintln!(
        "lag per m/s²: {lag_per_acc:e} s² (m/k = {:e}); per m/s: {lag_per_vel:e} s (c/k = {:e})",
        m_t * c_t,
        c_ax * c_t
    );
    // the library's quasi-static lag is this one
    let lib = linear.elastic_lag(sys.x_t).unwrap();
    assert!((lib.per_acceleration - lag_per_acc).abs() < 1e-9 * lag_per_acc);
    assert!((lib.per_velocity - lag_per_vel).abs() < 1e-9 * lag_per_vel);
    assert!((lib.compliance - c_t).abs() < 1e-9 * c_t);
    // m/k is the table's share; the full quasi-static lag also carries the screw's own rotary
    // inertia through the coupling and the screw's torsion (J_s/k_c alone is 1.1e-8 s², 4 %)
    // and the table's pitch (its inertia acts 60 mm above the screw axis): within 10 %
    assert!(lag_per_acc > m_t * c_t && lag_per_acc < 1.1 * m_t * c_t);
    // viscous forces to ground act on the table only (guideway): exactly c/k
    assert!((lag_per_vel - c_ax * c_t).abs() < 1e-6 * c_ax * c_t);
    let (mut sum_sim, mut sum_pred, mut sum_simple, mut n) = (0.0, 0.0, 0.0, 0);
    run_drive(
        x0,
        |_| {},
        |t| profile.at(t),
        |_| 0.0,
        window.1,
        |d, _| {
            let t = d.time();
            if t >= window.0 && t <= window.1 {
                let s_dd = p() * d.output("motor.angaccel").unwrap();
                let s_d = p() * d.output("motor.angvel").unwrap();
                let lag =
                    p() * d.output("motor.angle").unwrap() - d.output("table.disp.x").unwrap();
                sum_sim += lag;
                sum_pred += lag_per_acc * s_dd + lag_per_vel * s_d;
                sum_simple += (m_t * s_dd + c_ax * s_d) * c_t;
                n += 1;
            }
        },
    );
    let (sim, pred, simple) = (
        sum_sim / n as f64,
        sum_pred / n as f64,
        sum_simple / n as f64,
    );
    eprintln!(
        "mean elastic lag {sim:e} m; quasi-static {pred:e} m; (m·a + c·v)/k {simple:e} m; m·a/k {:e} m",
        m_t * a * c_t
    );
    assert!((sim - pred).abs() < 0.01 * pred, "{sim} vs {pred}");
    assert!(sim > simple && sim < 1.1 * simple, "{sim} vs {simple}");
}
