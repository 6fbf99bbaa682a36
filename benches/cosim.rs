//! One co-simulated step of the default drive (drive step + sync + Rapier pipeline step, with
//! the kinematic and with the dynamic coupling) against a bare Rapier step of the same bodies
//! and joints with no plugin, measured in the same run (issue 3 target: ≤ 1.5×, and ≥ 100 000
//! steps/s).
//!
//! Two measurements:
//!
//! * **interleaved** (printed first): 3000 rounds, each a batch of 100 bare steps, 100
//!   co-simulated steps with each coupling and 100 drive steps alone (the order rotates from
//!   round to round), and the median of the per-round ratios co-simulated / bare, with its quartiles and a 95 %
//!   confidence interval. The machine is shared, and its speed drifts by ±20 % (and more) over
//!   the seconds criterion spends on one benchmark before the next; within a round the batches
//!   are a millisecond apart, so the drift cancels in the ratio. A batch that the scheduler
//!   interrupts is an outlier the median ignores; short batches make those rare (measured on the
//!   loaded machine: quartiles of the ratio ±5 % with 100-step batches, ±10–50 % with 1000).
//!   `COSIM_BATCH` and `COSIM_ROUNDS` (environment) change the two counts.
//! * criterion's own benchmarks of the three, one after the other (kept for their statistics
//!   and history).
//!
//! Run: `cargo bench --features bench --bench cosim`. Without `--bench` (`cargo test --features bench --benches`) the interleaved
//! part runs 3 short rounds only, as a smoke test.

use criterion::{criterion_group, criterion_main, Criterion};
use feeddrive::model::samples;
use feeddrive::sim::{FeedDrive, RapierWorld, SimOptions};
use feeddrive::urdf::{self, UrdfOptions};
use nalgebra::Isometry3;
use std::time::Instant;

/// Drive and Rapier step [s].
const DT: f64 = 5e-5;

fn world(h_out: &mut Option<feeddrive::urdf::rapier::RapierHandles>) -> RapierWorld {
    let loaded = urdf::load(samples::default_drive_path(), &UrdfOptions::default()).unwrap();
    let mut w = RapierWorld::new(DT, 1);
    let h = w
        .insert_drive(&loaded, &Isometry3::identity(), 0.2)
        .unwrap();
    *h_out = Some(h);
    w
}

/// The bare world: the drive's bodies and joints in Rapier, no plugin.
fn bare_world() -> RapierWorld {
    let mut h = None;
    let mut bare = world(&mut h);
    for _ in 0..100 {
        bare.step();
    }
    bare
}

/// The co-simulated drive: a [`FeedDrive`] attached to its own Rapier world.
struct CoSim {
    drive: FeedDrive,
    world: RapierWorld,
    k: u64,
    /// Rapier integrates the table and the motor rotor (`attach_to_rapier_dynamic`).
    dynamic: bool,
}

impl CoSim {
    fn new(dynamic: bool) -> CoSim {
        let mut h = None;
        let mut world = world(&mut h);
        let model = samples::default_drive();
        let mut drive = FeedDrive::new(&model, 0.2, &SimOptions::default()).unwrap();
        let (h, bodies, joints) = (
            h.as_ref().unwrap(),
            &mut world.bodies,
            &mut world.impulse_joints,
        );
        if dynamic {
            drive.attach_to_rapier_dynamic(h, bodies, joints).unwrap();
        } else {
            drive.attach_to_rapier(h, bodies, joints).unwrap();
        }
        CoSim {
            drive,
            world,
            k: 0,
            dynamic,
        }
    }

    fn step(&mut self) {
        self.k += 1;
        // a torque pulse and, 1000 steps later, the opposite one: the table moves back and
        // forth by 35 µm instead of drifting to the end of the travel
        let torque = match self.k % 2000 {
            0..10 => 0.2,
            1000..1010 => -0.2,
            _ => 0.0,
        };
        self.drive.set_input("motor.torque", torque).unwrap();
        self.drive.step(DT).unwrap();
        self.drive.sync_to_rapier(&mut self.world.bodies);
        self.world.step();
        if self.dynamic {
            self.drive
                .sync_from_rapier(&mut self.world.bodies, DT)
                .unwrap();
        }
    }
}

/// Time of one step [s], from a batch of `n` steps.
fn batch(n: usize, mut step: impl FnMut()) -> f64 {
    let t0 = Instant::now();
    for _ in 0..n {
        step();
    }
    t0.elapsed().as_secs_f64() / n as f64
}

/// The `p`-quantile (0..=1) of sorted values, linear interpolation.
fn quantile(sorted: &[f64], p: f64) -> f64 {
    let x = p * (sorted.len() - 1) as f64;
    let (i, f) = (x.floor() as usize, x.fract());
    let j = (i + 1).min(sorted.len() - 1);
    sorted[i] * (1.0 - f) + sorted[j] * f
}

/// Distribution-free 95 % confidence interval of the median of sorted values: the order
/// statistics at ranks `N/2 ∓ 1.96 √N / 2` (normal approximation of the binomial).
fn median_ci(sorted: &[f64]) -> (f64, f64) {
    let n = sorted.len() as f64;
    let half = 0.98 * n.sqrt();
    let lo = ((0.5 * n - half).floor().max(0.0)) as usize;
    let hi = ((0.5 * n + half).ceil() as usize).min(sorted.len() - 1);
    (sorted[lo], sorted[hi])
}

fn sorted(mut v: Vec<f64>) -> Vec<f64> {
    v.sort_by(f64::total_cmp);
    v
}

