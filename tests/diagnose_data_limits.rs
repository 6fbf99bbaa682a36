//! What the data can hold: whether two candidates of an ambiguous verdict can be told apart
//! on these features at all (`diagnose::separability`), and which strengths of each candidate
//! a `none` verdict's data would have shown (`diagnose::detectability`).
//!
//! The limit cases checked here are physics no one here wrote: two springs in series are one
//! spring (a soft nut and a soft thrust bearing, where only the axial modes are seen, give the
//! same features), and a detection limit means what it says (an effect twice as far from the
//! baseline as the limit is named; one at 0.4 of the distance is not, on the same draw).

use feeddrive::diagnose::synth::{synthesize, SynthSpec};
use feeddrive::diagnose::trials::{run, Case, Size, TrialOptions};
use feeddrive::diagnose::{diagnose, DiagnoseOptions, Verdict};
use feeddrive::model::samples::default_drive;
use feeddrive::model::Effect;

const POSITIONS: [f64; 5] = [0.05, 0.125, 0.2, 0.275, 0.35];

/// A soft nut where the data hold the axial–torsional modes alone (no nut lateral stiffness,
/// rigid guideway: no lateral, pitch or yaw modes on these channels): in series with the
/// thrust bearing through the screw, `1/k = 1/k_b + x/(EA) + 1/k_n`, so a softer thrust
/// bearing gives the same features and only the screw's few kilograms between the two
/// springs tell them apart. (A halved nut stiffness: a 20 % soft nut stays under these data's
/// detection limit, see below.)
#[test]
fn springs_in_series_cannot_be_told_apart_and_the_verdict_says_so() {
    let mut base = default_drive();
    base.effects.disable(Effect::NutLateralStiffness);
    base.effects.disable(Effect::GuidewayCompliance);
    let mut seen = 0;
    let mut verdicts = Vec::new();
    for seed in [3, 4, 5] {
        let spec = SynthSpec {
            hidden: vec![("parameter:nut.ball_stiffness".into(), 0.5)],
            positions: POSITIONS.to_vec(),
            band_hz: (10.0, 1500.0),
            seed,
            ..SynthSpec::default()
        };
        let (_, data) = synthesize(&base, &spec).expect("synthesised");
        let d = diagnose(&base, &data, &DiagnoseOptions::default()).expect("diagnosed");
        verdicts.push((d.verdict, d.effect.clone(), d.ambiguous_with.clone()));
        if d.verdict != Verdict::Ambiguous {
            continue;
        }
        let sep = d
            .separability
            .as_ref()
            .expect("an ambiguous verdict has a separability");
        // the nut's spring (its ball stiffness, or a preload's tangent stiffness) beside a
        // mimic in the axial modes: the thrust bearing in series, or (in frequencies alone) a
        // thrust torque
        let nut = ["parameter:nut.ball_stiffness", "nut-preload"];
        assert!(
            nut.contains(&sep.first.as_str()) || nut.contains(&sep.second.as_str()),
            "seed {seed}: {sep:?}"
        );
        assert!(sep.data_limited, "seed {seed}: {sep:?}");
        assert!(
            sep.second_on_first < 1.0 && sep.first_on_second < 1.0,
            "seed {seed}: in series, the two are one spring: {sep:?}"
        );
        seen += 1;
    }
    assert!(
        seen >= 2,
        "the soft nut was ambiguous in {seen} of 3 draws: {verdicts:?}"
    );
}

