//! The diagnosis on data it was not tuned to (issue: "Diagnose on measurements as they
//! come"): random draws of every hidden effect with an absolute noise floor, flat modal
//! damping of 1.5 %, a ±2 % scatter of every parameter (the same at every position), decoys
//! (an effect the baseline lacks and the truth lacks too), at 5 positions on 3 channel pairs.
//! The truth is known by construction; the rates over many draws are in the README
//! (`cargo run --release --example diagnose_rates`); here a few draws of each case, seeds
//! not chosen.

use feeddrive::diagnose::trials::{
    rate_table, run, standard_cases, truth_candidate, Outcome, Size, TrialOptions,
};
use feeddrive::model::samples::default_drive;

fn draws(size_filter: &[Size], seeds: std::ops::Range<u64>) -> (Vec<Outcome>, String) {
    let model = default_drive();
    let cases: Vec<_> = standard_cases()
        .into_iter()
        .filter(|c| size_filter.contains(&c.size))
        .collect();
    let opts = TrialOptions::default();
    let jobs: Vec<(usize, u64)> = (0..cases.len())
        .flat_map(|i| seeds.clone().map(move |s| (i, s)))
        .collect();
    use rayon::prelude::*;
    let outcomes: Vec<Outcome> = jobs
        .par_iter()
        .map(|&(i, s)| run(&model, &cases[i], s, &opts).expect("trial runs").0)
        .collect();
    let table = rate_table(&cases, &outcomes);
    (outcomes, table)
}

/// Every clear effect of the vocabulary named right with its strength within ±10 % in a
/// random draw; the recalibration case named or ambiguous with the truth listed.
#[test]
fn clear_effects_are_named_with_their_strength() {
    let (o, table) = draws(&[Size::Clear], 1..2);
    println!("{table}");
    // open (docs/identify_and_diagnose.md, rates): a clear coupling compliance is mostly
    // ambiguous with a thrust-bearing stiffness or a thrust torque, a clear preload often
    // missed; not asserted until FRF amplitudes separate them
    let open = ["coupling-compliance", "nut-preload"];
    let wrong: Vec<&Outcome> = o
        .iter()
        .filter(|o| !o.right && !open.contains(&o.case.as_str()))
        .collect();
    assert!(wrong.is_empty(), "{table}\n{wrong:#?}");
}

/// Null data: `none`; a flexible frame behind the thrust bearing (no effect of the
/// vocabulary, its stiffness far outside a plausible recalibration): `unexplained`.
#[test]
fn null_is_none_and_out_of_vocabulary_is_unexplained() {
    let (o, table) = draws(&[Size::Null, Size::OutOfVocabulary], 1..3);
    println!("{table}");
    assert!(o.iter().all(|o| o.right), "{table}\n{o:#?}");
}

/// The trials' null case (no hidden effect).
fn null_case() -> feeddrive::diagnose::trials::Case {
    standard_cases()
        .into_iter()
        .find(|c| c.size == Size::Null)
        .expect("the trials have a null case")
}

/// Null FRF data of the complete model (no decoy: the baseline is the truth's model, only
/// scattered ±2 %) are `none`. Before the pairing ignored a channel where a mode does not
/// stand above the noise (`diagnose::measured`'s visibility), 7 of 40 such draws (seeds
/// 1–40) had a false alarm: a lateral mode's noise-fitted visibility on the motor channel
/// paired it with the wrong model mode, and a parameter change of 1–2 % flipped the pairing
/// back (a drop of χ² by 9, `parameter:table.mass` named). Seeds 4, 21, 35 were named, 11
/// and 30 `ambiguous` among parameters.
#[test]
fn null_frfs_of_the_complete_model_are_none() {
    let model = default_drive();
    let null = null_case();
    let opts = TrialOptions {
        frf: true,
        decoys: 0,
        ..TrialOptions::default()
    };
    use rayon::prelude::*;
    let o: Vec<Outcome> = [4, 11, 21, 30, 35]
        .par_iter()
        .map(|&s| run(&model, &null, s, &opts).expect("trial runs").0)
        .collect();
    for x in &o {
        assert!(x.decoys.is_empty(), "{x:#?}");
        assert!(x.right, "null draw {} without decoy: {x:#?}", x.seed);
    }
}

