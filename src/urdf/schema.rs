//! The schema of the `<feed_drive>` extension (elements and their attributes, listed in
//! [`super::extension`]'s module doc) and the check that a file uses only those names: a
//! misspelt optional element or attribute would otherwise be ignored without a word.

use super::error::UrdfError;
use super::xml::El;

/// Every element of the extension with its attributes (the schema above).
pub(crate) const SCHEMA: [(&str, &[&str]); 15] = [
    (
        "screw",
        &[
            "link",
            "joint",
            "length_m",
            "nominal_diameter_m",
            "root_diameter_m",
            "lead_m",
            "young_modulus_pa",
            "poisson_ratio",
            "density_kg_per_m3",
            "elements",
            "modes",
            "structural_damping_s",
        ],
    ),
    ("motor", &["link", "joint", "damping_nms_per_rad"]),
    ("table", &["link", "joint"]),
    (
        "thrust_bearing",
        &[
            "position_m",
            "axial_n_per_m",
            "radial_n_per_m",
            "tilting_nm_per_rad",
            "axial_damping_ns_per_m",
            "radial_damping_ns_per_m",
            "tilting_damping_nms_per_rad",
        ],
    ),
    (
        "radial_bearing",
        &["position_m", "radial_n_per_m", "radial_damping_ns_per_m"],
    ),
    ("coupling", &["torsional_nm_per_rad", "damping_nms_per_rad"]),
    (
        "nut",
        &[
            "link",
            "ball_stiffness_n_per_m",
            "ball_damping_ns_per_m",
            "contact_angle_deg",
            "helix_angle_deg",
            "ball_circle_radius_m",
            "ball_radius_m",
            "length_m",
            "lateral_strength",
        ],
    ),
    (
        "guideway",
        &[
            "lateral_n_per_m",
            "vertical_n_per_m",
            "lateral_damping_ns_per_m",
            "vertical_damping_ns_per_m",
            "axial_damping_ns_per_m",
        ],
    ),
    (
        "preload",
        &["preload_n", "residual_preload_n", "reference_preload_n"],
    ),
    ("thrust_torque", &["coefficient_m"]),
    (
        "payload",
        &[
            "mass_kg", "com_x_m", "com_y_m", "com_z_m", "ixx_kgm2", "iyy_kgm2", "izz_kgm2",
        ],
    ),
    (
        "friction",
        &[
            "guideway_coulomb_n",
            "bearing_coulomb_nm",
            "guideway_viscous_ns_per_m",
            "bearing_viscous_nms_per_rad",
            "guideway_presliding_m",
            "bearing_presliding_rad",
            "guideway_bristle_damping_ns_per_m",
            "bearing_bristle_damping_nms_per_rad",
        ],
    ),
    ("backlash", &["width_m"]),
    (
        "servo",
        &[
            "position_gain_per_s",
            "velocity_gain_nms_per_rad",
            "velocity_integral_time_s",
            "current_bandwidth_hz",
            "torque_limit_nm",
            "sample_time_s",
            "velocity_feedforward",
            "position_feedback",
        ],
    ),
    ("effects", &["enabled"]),
];
pub(crate) const BALL_SET: &[&str] = &[
    "count",
    "phi_start_deg",
    "phi_end_deg",
    "flank",
    "axial_offset_m",
];

pub(crate) fn attributes_of(tag: &str) -> &'static [&'static str] {
    SCHEMA
        .iter()
        .find(|(t, _)| *t == tag)
        .map_or(&[], |(_, a)| a)
}

/// Check the element names and attributes against the schema: a misspelt optional element or
/// attribute would otherwise be ignored without a word.
pub(crate) fn check(fd: &El) -> Result<(), UrdfError> {
    fd.only_attributes(&["version", "base_link"])?;
    if let Some(v) = crate::urdf::xml::attr(fd.node, "version") {
        if v.trim() != "1" {
            return Err(fd.bad("version", v, "1 (the only version of the extension)"));
        }
    }
    let known = SCHEMA.map(|(t, _)| t).join(">, <");
    for e in fd.elements() {
        let name = e.name();
        if !SCHEMA.iter().any(|(t, _)| *t == name) {
            return Err(UrdfError::UnexpectedElement {
                at: e.at(),
                element: name,
                parent: "feed_drive".into(),
                expected: format!("one of <{known}>"),
            });
        }
        e.only_attributes(attributes_of(&name))?;
        let (child, child_attrs): (&str, &[&str]) = match name.as_str() {
            "nut" => ("ball_set", BALL_SET),
            "guideway" => ("carriage", &["link"]),
            _ => ("", &[]),
        };
        for c in e.elements() {
            if c.name() != child {
                return Err(UrdfError::UnexpectedElement {
                    at: c.at(),
                    element: c.name(),
                    parent: name.clone(),
                    expected: if child.is_empty() {
                        format!("no child elements inside <{name}>")
                    } else {
                        format!("only <{child}> elements inside <{name}>")
                    },
                });
            }
            c.only_attributes(child_attrs)?;
        }
    }
    Ok(())
}

/// The attributes of an optional effect element, space separated, optional ones in brackets
/// (for messages).
pub(crate) fn effect_attributes(tag: &str) -> &'static str {
    match tag {
        "preload" => "preload_n [residual_preload_n reference_preload_n]",
        "thrust_torque" => "coefficient_m",
        "payload" => "mass_kg com_x_m com_y_m com_z_m ixx_kgm2 iyy_kgm2 izz_kgm2",
        "friction" => {
            "guideway_coulomb_n bearing_coulomb_nm [guideway_viscous_ns_per_m \
             bearing_viscous_nms_per_rad guideway_presliding_m bearing_presliding_rad \
             guideway_bristle_damping_ns_per_m bearing_bristle_damping_nms_per_rad]"
        }
        "backlash" => "width_m",
        _ => "",
    }
}
