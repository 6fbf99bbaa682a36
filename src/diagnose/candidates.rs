//! The candidate explanations: every effect of the vocabulary that the baseline lacks (the
//! element library is the library of effects), and the recalibration of each existing
//! parameter alone (`parameter:<name>`). Each candidate knows its parameters, their bounds,
//! and how to write them into a model.

use crate::model::{
    DriveModel, Effect, MassProperties, PayloadSpec, PreloadSpec, ThrustTorqueSpec,
};
use serde::Serialize;

/// How a parameter is searched.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum Scale {
    /// A positive factor or value, searched in its logarithm.
    Log,
    /// A value searched on a linear scale (may be zero or negative).
    Linear,
}

/// One fitted parameter.
#[derive(Debug, Clone, Serialize)]
pub struct Param {
    /// Name as written in the report (with unit).
    pub name: String,
    /// Lower bound.
    pub lo: f64,
    /// Upper bound.
    pub hi: f64,
    /// The range a fitted value must lie in to count as an explanation (a recalibration by a
    /// factor no datasheet tolerance allows is a stand-in for a missing effect).
    pub plausible: (f64, f64),
    /// Search scale.
    pub scale: Scale,
}

/// What a candidate changes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Knob {
    /// Scale one existing parameter by a factor.
    Recalibrate(Parameter),
    /// Switch an effect on, with its own parameter.
    AddEffect(Effect),
}

/// The existing parameters a recalibration may scale.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Parameter {
    /// `nut.ball_stiffness`.
    NutStiffness,
    /// `thrust_bearing.axial_stiffness`.
    ThrustBearingAxial,
    /// `thrust_bearing.radial_stiffness` and `tilting_stiffness`.
    ThrustBearingRadial,
    /// `radial_bearing.radial_stiffness`.
    RadialBearing,
    /// `coupling.torsional_stiffness`.
    Coupling,
    /// `guideway.lateral_stiffness`.
    GuidewayLateral,
    /// `guideway.vertical_stiffness`.
    GuidewayVertical,
    /// `table.mass` (mass and inertia together).
    TableMass,
    /// `motor.inertia`.
    MotorInertia,
    /// `screw.young_modulus`.
    ScrewModulus,
}

impl Parameter {
    /// The factor range a recalibration of this parameter may plausibly need: ±30 % for
    /// the stiffnesses of bearings, nut, coupling and guideways (catalogue values and
    /// mounting), ±10 % for the table's mass (weighed or from CAD), −15/+18 % for the motor
    /// inertia (catalogue, plus hubs), ±5 % for the screw's modulus (steel).
    #[must_use]
    pub fn plausible(self) -> (f64, f64) {
        match self {
            Parameter::TableMass => (1.0 / 1.1, 1.1),
            Parameter::MotorInertia => (0.85, 1.0 / 0.85),
            Parameter::ScrewModulus => (0.95, 1.05),
            _ => (1.0 / 1.3, 1.3),
        }
    }
    /// Every parameter.
    pub const ALL: [Parameter; 10] = [
        Parameter::NutStiffness,
        Parameter::ThrustBearingAxial,
        Parameter::ThrustBearingRadial,
        Parameter::RadialBearing,
        Parameter::Coupling,
        Parameter::GuidewayLateral,
        Parameter::GuidewayVertical,
        Parameter::TableMass,
        Parameter::MotorInertia,
        Parameter::ScrewModulus,
    ];
    /// The model-file name.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Parameter::NutStiffness => "nut.ball_stiffness",
            Parameter::ThrustBearingAxial => "thrust_bearing.axial_stiffness",
            Parameter::ThrustBearingRadial => "thrust_bearing.radial_stiffness",
            Parameter::RadialBearing => "radial_bearing.radial_stiffness",
            Parameter::Coupling => "coupling.torsional_stiffness",
            Parameter::GuidewayLateral => "guideway.lateral_stiffness",
            Parameter::GuidewayVertical => "guideway.vertical_stiffness",
            Parameter::TableMass => "table.mass",
            Parameter::MotorInertia => "motor.inertia",
            Parameter::ScrewModulus => "screw.young_modulus",
        }
    }
    /// Does the parameter act in `model` (its effect is on)?
    #[must_use]
    pub fn acts_in(self, model: &DriveModel) -> bool {
        match self {
            Parameter::ThrustBearingAxial
            | Parameter::ThrustBearingRadial
            | Parameter::RadialBearing => model.has(Effect::BearingCompliance),
            Parameter::Coupling => model.has(Effect::CouplingCompliance),
            Parameter::GuidewayLateral | Parameter::GuidewayVertical => {
                model.has(Effect::GuidewayCompliance)
            }
            Parameter::ScrewModulus => model.has(Effect::ScrewFlexibility),
            _ => true,
        }
    }
    fn scale(self, m: &mut DriveModel, f: f64) {
        match self {
            Parameter::NutStiffness => m.nut.ball_stiffness *= f,
            Parameter::ThrustBearingAxial => m.thrust_bearing.axial_stiffness *= f,
            Parameter::ThrustBearingRadial => {
                m.thrust_bearing.radial_stiffness *= f;
                m.thrust_bearing.tilting_stiffness *= f;
            }
            Parameter::RadialBearing => m.radial_bearing.radial_stiffness *= f,
            Parameter::Coupling => m.coupling.torsional_stiffness *= f,
            Parameter::GuidewayLateral => m.guideway.lateral_stiffness *= f,
            Parameter::GuidewayVertical => m.guideway.vertical_stiffness *= f,
            Parameter::TableMass => {
                m.table.mass.mass *= f;
                m.table.mass.inertia *= f;
            }
            Parameter::MotorInertia => m.motor.inertia *= f,
            Parameter::ScrewModulus => m.screw.young_modulus *= f,
        }
    }
}

