//! The discrepancy workflow on data in which an effect is hidden (issue 4): the generator
//! (`diagnose::synth`) builds "measured" modes from the default drive with an effect switched
//! on, every parameter scattered by ±3 % and 0.5 % frequency noise; `diagnose` sees only the
//! data and a baseline without the effect.
//!
//! References: the truth is known by construction (what was hidden); the statistics are
//! stated in `feeddrive::diagnose` (χ² test at 99 %, BIC gain ≥ 6, rivals within 6).

use feeddrive::diagnose::synth::{synthesize, SynthSpec};
use feeddrive::diagnose::{diagnose, DiagnoseOptions, Diagnosis, Verdict};
use feeddrive::model::{samples, DriveModel, Effect};

fn run(base: &DriveModel, hidden: &[(&str, f64)], seed: u64) -> Diagnosis {
    let spec = SynthSpec {
        hidden: hidden.iter().map(|(i, v)| ((*i).to_string(), *v)).collect(),
        seed,
        ..Default::default()
    };
    let (_, data) = synthesize(base, &spec).unwrap();
    let d = diagnose(base, &data, &DiagnoseOptions::default()).unwrap();
    println!(
        "hidden {hidden:?} seed {seed}: {:?} `{}` {:?} ambiguous {:?}; gap {:.2} % -> {:.2} %; χ² {:.1} -> {:.1} (threshold {:.1})",
        d.verdict,
        d.effect,
        d.effects,
        d.ambiguous_with,
        d.gap_before * 100.0,
        d.gap_after * 100.0,
        d.chi2_before,
        d.chi2_after,
        d.chi2_threshold
    );
    d
}

fn without(e: Effect) -> DriveModel {
    let mut m = samples::default_drive();
    m.effects.disable(e);
    m
}

fn assert_named(d: &Diagnosis, id: &str) {
    assert_eq!(d.verdict, Verdict::Named, "{}", d.evidence.join("\n"));
    assert_eq!(d.effect, id, "{}", d.evidence.join("\n"));
    // the gap shrinks to what the ±3 % scatter of every parameter leaves: the χ² with the
    // correlated scatter (not the rms error, which keeps the scatter's part) reaches noise
    let shrink = 1.0 - d.gap_after / d.gap_before;
    assert!(shrink >= 0.5, "gap shrank by {:.0} % only", shrink * 100.0);
    assert!(
        d.chi2_after <= d.chi2_threshold,
        "χ² {:.1} after, threshold {:.1}\n{}",
        d.chi2_after,
        d.chi2_threshold,
        d.evidence.join("\n")
    );
}

#[test]
fn a_hidden_payload_is_named_and_the_gap_shrinks() {
    // 5 kg on a 20 kg table: the table modes move by 5-20 %, ≈ 5-15× the 1.3 % feature noise
    let d = run(&without(Effect::PayloadMass), &[("payload-mass", 5.0)], 11);
    assert_named(&d, "payload-mass");
    let m = d.candidates[0].params["payload mass [kg]"];
    assert!((m / 5.0 - 1.0).abs() < 0.2, "fitted {m} kg for 5 kg");
}

#[test]
fn a_hidden_preload_law_is_named() {
    let d = run(&without(Effect::NutPreload), &[("nut-preload", 200.0)], 12);
    assert_named(&d, "nut-preload");
}

#[test]
fn a_hidden_thrust_torque_is_named() {
    let d = run(
        &without(Effect::ThrustTorque),
        &[("thrust-torque", 0.005)],
        13,
    );
    assert_named(&d, "thrust-torque");
}

#[test]
fn a_hidden_coupling_compliance_is_named() {
    // baseline: rigid coupling; truth: a coupling of half the file's 6500 N·m/rad
    let d = run(
        &without(Effect::CouplingCompliance),
        &[("coupling-compliance", 0.5)],
        14,
    );
    assert_named(&d, "coupling-compliance");
}

#[test]
fn a_recalibrated_parameter_is_named_as_a_parameter() {
    // coupling 20 % softer than the file says: the form is right, a value is off (within the
    // ±30 % a catalogue stiffness may plausibly be off)
    let d = run(
        &samples::default_drive(),
        &[("parameter:coupling.torsional_stiffness", 0.8)],
        15,
    );
    assert_named(&d, "parameter:coupling.torsional_stiffness");
}

#[test]
fn an_implausible_recalibration_is_unexplained_with_the_partial_candidate() {
    // coupling 40 % softer: no datasheet tolerance allows it, so the recalibration that fits
    // is a stand-in (a softer part than the one listed, a flexible hub…), not an explanation
    let d = run(
        &samples::default_drive(),
        &[("parameter:coupling.torsional_stiffness", 0.6)],
        15,
    );
    assert_eq!(d.verdict, Verdict::Unexplained, "{}", d.evidence.join("\n"));
    let p = d.partial.as_deref().unwrap_or("");
    assert!(
        p.starts_with("parameter:coupling.torsional_stiffness"),
        "{p}"
    );
}

#[test]
fn the_baseline_plus_noise_is_none_in_all_but_the_false_alarm_rate() {
    // 99 % quantile: 1 % false alarms expected; 20 seeds → at most 1 allowed
    let base = samples::default_drive();
    let alarms = (100..120)
        .filter(|&s| run(&base, &[], s).verdict != Verdict::None)
        .count();
    assert!(alarms <= 1, "{alarms} false alarms in 20 null cases");
}

#[test]
fn the_same_input_gives_the_same_output() {
    let base = without(Effect::ThrustTorque);
    let a = run(&base, &[("thrust-torque", 0.004)], 21);
    let b = run(&base, &[("thrust-torque", 0.004)], 21);
    assert_eq!(
        serde_json::to_string(&a).unwrap(),
        serde_json::to_string(&b).unwrap()
    );
}

