//! `DriveModel`: the whole feed drive as plain, validated data (SI units, serde).
//!
//! A model comes from a URDF file with a `<feed_drive>` extension ([`crate::urdf`]) or is built in
//! code; [`DriveModel::validate`] checks every value. The time-domain plugin, the linear analysis
//! and `diagnose` all read this one object ("one element, two consumers").
//!
//! Frames: screw axis = x, x = 0 at the thrust bearing (motor side), z up. The table position
//! `x_t` is the nut centre's distance from the thrust bearing.

mod effects;
pub mod samples;
mod servo;
mod validate;

pub use effects::{Effect, EffectSet, UnknownEffect};
pub use servo::{PositionFeedback, ServoSpec};
pub(crate) use validate::Range;
pub use validate::{ModelError, ModelWarning, MAX_DAMPING_TIME_S, MAX_MAGNITUDE};

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// Mass properties of a rigid body: mass \[kg\], centre of mass in the body frame \[m\], inertia
/// about the centre of mass in the body frame [kg·m²].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MassProperties {
    /// Mass \[kg\].
    pub mass: f64,
    /// Centre of mass in the body frame \[m\].
    pub com: Vector3<f64>,
    /// Inertia tensor about the centre of mass, body axes [kg·m²].
    pub inertia: Matrix3<f64>,
}

impl MassProperties {
    /// Combine two bodies given in the same frame (parallel-axis theorem).
    #[must_use]
    pub fn combine(&self, other: &MassProperties) -> MassProperties {
        let m = self.mass + other.mass;
        if m <= 0.0 {
            return *self;
        }
        let com = (self.com * self.mass + other.com * other.mass) / m;
        let shift = |p: &MassProperties| {
            let d = p.com - com;
            p.inertia + (Matrix3::identity() * d.dot(&d) - d * d.transpose()) * p.mass
        };
        MassProperties {
            mass: m,
            com,
            inertia: shift(self) + shift(other),
        }
    }

    /// Express in a frame whose pose relative to the current one is (`rotation`, `translation`):
    /// a point p in the current frame is `rotation * p + translation` in the new one.
    #[must_use]
    pub fn transformed(&self, rotation: &Matrix3<f64>, translation: &Vector3<f64>) -> Self {
        MassProperties {
            mass: self.mass,
            com: rotation * self.com + translation,
            inertia: rotation * self.inertia * rotation.transpose(),
        }
    }
}

/// Screw geometry, material, mesh and reduction settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScrewSpec {
    /// Length between the thrust bearing (x = 0) and the radial bearing \[m\].
    pub length: f64,
    /// Nominal (ball-circle) diameter \[m\].
    pub nominal_diameter: f64,
    /// Root diameter, used for the stiffness of the section \[m\].
    pub root_diameter: f64,
    /// Lead: nut travel per screw revolution [m/rev].
    pub lead: f64,
    /// Young's modulus \[Pa\].
    pub young_modulus: f64,
    /// Poisson's ratio [-].
    pub poisson_ratio: f64,
    /// Density [kg/m³].
    pub density: f64,
    /// Number of Timoshenko elements between the bearings.
    pub elements: usize,
    /// Number of fixed-interface modes kept in the reduced screw.
    pub modes: usize,
    /// Stiffness-proportional (Rayleigh β) structural damping of the screw \[s\].
    pub structural_damping_s: f64,
}

impl ScrewSpec {
    /// `p = lead / 2π` [m/rad]: converts screw rotation to nut travel.
    #[must_use]
    pub fn lead_per_rad(&self) -> f64 {
        self.lead / (2.0 * std::f64::consts::PI)
    }
}

/// The motor rotor (with encoder): rotation about the screw axis only.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MotorSpec {
    /// URDF link of the rotor.
    pub link: String,
    /// URDF joint of the rotor (revolute about x).
    pub joint: String,
    /// Polar inertia about the screw axis, rotor + encoder + hub [kg·m²].
    pub inertia: f64,
    /// Viscous damping of the rotor to the frame [N·m·s/rad].
    pub damping: f64,
}

/// The moving table (table + nut + carriages + payload, merged into one rigid body).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TableSpec {
    /// URDF link of the table.
    pub link: String,
    /// URDF joint of the table (prismatic along x).
    pub joint: String,
    /// Mass properties of the merged body in the table frame, whose origin is the nut centre on
    /// the screw axis.
    pub mass: MassProperties,
    /// Travel of the nut centre \[m\]: `(min, max)` measured from the thrust bearing.
    pub travel: (f64, f64),
}

/// A payload rigidly fixed to the table (effect `payload-mass`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PayloadSpec {
    /// Mass properties in the table frame.
    pub mass: MassProperties,
}

/// Thrust bearing at x = 0: axial, radial and tilting stiffness (paper 000, Table 1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ThrustBearingSpec {
    /// Axial position \[m\] (0 by convention).
    pub position: f64,
    /// Axial stiffness [N/m].
    pub axial_stiffness: f64,
    /// Radial stiffness, each lateral direction [N/m].
    pub radial_stiffness: f64,
    /// Tilting stiffness, about each lateral axis [N·m/rad].
    pub tilting_stiffness: f64,
    /// Axial damping [N·s/m].
    pub axial_damping: f64,
    /// Radial damping [N·s/m].
    pub radial_damping: f64,
    /// Tilting damping [N·m·s/rad].
    pub tilting_damping: f64,
}

