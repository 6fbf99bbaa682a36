//! The effect vocabulary: stable identifiers used
//! in model files, the CLI and diagnose output.

use serde::{Deserialize, Serialize};
use std::collections::BTreeSet;
use std::fmt;
use std::str::FromStr;

/// One physical effect the model can switch on or off.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Effect {
    /// Distributed axial/torsional/lateral flexibility of the screw (off: rigid screw).
    ScrewFlexibility,
    /// Radial and tilting restraint of the screw by the nut and the cross-coupling terms of the
    /// ball-by-ball interface (off: the balls act along the axis only), at the strength
    /// `nut.lateral_strength` (1: the full interface; [`crate::model::NutSpec::lateral_strength`]).
    NutLateralStiffness,
    /// Torque at the nut proportional to the thrust it transmits (paper 001).
    ThrustTorque,
    /// Preload-dependent (Hertzian) stiffness of the double nut (paper 001).
    NutPreload,
    /// Finite stiffness of the thrust and radial bearings (off: rigid supports).
    BearingCompliance,
    /// Finite torsional stiffness of the motor coupling (off: rigid coupling).
    CouplingCompliance,
    /// Lateral, vertical and rocking stiffness of the guide carriages (off: ideal prismatic guide).
    GuidewayCompliance,
    /// Mass and inertia added to the table.
    PayloadMass,
    /// Coulomb + viscous friction in guideways and bearings (time domain).
    CoulombFriction,
    /// Lost motion in the nut (time domain).
    Backlash,
}

impl Effect {
    /// Every effect, in the order of the vocabulary table.
    pub const ALL: [Effect; 10] = [
        Effect::ScrewFlexibility,
        Effect::NutLateralStiffness,
        Effect::ThrustTorque,
        Effect::NutPreload,
        Effect::BearingCompliance,
        Effect::CouplingCompliance,
        Effect::GuidewayCompliance,
        Effect::PayloadMass,
        Effect::CoulombFriction,
        Effect::Backlash,
    ];

    /// The stable identifier, e.g. `"screw-flexibility"`.
    #[must_use]
    pub fn id(self) -> &'static str {
        match self {
            Effect::ScrewFlexibility => "screw-flexibility",
            Effect::NutLateralStiffness => "nut-lateral-stiffness",
            Effect::ThrustTorque => "thrust-torque",
            Effect::NutPreload => "nut-preload",
            Effect::BearingCompliance => "bearing-compliance",
            Effect::CouplingCompliance => "coupling-compliance",
            Effect::GuidewayCompliance => "guideway-compliance",
            Effect::PayloadMass => "payload-mass",
            Effect::CoulombFriction => "coulomb-friction",
            Effect::Backlash => "backlash",
        }
    }

    /// All identifiers, comma separated (for error messages).
    #[must_use]
    pub fn all_ids() -> String {
        Effect::ALL.map(Effect::id).join(", ")
    }
}

impl fmt::Display for Effect {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.id())
    }
}

/// An effect identifier that is not in the vocabulary.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown effect id `{0}`; expected one of: {ids}", ids = Effect::all_ids())]
pub struct UnknownEffect(pub String);

impl FromStr for Effect {
    type Err = UnknownEffect;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Effect::ALL
            .into_iter()
            .find(|e| e.id() == s.trim())
            .ok_or_else(|| UnknownEffect(s.trim().to_string()))
    }
}

/// The set of effects switched on in a model.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct EffectSet(pub BTreeSet<Effect>);

impl EffectSet {
    /// Is `e` switched on?
    #[must_use]
    pub fn has(&self, e: Effect) -> bool {
        self.0.contains(&e)
    }
    /// Switch `e` on.
    pub fn enable(&mut self, e: Effect) {
        self.0.insert(e);
    }
    /// Switch `e` off.
    pub fn disable(&mut self, e: Effect) {
        self.0.remove(&e);
    }
    /// Parse a whitespace- or comma-separated list of ids.
    pub fn parse_list(s: &str) -> Result<Self, UnknownEffect> {
        let mut set = EffectSet::default();
        for tok in s.split(|c: char| c == ',' || c.is_whitespace()) {
            if !tok.is_empty() {
                set.enable(tok.parse()?);
            }
        }
        Ok(set)
    }
    /// The ids, space separated.
    #[must_use]
    pub fn to_list(&self) -> String {
        self.0.iter().map(|e| e.id()).collect::<Vec<_>>().join(" ")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_round_trip() {
        for e in Effect::ALL {
            assert_eq!(e.id().parse::<Effect>().unwrap(), e);
            assert_eq!(
                serde_json::to_string(&e).unwrap(),
                format!("\"{}\"", e.id())
            );
        }
        assert!("screw-flex".parse::<Effect>().is_err());
        let s = EffectSet::parse_list("backlash, payload-mass  screw-flexibility").unwrap();
        assert!(s.has(Effect::Backlash) && s.has(Effect::PayloadMass));
        assert_eq!(s.0.len(), 3);
    }
}