/// A candidate whose gain comes from pairing a measured mode with another model mode is not
/// added (`explain`'s check at the candidate's pairing): null FRF draw 1004 of the trials (3
/// channel pairs, the coupling decoy), at 200 mm one identified mode at 239.2 Hz where the
/// truth has two (232.4 and 238.9 Hz); the baseline pairs it with its 234.4 Hz mode, a table
/// mass 0.2 % lower with its 240.9 Hz mode, and χ² fell by 6 in that step, so
/// `parameter:table.mass` and `parameter:nut.ball_stiffness` came out `ambiguous`. With the
/// baseline held at the candidate's pairing (and the scatter's covariance at it) the gain is 2.
#[test]
fn a_gain_made_by_a_pairing_flip_is_no_explanation() {
    let model = default_drive();
    let null = null_case();
    let opts = TrialOptions {
        frf: true,
        ..TrialOptions::default()
    };
    let (o, d) = run(&model, &null, 1004, &opts).expect("trial runs");
    assert!(o.right, "null draw 1004: {o:#?}");
    assert!(
        d.evidence
            .iter()
            .any(|e| e.contains("by pairing a measured mode with another model mode")),
        "the check names the pairing: {:#?}",
        d.evidence
    );
}

/// FRFs through identification, with the amplitude features (the default): the null draws
/// that gave false alarms before the amplitudes were limited to modes the model shows alone
/// on their channel (seeds 1004, 1006, 1008: a lateral mode's residue on a channel where the
/// baseline's partner is a near-degenerate pair's other half; 1009: an axial mode the model
/// barely shows on the lateral driving point) are `none`; a clear coupling compliance is
/// named, where frequencies alone leave it `ambiguous` with the thrust bearing's axial
/// stiffness (in the axial–torsional mode both are springs in series; the coupling's share
/// of motor rotation shows in the torque → angle residue).
#[test]
fn frf_amplitudes_name_the_coupling_without_false_alarms() {
    let model = default_drive();
    let cases = standard_cases();
    let find = |name: &str, size: Size| {
        cases
            .iter()
            .find(|c| c.name == name && c.size == size)
            .unwrap()
    };
    // the draws below were found on four channel pairs (the table's vertical driving point
    // too, as the trials drew before 2026-12-24), and they are kept on those data
    let frf = TrialOptions {
        frf: true,
        channels: feeddrive::diagnose::features::default_channels(),
        ..TrialOptions::default()
    };
    let mut no_amplitudes = frf.clone();
    no_amplitudes.diagnose.amplitude_tolerance = 0.0;
    let null = find("none", Size::Null);
    let coupling = find("coupling-compliance", Size::Clear);
    use rayon::prelude::*;
    let jobs: Vec<(&feeddrive::diagnose::trials::Case, u64, &TrialOptions)> = vec![
        (coupling, 1000, &frf),
        (coupling, 1000, &no_amplitudes),
        (null, 1004, &frf),
        (null, 1006, &frf),
        (null, 1008, &frf),
        (null, 1009, &frf),
        // false alarms of the 50-draw run before the pairing took the model's common
        // frequency offset out (`pairing::pair_shifted`): a lateral mode paired with the
        // rocking one that merged into it
        (null, 1021, &frf),
        (null, 1039, &frf),
        // and before the identification refused a pole that no refinement moved from where
        // it was proposed (`identify::augment`): two such poles 4 % and 12 % off a true pair
        (null, 1022, &frf),
        // and before an addition's damping bound came from the resolved modes (one stray
        // pole on a line at ζ 0.0004 refused a 144 Hz mode, and a spurious 159.8 Hz one was
        // paired with the model's 144.7 Hz mode) and a stray diagram pole that an addition
        // frees was held in the band (`identify::augment`)
        (null, 1013, &frf),
        // and a 319.7 Hz mode split into two poles 0.4 Hz apart (merged since)
        (null, 1003, &frf),
    ];
    let o: Vec<Outcome> = jobs
        .par_iter()
        .map(|(c, s, opts)| run(&model, c, *s, opts).expect("trial runs").0)
        .collect();
    for x in &o[2..] {
        assert!(x.right, "null draw {}: {x:#?}", x.seed);
    }
    assert!(o[0].right && o[0].strength_ok, "{:#?}", o[0]);
    assert!(
        o[1].verdict == feeddrive::diagnose::Verdict::Ambiguous
            && o[1]
                .ambiguous_with
                .contains(&"parameter:thrust_bearing.axial_stiffness".to_string()),
        "frequencies alone: {:#?}",
        o[1]
    );
}

