//! Trials of the diagnosis on data it was not tuned to: many random draws of every hidden
//! effect at a clear and at a marginal size, with what real modal tests carry (an absolute
//! noise floor, flat modal damping, a ±2 % scatter of every parameter, decoys: effects the
//! baseline lacks and the truth lacks too), plus null data and an effect outside the
//! vocabulary — and the rates a test engineer asks for (named right, strength within ±10 %,
//! false alarms, `unexplained`).
//!
//! `cargo run --release --example diagnose_rates` prints the table of these rates; the test
//! suite runs a few draws of each case (`tests/diagnose_realistic.rs`).

use super::features::ChannelPair;
use super::synth::{synthesize, synthesize_frf, SynthSpec};
use super::{diagnose, CandidateScore, DiagnoseError, DiagnoseOptions, Diagnosis, Verdict};
use crate::excite::SplitMix64;
use crate::identify::IdentifyOptions;
use crate::model::{DriveModel, Effect};
use std::fmt::Write as _;

/// How large a hidden effect is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Size {
    /// Clearly above the noise and the parameter scatter.
    Clear,
    /// Near the limit of what the data can show.
    Marginal,
    /// Nothing hidden (the false-alarm check).
    Null,
    /// An effect outside the vocabulary (the right answer is `unexplained`).
    OutOfVocabulary,
}

impl Size {
    /// Label for tables.
    #[must_use]
    pub fn label(self) -> &'static str {
        match self {
            Size::Clear => "clear",
            Size::Marginal => "marginal",
            Size::Null => "null",
            Size::OutOfVocabulary => "out of vocabulary",
        }
    }
}

/// One trial case: what is hidden and what the right answer is.
#[derive(Debug, Clone)]
pub struct Case {
    /// The effect or parameter hidden (`none` for a null case; a description for an
    /// out-of-vocabulary one).
    pub name: String,
    /// How large.
    pub size: Size,
    /// Hidden changes (as `synth --hide`): candidate id and value.
    pub hidden: Vec<(String, f64)>,
    /// The effect the baseline lacks because it is hidden (switched off in the baseline).
    pub lacking: Option<Effect>,
    /// The right name (`None`: `none` for null data, `unexplained` out of the vocabulary).
    pub expect: Option<String>,
    /// The true strength of the named effect, as the candidate fits it (`None`: not
    /// checked).
    pub strength: Option<f64>,
    /// `ambiguous` with the truth listed counts as right: the effect has an exact mimic in
    /// the features (a soft nut and a lightly preloaded nut have the same tangent
    /// stiffness, so no linear test tells them apart).
    pub ambiguous_ok: bool,
    /// The strength is compared as `(fitted/true)^exponent` (1; ⅓ for a preload, whose
    /// tangent stiffness goes with `F^{1/3}` (paper 001's Hertzian double nut), so that the
    /// ±10 % applies to what the data see).
    pub strength_exponent: f64,
}

/// The channel pairs of the modal test (issue 10): the motor's torque → angle and
/// the table's lateral driving points x and y (`motor.torque>motor.angle`,
/// `table.force.x>table.disp.x`, `table.force.y>table.disp.y`). Not the vertical one
/// ([`super::features::default_channels`] has it too): a rig seldom excites the table
/// vertically, and without it the table's vertical modes show only through their coupling
/// to the other channels. The same three as the identification's realistic draws
/// ([`crate::identify::realistic::CHANNELS`]).
#[must_use]
pub fn test_rig_channels() -> Vec<ChannelPair> {
    crate::identify::realistic::CHANNELS
        .iter()
        .map(|(i, o)| ((*i).to_string(), (*o).to_string()))
        .collect()
}

/// The data a trial draws.
#[derive(Debug, Clone)]
pub struct TrialOptions {
    /// Table positions \[m\] (default 50, 125, 200, 275, 350 mm).
    pub positions: Vec<f64>,
    /// Band \[Hz\] (default 10–1500).
    pub band_hz: (f64, f64),
    /// The channel pairs measured (default: a modal test's three driving points,
    /// [`test_rig_channels`]).
    pub channels: Vec<ChannelPair>,
    /// Modal tables (`false`, default) or FRFs identified by `diagnose` (`true`).
    pub frf: bool,
    /// FRF line spacing \[Hz\] (default 0.5).
    pub df_hz: f64,
    /// Relative noise: per FRF line (default 0.015), or a modal table's frequency noise
    /// (default 0.002).
    pub frf_noise: f64,
    /// Frequency noise of a modal table (default 0.002).
    pub freq_noise: f64,
    /// Absolute floor per FRF, fraction of its maximum (default 0.002).
    pub floor: f64,
    /// Flat modal damping (default 0.015).
    pub modal_damping: f64,
    /// Scatter of every parameter, uniform ± (default 0.02).
    pub perturb: f64,
    /// Decoys per draw: this many of the compliance effects other than the hidden one are
    /// switched off in the truth *and* the baseline (default 1).
    pub decoys: usize,
    /// The diagnosis' settings.
    pub diagnose: DiagnoseOptions,
}

