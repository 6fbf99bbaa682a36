//! Servo-controlled feed moves of the default drive (paper 004: feeds of 1-3 cm/s and the
//! transient tracking and positioning error from elastic deformation).
//!
//! The drive's `<servo>` (semi-closed loop on the motor encoder) moves the table 30 mm from
//! 100 mm at 1, 2 and 3 cm/s with a jerk-limited profile (1 m/s², 100 m/s³), and once at 3 cm/s
//! with a plain trapezoid (unlimited jerk) and once with full velocity feed-forward (which
//! removes the following error `v/K_v` and leaves the dynamic and elastic part). The time-domain drive carries the
//! flexible screw and every element; the elastic deformation between the motor side
//! (`p·θ_motor`) and the table is compared with the quasi-static lag of the linear model
//! (`LinearDrive::elastic_lag`: `(m·a + c·v)/k`, paper 004 Eq. 11).
//!
//! Writes `out/feed_move/<run>.csv` (time histories), `out/feed_move/<run>.svg` (commanded vs
//! table position, tracking errors, elastic deformation, motor torque) and
//! `out/feed_move/summary.csv`, and prints the summary table.
//!
//! `cargo run --release --example feed_move`

use feeddrive::linear::{ElasticLagTable, LinearDrive, LinearOptions};
use feeddrive::model::DriveModel;
use feeddrive::report::{self, Panel, TimeSeries};
use feeddrive::sim::{FeedDrive, MoveProfile, Servo, SimOptions};
use rayon::prelude::*;
use std::fmt::Write as _;
use std::path::Path;

type AnyError = Box<dyn std::error::Error + Send + Sync>;

/// Drive time step [s]: a fifth of the servo's 125 µs sample time.
const DT: f64 = 2.5e-5;
const START: f64 = 0.10;
const STROKE: f64 = 0.03;
const A_MAX: f64 = 1.0;
const JERK: f64 = 100.0;
/// Time simulated after the command has stopped [s].
const SETTLE: f64 = 0.2;
/// Record every n-th step in the CSV and plots (0.25 ms).
const RECORD_EVERY: usize = 10;
/// Settled: within this of the target [m].
const SETTLED: f64 = 1e-6;

struct Run {
    label: String,
    feed: f64,
    jerk_limited: bool,
    feedforward: bool,
    t: Vec<f64>,
    cmd: Vec<f64>,
    table: Vec<f64>,
    motor: Vec<f64>,
    elastic_qs: Vec<f64>,
    torque: Vec<f64>,
    summary: Summary,
}

#[derive(Default)]
struct Summary {
    max_error_table: f64,
    max_error_motor: f64,
    max_elastic: f64,
    max_elastic_qs: f64,
    rms_elastic_dynamic: f64,
    end_error: f64,
    settling: Option<f64>,
    max_torque: f64,
    duration: f64,
}

