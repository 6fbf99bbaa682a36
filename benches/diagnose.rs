//! `diagnose` at the size of a real modal test (issue 10: "under 10 s on 2 cores"): 5 table
//! positions × 3 channel pairs (`motor.torque>motor.angle`, `table.force.x>table.disp.x`,
//! `table.force.y>table.disp.y`) × 2981 lines (10–1500 Hz at 0.5 Hz), made by `synth` as a
//! modal test delivers them: a hidden 5 kg payload, every parameter scattered ±2 %, flat
//! 1.5 % modal damping, 1.5 % relative noise and an absolute floor of 0.2 % of each FRF's
//! maximum.
//!
//! * `diagnose from FRFs`: the whole command without file I/O (identification of every
//!   position, pairing, the correlated covariance, every candidate fitted, held-out refits,
//!   the second step, the FRF-level comparison).
//! * `diagnose null data from FRFs`: the same on data with nothing hidden (seed 4), where the
//!   verdict is `none` and the diagnosis also searches every candidate's detection limits
//!   (a few hundred evaluations more).
//! * `diagnose from the modal table`: the same data's identified modes given as a table
//!   (identification done once, outside the timing).
//! * baseline: one model evaluation (`features::modes_of`: the modes of the baseline at the
//!   5 positions on the measured channels, with their visibility), so that the ratio — the
//!   diagnosis in units of model evaluations — is meaningful on a loaded machine.
//!   `Diagnosis::evaluations` counts them.
//!
//! The four are interleaved: one sample of each in turn (criterion groups run one after the
//! other, so a load that changes between them would bias a ratio of separate groups).

use feeddrive::diagnose::{self, features, synth, trials, DiagnoseOptions};
use feeddrive::identify::IdentifyOptions;
use feeddrive::model::{samples, DriveModel};
use feeddrive::urdf::{self, UrdfOptions};
use std::hint::black_box;
use std::time::{Duration, Instant};

/// The FRF rows of a data set with `hidden` (synthesised once).
fn frf_rows(
    base: &DriveModel,
    hidden: &[(&str, f64)],
    seed: u64,
) -> Vec<feeddrive::report::FrfRow> {
    let spec = synth::SynthSpec {
        hidden: hidden.iter().map(|(n, v)| (n.to_string(), *v)).collect(),
        positions: vec![0.05, 0.125, 0.2, 0.275, 0.35],
        channels: trials::test_rig_channels(),
        band_hz: (10.0, 1500.0),
        perturb: 0.02,
        floor: 0.002,
        modal_damping: Some(0.015),
        seed,
        ..Default::default()
    };
    let (_, rows) = synth::synthesize_frf(base, &spec, 0.5, 0.015).expect("synth");
    assert_eq!(rows.len(), 5 * 3 * 2981);
    rows
}

/// Identification of every position, as `diagnose --measured <FRF CSV>` does it.
fn identified(rows: &[feeddrive::report::FrfRow]) -> features::MeasuredModes {
    let levels = vec![None; rows.len()];
    diagnose::measured::from_frf_rows(rows.to_vec(), levels, &IdentifyOptions::default())
        .expect("identify")
}

fn time<T>(f: impl FnOnce() -> T) -> Duration {
    let t = Instant::now();
    black_box(f());
    t.elapsed()
}

fn median(v: &mut [Duration]) -> Duration {
    v.sort();
    v[v.len() / 2]
}

fn main() {
    let base = urdf::load(samples::default_drive_path(), &UrdfOptions::default())
        .expect("default drive")
        .model;
    let rows = frf_rows(&base, &[("payload-mass", 5.0)], 3);
    let null_rows = frf_rows(&base, &[], 4);
    let modal = identified(&rows);
    println!(
        "data: {} FRF lines, {} identified modes at {} positions",
        rows.len(),
        modal.modes.len(),
        modal.positions().len()
    );
    let opts = DiagnoseOptions::default();
    let samples: usize = std::env::var("FEEDDRIVE_BENCH_SAMPLES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(5);
    let positions = modal.positions();
    let channels = modal.channels.clone();
    let (mut full, mut null, mut table, mut one) = (vec![], vec![], vec![], vec![]);
    let (mut evaluations, mut null_evaluations) = (0, 0);
    let mut null_verdict = String::new();
    for _ in 0..samples {
        full.push(time(|| {
            diagnose::diagnose(&base, &identified(&rows), &opts).expect("diagnose")
        }));
        null.push(time(|| {
            let r = diagnose::diagnose(&base, &identified(&null_rows), &opts).expect("diagnose");
            null_evaluations = r.evaluations;
            null_verdict = format!(
                "{:?}, {} detection limits",
                r.verdict,
                r.detection_limits.len()
            );
            r
        }));
        table.push(time(|| {
            let r = diagnose::diagnose(&base, &modal, &opts).expect("diagnose");
            evaluations = r.evaluations;
            r
        }));
        one.push(time(|| {
            features::modes_of(&base, &positions, &channels, (10.0, 1500.0)).expect("modes")
        }));
    }
    let (f, n, t, o) = (
        median(&mut full),
        median(&mut null),
        median(&mut table),
        median(&mut one),
    );
    println!("{samples} interleaved samples, medians:");
    println!(
        "  diagnose from FRFs        {:8.2} s   ({:.0}× one evaluation)",
        f.as_secs_f64(),
        f.as_secs_f64() / o.as_secs_f64()
    );
    println!(
        "  diagnose null data, FRFs  {:8.2} s   ({:.0}× one evaluation; {null_evaluations} evaluations counted; {null_verdict})",
        n.as_secs_f64(),
        n.as_secs_f64() / o.as_secs_f64()
    );
    println!(
        "  diagnose from the table   {:8.2} s   ({:.0}× one evaluation; {evaluations} evaluations counted)",
        t.as_secs_f64(),
        t.as_secs_f64() / o.as_secs_f64()
    );
    println!(
        "  one model evaluation      {:8.2} ms",
        o.as_secs_f64() * 1e3
    );
    println!("  target: diagnose from FRFs (either data) under 10 s on 2 cores");
}
