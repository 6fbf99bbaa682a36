//! The `<feed_drive>` extension element: flexible screw, bearings, coupling, nut interface,
//! guideway, optional effect elements and the effect switches. Units are in attribute names.
//!
//! Schema (all attributes required unless marked optional):
//!
//! ```text
//! <feed_drive version="1" base_link="…">
//!   <screw link joint length_m nominal_diameter_m root_diameter_m lead_m young_modulus_pa
//!          poisson_ratio density_kg_per_m3 elements modes structural_damping_s/>
//!   <motor link joint damping_nms_per_rad/>
//!   <table link joint/>
//!   <thrust_bearing position_m axial_n_per_m radial_n_per_m tilting_nm_per_rad
//!                   axial_damping_ns_per_m radial_damping_ns_per_m tilting_damping_nms_per_rad/>
//!   <radial_bearing position_m radial_n_per_m radial_damping_ns_per_m/>
//!   <coupling torsional_nm_per_rad damping_nms_per_rad/>
//!   <nut link ball_stiffness_n_per_m ball_damping_ns_per_m contact_angle_deg helix_angle_deg
//!        ball_circle_radius_m ball_radius_m length_m [lateral_strength]>
//!     <ball_set count phi_start_deg phi_end_deg flank axial_offset_m/>   (one or more)
//!   </nut>
//!   <guideway lateral_n_per_m vertical_n_per_m lateral_damping_ns_per_m
//!             vertical_damping_ns_per_m axial_damping_ns_per_m>
//!     <carriage link/>                                                   (two or more)
//!   </guideway>
//!   <preload preload_n [residual_preload_n reference_preload_n]/>   (optional: nut-preload)
//!   <thrust_torque coefficient_m/>                         (optional: thrust-torque)
//!   <payload mass_kg com_x_m com_y_m com_z_m ixx_kgm2 iyy_kgm2 izz_kgm2/>  (optional: payload-mass)
//!   <friction guideway_coulomb_n bearing_coulomb_nm
//!             [guideway_viscous_ns_per_m bearing_viscous_nms_per_rad
//!              guideway_presliding_m bearing_presliding_rad
//!              guideway_bristle_damping_ns_per_m bearing_bristle_damping_nms_per_rad]/>
//!                                                          (optional: coulomb-friction)
//!   <backlash width_m/>                                    (optional: backlash)
//!   <servo position_gain_per_s velocity_gain_nms_per_rad velocity_integral_time_s
//!          current_bandwidth_hz torque_limit_nm sample_time_s velocity_feedforward
//!          position_feedback/>                             (optional: the servo)
//!   <effects enabled="id id …"/>
//! </feed_drive>
//! ```
//!
//! Attributes in brackets are optional, with these defaults: `lateral_strength` 1 (the full
//! ball-by-ball interface when `nut-lateral-stiffness` is on; [`crate::model::NutSpec`]);
//! `residual_preload_n` 0;
//! `reference_preload_n` = `preload_n + residual_preload_n` (then it must be > 0); viscous and
//! bristle damping 0; `guideway_presliding_m` 1e-6 and `bearing_presliding_rad` 1e-4
//! ([`FrictionSpec::DEFAULT_GUIDEWAY_PRESLIDING`], [`FrictionSpec::DEFAULT_BEARING_PRESLIDING`]).
//!
//! `<servo>` ([`ServoSpec`]) has no defaults: `velocity_integral_time_s` is a time > 0 or
//! `none` (a proportional velocity loop), `velocity_feedforward` is in [0, 1], and
//! `position_feedback` is `motor-encoder` (semi-closed loop) or `linear-scale` (closed loop).
//! The servo is for the time domain only; the linear analysis is open-loop.

use super::error::{Location, UrdfError};
use super::schema;
use super::xml::El;
use crate::model::{
    BacklashSpec, BallSetSpec, CouplingSpec, Effect, EffectSet, FrictionSpec, MassProperties,
    PayloadSpec, PositionFeedback, PreloadSpec, RadialBearingSpec, Range, ScrewSpec, ServoSpec,
    ThrustBearingSpec, ThrustTorqueSpec,
};
use nalgebra::{Matrix3, Vector3};

/// A link or joint name in the extension, with where it is written.
#[derive(Debug, Clone)]
pub(crate) struct NameRef {
    /// The name.
    pub name: String,
    /// The element and attribute holding it, e.g. `<nut link>`.
    pub by: String,
    /// Where that element is.
    pub at: Location,
}