/// A marginal effect whose likelihood-ratio gain is "strong" but not "very strong" (a BIC
/// gain between 6 and 10 on Kass & Raftery's 1995 scale) is named, or `ambiguous` with the
/// truth listed: FRF draws that were `none` while the diagnosis asked for 10 (a 2 kg payload,
/// seed 1002: gain 7.5; the file's coupling compliance, seed 1000: gain 8.5). The threshold 6
/// keeps null data `none`: on 100 null FRF draws (seeds 1000–1099) the best plausible
/// candidate's gain never reached 6 (largest 5.8).
#[test]
fn a_strong_but_not_very_strong_gain_names_a_marginal_effect() {
    let model = default_drive();
    let cases = standard_cases();
    let find = |name: &str| {
        cases
            .iter()
            .find(|c| c.name == name && c.size == Size::Marginal)
            .unwrap()
    };
    let frf = TrialOptions {
        frf: true,
        ..TrialOptions::default()
    };
    use rayon::prelude::*;
    let jobs = [
        (find("payload-mass"), 1002),
        (find("coupling-compliance"), 1000),
    ];
    let runs: Vec<_> = jobs
        .par_iter()
        .map(|(c, s)| run(&model, c, *s, &frf).expect("trial runs"))
        .collect();
    for ((c, _), (o, d)) in jobs.iter().zip(&runs) {
        let truth = truth_candidate(c, d).expect("the truth is a candidate");
        let gain = d.chi2_before - truth.score;
        assert!(
            (6.0..10.0).contains(&gain),
            "{} seed {}: gain {gain} (the draw no longer tests the threshold)",
            c.name,
            o.seed
        );
        assert!(
            o.right,
            "{} seed {}: {o:#?}\n{:#?}",
            c.name, o.seed, d.evidence
        );
    }
}

/// A named effect's stated uncertainty covers its true strength: over random draws of every
/// clear effect (modal tables), each one named right lies within 3σ of the truth. Before the
/// strength was refitted under the parameter scatter linearised with the effect in
/// (`explain::refit_relinearised`), the modes the effect adds carried no scatter and the
/// fit trusted them to 0.3 %: a guideway compliance 7.6σ off (seed 1000), a nut lateral
/// strength 4.8σ (1001).
#[test]
fn a_named_strength_is_within_its_stated_sigma() {
    let model = default_drive();
    let cases: Vec<_> = standard_cases()
        .into_iter()
        .filter(|c| c.size == Size::Clear && c.strength.is_some())
        .collect();
    let opts = TrialOptions::default();
    let jobs: Vec<(usize, u64)> = (0..cases.len())
        .flat_map(|i| (1000..1003u64).map(move |s| (i, s)))
        .collect();
    use rayon::prelude::*;
    let pulls: Vec<(String, u64, f64, f64, f64)> = jobs
        .par_iter()
        .filter_map(|&(i, s)| {
            let c = &cases[i];
            let o = run(&model, c, s, &opts).expect("trial runs").0;
            if !o.right {
                return None;
            }
            Some((c.name.clone(), s, o.fitted?, o.fitted_sigma?, c.strength?))
        })
        .collect();
    assert!(
        pulls.len() >= 15,
        "most clear draws named right: {pulls:#?}"
    );
    for (name, seed, v, sd, t) in &pulls {
        assert!(
            sd.is_finite() && *sd > 0.0 && (v - t).abs() <= 3.0 * sd,
            "{name} seed {seed}: fitted {v} ± {sd}, true {t}\n{pulls:#?}"
        );
    }
}