/// One candidate explanation.
#[derive(Debug, Clone, Serialize)]
pub struct Candidate {
    /// `effect-id` or `parameter:<name>`.
    pub id: String,
    /// What it changes.
    pub knob: Knob,
    /// Its parameters (one for every candidate here).
    pub params: Vec<Param>,
}

/// Effects a linear model cannot show (level-dependent: they need a time-domain check with
/// data at two or more excitation levels).
pub const NONLINEAR: [Effect; 2] = [Effect::CoulombFriction, Effect::Backlash];

/// The reference preload used when the model has no preload data [N].
const DEFAULT_REFERENCE_PRELOAD: f64 = 1000.0;

/// Every candidate for `baseline`: the effects it lacks (except the nonlinear ones) and a
/// recalibration of each parameter that acts in it.
#[must_use]
pub fn candidates(baseline: &DriveModel) -> Vec<Candidate> {
    let mut out = Vec::new();
    let factor = |name: &str| Param {
        name: format!("{name} factor"),
        lo: 0.25,
        hi: 4.0,
        plausible: (0.25, 4.0),
        scale: Scale::Log,
    };
    for e in Effect::ALL {
        if baseline.has(e) || NONLINEAR.contains(&e) {
            continue;
        }
        let p = match e {
            Effect::PayloadMass => {
                let (lo, hi) = (
                    0.01 * baseline.table.mass.mass,
                    10.0 * baseline.table.mass.mass,
                );
                Param {
                    name: "payload mass [kg]".into(),
                    lo,
                    hi,
                    plausible: (lo, hi),
                    scale: Scale::Log,
                }
            }
            Effect::NutPreload => {
                let (lo, hi) = (
                    0.02 * reference_preload(baseline),
                    8.0 * reference_preload(baseline),
                );
                Param {
                    name: "preload per nut [N]".into(),
                    lo,
                    hi,
                    plausible: (lo, hi),
                    scale: Scale::Log,
                }
            }
            Effect::ThrustTorque => Param {
                name: "thrust-torque coefficient [m]".into(),
                lo: -0.02,
                hi: 0.02,
                plausible: (-0.02, 0.02),
                scale: Scale::Linear,
            },
            Effect::CouplingCompliance => factor("coupling stiffness"),
            Effect::BearingCompliance => factor("bearing stiffness"),
            Effect::GuidewayCompliance => factor("guideway stiffness"),
            // the strength λ of the lateral and tilting action (1: the full ball-by-ball
            // interface; 0: the baseline without it)
            Effect::NutLateralStiffness => Param {
                name: "nut lateral strength λ".into(),
                lo: 0.01,
                hi: 4.0,
                plausible: (0.01, 4.0),
                scale: Scale::Log,
            },
            Effect::ScrewFlexibility => factor("screw Young's modulus"),
            Effect::CoulombFriction | Effect::Backlash => continue,
        };
        out.push(Candidate {
            id: e.id().to_string(),
            knob: Knob::AddEffect(e),
            params: vec![p],
        });
    }
    for p in Parameter::ALL {
        if p.acts_in(baseline) {
            out.push(Candidate {
                id: format!("parameter:{}", p.name()),
                knob: Knob::Recalibrate(p),
                params: vec![Param {
                    plausible: p.plausible(),
                    ..factor(p.name())
                }],
            });
        }
    }
    out
}