/// The positional filter of criterion's command line (`cargo bench --features bench --bench cosim -- FILTER`).
fn cli_filter() -> Option<String> {
    const WITH_VALUE: [&str; 19] = [
        "-c",
        "-s",
        "-b",
        "--color",
        "--save-baseline",
        "--baseline",
        "--baseline-lenient",
        "--format",
        "--profile-time",
        "--load-baseline",
        "--sample-size",
        "--warm-up-time",
        "--measurement-time",
        "--nresamples",
        "--noise-threshold",
        "--confidence-level",
        "--significance-level",
        "--plotting-backend",
        "--output-format",
    ];
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        if WITH_VALUE.contains(&a.as_str()) {
            args.next();
        } else if !a.starts_with('-') {
            return Some(a);
        }
    }
    None
}

/// Interleaved batches: the ratio co-simulated / bare that is robust to the machine's drift.
/// Runs unless criterion's filter excludes the name "interleaved".
fn interleaved(_c: &mut Criterion) {
    if cli_filter().is_some_and(|f| !"interleaved".contains(&f)) {
        return;
    }
    let full = std::env::args().any(|a| a == "--bench");
    let (rounds, n) = if full { (3000, 100) } else { (3, 100) };
    let env = |name: &str, default: usize| {
        std::env::var(name).map_or(default, |s| {
            s.parse()
                .unwrap_or_else(|_| panic!("{name}={s}: expected a count of steps or rounds"))
        })
    };
    let (rounds, n) = (
        env("COSIM_ROUNDS", rounds).max(1),
        env("COSIM_BATCH", n).max(1),
    );
    let mut bare = bare_world();
    let mut co = CoSim::new(false);
    let mut co_dyn = CoSim::new(true);
    let mut alone = FeedDrive::new(&samples::default_drive(), 0.2, &SimOptions::default()).unwrap();
    // warm-up: caches, branch predictors, the drive past its first pulse
    for _ in 0..2000 {
        bare.step();
        co.step();
        co_dyn.step();
        alone.step(DT).unwrap();
    }
    let (mut tb, mut tc, mut tdy, mut td) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let (mut r_co, mut r_dyn, mut r_alone) = (Vec::new(), Vec::new(), Vec::new());
    for round in 0..rounds {
        let (mut b, mut c, mut y, mut d) = (0.0, 0.0, 0.0, 0.0);
        // rotate the order, so that no batch always follows the same one
        for slot in 0..4 {
            match (slot + round) % 4 {
                0 => b = batch(n, || bare.step()),
                1 => c = batch(n, || co.step()),
                2 => y = batch(n, || co_dyn.step()),
                _ => d = batch(n, || alone.step(DT).unwrap()),
            }
        }
        tb.push(b);
        tc.push(c);
        tdy.push(y);
        td.push(d);
        r_co.push(c / b);
        r_dyn.push(y / b);
        r_alone.push(d / b);
    }
    let (tb, tc, tdy, td) = (sorted(tb), sorted(tc), sorted(tdy), sorted(td));
    let (r_co, r_dyn, r_alone) = (sorted(r_co), sorted(r_dyn), sorted(r_alone));
    let us = |v: &[f64]| {
        format!(
            "median {:6.2} µs  (quartiles {:.2}–{:.2})",
            quantile(v, 0.5) * 1e6,
            quantile(v, 0.25) * 1e6,
            quantile(v, 0.75) * 1e6
        )
    };
    let ratio = |v: &[f64]| {
        format!(
            "median {:.3}  (quartiles {:.3}–{:.3}, 5–95 % {:.3}–{:.3})",
            quantile(v, 0.5),
            quantile(v, 0.25),
            quantile(v, 0.75),
            quantile(v, 0.05),
            quantile(v, 0.95)
        )
    };
    println!("\n== interleaved: {rounds} rounds of {n}-step batches (bare, co-simulated with each coupling, drive alone) ==");
    println!("bare Rapier step            {}", us(&tb));
    println!("co-simulated step           {}", us(&tc));
    println!("  dynamic coupling          {}", us(&tdy));
    println!("drive step alone            {}", us(&td));
    println!(
        "ratio co-simulated / bare   {}   target ≤ 1.5",
        ratio(&r_co)
    );
    println!(
        "  dynamic coupling / bare   {}   target ≤ 1.5",
        ratio(&r_dyn)
    );
    println!("ratio drive alone / bare    {}", ratio(&r_alone));
    let (lo, hi) = median_ci(&r_co);
    println!("  95 % confidence interval of that median (order statistics): {lo:.3}–{hi:.3}");
    println!(
        "  the fastest tenth of the batches: co-simulated {:.2} µs / bare {:.2} µs = {:.3}",
        quantile(&tc, 0.1) * 1e6,
        quantile(&tb, 0.1) * 1e6,
        quantile(&tc, 0.1) / quantile(&tb, 0.1)
    );
    println!(
        "co-simulated steps per second: {:.0} (dynamic coupling {:.0})   target ≥ 100 000\n",
        1.0 / quantile(&tc, 0.5),
        1.0 / quantile(&tdy, 0.5)
    );
}

fn bench(c: &mut Criterion) {
    let mut bare = bare_world();
    c.bench_function(
        "bare Rapier step (same bodies and joints, no plugin)",
        |b| b.iter(|| bare.step()),
    );
    let mut co = CoSim::new(false);
    c.bench_function("co-simulated step (drive + sync + Rapier)", |b| {
        b.iter(|| co.step())
    });
    let mut co_dyn = CoSim::new(true);
    c.bench_function("co-simulated step, dynamic coupling", |b| {
        b.iter(|| co_dyn.step())
    });
    let mut d2 = FeedDrive::new(&samples::default_drive(), 0.2, &SimOptions::default()).unwrap();
    c.bench_function("drive step alone", |b| b.iter(|| d2.step(DT).unwrap()));
}

criterion_group!(benches, interleaved, bench);
criterion_main!(benches);
