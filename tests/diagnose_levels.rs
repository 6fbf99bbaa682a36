//! Level dependence (issue 4, step 5): data at two excitation levels from the time-domain
//! drive (periodic-random tests, `feeddrive::sim::RandomTest`). Coulomb friction hidden in the
//! data makes the modes move with the level — at a low level the guideway sticks and its
//! presliding stiffness `F_c/z_p` stiffens the drive, at a high level it slides (papers 002,
//! 004) — which no linear candidate can show: `diagnose` must say so, route the nonlinear
//! candidates to the time domain and fit friction there with a Coulomb force near the hidden
//! one (a soft preloaded nut explains the same shift within the model tolerance: ambiguous,
//! with the separating measurement named). Backlash hidden in the data makes the modes rise
//! with the level and is named. Without a nonlinear effect the two levels must agree (a linear
//! drive's FRF does not depend on the level).

use feeddrive::diagnose::{
    self, measured, synth::SynthSpec, time_domain::CheckOptions, DiagnoseOptions, Verdict,
};
use feeddrive::model::{samples::default_drive, Effect};
use std::path::PathBuf;

/// Time-domain data at `levels` (motor torque rms [N·m]) at 200 mm, 150–700 Hz, written as an
/// FRF CSV with a `level` column, and read back as `diagnose` reads it.
fn data(hidden: &[(Effect, f64)], levels: &[f64], name: &str) -> diagnose::features::MeasuredModes {
    data_in(hidden, levels, name, (150.0, 700.0))
}