/// Where a candidate's parameter leaves the baseline as it is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Neutral {
    /// At this value: 1 for a recalibration factor, 0 for the thrust-torque coefficient, the
    /// reference preload (where the Hertzian double nut has the linear interface's axial and
    /// torsional stiffness).
    At(f64),
    /// Below the range: the baseline is the limit 0 (a payload of 0 kg, a lateral strength
    /// of 0).
    BelowRange,
    /// Above the range: the baseline is the limit ∞ (a compliance the baseline lacks: a rigid
    /// coupling, bearing, guideway or screw is a stiffness factor → ∞).
    AboveRange,
}

/// Where candidate `c` leaves `baseline` as it is ([`Neutral`]).
#[must_use]
pub fn neutral(baseline: &DriveModel, c: &Candidate) -> Neutral {
    match c.knob {
        Knob::Recalibrate(_) => Neutral::At(1.0),
        Knob::AddEffect(e) => match e {
            Effect::ThrustTorque => Neutral::At(0.0),
            Effect::NutPreload => Neutral::At(reference_preload(baseline)),
            Effect::CouplingCompliance
            | Effect::BearingCompliance
            | Effect::GuidewayCompliance
            | Effect::ScrewFlexibility => Neutral::AboveRange,
            Effect::PayloadMass
            | Effect::NutLateralStiffness
            | Effect::CoulombFriction
            | Effect::Backlash => Neutral::BelowRange,
        },
    }
}

fn reference_preload(m: &DriveModel) -> f64 {
    m.preload
        .as_ref()
        .map_or(DEFAULT_REFERENCE_PRELOAD, |p| p.reference_preload)
}

/// `baseline` with candidate `c`'s parameters `values` written in.
#[must_use]
pub fn apply(baseline: &DriveModel, c: &Candidate, values: &[f64]) -> DriveModel {
    let mut m = baseline.clone();
    let v = values.first().copied().unwrap_or(1.0);
    match c.knob {
        Knob::Recalibrate(p) => p.scale(&mut m, v),
        Knob::AddEffect(e) => {
            m.effects.enable(e);
            match e {
                Effect::PayloadMass => {
                    // the file's payload shape scaled to the fitted mass; without one, a body
                    // distributed like the table itself
                    let shape: MassProperties = m.payload.as_ref().map_or(m.table.mass, |p| p.mass);
                    let s = if shape.mass > 0.0 {
                        v / shape.mass
                    } else {
                        0.0
                    };
                    m.payload = Some(PayloadSpec {
                        mass: MassProperties {
                            mass: v,
                            com: shape.com,
                            inertia: shape.inertia * s,
                        },
                    });
                }
                Effect::NutPreload => {
                    let (fr, fref) = m
                        .preload
                        .as_ref()
                        .map_or((0.0, DEFAULT_REFERENCE_PRELOAD), |p| {
                            (p.residual_preload, p.reference_preload)
                        });
                    m.preload = Some(PreloadSpec {
                        preload: v,
                        residual_preload: fr,
                        reference_preload: fref,
                    });
                }
                Effect::ThrustTorque => {
                    m.thrust_torque = Some(ThrustTorqueSpec { coefficient: v });
                }
                Effect::CouplingCompliance => m.coupling.torsional_stiffness *= v,
                Effect::BearingCompliance => {
                    m.thrust_bearing.axial_stiffness *= v;
                    m.thrust_bearing.radial_stiffness *= v;
                    m.thrust_bearing.tilting_stiffness *= v;
                    m.radial_bearing.radial_stiffness *= v;
                }
                Effect::GuidewayCompliance => {
                    m.guideway.lateral_stiffness *= v;
                    m.guideway.vertical_stiffness *= v;
                }
                Effect::NutLateralStiffness => m.nut.lateral_strength = v,
                Effect::ScrewFlexibility => m.screw.young_modulus *= v,
                Effect::CoulombFriction | Effect::Backlash => {}
            }
        }
    }
    m
}