/// Radial (floating) bearing at the far end: radial stiffness only.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RadialBearingSpec {
    /// Axial position \[m\] (the screw length by convention).
    pub position: f64,
    /// Radial stiffness, each lateral direction [N/m].
    pub radial_stiffness: f64,
    /// Radial damping [N·s/m].
    pub radial_damping: f64,
}

/// Torsional coupling between motor rotor and screw (at x = 0).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CouplingSpec {
    /// Torsional stiffness [N·m/rad].
    pub torsional_stiffness: f64,
    /// Torsional damping [N·m·s/rad].
    pub torsional_damping: f64,
}

/// One group of balls on a helix: `count` contact points evenly spaced in screw angle from
/// `phi_start` to `phi_end` (inclusive), each at axial offset `phi/2π · lead` from the nut centre.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BallSetSpec {
    /// Number of contact points.
    pub count: usize,
    /// Angular position of the first point \[rad\].
    pub phi_start: f64,
    /// Angular position of the last point \[rad\].
    pub phi_end: f64,
    /// Loaded flank: +1 or −1 (the two nuts of a preloaded double nut load opposite flanks).
    pub flank: i8,
    /// Extra axial offset of the set from the nut centre \[m\] (e.g. second nut of a double nut).
    pub axial_offset: f64,
}

/// The screw–nut interface: ball-by-ball contact springs (paper 000 §3.3; Okwudire & Altintas 2009).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NutSpec {
    /// URDF link of the nut (fixed to the table).
    pub link: String,
    /// Stiffness of one contact point along its contact normal [N/m].
    pub ball_stiffness: f64,
    /// Damping of one contact point along its contact normal [N·s/m].
    pub ball_damping: f64,
    /// Contact angle β between the contact normal and the radial direction, in the plane normal
    /// to the helix \[rad\].
    pub contact_angle: f64,
    /// Helix (lead) angle α at the ball circle, tan α = lead / (2π·R) \[rad\].
    pub helix_angle: f64,
    /// Ball-circle (nominal) radius R \[m\].
    pub ball_circle_radius: f64,
    /// Ball radius \[m\] (geometry; Hertz contact).
    pub ball_radius: f64,
    /// Nut length \[m\] (geometry).
    pub length: f64,
    /// The contact points.
    pub ball_sets: Vec<BallSetSpec>,
    /// Strength `λ ≥ 0` of the interface's lateral and tilting action when
    /// `nut-lateral-stiffness` is on ([`crate::elements::nut_interface`]): each ball's
    /// deflection is its axial–torsional part plus `√λ` times its lateral and tilting part, so
    /// the lateral and tilting stiffnesses scale with `λ` and the axial–torsional ones stay. 1
    /// (the default) is the full ball-by-ball interface of paper 000 §3.3; 0 is the interface
    /// with the effect off.
    #[serde(default = "one")]
    pub lateral_strength: f64,
}

fn one() -> f64 {
    1.0
}

/// Preload of a double nut (effect `nut-preload`, paper 001): Hertzian contacts, stiffness
/// growing with preload (see [`crate::elements::preload`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PreloadSpec {
    /// Nominal axial preload of each nut half `F_p` \[N\] (nut A and nut B each carry it at
    /// rest), ≥ 0.
    pub preload: f64,
    /// Residual preload `F_r` \[N\], ≥ 0: what machining and assembly leave in the nut at zero
    /// nominal preload (paper 001, "Vibration tests"); each nut carries `F_p + F_r` at rest.
    pub residual_preload: f64,
    /// Reference preload `F_ref` \[N\], > 0: the preload at which the contacts have the stiffness
    /// `nut.ball_stiffness` (calibrates the Hertz constant; at `F_p + F_r = F_ref` the
    /// double nut is as stiff as the linear interface).
    pub reference_preload: f64,
}

/// Thrust-induced torque at the nut (effect `thrust-torque`, paper 001): `T = c·F`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ThrustTorqueSpec {
    /// Torque per unit transmitted thrust [N·m/N = m].
    pub coefficient: f64,
}

/// One guide carriage: where it sits on the table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CarriageSpec {
    /// URDF link of the carriage.
    pub link: String,
    /// Position of the carriage's contact centre in the table frame \[m\].
    pub position: Vector3<f64>,
}

/// Linear guideway (paper 000 §3.2, Eq. 1): each carriage is a lateral (y) and vertical (z)
/// spring; their layout gives the table's rocking stiffness.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GuidewaySpec {
    /// Total lateral (y) stiffness of all carriages together [N/m].
    pub lateral_stiffness: f64,
    /// Total vertical (z) stiffness of all carriages together [N/m].
    pub vertical_stiffness: f64,
    /// Total lateral damping [N·s/m].
    pub lateral_damping: f64,
    /// Total vertical damping [N·s/m].
    pub vertical_damping: f64,
    /// Viscous damping of the table along the guide (x) [N·s/m].
    pub axial_damping: f64,
    /// The carriages (the totals are shared equally).
    pub carriages: Vec<CarriageSpec>,
}

