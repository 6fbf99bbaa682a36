//! Identification at the size of a real modal test (issue 4): 5 table positions × 3 channel
//! pairs × 2981 lines (10–1500 Hz at 0.5 Hz), 12 modes of 1–3 % damping with 1 % noise
//! (nine of them absent from one of the three channels), LSCF orders 2..=60.
//!
//! * `identify one position` and `identify 5 positions`: the whole pipeline (noise estimate,
//!   sub-bands with LSCF over the orders, stabilisation, clustering, modes added from the
//!   residual, LSFD, cross-checks).
//! * `identify 5 realistic positions`: five draws of `identify::realistic` (issue 10: an
//!   absolute floor, flat damping, close pairs) at the default options.
//! * baseline: one dense least-squares solve (faer QR) of a 17 886 × 61 real system: the
//!   real-stacked LSCF matrix of the three channels at the highest order, so the ratio is
//!   meaningful on a noisy machine.

use criterion::{criterion_group, criterion_main, Criterion};
use feeddrive::excite::SplitMix64;
use feeddrive::identify::{
    identify_position, realistic, FrfChannel, IdentifyOptions, PositionFrfs,
};
use num_complex::Complex64;
use std::f64::consts::TAU;
use std::hint::black_box;

fn position(x: f64, seed: u64) -> (PositionFrfs, Vec<f64>) {
    let f: Vec<f64> = (0..2981).map(|k| 10.0 + 0.5 * k as f64).collect();
    let fr: Vec<f64> = [
        95.0, 160.0, 240.0, 310.0, 420.0, 515.0, 640.0, 760.0, 880.0, 1010.0, 1190.0, 1370.0,
    ]
    .iter()
    .map(|f| f * (1.0 + 0.1 * x))
    .collect();
    let mut rng = SplitMix64::new(seed);
    let channels = (0..3)
        .map(|p| {
            let h = f
                .iter()
                .map(|&fk| {
                    let w = TAU * fk;
                    let h: Complex64 = fr
                        .iter()
                        .enumerate()
                        .map(|(r, &f_r)| {
                            let wr = TAU * f_r;
                            let zeta = 0.01 + 0.02 * ((r * 7) % 5) as f64 / 4.0;
                            // mode r shows in channel p unless (r + p) % 4 == 0
                            let phi2 = if (r + p) % 4 == 0 {
                                0.0
                            } else {
                                1.0 + 0.3 * p as f64
                            };
                            phi2 / Complex64::new(wr * wr - w * w, 2.0 * zeta * wr * w)
                        })
                        .sum();
                    let s = 0.01 * h.norm() / 2f64.sqrt();
                    h + Complex64::new(s * rng.next_gaussian(), s * rng.next_gaussian())
                })
                .collect();
            FrfChannel {
                input: format!("in{p}"),
                output: format!("out{p}"),
                freq_hz: f.clone(),
                h,
            }
        })
        .collect();
    (
        PositionFrfs {
            position_m: x,
            channels,
        },
        fr,
    )
}

fn bench(c: &mut Criterion) {
    let data: Vec<(PositionFrfs, Vec<f64>)> = (0..5)
        .map(|i| position(0.05 + 0.075 * i as f64, i as u64))
        .collect();
    let opts = IdentifyOptions {
        max_order: 60,
        ..Default::default()
    };
    for (d, fr) in &data {
        let r = identify_position(d, &opts).unwrap();
        let (mut wf, mut wz, mut found) = (0.0f64, 0.0f64, 0);
        let mut missed = Vec::new();
        for (k, f) in fr.iter().enumerate() {
            let zeta = 0.01 + 0.02 * ((k * 7) % 5) as f64 / 4.0;
            if let Some(m) = r.modes.iter().find(|m| (m.freq_hz / f - 1.0).abs() < 0.005) {
                found += 1;
                wf = wf.max((m.freq_hz / f - 1.0).abs());
                wz = wz.max((m.damping_ratio / zeta - 1.0).abs());
            } else {
                missed.push(format!("{f:.0} Hz ζ {:.1} %", zeta * 100.0));
            }
        }
        eprintln!(
            "x = {:.3} m, max order {}: {found} of {} modes identified ({} in all), worst errors: frequency {:.4} %, damping {:.2} %; missed {missed:?}",
            d.position_m,
            opts.max_order,
            fr.len(),
            r.modes.len(),
            wf * 100.0,
            wz * 100.0
        );
    }
    c.bench_function(
        "identify one position (3 × 2981 lines, orders 2..=60)",
        |b| b.iter(|| black_box(identify_position(black_box(&data[0].0), &opts).unwrap())),
    );
    c.bench_function("identify 5 positions", |b| {
        b.iter(|| {
            for (d, _) in &data {
                black_box(identify_position(d, &opts).unwrap());
            }
        })
    });
    // issue 10: data as a modal test delivers them (floor, flat damping, close pairs), at the
    // default options, as `diagnose` runs them
    let real: Vec<PositionFrfs> = (0..5u64)
        .map(|i| realistic::draw(100 + i, 0.05 + 0.075 * i as f64).data)
        .collect();
    let dflt = IdentifyOptions::default();
    c.bench_function(
        "identify 5 realistic positions (3 × 2981 lines, default options)",
        |b| {
            b.iter(|| {
                for d in &real {
                    black_box(identify_position(d, &dflt).unwrap());
                }
            })
        },
    );
    let mut rng = SplitMix64::new(1);
    let a = faer::Mat::<f64>::from_fn(17_886, 61, |_, _| rng.next_gaussian());
    let rhs = faer::Mat::<f64>::from_fn(17_886, 1, |_, _| rng.next_gaussian());
    c.bench_function("baseline: dense least squares 17886 × 61 (faer QR)", |b| {
        b.iter(|| {
            use faer::linalg::solvers::SolveLstsq;
            black_box(a.qr().solve_lstsq(&rhs))
        })
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10);
    targets = bench
}
criterion_main!(benches);