#[test]
fn two_hidden_effects_are_both_found_one_at_a_time() {
    let mut base = without(Effect::PayloadMass);
    base.effects.disable(Effect::ThrustTorque);
    let d = run(
        &base,
        &[("payload-mass", 5.0), ("thrust-torque", 0.006)],
        31,
    );
    assert_eq!(d.verdict, Verdict::Named, "{}", d.evidence.join("\n"));
    assert!(
        d.effects.contains(&"payload-mass".to_string())
            && d.effects.contains(&"thrust-torque".to_string()),
        "found {:?}\n{}",
        d.effects,
        d.evidence.join("\n")
    );
    assert!(
        d.gap_after < 0.3 * d.gap_before,
        "{}",
        d.evidence.join("\n")
    );
}

#[test]
fn a_marginal_effect_is_named_or_ambiguous_but_never_misnamed() {
    // 1.5 kg: table modes move by ≈ 2-5 %, about twice the feature noise
    let d = run(&without(Effect::PayloadMass), &[("payload-mass", 1.5)], 32);
    match d.verdict {
        Verdict::Named => assert_eq!(d.effect, "payload-mass"),
        Verdict::Ambiguous => assert!(d.ambiguous_with.contains(&"payload-mass".to_string())),
        Verdict::None => {} // below the noise: allowed, no name is not a wrong name
        Verdict::Unexplained => panic!("a library effect called unexplained"),
    }
}

#[test]
fn confounded_candidates_with_frequencies_only_are_ambiguous() {
    // only the torsional mode (rotor on the coupling) is measured: its frequency fixes
    // k_coupling / J_motor, not each (f² ∝ k/J): a softer coupling and a heavier rotor fit
    // equally well
    let base = samples::default_drive();
    let spec = SynthSpec {
        hidden: vec![("parameter:coupling.torsional_stiffness".into(), 0.88)],
        seed: 33,
        ..Default::default()
    };
    let (_, mut data) = synthesize(&base, &spec).unwrap();
    data.modes.retain(|m| m.freq_hz > 800.0);
    assert!(data.modes.len() >= 3, "{:?}", data.modes);
    let d = diagnose(&base, &data, &DiagnoseOptions::default()).unwrap();
    println!(
        "{:?} {:?} {:?}",
        d.verdict, d.ambiguous_with, d.separating_measurement
    );
    assert_eq!(d.verdict, Verdict::Ambiguous, "{}", d.evidence.join("\n"));
    // within the plausible ranges and the correlated scatter, other candidates that move the
    // torsional mode (a softer nut through preload, thrust torque) mimic it too: the coupling
    // must be among them
    let id = "parameter:coupling.torsional_stiffness".to_string();
    assert!(d.ambiguous_with.contains(&id), "{:?}", d.ambiguous_with);
    assert!(d.separating_measurement.is_some());
}

#[test]
fn an_effect_outside_the_library_is_unexplained() {
    // measured frequencies of every mode at the middle position 8 % low and elsewhere right:
    // no change of a drive parameter moves one position alone
    let base = samples::default_drive();
    let (_, mut data) = synthesize(
        &base,
        &SynthSpec {
            seed: 34,
            ..Default::default()
        },
    )
    .unwrap();
    for m in &mut data.modes {
        if (m.position_m - 0.2).abs() < 1e-9 {
            m.freq_hz *= 0.92;
        }
    }
    let d = diagnose(&base, &data, &DiagnoseOptions::default()).unwrap();
    println!(
        "{:?} {} {:?}\n{}",
        d.verdict,
        d.effect,
        d.effects,
        d.evidence.join("\n")
    );
    assert_eq!(d.verdict, Verdict::Unexplained);
}

#[test]
fn paper_000_table_2_measured_modes_with_the_default_drive() {
    // the published modal table (paper 000 Table 2, measured column), used as given
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/paper000_table2_measured.csv");
    let data = feeddrive::diagnose::measured::load(&[path], &Default::default()).unwrap();
    assert_eq!(data.modes.len(), 9);
    let d = diagnose(
        &samples::default_drive(),
        &data,
        &DiagnoseOptions::default(),
    )
    .unwrap();
    println!(
        "paper 000 Table 2: {:?} `{}` {:?} ambiguous {:?}; gap {:.2} % -> {:.2} %\n{}",
        d.verdict,
        d.effect,
        d.effects,
        d.ambiguous_with,
        d.gap_before * 100.0,
        d.gap_after * 100.0,
        d.evidence.join("\n")
    );
    for c in d.candidates.iter().take(4) {
        println!(
            "  {} χ² {:.1} held-out {:?} {:?}",
            c.effect, c.chi2, c.held_out_chi2_per_feature, c.params
        );
    }
    // the default drive is far from this table (its torsional mode is 1010-1030 Hz against
    // 722 Hz, README): the gap is significant
    assert_ne!(d.verdict, Verdict::None);
    assert!(d.gap_after <= d.gap_before);
}

#[test]
fn every_compliance_missing_from_the_baseline_is_named() {
    // baseline with a rigid part (bearings, guide, nut laterally, screw); truth with the
    // file's stiffness: each changes modes by 8-19 %, far above the noise
    for e in [
        Effect::BearingCompliance,
        Effect::GuidewayCompliance,
        Effect::NutLateralStiffness,
        Effect::ScrewFlexibility,
    ] {
        let d = run(&without(e), &[(e.id(), 1.0)], 40);
        assert_named(&d, e.id());
    }
}