/// Coulomb + viscous friction with stick (effect `coulomb-friction`, papers 002 and 004): the
/// guideway on the table's x motion, the bearings on the screw's rotation at the thrust bearing
/// (elasto-plastic bristle law, see [`crate::elements::friction`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FrictionSpec {
    /// Coulomb friction force of the guideway along x \[N\], ≥ 0.
    pub guideway_coulomb: f64,
    /// Coulomb friction torque of the bearings [N·m], ≥ 0.
    pub bearing_coulomb: f64,
    /// Viscous friction of the guideway along x [N·s/m], ≥ 0 (paper 004 Eq. 9, `u_v`), in
    /// addition to `guideway.axial_damping`.
    pub guideway_viscous: f64,
    /// Viscous friction of the bearings [N·m·s/rad], ≥ 0.
    pub bearing_viscous: f64,
    /// Presliding displacement of the guideway \[m\], > 0: table displacement from stick at
    /// which the friction force reaches the Coulomb value (bristle stiffness
    /// `guideway_coulomb / guideway_presliding`).
    pub guideway_presliding: f64,
    /// Presliding rotation of the bearings \[rad\], > 0.
    pub bearing_presliding: f64,
    /// Bristle damping of the guideway in stick [N·s/m], ≥ 0.
    pub guideway_bristle_damping: f64,
    /// Bristle damping of the bearings in stick [N·m·s/rad], ≥ 0.
    pub bearing_bristle_damping: f64,
}

impl FrictionSpec {
    /// Presliding displacement of the guideway used when a file does not give one \[m\]:
    /// 1 µm, assumed (the presliding range of rolling guides is of the order of micrometres).
    pub const DEFAULT_GUIDEWAY_PRESLIDING: f64 = 1e-6;
    /// Presliding rotation of the bearings used when a file does not give one \[rad\]: 1e-4 rad,
    /// assumed (about 1.5 µm at the ~15 mm pitch radius of the screw's support bearings).
    pub const DEFAULT_BEARING_PRESLIDING: f64 = 1e-4;
}

/// Lost motion in the nut (effect `backlash`, paper 002): a dead band on the nut's axial
/// deflection (see [`crate::elements::backlash`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BacklashSpec {
    /// Total axial dead band `w` \[m\], ≥ 0: no force for axial deflections inside `±w/2`.
    pub width: f64,
}

/// The whole drive.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DriveModel {
    /// Name (the URDF robot name).
    pub name: String,
    /// URDF link of the frame (fixed to the world).
    pub base_link: String,
    /// URDF link of the screw.
    pub screw_link: String,
    /// URDF joint of the screw (revolute about x).
    pub screw_joint: String,
    /// Screw.
    pub screw: ScrewSpec,
    /// Motor rotor.
    pub motor: MotorSpec,
    /// Table (with nut and carriages).
    pub table: TableSpec,
    /// Thrust bearing.
    pub thrust_bearing: ThrustBearingSpec,
    /// Radial bearing.
    pub radial_bearing: RadialBearingSpec,
    /// Coupling.
    pub coupling: CouplingSpec,
    /// Screw–nut interface.
    pub nut: NutSpec,
    /// Guideway carriages.
    pub guideway: GuidewaySpec,
    /// Double-nut preload (used when `nut-preload` is on).
    pub preload: Option<PreloadSpec>,
    /// Thrust-induced torque (used when `thrust-torque` is on).
    pub thrust_torque: Option<ThrustTorqueSpec>,
    /// Payload (used when `payload-mass` is on).
    pub payload: Option<PayloadSpec>,
    /// Friction (used when `coulomb-friction` is on).
    pub friction: Option<FrictionSpec>,
    /// Backlash (used when `backlash` is on).
    pub backlash: Option<BacklashSpec>,
    /// The servo (position/velocity/current loops) of the time-domain path, if the file has
    /// one; the linear analysis ignores it (open loop).
    pub servo: Option<ServoSpec>,
    /// Effects switched on.
    pub effects: EffectSet,
}

impl DriveModel {
    /// Is effect `e` switched on?
    #[must_use]
    pub fn has(&self, e: Effect) -> bool {
        self.effects.has(e)
    }

    /// Mass properties of the moving table, including the payload if `payload-mass` is on.
    #[must_use]
    pub fn table_mass(&self) -> MassProperties {
        match (&self.payload, self.has(Effect::PayloadMass)) {
            (Some(p), true) => self.table.mass.combine(&p.mass),
            _ => self.table.mass,
        }
    }

    /// Check a table position against the travel.
    pub fn check_position(&self, x_t: f64) -> Result<(), ModelError> {
        let (lo, hi) = self.table.travel;
        if !x_t.is_finite() || x_t < lo - 1e-12 || x_t > hi + 1e-12 {
            return Err(ModelError::PositionOutsideTravel {
                position_m: x_t,
                min_m: lo,
                max_m: hi,
            });
        }
        Ok(())
    }
}