/// The parts of the extension that do not need the kinematic tree.
pub(crate) struct Extension {
    pub base_link: NameRef,
    pub screw_link: NameRef,
    pub screw_joint: NameRef,
    pub screw: ScrewSpec,
    pub motor_link: NameRef,
    pub motor_joint: NameRef,
    pub motor_damping: f64,
    pub table_link: NameRef,
    pub table_joint: NameRef,
    pub thrust_bearing: ThrustBearingSpec,
    pub radial_bearing: RadialBearingSpec,
    pub coupling: CouplingSpec,
    pub nut_link: NameRef,
    pub nut: NutPart,
    pub guideway: GuidewayPart,
    pub preload: Option<PreloadSpec>,
    pub thrust_torque: Option<ThrustTorqueSpec>,
    pub payload: Option<PayloadSpec>,
    pub friction: Option<FrictionSpec>,
    pub backlash: Option<BacklashSpec>,
    pub servo: Option<ServoSpec>,
    pub effects: EffectSet,
}

pub(crate) struct NutPart {
    pub ball_stiffness: f64,
    pub ball_damping: f64,
    pub contact_angle: f64,
    pub helix_angle: f64,
    pub ball_circle_radius: f64,
    pub ball_radius: f64,
    pub length: f64,
    pub ball_sets: Vec<BallSetSpec>,
    pub lateral_strength: f64,
}

pub(crate) struct GuidewayPart {
    pub lateral_stiffness: f64,
    pub vertical_stiffness: f64,
    pub lateral_damping: f64,
    pub vertical_damping: f64,
    pub axial_damping: f64,
    /// Carriage links.
    pub carriages: Vec<NameRef>,
}

const NAME: &str = "the name of a URDF link or joint";

fn name_ref(e: &El, attr: &str) -> Result<NameRef, UrdfError> {
    Ok(NameRef {
        name: e.str(attr, NAME)?.to_string(),
        by: format!("<{} {attr}>", e.name()),
        at: e.at(),
    })
}

fn required<'n, 'a, 'i>(
    fd: &El<'n, 'a, 'i>,
    tag: &'static str,
) -> Result<El<'n, 'a, 'i>, UrdfError> {
    let attrs = schema::attributes_of(tag).join(" ");
    fd.child(
        tag,
        format!("<{tag} {attrs}/> (see the schema in the crate docs)"),
    )
}

