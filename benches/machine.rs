//! One step of a whole machine ([`MachineSim`]: drives with their servos, the machine's other
//! bodies and joints, one Rapier pipeline step) against a bare Rapier step of the same bodies
//! and joints with no drive attached ([`MachineSim::bare_world`]), measured interleaved (issue
//! 11 target: ≤ 1.3× for the three-axis machine), and how the cost grows with 1, 2, 3 and 6
//! drives.
//!
//! * `urdf/machine_3axis.urdf`: X carrying Y (stacked, kinematic coupling on a mount), Z
//!   vertical with the spindle on its joint (dynamic coupling).
//! * `N parallel axes`: N copies of the X axis side by side on one bed (dynamic coupling each),
//!   generated from the same file's `<feed_drive>`.
//!
//! Every axis follows a slow sine (±0.5 mm at 1 Hz) under its servo. Interleaved: `rounds`
//! rounds, each a batch of `n` machine steps and `n` bare steps per machine (the order rotates),
//! the median of the per-round ratios with its quartiles: the shared machine's speed drifts,
//! the batches of a round are milliseconds apart (see `benches/cosim.rs`). `MACHINE_ROUNDS`,
//! `MACHINE_BATCH` (environment) change the counts.
//!
//! Run: `cargo bench --features bench --bench machine`. Without `--bench` (`cargo test
//! --features bench --benches`) it runs 3 short rounds, as a smoke test.

use criterion::{criterion_group, criterion_main, Criterion};
use feeddrive::sim::{MachineOptions, MachineSim, MotionPoint, RapierWorld};
use feeddrive::urdf::{load_machine, load_machine_from_str, Machine, UrdfOptions};
use std::path::{Path, PathBuf};
use std::time::Instant;

fn machine_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("urdf/machine_3axis.urdf")
}

/// A bed with `n` X axes side by side, 0.5 m apart, each a drive with the parameters of the
/// three-axis machine's X drive.
fn parallel_axes(n: usize) -> Machine {
    let text = std::fs::read_to_string(machine_path()).unwrap();
    let a = text.find("<feed_drive joint=\"x_axis\">").unwrap();
    let b = a + text[a..].find("</feed_drive>").unwrap() + "</feed_drive>".len();
    let fd = &text[a..b];
    let mut s = String::from(
        "<?xml version=\"1.0\"?><robot name=\"parallel\"><link name=\"bed\"><inertial>\
         <mass value=\"800\"/><inertia ixx=\"70\" ixy=\"0\" ixz=\"0\" iyy=\"99\" iyz=\"0\" \
         izz=\"160\"/></inertial></link>\n",
    );
    for k in 0..n {
        s.push_str(&format!(
            "<link name=\"saddle_{k}\"><inertial><mass value=\"30\"/><inertia ixx=\"0.23\" \
             ixy=\"0\" ixz=\"0\" iyy=\"0.41\" iyz=\"0\" izz=\"0.63\"/></inertial></link>\
             <joint name=\"axis_{k}\" type=\"prismatic\"><parent link=\"bed\"/>\
             <child link=\"saddle_{k}\"/><origin xyz=\"0 {} 0.05\"/><axis xyz=\"1 0 0\"/>\
             <limit lower=\"-0.1\" upper=\"0.1\" effort=\"2000\" velocity=\"0.5\"/></joint>\n{}\n",
            0.5 * k as f64,
            fd.replace("joint=\"x_axis\"", &format!("joint=\"axis_{k}\""))
        ));
    }
    s.push_str("</robot>\n");
    load_machine_from_str(
        &s,
        Path::new("parallel.urdf"),
        Path::new("."),
        &UrdfOptions::default(),
    )
    .unwrap()
}

/// A machine and its bare world, stepping.
struct Pair {
    name: String,
    sim: MachineSim,
    bare: RapierWorld,
    k: u64,
}

impl Pair {
    fn new(name: &str, m: &Machine) -> Pair {
        let opts = MachineOptions::default();
        let mut p = Pair {
            name: name.to_string(),
            sim: MachineSim::new(m, &opts).unwrap(),
            bare: MachineSim::bare_world(m, &opts).unwrap(),
            k: 0,
        };
        for _ in 0..2000 {
            p.step();
            p.bare.step();
        }
        p
    }