/// Where the rivals do differ on these features, the ambiguity is this draw's noise: FRF draw
/// 1034 of a clear coupling compliance (guideway decoy) was `ambiguous` with the thrust
/// bearing's axial stiffness, which differ by λ ≈ 11 on its features (above the margin 6);
/// FRF draw 1000 of a clear preload (guideway decoy) is `ambiguous` with the same bearing,
/// which the features cannot tell from the nut (λ ≈ 3).
#[test]
fn an_ambiguity_of_noise_is_told_from_one_of_the_data() {
    let model = default_drive();
    let cases = feeddrive::diagnose::trials::standard_cases();
    let find = |name: &str| {
        cases
            .iter()
            .find(|c| c.name == name && c.size == Size::Clear)
            .unwrap()
    };
    let frf = TrialOptions {
        frf: true,
        ..TrialOptions::default()
    };
    let (coupling, d) = run(&model, find("coupling-compliance"), 1034, &frf).unwrap();
    assert_eq!(coupling.verdict, Verdict::Ambiguous, "{:?}", d.evidence);
    let sep = d.separability.as_ref().unwrap();
    assert!(!sep.data_limited && !coupling.data_limited, "{sep:?}");
    assert!(
        sep.second_on_first.min(sep.first_on_second) > 6.0,
        "{sep:?}"
    );
    let (preload, d) = run(&model, find("nut-preload"), 1000, &frf).unwrap();
    assert_eq!(preload.verdict, Verdict::Ambiguous, "{:?}", d.evidence);
    let sep = d.separability.as_ref().unwrap();
    assert!(sep.data_limited && preload.data_limited, "{sep:?}");
    assert!(
        d.evidence.iter().any(|e| e.contains("cannot decide")),
        "{:?}",
        d.evidence
    );
}

fn thrust_torque_case(coefficient: f64) -> Case {
    Case {
        name: "thrust-torque".into(),
        size: Size::Marginal,
        hidden: vec![("thrust-torque".into(), coefficient)],
        lacking: Some(Effect::ThrustTorque),
        expect: Some("thrust-torque".into()),
        strength: Some(coefficient),
        ambiguous_ok: false,
        strength_exponent: 1.0,
    }
}

/// A detection limit means what it says: on the same draw (scatter, decoy and noise), a
/// thrust torque twice as far from 0 as the limit a null draw states is detected, one at 0.4
/// of it is not (λ grows as the square of the distance: 4× and 0.16× the threshold).
#[test]
fn a_detection_limit_separates_what_is_named_from_what_is_not() {
    let model = default_drive();
    let opts = TrialOptions::default();
    let null = Case {
        name: "none".into(),
        size: Size::Null,
        hidden: vec![],
        lacking: None,
        expect: None,
        strength: None,
        ambiguous_ok: false,
        strength_exponent: 1.0,
    };
    for seed in [1000, 1001] {
        let (o, d) = run(&model, &null, seed, &opts).unwrap();
        assert_eq!(o.verdict, Verdict::None, "{:?}", d.evidence);
        let limit = d
            .detection_limits
            .iter()
            .find(|l| l.candidate == "thrust-torque")
            .expect("a limit for the thrust torque");
        let above = limit
            .above
            .expect("a positive thrust torque is detected somewhere");
        let below = limit.below.expect("and a negative one");
        assert!(below < 0.0 && above > 0.0, "{limit:?}");
        assert!(limit.hides(0.4 * above) && !limit.hides(2.0 * above));
        // the null draw's seed decides the scatter and the noise: the same draw with the
        // effect in. The baseline of the case lacks the thrust torque, as the null's does
        // detected: named, or (modal tables hold frequencies alone) `ambiguous` with the
        // thrust bearing's axial stiffness, the truth listed
        let (far, _) = run(&model, &thrust_torque_case(2.0 * above), seed, &opts).unwrap();
        assert!(
            far.verdict != Verdict::None && far.effect == "thrust-torque"
                || far.ambiguous_with.iter().any(|e| e == "thrust-torque"),
            "seed {seed}, 2× the limit {above}: {far:?}"
        );
        let (near, dn) = run(&model, &thrust_torque_case(0.4 * above), seed, &opts).unwrap();
        assert_eq!(
            near.verdict,
            Verdict::None,
            "seed {seed}, 0.4× the limit: {near:?}"
        );
        assert!(near.data_limited, "{:?}", dn.detection_limits);
    }
}