pub(crate) fn parse(fd: &El) -> Result<Extension, UrdfError> {
    use Range::*;
    schema::check(fd)?;
    let s = required(fd, "screw")?;
    let screw = ScrewSpec {
        length: s.f64("length_m", Positive)?,
        nominal_diameter: s.f64("nominal_diameter_m", Positive)?,
        root_diameter: s.f64("root_diameter_m", Positive)?,
        lead: s.f64("lead_m", Positive)?,
        young_modulus: s.f64("young_modulus_pa", Positive)?,
        poisson_ratio: s.f64("poisson_ratio", Open(-1.0, 0.5))?,
        density: s.f64("density_kg_per_m3", Positive)?,
        elements: s.usize("elements", 2)?,
        modes: s.usize("modes", 1)?,
        structural_damping_s: s.f64("structural_damping_s", NonNegative)?,
    };
    let m = required(fd, "motor")?;
    let t = required(fd, "table")?;
    let tb = required(fd, "thrust_bearing")?;
    let thrust_bearing = ThrustBearingSpec {
        position: tb.f64("position_m", Finite)?,
        axial_stiffness: tb.f64("axial_n_per_m", Positive)?,
        radial_stiffness: tb.f64("radial_n_per_m", Positive)?,
        tilting_stiffness: tb.f64("tilting_nm_per_rad", NonNegative)?,
        axial_damping: tb.f64("axial_damping_ns_per_m", NonNegative)?,
        radial_damping: tb.f64("radial_damping_ns_per_m", NonNegative)?,
        tilting_damping: tb.f64("tilting_damping_nms_per_rad", NonNegative)?,
    };
    let rb = required(fd, "radial_bearing")?;
    let radial_bearing = RadialBearingSpec {
        position: rb.f64("position_m", Finite)?,
        radial_stiffness: rb.f64("radial_n_per_m", Positive)?,
        radial_damping: rb.f64("radial_damping_ns_per_m", NonNegative)?,
    };
    let c = required(fd, "coupling")?;
    let coupling = CouplingSpec {
        torsional_stiffness: c.f64("torsional_nm_per_rad", Positive)?,
        torsional_damping: c.f64("damping_nms_per_rad", NonNegative)?,
    };
    let n = required(fd, "nut")?;
    let nut_scalars = (
        n.f64("ball_stiffness_n_per_m", Positive)?,
        n.f64("ball_damping_ns_per_m", NonNegative)?,
        n.deg("contact_angle_deg", OpenClosed(0.0, 90.0))?,
        n.deg("helix_angle_deg", Open(0.0, 90.0))?,
        n.f64("ball_circle_radius_m", Positive)?,
        n.f64("ball_radius_m", Positive)?,
        n.f64("length_m", Positive)?,
    );
    let sets = n.children("ball_set");
    if sets.is_empty() {
        return Err(UrdfError::MissingElement {
            at: n.at(),
            element: "ball_set",
            parent: "nut".into(),
            expected: format!("one or more <ball_set {}/>", schema::BALL_SET.join(" ")),
        });
    }
    let mut ball_sets = Vec::new();
    for b in &sets {
        let raw = b.str("flank", "1 or -1")?;
        let flank = match raw.trim() {
            "1" | "+1" | "1.0" => 1,
            "-1" | "-1.0" => -1,
            _ => return Err(b.bad("flank", raw, "1 or -1 (the loaded flank)")),
        };
        ball_sets.push(BallSetSpec {
            count: b.usize("count", 1)?,
            phi_start: b.deg("phi_start_deg", Finite)?,
            phi_end: b.deg("phi_end_deg", Finite)?,
            flank,
            axial_offset: b.f64("axial_offset_m", Finite)?,
        });
    }
    let nut = NutPart {
        ball_stiffness: nut_scalars.0,
        ball_damping: nut_scalars.1,
        contact_angle: nut_scalars.2,
        helix_angle: nut_scalars.3,
        ball_circle_radius: nut_scalars.4,
        ball_radius: nut_scalars.5,
        length: nut_scalars.6,
        ball_sets,
        lateral_strength: n.opt_f64("lateral_strength", NonNegative)?.unwrap_or(1.0),
    };
    let g = required(fd, "guideway")?;
    let guideway = GuidewayPart {
        lateral_stiffness: g.f64("lateral_n_per_m", Positive)?,
        vertical_stiffness: g.f64("vertical_n_per_m", Positive)?,
        lateral_damping: g.f64("lateral_damping_ns_per_m", NonNegative)?,
        vertical_damping: g.f64("vertical_damping_ns_per_m", NonNegative)?,
        axial_damping: g.f64("axial_damping_ns_per_m", NonNegative)?,
        carriages: g
            .children("carriage")
            .iter()
            .map(|c| name_ref(c, "link"))
            .collect::<Result<Vec<_>, UrdfError>>()?,
    };
    if guideway.carriages.len() < 2 {
        return Err(UrdfError::MissingElement {
            at: g.at(),
            element: "carriage",
            parent: "guideway".into(),
            expected: format!(
                "at least two <carriage link=\"…\"/> elements (found {})",
                guideway.carriages.len()
            ),
        });
    }
    let preload = fd
        .opt_child("preload")?
        .map(|p| {
            let preload = p.f64("preload_n", NonNegative)?;
            let residual_preload = p.opt_f64("residual_preload_n", NonNegative)?.unwrap_or(0.0);
            let reference_preload = match p.opt_f64("reference_preload_n", Positive)? {
                Some(f) => f,
                None if preload + residual_preload > 0.0 => preload + residual_preload,
                None => {
                    return Err(UrdfError::MissingAttribute {
                        at: p.at(),
                        element: p.name(),
                        attribute: "reference_preload_n".into(),
                        expected: format!(
                            "{} (the preload at which <nut ball_stiffness_n_per_m> holds; \
                             required when preload_n + residual_preload_n is 0)",
                            Positive.expected()
                        ),
                    })
                }
            };
            Ok::<_, UrdfError>(PreloadSpec {
                preload,
                residual_preload,
                reference_preload,
            })
        })
        .transpose()?;
    let thrust_torque = fd
        .opt_child("thrust_torque")?
        .map(|p| {
            Ok::<_, UrdfError>(ThrustTorqueSpec {
                coefficient: p.f64("coefficient_m", Finite)?,
            })
        })
        .transpose()?;
    let payload = fd
        .opt_child("payload")?
        .map(|p| {
            Ok::<_, UrdfError>(PayloadSpec {
                mass: MassProperties {
                    mass: p.f64("mass_kg", Positive)?,
                    com: Vector3::new(
                        p.f64("com_x_m", Finite)?,
                        p.f64("com_y_m", Finite)?,
                        p.f64("com_z_m", Finite)?,
                    ),
                    inertia: Matrix3::from_diagonal(&Vector3::new(
                        p.f64("ixx_kgm2", NonNegative)?,
                        p.f64("iyy_kgm2", NonNegative)?,
                        p.f64("izz_kgm2", NonNegative)?,
                    )),
                },
            })
        })
        .transpose()?;
    let friction = fd
        .opt_child("friction")?
        .map(|p| {
            let opt = |attr: &str, r: Range, default: f64| {
                p.opt_f64(attr, r).map(|v| v.unwrap_or(default))
            };
            Ok::<_, UrdfError>(FrictionSpec {
                guideway_coulomb: p.f64("guideway_coulomb_n", NonNegative)?,
                bearing_coulomb: p.f64("bearing_coulomb_nm", NonNegative)?,
                guideway_viscous: opt("guideway_viscous_ns_per_m", NonNegative, 0.0)?,
                bearing_viscous: opt("bearing_viscous_nms_per_rad", NonNegative, 0.0)?,
                guideway_presliding: opt(
                    "guideway_presliding_m",
                    Positive,
                    FrictionSpec::DEFAULT_GUIDEWAY_PRESLIDING,
                )?,
                bearing_presliding: opt(
                    "bearing_presliding_rad",
                    Positive,
                    FrictionSpec::DEFAULT_BEARING_PRESLIDING,
                )?,
                guideway_bristle_damping: opt(
                    "guideway_bristle_damping_ns_per_m",
                    NonNegative,
                    0.0,
                )?,
                bearing_bristle_damping: opt(
                    "bearing_bristle_damping_nms_per_rad",
                    NonNegative,
                    0.0,
                )?,
            })
        })
        .transpose()?;
    let backlash = fd
        .opt_child("backlash")?
        .map(|p| {
            Ok::<_, UrdfError>(BacklashSpec {
                width: p.f64("width_m", NonNegative)?,
            })
        })
        .transpose()?;
    let servo = fd.opt_child("servo")?.map(|p| servo(&p)).transpose()?;
    let e = required(fd, "effects")?;
    let mut effects = EffectSet::default();
    for id in e
        .str("enabled", "a space-separated list of effect ids")?
        .split(|ch: char| ch == ',' || ch.is_whitespace())
        .filter(|s| !s.is_empty())
    {
        let eff: Effect = id.parse().map_err(|_| UrdfError::UnknownEffect {
            at: e.at(),
            id: id.to_string(),
            expected: Effect::all_ids(),
        })?;
        effects.enable(eff);
    }
    // An effect switched on needs its element.
    let needs: [(Effect, bool, &'static str); 5] = [
        (Effect::NutPreload, preload.is_some(), "preload"),
        (
            Effect::ThrustTorque,
            thrust_torque.is_some(),
            "thrust_torque",
        ),
        (Effect::PayloadMass, payload.is_some(), "payload"),
        (Effect::CoulombFriction, friction.is_some(), "friction"),
        (Effect::Backlash, backlash.is_some(), "backlash"),
    ];
    for (eff, present, tag) in needs {
        if effects.has(eff) && !present {
            return Err(UrdfError::EffectWithoutElement {
                at: e.at(),
                effect: eff.id().to_string(),
                element: tag,
                attributes: schema::effect_attributes(tag),
            });
        }
    }
    Ok(Extension {
        base_link: name_ref(fd, "base_link")?,
        screw_link: name_ref(&s, "link")?,
        screw_joint: name_ref(&s, "joint")?,
        screw,
        motor_link: name_ref(&m, "link")?,
        motor_joint: name_ref(&m, "joint")?,
        motor_damping: m.f64("damping_nms_per_rad", NonNegative)?,
        table_link: name_ref(&t, "link")?,
        table_joint: name_ref(&t, "joint")?,
        thrust_bearing,
        radial_bearing,
        coupling,
        nut_link: name_ref(&n, "link")?,
        nut,
        guideway,
        preload,
        thrust_torque,
        payload,
        friction,
        backlash,
        servo,
        effects,
    })
}

fn servo(p: &El) -> Result<ServoSpec, UrdfError> {
    use Range::*;
    const TN: &str = "velocity_integral_time_s";
    let tn_expected = format!(
        "{} or `none` (a proportional velocity loop)",
        Positive.expected()
    );
    let raw = p.str(TN, tn_expected.clone())?;
    let velocity_integral_time = if raw.trim() == "none" {
        None
    } else {
        match raw.trim().parse::<f64>() {
            Ok(v) if Positive.holds(v) => Some(v),
            _ => return Err(p.bad(TN, raw, tn_expected)),
        }
    };
    const FB: &str = "position_feedback";
    let fb_expected = "`motor-encoder` (semi-closed loop) or `linear-scale` (closed loop)";
    let raw = p.str(FB, fb_expected)?;
    let position_feedback =
        PositionFeedback::from_id(raw).ok_or_else(|| p.bad(FB, raw, fb_expected))?;
    Ok(ServoSpec {
        position_gain: p.f64("position_gain_per_s", Positive)?,
        velocity_gain: p.f64("velocity_gain_nms_per_rad", Positive)?,
        velocity_integral_time,
        current_bandwidth_hz: p.f64("current_bandwidth_hz", Positive)?,
        torque_limit: p.f64("torque_limit_nm", Positive)?,
        sample_time: p.f64("sample_time_s", Positive)?,
        velocity_feedforward: p.f64("velocity_feedforward", Closed(0.0, 1.0))?,
        position_feedback,
    })
}