    fn step(&mut self) {
        self.k += 1;
        let t = self.k as f64 * self.sim.dt();
        let w = std::f64::consts::TAU;
        let cmds: Vec<MotionPoint> = self
            .sim
            .start
            .iter()
            .map(|&q0| MotionPoint {
                position: q0 + 5e-4 * (w * t).sin(),
                velocity: 5e-4 * w * (w * t).cos(),
                acceleration: -5e-4 * w * w * (w * t).sin(),
            })
            .collect();
        self.sim.step(&cmds).unwrap();
    }
}

fn batch(n: usize, mut step: impl FnMut()) -> f64 {
    let t0 = Instant::now();
    for _ in 0..n {
        step();
    }
    t0.elapsed().as_secs_f64() / n as f64
}

fn quantile(sorted: &[f64], p: f64) -> f64 {
    let x = p * (sorted.len() - 1) as f64;
    let (i, f) = (x.floor() as usize, x.fract());
    let j = (i + 1).min(sorted.len() - 1);
    sorted[i] * (1.0 - f) + sorted[j] * f
}

fn sorted(mut v: Vec<f64>) -> Vec<f64> {
    v.sort_by(f64::total_cmp);
    v
}

fn interleaved(_c: &mut Criterion) {
    let full = std::env::args().any(|a| a == "--bench");
    let env = |name: &str, default: usize| {
        std::env::var(name).map_or(default, |s| {
            s.parse()
                .unwrap_or_else(|_| panic!("{name}={s}: expected a count"))
        })
    };
    let rounds = env("MACHINE_ROUNDS", if full { 300 } else { 3 }).max(1);
    let n = env("MACHINE_BATCH", 100).max(1);
    let three = load_machine(machine_path(), &UrdfOptions::default()).unwrap();
    let mut pairs = vec![Pair::new(
        "machine_3axis (X+Y stacked, Z + spindle)",
        &three,
    )];
    for k in [1, 2, 3, 6] {
        pairs.push(Pair::new(&format!("{k} parallel axes"), &parallel_axes(k)));
    }
    let m = pairs.len();
    let mut t_sim = vec![Vec::new(); m];
    let mut t_bare = vec![Vec::new(); m];
    let mut ratio = vec![Vec::new(); m];
    for round in 0..rounds {
        for (i, p) in pairs.iter_mut().enumerate() {
            let (s, b) = if round % 2 == 0 {
                let s = batch(n, || p.step());
                (s, batch(n, || p.bare.step()))
            } else {
                let b = batch(n, || p.bare.step());
                (batch(n, || p.step()), b)
            };
            t_sim[i].push(s);
            t_bare[i].push(b);
            ratio[i].push(s / b);
        }
    }
    println!("\n== interleaved: {rounds} rounds of {n}-step batches, machine step vs bare Rapier step of the same bodies and joints ==");
    for (i, p) in pairs.iter().enumerate() {
        let (s, b, r) = (
            sorted(t_sim[i].clone()),
            sorted(t_bare[i].clone()),
            sorted(ratio[i].clone()),
        );
        println!(
            "{:<42} machine {:7.2} µs, bare {:6.2} µs, ratio median {:.3} (quartiles {:.3}–{:.3}){}",
            p.name,
            quantile(&s, 0.5) * 1e6,
            quantile(&b, 0.5) * 1e6,
            quantile(&r, 0.5),
            quantile(&r, 0.25),
            quantile(&r, 0.75),
            if i == 0 { "   target ≤ 1.3" } else { "" }
        );
    }
    println!();
}

fn bench(c: &mut Criterion) {
    let three = load_machine(machine_path(), &UrdfOptions::default()).unwrap();
    let mut p = Pair::new("3-axis", &three);
    c.bench_function("machine_3axis step (3 drives + servos + Rapier)", |b| {
        b.iter(|| p.step())
    });
    c.bench_function(
        "machine_3axis bare Rapier step (same bodies and joints)",
        |b| b.iter(|| p.bare.step()),
    );
}

criterion_group!(benches, interleaved, bench);
criterion_main!(benches);