/// The rates over many draws (`FEEDDRIVE_DRAWS`, default 10) of every case — what the
/// README's table reports; `--ignored` since it takes minutes.
#[test]
#[ignore = "minutes: the README's rate table (cargo run --release --example diagnose_rates)"]
fn rates_over_many_draws() {
    let n: u64 = std::env::var("FEEDDRIVE_DRAWS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(10);
    let (_, table) = draws(
        &[
            Size::Clear,
            Size::Marginal,
            Size::Null,
            Size::OutOfVocabulary,
        ],
        100..100 + n,
    );
    println!("{table}");
}

/// One draw of one case with the diagnosis' evidence printed (`FEEDDRIVE_CASE` = index into
/// `standard_cases()`, `FEEDDRIVE_SEED`): for looking into a wrong answer.
#[test]
#[ignore = "a tool for looking into one draw"]
fn one_draw() {
    let env = |k: &str, d: u64| {
        std::env::var(k)
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(d)
    };
    let cases = standard_cases();
    let c = &cases[env("FEEDDRIVE_CASE", 0) as usize];
    // FEEDDRIVE_FRF=1: FRFs through identification instead of a modal table
    // FEEDDRIVE_AMPLITUDES=0: without the amplitude features (frequencies alone)
    let mut opts = TrialOptions {
        frf: env("FEEDDRIVE_FRF", 0) == 1,
        ..TrialOptions::default()
    };
    if env("FEEDDRIVE_AMPLITUDES", 1) == 0 {
        opts.diagnose.amplitude_tolerance = 0.0;
    }
    let (o, d) = run(&default_drive(), c, env("FEEDDRIVE_SEED", 100), &opts).unwrap();
    println!("{o:#?}");
    for l in d.located.iter().chain(&d.evidence) {
        println!("{l}");
    }
    for s in d.candidates.iter().filter(|s| s.step == 0).take(8) {
        println!(
            "{} chi2 {:.1} bic {:.1} plausible {} {:?}",
            s.effect, s.chi2, s.score, s.plausible, s.params
        );
    }
    println!(
        "chi2 before {:.1} threshold {:.1} n {}",
        d.chi2_before, d.chi2_threshold, d.features
    );
}

/// Identified frequencies are no more precise than they claim: FRFs as a modal test delivers
/// them (the realistic `synth` of these trials, a hidden 5 kg payload, at the two table
/// positions where the screw's lateral pair (2 % apart) and a trio of modes near 330 Hz sit
/// within one half-power bandwidth of each other), identified as `diagnose` does; every
/// identified mode lies within 3 of its stated σ of the nearest true mode (the truth model's
/// modes, flat modal damping: the undamped frequencies). A merged pair shows as one broader
/// peak, and its σ grows with that excess damping (`measured::identified_freq_sigma`).
#[test]
fn identified_frequencies_are_within_their_stated_sigma() {
    use feeddrive::diagnose::{features, measured, synth};
    let model = default_drive();
    let channels: Vec<(String, String)> = [
        ("motor.torque", "motor.angle"),
        ("table.force.x", "table.disp.x"),
        ("table.force.y", "table.disp.y"),
    ]
    .iter()
    .map(|(i, o)| (i.to_string(), o.to_string()))
    .collect();
    let mut worst: f64 = 0.0;
    for seed in [3, 4] {
        let spec = synth::SynthSpec {
            hidden: vec![("payload-mass".into(), 5.0)],
            positions: vec![0.05, 0.275],
            channels: channels.clone(),
            band_hz: (10.0, 1500.0),
            perturb: 0.02,
            modal_damping: Some(0.015),
            seed,
            ..Default::default()
        };
        let truth = synth::truth_model(&model, &spec).unwrap();
        let (_, rows) = synth::synthesize_frf(&model, &spec, 0.5, 0.015).unwrap();
        let levels = vec![None; rows.len()];
        let m = measured::from_frf_rows(rows, levels, &Default::default()).unwrap();
        let true_modes =
            features::modes_of(&truth, &spec.positions, &channels, (1.0, 3000.0)).unwrap();
        for id in &m.modes {
            let p = spec
                .positions
                .iter()
                .position(|x| (x - id.position_m).abs() < 1e-9);
            let nearest = true_modes[p.unwrap()]
                .iter()
                .map(|t| (id.freq_hz / t.freq_hz - 1.0).abs())
                .fold(f64::INFINITY, f64::min);
            let sigma = id.freq_rel_sigma.unwrap();
            worst = worst.max(nearest / sigma);
            assert!(
                nearest <= 3.0 * sigma,
                "seed {seed}, {:.0} mm: identified {:.2} Hz (ζ {:.2} %) is {:.2} % from the nearest true mode, σ {:.2} %",
                id.position_m * 1e3,
                id.freq_hz,
                id.damping_ratio.unwrap_or(f64::NAN) * 100.0,
                nearest * 100.0,
                sigma * 100.0
            );
        }
    }
    println!("largest |error|/σ: {worst:.2}");
}

/// The amplitude features compare like with like: the residues the identification estimates
/// from FRFs (LSFD, `H = Σ A/(iω − s) + Ā/(iω − s̄)`) equal the model's own
/// (`ModalAnalysis::residues_and_visibility`, from the state-space partial fractions) for the
/// modes that stand clearly out of the noise, on the default drive's FRFs with 0.2 % noise and
/// no parameter scatter: the same convention, the same units (rad/s × the FRF's unit; the
/// torque→angle and force→displacement receptances).
#[test]
fn identified_residues_equal_the_model_residues() {
    use feeddrive::diagnose::{features, measured, synth};
    let model = default_drive();
    let channels: Vec<(String, String)> = [
        ("motor.torque", "motor.angle"),
        ("table.force.x", "table.disp.x"),
    ]
    .iter()
    .map(|(i, o)| (i.to_string(), o.to_string()))
    .collect();
    let spec = synth::SynthSpec {
        positions: vec![0.2],
        channels: channels.clone(),
        band_hz: (50.0, 1100.0),
        perturb: 0.0,
        floor: 0.0,
        seed: 5,
        ..Default::default()
    };
    let (_, rows) = synth::synthesize_frf(&model, &spec, 0.5, 0.002).unwrap();
    let levels = vec![None; rows.len()];
    let m = measured::from_frf_rows(rows, levels, &Default::default()).unwrap();
    let truth = features::modes_of(&model, &[0.2], &channels, (50.0, 1100.0)).unwrap();
    let mut compared = 0;
    for id in &m.modes {
        let t = truth[0]
            .iter()
            .min_by(|a, b| {
                (a.freq_hz - id.freq_hz)
                    .abs()
                    .total_cmp(&(b.freq_hz - id.freq_hz).abs())
            })
            .unwrap();
        if (t.freq_hz / id.freq_hz - 1.0).abs() > 0.002 {
            continue;
        }
        for (key, r) in &id.residues {
            let model_abs = t.residues[key];
            let err = (r.abs / model_abs - 1.0).abs();
            assert!(
                err <= 0.05_f64.max(3.0 * r.rel_sigma),
                "{:.1} Hz on {key}: identified |A| {:.4e}, model {:.4e} ({:.1} %)",
                id.freq_hz,
                r.abs,
                model_abs,
                err * 100.0
            );
            compared += 1;
        }
    }
    assert!(compared >= 4, "only {compared} residues compared");
}