fn simulate(
    model: &DriveModel,
    lags: &ElasticLagTable,
    feed: f64,
    jerk_limited: bool,
    feedforward: bool,
) -> Result<Run, AnyError> {
    let mut model = model.clone();
    if feedforward {
        model
            .servo
            .as_mut()
            .ok_or("the model has no servo")?
            .velocity_feedforward = 1.0;
    }
    let model = &model;
    let end = START + STROKE;
    let profile = if jerk_limited {
        MoveProfile::jerk_limited(START, end, feed, A_MAX, JERK)?
    } else {
        MoveProfile::trapezoidal(START, end, feed, A_MAX)?
    };
    let mut drive = FeedDrive::new(model, START, &SimOptions::default())?;
    let mut servo = Servo::from_model(model)?;
    let p = model.screw.lead_per_rad();
    let n = ((profile.duration() + SETTLE) / DT).ceil() as usize;
    let label = format!(
        "{}_{:.0}cm_s{}",
        if jerk_limited { "jerk" } else { "trapezoid" },
        feed * 100.0,
        if feedforward { "_ff" } else { "" }
    );
    let mut run = Run {
        label,
        feed,
        jerk_limited,
        feedforward,
        t: vec![],
        cmd: vec![],
        table: vec![],
        motor: vec![],
        elastic_qs: vec![],
        torque: vec![],
        summary: Summary {
            duration: profile.duration(),
            ..Summary::default()
        },
    };
    let s = &mut run.summary;
    let (mut sum_sq, mut count) = (0.0, 0usize);
    let mut last_unsettled = 0.0;
    for k in 0..n {
        let cmd_now = profile.at(drive.time());
        let torque = servo.step(&mut drive, &cmd_now, DT)?;
        let t = drive.time();
        let cmd = profile.at(t).position;
        let table = drive.table_position();
        let motor = START + p * drive.output("motor.angle")?;
        let acc = p * drive.output("motor.angaccel")?;
        let vel = p * drive.output("motor.angvel")?;
        let elastic = motor - table;
        let elastic_qs = lags.lag(table, acc, vel);
        s.max_error_table = s.max_error_table.max((cmd - table).abs());
        s.max_error_motor = s.max_error_motor.max((cmd - motor).abs());
        s.max_elastic = s.max_elastic.max(elastic.abs());
        s.max_elastic_qs = s.max_elastic_qs.max(elastic_qs.abs());
        s.max_torque = s.max_torque.max(torque.abs());
        sum_sq += (elastic - elastic_qs).powi(2);
        count += 1;
        if (table - end).abs() > SETTLED {
            last_unsettled = t;
        }
        if k % RECORD_EVERY == 0 || k + 1 == n {
            run.t.push(t);
            run.cmd.push(cmd);
            run.table.push(table);
            run.motor.push(motor);
            run.elastic_qs.push(elastic_qs);
            run.torque.push(torque);
        }
    }
    s.rms_elastic_dynamic = (sum_sq / count as f64).sqrt();
    s.end_error = end - drive.table_position();
    s.settling =
        (last_unsettled < drive.time() - 1e-3).then_some(last_unsettled - profile.duration());
    Ok(run)
}

fn write_run(out: &Path, run: &Run) -> Result<(), AnyError> {
    let mut csv = String::from(
        "time_s,command_m,table_m,motor_side_m,error_table_m,error_motor_side_m,\
         elastic_m,elastic_quasi_static_m,motor_torque_nm\n",
    );
    for i in 0..run.t.len() {
        let (c, x, m) = (run.cmd[i], run.table[i], run.motor[i]);
        writeln!(
            csv,
            "{:.6},{c:.12},{x:.12},{m:.12},{:.6e},{:.6e},{:.6e},{:.6e},{:.6e}",
            run.t[i],
            c - x,
            c - m,
            m - x,
            run.elastic_qs[i],
            run.torque[i]
        )?;
    }
    report::write_atomic(&out.join(format!("{}.csv", run.label)), csv.as_bytes())?;
    let um = |v: Vec<f64>| v.into_iter().map(|x| x * 1e6).collect::<Vec<_>>();
    let series = |label: &str, y: Vec<f64>, dashed: bool| TimeSeries {
        label: label.into(),
        y,
        dashed,
    };
    let zip = |f: &dyn Fn(usize) -> f64| (0..run.t.len()).map(f).collect::<Vec<f64>>();
    let panels = [
        Panel {
            y_label: "position [mm]".into(),
            series: vec![
                series("command", zip(&|i| run.cmd[i] * 1e3), true),
                series("table", zip(&|i| run.table[i] * 1e3), false),
            ],
        },
        Panel {
            y_label: "tracking error [µm]".into(),
            series: vec![
                series(
                    "command − table",
                    um(zip(&|i| run.cmd[i] - run.table[i])),
                    false,
                ),
                series(
                    "command − motor side (p·θ)",
                    um(zip(&|i| run.cmd[i] - run.motor[i])),
                    true,
                ),
            ],
        },
        Panel {
            y_label: "elastic deformation [µm]".into(),
            series: vec![
                series(
                    "motor side − table (simulated)",
                    um(zip(&|i| run.motor[i] - run.table[i])),
                    false,
                ),
                series(
                    "quasi-static (m·a + c·v)/k",
                    um(run.elastic_qs.clone()),
                    true,
                ),
            ],
        },
        Panel {
            y_label: "motor torque [N·m]".into(),
            series: vec![series("motor torque", run.torque.clone(), false)],
        },
    ];
    let title = format!(
        "feed move {} mm → {} mm at {:.0} cm/s ({}{}), semi-closed loop",
        START * 1e3,
        (START + STROKE) * 1e3,
        run.feed * 100.0,
        if run.jerk_limited {
            "jerk-limited"
        } else {
            "trapezoid"
        },
        if run.feedforward {
            ", velocity feed-forward"
        } else {
            ""
        }
    );
    report::time_series_svg(
        &out.join(format!("{}.svg", run.label)),
        &title,
        &run.t,
        &panels,
    )?;
    Ok(())
}