/// [`data`] over the band `band_hz`.
fn data_in(
    hidden: &[(Effect, f64)],
    levels: &[f64],
    name: &str,
    band_hz: (f64, f64),
) -> diagnose::features::MeasuredModes {
    let spec = SynthSpec {
        positions: vec![0.2],
        channels: vec![("motor.torque".into(), "motor.angle".into())],
        band_hz,
        perturb: 0.0,
        seed: 3,
        // these level tests were designed on time-domain data with relative noise only; the
        // absolute floor (synth's default since the realistic-data work) buries the 974 Hz
        // mode backlash moves at the lower level: realistic level data are an open point
        floor: 0.0,
        ..Default::default()
    };
    let (_, rows) = diagnose::synth::synthesize_levels(
        &default_drive(),
        &spec,
        hidden,
        levels,
        0.01,
        &CheckOptions::default(),
    )
    .unwrap();
    let dir = std::env::temp_dir().join(format!("feeddrive_levels_{name}_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path: PathBuf = dir.join("data.csv");
    std::fs::write(&path, diagnose::synth::frf_csv_with_levels(&rows)).unwrap();
    let m = measured::load(&[path], &Default::default()).unwrap();
    std::fs::remove_dir_all(&dir).ok();
    m
}

/// `diagnose` on the default drive, printing the level summary and the time-domain checks.
fn diagnose_printing(m: &diagnose::features::MeasuredModes) -> diagnose::Diagnosis {
    let d = diagnose::diagnose(&default_drive(), m, &DiagnoseOptions::default()).unwrap();
    if let Some(ld) = d.level_dependence.as_ref() {
        println!("{:#?}", ld.summary);
    }
    for c in &d.time_domain_checks {
        println!("{}", c.note);
    }
    d
}

#[test]
fn hidden_friction_moves_the_modes_with_the_level_and_the_time_domain_check_fits_it() {
    let f_c = 30.0;
    let m = data(&[(Effect::CoulombFriction, f_c)], &[0.01, 1.0], "friction");
    assert_eq!(m.levels(), vec![0.01, 1.0]);
    let d = diagnose_printing(&m);
    let ld = d.level_dependence.as_ref().expect("two levels");
    assert!(ld.significant, "χ² {} vs {}", ld.chi2, ld.chi2_threshold);
    assert_eq!(ld.trend, "falls");
    assert!(ld.routed.contains(&"coulomb-friction".to_string()));
    // friction reproduces both the shift and the frequency at the highest level
    let fr = d
        .time_domain_checks
        .iter()
        .find(|c| c.effect == "coulomb-friction")
        .unwrap();
    assert!(fr.consistent);
    // the fitted Coulomb force: within 30 % of the hidden 30 N (the measured shift of 1 % has
    // a standard uncertainty of 0.14 %, and the shift is about proportional to F_c)
    let v = fr.best_value.unwrap();
    assert!((v / f_c - 1.0).abs() < 0.3, "F_c = {v} N");
    // a soft preloaded nut (~100 N) also gives a falling shift of that size, but it softens the
    // drive at the highest level too (−1.9 % measured): within the model tolerance (1.2 %, 3σ),
    // so two levels on one channel do not separate the two — the verdict says so, and names the
    // measurement that would (a third level and the damping at each). Friction fits better.
    let others: Vec<_> = d
        .time_domain_checks
        .iter()
        .filter(|c| c.consistent && c.effect != "coulomb-friction")
        .collect();
    for o in &others {
        assert!(
            fr.high_level_error.unwrap().abs() < o.high_level_error.unwrap().abs(),
            "{} fits the highest level better",
            o.effect
        );
    }
    if others.is_empty() {
        assert_eq!(d.verdict, Verdict::Named, "{:?}", d.evidence);
        assert!(d.effects.contains(&"coulomb-friction".to_string()));
        // the updated model has the friction at that value
        let spec = d.updated.friction.as_ref().unwrap();
        assert!((spec.guideway_coulomb - v).abs() < 1e-9 * v);
    } else {
        assert_eq!(d.verdict, Verdict::Ambiguous, "{:?}", d.evidence);
        assert!(d.ambiguous_with.contains(&"coulomb-friction".to_string()));
        assert!(d.separating_measurement.is_some());
        // nothing is written into the updated model on an ambiguous verdict
        assert!(!d.updated.has(Effect::CoulombFriction));
    }
    let md = diagnose::report::markdown(&d);
    assert!(
        md.contains("## Excitation levels") && md.contains("Time-domain check: `coulomb-friction`")
    );
}

/// A 5 µm backlash band hidden in the data: the modes rise with the level (at a low level the
/// balls hang in the band, at a high level the nut is pressed against a flank most of the
/// time), the route is `backlash` alone, and its time-domain check names it. The band is
/// weakly identifiable from one shift (one mode, two levels): its width is asserted within a
/// factor of two.
#[test]
fn hidden_backlash_raises_the_modes_with_the_level_and_is_named_in_the_time_domain() {
    let w = 5e-6;
    let m = data_in(
        &[(Effect::Backlash, w)],
        &[0.003, 0.3],
        "backlash",
        (50.0, 1100.0),
    );
    let d = diagnose_printing(&m);
    let ld = d.level_dependence.as_ref().expect("two levels");
    assert!(ld.significant, "χ² {} vs {}", ld.chi2, ld.chi2_threshold);
    assert_eq!(ld.trend, "rises");
    assert_eq!(ld.routed, vec!["backlash".to_string()]);
    assert_eq!(d.verdict, Verdict::Named, "{:?}", d.evidence);
    assert!(d.effects.contains(&"backlash".to_string()));
    let bl = &d.time_domain_checks[0];
    let v = bl.best_value.unwrap();
    assert!(v > 0.5 * w && v < 2.0 * w, "w = {v} m");
    assert_eq!(d.updated.backlash.as_ref().unwrap().width, v);
}

#[test]
fn without_a_nonlinear_effect_the_levels_agree() {
    let m = data(&[], &[0.01, 1.0], "linear");
    let d = diagnose::diagnose(&default_drive(), &m, &DiagnoseOptions::default()).unwrap();
    let ld = d.level_dependence.as_ref().expect("two levels");
    println!("{:#?} {:?}", ld.summary, ld.shifts);
    // a linear drive: its FRF does not depend on the level; what differs is the 1 % FRF
    // noise, i.e. each shift within 3 σ (σ = √2 · 0.1 %) and well below 0.1 %
    for s in &ld.shifts {
        assert!(s.sigma.abs() < 3.0 && s.rel_shift.abs() < 1e-3, "{s:?}");
    }
    assert!(!ld.significant && ld.routed.is_empty());
    assert!(d.time_domain_checks.is_empty());
    assert_eq!(d.verdict, Verdict::None, "{:?}", d.evidence);
}

#[test]
fn levels_must_be_given_for_all_data_or_none_and_be_positive() {
    let dir = std::env::temp_dir().join(format!("feeddrive_levels_bad_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let a = dir.join("a.csv");
    let b = dir.join("b.csv");
    std::fs::write(&a, "position_m,mode,freq_hz,level\n0.2,1,290,0.5\n").unwrap();
    std::fs::write(&b, "position_m,mode,freq_hz\n0.05,1,300\n").unwrap();
    let m = measured::load(&[a.clone(), b], &Default::default()).unwrap();
    let e = diagnose::diagnose(&default_drive(), &m, &DiagnoseOptions::default()).unwrap_err();
    assert!(e.to_string().contains("state an excitation level"), "{e}");
    std::fs::write(&a, "position_m,mode,freq_hz,level\n0.2,1,290,-1\n").unwrap();
    let e = measured::load(std::slice::from_ref(&a), &Default::default()).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("a.csv") && msg.contains("line 2") && msg.contains("`-1`"),
        "{msg}"
    );
    std::fs::remove_dir_all(&dir).ok();
}