impl Default for TrialOptions {
    fn default() -> Self {
        TrialOptions {
            positions: vec![0.05, 0.125, 0.2, 0.275, 0.35],
            band_hz: (10.0, 1500.0),
            channels: test_rig_channels(),
            frf: false,
            df_hz: 0.5,
            frf_noise: 0.015,
            freq_noise: 0.002,
            floor: 0.002,
            modal_damping: 0.015,
            perturb: 0.02,
            decoys: 1,
            diagnose: DiagnoseOptions::default(),
        }
    }
}

/// The outcome of one draw.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// Case name.
    pub case: String,
    /// Case size.
    pub size: Size,
    /// Seed of the draw.
    pub seed: u64,
    /// Decoys of this draw.
    pub decoys: Vec<Effect>,
    /// The verdict.
    pub verdict: Verdict,
    /// The named (or best ambiguous) effect.
    pub effect: String,
    /// The ambiguous set.
    pub ambiguous_with: Vec<String>,
    /// The expected effect's fitted strength (first step), if fitted.
    pub fitted: Option<f64>,
    /// Its stated standard uncertainty.
    pub fitted_sigma: Option<f64>,
    /// Named right (or, at marginal size, ambiguous with the truth listed; `none` for null
    /// data; `unexplained` out of the vocabulary).
    pub right: bool,
    /// Named right and the fitted strength within ±10 % of the truth.
    pub strength_ok: bool,
    /// The true strength within 2 stated σ of the true candidate's first fit, whatever the
    /// verdict (is the stated uncertainty honest?).
    pub covered: bool,
    /// The verdict is the data's limit, not the diagnosis' miss: `ambiguous` between the truth
    /// and a rival these data cannot tell apart whatever their noise
    /// ([`super::separability`]), or `none` with the truth's strength inside its detection
    /// limits ([`super::detectability`]).
    pub data_limited: bool,
}

/// The effects whose compliance a decoy may remove (they are on in the default drive).
const DECOY_POOL: [Effect; 4] = [
    Effect::BearingCompliance,
    Effect::CouplingCompliance,
    Effect::GuidewayCompliance,
    Effect::NutLateralStiffness,
];

fn case(name: &str, size: Size, hidden: &[(&str, f64)], expect: Option<&str>) -> Case {
    let lacking = Effect::ALL.into_iter().find(|e| e.id() == name);
    Case {
        name: name.to_string(),
        size,
        hidden: hidden.iter().map(|(i, v)| ((*i).to_string(), *v)).collect(),
        lacking,
        expect: expect.map(str::to_string),
        strength: hidden.first().map(|h| h.1).filter(|_| expect.is_some()),
        ambiguous_ok: size == Size::Marginal,
        strength_exponent: if name == "nut-preload" {
            1.0 / 3.0
        } else {
            1.0
        },
    }
}