fn main() -> Result<(), AnyError> {
    let wall = std::time::Instant::now();
    let model = feeddrive::model::samples::default_drive();
    let out = Path::new("out/feed_move");
    // the quasi-static lag along the stroke (the compliance grows away from the thrust bearing)
    let lags = LinearDrive::new(&model, &LinearOptions::default())?
        .elastic_lag_table(START, START + STROKE)?;
    let cases = [
        (0.01, true, false),
        (0.02, true, false),
        (0.03, true, false),
        (0.03, false, false),
        (0.03, true, true),
    ];
    let runs = cases
        .par_iter()
        .map(|&(v, j, ff)| simulate(&model, &lags, v, j, ff))
        .collect::<Result<Vec<_>, _>>()?;
    for r in &runs {
        write_run(out, r)?;
    }
    let s = model.servo.as_ref().ok_or("the model has no servo")?;
    println!(
        "Feed moves {:.1} → {:.1} mm, servo K_v = {} 1/s, K_p = {} N·m·s/rad, T_n = {}, f_c = {} Hz, \
         T_s = {} s, k_ff = {}, {}",
        START * 1e3,
        (START + STROKE) * 1e3,
        s.position_gain,
        s.velocity_gain,
        s.velocity_integral_time
            .map_or("none (P velocity loop)".to_string(), |t| format!("{t} s")),
        s.current_bandwidth_hz,
        s.sample_time,
        s.velocity_feedforward,
        s.position_feedback.id()
    );
    let l0 = &lags.nodes[0];
    println!(
        "static stiffness with the motor held at {} mm: k = {:.4e} N/m; quasi-static lag {:.4e} m per m/s² (m/k), {:.4e} m per m/s\n",
        l0.x_t * 1e3,
        1.0 / l0.compliance,
        l0.per_acceleration,
        l0.per_velocity
    );
    let following = |r: &Run| {
        if r.feedforward {
            0.0
        } else {
            r.feed / s.position_gain
        }
    };
    let mut table = String::from(
        "| run | feed [cm/s] | (1 − k_ff)·v/K_v [µm] | max cmd − table [µm] | max cmd − motor [µm] | max elastic [µm] | max quasi-static [µm] | rms dynamic part [µm] | end error (after 0.2 s) [µm] | settling to 1 µm [ms] | max torque [N·m] |\n|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    let mut csv = String::from(
        "run,feed_m_s,following_error_m,max_error_table_m,max_error_motor_m,max_elastic_m,max_elastic_quasi_static_m,rms_elastic_dynamic_m,end_error_m,settling_s,max_torque_nm\n",
    );
    for r in &runs {
        let m = &r.summary;
        let settle = m
            .settling
            .map_or("not settled".to_string(), |t| format!("{:.1}", t * 1e3));
        writeln!(
            table,
            "| {} | {:.0} | {:.1} | {:.2} | {:.2} | {:.4} | {:.4} | {:.1e} | {:.1e} | {settle} | {:.3} |",
            r.label,
            r.feed * 100.0,
            following(r) * 1e6,
            m.max_error_table * 1e6,
            m.max_error_motor * 1e6,
            m.max_elastic * 1e6,
            m.max_elastic_qs * 1e6,
            m.rms_elastic_dynamic * 1e6,
            m.end_error * 1e6,
            m.max_torque
        )?;
        writeln!(
            csv,
            "{},{},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{},{:e}",
            r.label,
            r.feed,
            following(r),
            m.max_error_table,
            m.max_error_motor,
            m.max_elastic,
            m.max_elastic_qs,
            m.rms_elastic_dynamic,
            m.end_error,
            m.settling.map_or(String::new(), |t| format!("{t:e}")),
            m.max_torque
        )?;
    }
    report::write_atomic(&out.join("summary.csv"), csv.as_bytes())?;
    print!("{table}");
    let sim_time: f64 = runs.iter().map(|r| r.summary.duration + SETTLE).sum();
    println!(
        "\n{:.1} s simulated at dt = {DT} s in {:.1} s wall time; files in {}",
        sim_time,
        wall.elapsed().as_secs_f64(),
        out.display()
    );
    Ok(())
}