/// The standard cases on the default drive: each linear effect of the vocabulary at a clear
/// and a marginal size, a 15 % soft nut (a recalibration), null data, and a flexible frame
/// behind the thrust bearing (its axial stiffness at 0.35 of the datasheet's, which no
/// plausible recalibration reaches: `unexplained`).
#[must_use]
pub fn standard_cases() -> Vec<Case> {
    use Size::{Clear, Marginal, Null, OutOfVocabulary};
    let nut = "parameter:nut.ball_stiffness";
    vec![
        case(
            "payload-mass",
            Clear,
            &[("payload-mass", 20.0)],
            Some("payload-mass"),
        ),
        case(
            "payload-mass",
            Marginal,
            &[("payload-mass", 2.0)],
            Some("payload-mass"),
        ),
        case(
            "thrust-torque",
            Clear,
            &[("thrust-torque", 0.005)],
            Some("thrust-torque"),
        ),
        case(
            "thrust-torque",
            Marginal,
            &[("thrust-torque", 0.0015)],
            Some("thrust-torque"),
        ),
        case(
            "nut-preload",
            Clear,
            &[("nut-preload", 200.0)],
            Some("nut-preload"),
        ),
        case(
            "nut-preload",
            Marginal,
            &[("nut-preload", 600.0)],
            Some("nut-preload"),
        ),
        // the file's coupling (factor 1) shows only as a small shift of the axial–torsional
        // mode when the floor buries the torsional one: that is the marginal size here
        case(
            "coupling-compliance",
            Clear,
            &[("coupling-compliance", 0.5)],
            Some("coupling-compliance"),
        ),
        case(
            "coupling-compliance",
            Marginal,
            &[("coupling-compliance", 1.0)],
            Some("coupling-compliance"),
        ),
        case(
            "bearing-compliance",
            Clear,
            &[("bearing-compliance", 1.0)],
            Some("bearing-compliance"),
        ),
        case(
            "bearing-compliance",
            Marginal,
            &[("bearing-compliance", 3.0)],
            Some("bearing-compliance"),
        ),
        case(
            "guideway-compliance",
            Clear,
            &[("guideway-compliance", 1.0)],
            Some("guideway-compliance"),
        ),
        case(
            "guideway-compliance",
            Marginal,
            &[("guideway-compliance", 3.0)],
            Some("guideway-compliance"),
        ),
        case(
            "nut-lateral-stiffness",
            Clear,
            &[("nut-lateral-stiffness", 1.0)],
            Some("nut-lateral-stiffness"),
        ),
        // a third of the ball-by-ball interface's lateral and tilting stiffness
        case(
            "nut-lateral-stiffness",
            Marginal,
            &[("nut-lateral-stiffness", 0.3)],
            Some("nut-lateral-stiffness"),
        ),
        case(
            "screw-flexibility",
            Clear,
            &[("screw-flexibility", 1.0)],
            Some("screw-flexibility"),
        ),
        // a 15 % soft nut shows in the axial modes only, which the floor leaves at few
        // positions: marginal in these data
        Case {
            ambiguous_ok: true,
            ..case(nut, Marginal, &[(nut, 0.85)], Some(nut))
        },
        case("none", Null, &[], None),
        Case {
            name: "flexible frame behind the thrust bearing".into(),
            size: OutOfVocabulary,
            hidden: vec![("parameter:thrust_bearing.axial_stiffness".into(), 0.35)],
            lacking: None,
            expect: None,
            strength: None,
            ambiguous_ok: false,
            strength_exponent: 1.0,
        },
    ]
}

/// Draw `seed` of `case` on `model` and diagnose it.
pub fn run(
    model: &DriveModel,
    case: &Case,
    seed: u64,
    opts: &TrialOptions,
) -> Result<(Outcome, Diagnosis), DiagnoseError> {
    let mut rng = SplitMix64::new(seed ^ 0xd1b5_4a32_d192_ed03);
    // a decoy must not remove what the hidden change acts on (a thrust-bearing stiffness
    // needs the bearings' compliance)
    let acts_without = |e: Effect| {
        let mut m = model.clone();
        m.effects.disable(e);
        case.hidden
            .iter()
            .all(|(id, _)| super::synth::knob(&m, id).is_ok())
    };
    let pool: Vec<Effect> = DECOY_POOL
        .into_iter()
        .filter(|e| Some(*e) != case.lacking && model.has(*e) && acts_without(*e))
        .collect();
    let mut decoys = Vec::new();
    for _ in 0..opts.decoys.min(pool.len()) {
        let left: Vec<Effect> = pool
            .iter()
            .copied()
            .filter(|e| !decoys.contains(e))
            .collect();
        let k = ((rng.next_f64() * left.len() as f64) as usize).min(left.len() - 1);
        decoys.push(left[k]);
    }
    let mut truth_base = model.clone();
    for e in &decoys {
        truth_base.effects.disable(*e);
    }
    let mut baseline = truth_base.clone();
    if let Some(e) = case.lacking {
        baseline.effects.disable(e);
    }
    let spec = SynthSpec {
        hidden: case.hidden.clone(),
        positions: opts.positions.clone(),
        band_hz: opts.band_hz,
        channels: opts.channels.clone(),
        perturb: opts.perturb,
        freq_noise: opts.freq_noise,
        floor: opts.floor,
        modal_damping: Some(opts.modal_damping),
        seed,
        ..SynthSpec::default()
    };
    let data = if opts.frf {
        let (_, rows) = synthesize_frf(&truth_base, &spec, opts.df_hz, opts.frf_noise)?;
        let levels = vec![None; rows.len()];
        super::measured::from_frf_rows(rows, levels, &IdentifyOptions::default())
            .map_err(|e| DiagnoseError::TimeDomain(format!("identification: {e}")))?
    } else {
        synthesize(&truth_base, &spec)?.1
    };
    let d = diagnose(&baseline, &data, &opts.diagnose)?;
    Ok((judge(case, seed, decoys, &d), d))
}

/// The first step's fit of the candidate `case` expects (None: the case expects none, or it
/// was not fitted).
#[must_use]
pub fn truth_candidate<'a>(case: &Case, d: &'a Diagnosis) -> Option<&'a CandidateScore> {
    case.expect
        .as_ref()
        .and_then(|id| d.candidates.iter().find(|c| c.step == 0 && &c.effect == id))
}

fn judge(case: &Case, seed: u64, decoys: Vec<Effect>, d: &Diagnosis) -> Outcome {
    let first = truth_candidate(case, d);
    let fitted = first.and_then(|c| c.params.values().next().copied());
    let fitted_sigma = first.and_then(|c| c.sigma.values().next().copied());
    let named_right = case
        .expect
        .as_ref()
        .is_some_and(|id| d.verdict == Verdict::Named && &d.effect == id);
    let right = match (case.size, &case.expect) {
        (Size::Null, _) => d.verdict == Verdict::None,
        (Size::OutOfVocabulary, _) => d.verdict == Verdict::Unexplained,
        (_, Some(id)) if case.ambiguous_ok => {
            named_right || (d.verdict == Verdict::Ambiguous && d.ambiguous_with.contains(id))
        }
        (_, Some(_)) => named_right,
        (_, None) => false,
    };
    let strength_ok = named_right
        && match (case.strength, fitted) {
            (Some(t), Some(f)) => ((f / t).powf(case.strength_exponent) - 1.0).abs() <= 0.10,
            (None, _) => true,
            _ => false,
        };
    // whatever the verdict: the stated σ of the true candidate's fit is honest or not also
    // where the data leave it `none` or `ambiguous`
    let covered = match (case.strength, fitted, fitted_sigma) {
        (Some(t), Some(f), Some(sd)) => sd.is_finite() && (f - t).abs() <= 2.0 * sd,
        (None, _, _) => named_right,
        _ => false,
    };
    Outcome {
        case: case.name.clone(),
        size: case.size,
        seed,
        decoys,
        verdict: d.verdict,
        effect: d.effect.clone(),
        ambiguous_with: d.ambiguous_with.clone(),
        fitted,
        fitted_sigma,
        right,
        strength_ok,
        covered,
        data_limited: data_limited(case, d),
    }
}

/// The verdict is what these data hold, not the diagnosis' miss: `ambiguous` between the
/// truth and a rival they cannot tell apart whatever their noise ([`super::separability`]), or
/// `none` where the truth's strength lies inside its detection limits
/// ([`super::detectability`]).
fn data_limited(case: &Case, d: &Diagnosis) -> bool {
    let Some(id) = case.expect.as_ref() else {
        return false;
    };
    match d.verdict {
        Verdict::Ambiguous => d
            .separability
            .as_ref()
            .is_some_and(|sep| sep.data_limited && [&sep.first, &sep.second].contains(&id)),
        Verdict::None => case.strength.is_some_and(|v| {
            d.detection_limits
                .iter()
                .any(|l| &l.candidate == id && l.hides(v))
        }),
        Verdict::Named | Verdict::Unexplained => false,
    }
}

/// The rates per case as a Markdown table: draws, right, strength within ±10 % and the truth
/// within 2 stated σ of the fitted strength (where checked), what the wrong answers were, and
/// how many of them are the data's limit ([`Outcome::data_limited`]).
#[must_use]
pub fn rate_table(cases: &[Case], outcomes: &[Outcome]) -> String {
    let mut s = String::from(
        "| hidden | size | draws | right | strength ±10 % | truth within 2σ | wrong answers | of them, data cannot tell |\n|---|---|---|---|---|---|---|---|\n",
    );
    for c in cases {
        let o: Vec<&Outcome> = outcomes
            .iter()
            .filter(|o| o.case == c.name && o.size == c.size)
            .collect();
        if o.is_empty() {
            continue;
        }
        let n = o.len();
        let right = o.iter().filter(|o| o.right).count();
        let share = |pass: fn(&Outcome) -> bool| {
            if c.strength.is_some() {
                let k = o.iter().filter(|o| pass(o)).count();
                format!("{:.0} %", 100.0 * k as f64 / n as f64)
            } else {
                "–".into()
            }
        };
        let strength = share(|o| o.strength_ok);
        let covered = share(|o| o.covered);
        let mut wrong: std::collections::BTreeMap<String, usize> = Default::default();
        for x in o.iter().filter(|o| !o.right) {
            let what = match x.verdict {
                Verdict::Ambiguous => format!("ambiguous {}", x.ambiguous_with.join("/")),
                Verdict::Named => format!("named {}", x.effect),
                Verdict::None => "none".into(),
                Verdict::Unexplained => "unexplained".into(),
            };
            *wrong.entry(what).or_default() += 1;
        }
        let wrong: Vec<String> = wrong.iter().map(|(k, v)| format!("{k} ×{v}")).collect();
        let limited = o.iter().filter(|o| !o.right && o.data_limited).count();
        let _ = writeln!(
            s,
            "| {} | {} | {n} | {:.0} % | {strength} | {covered} | {} | {} |",
            c.name,
            c.size.label(),
            100.0 * right as f64 / n as f64,
            wrong.join(", "),
            if right == n {
                String::new()
            } else {
                format!("{limited} of {}", n - right)
            }
        );
    }
    s
}
