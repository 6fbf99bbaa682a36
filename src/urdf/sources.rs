//! Where in the drive file a [`DriveModel`] field comes from, so that a validation error
//! ([`ModelError`], which speaks of model fields such as `nut.helix_angle`) can name the file's
//! elements, attributes, values and lines (`<nut helix_angle_deg="25"> at drive.urdf:230:5`).

use super::error::{Location, UrdfError};
use super::schema::{BALL_SET, SCHEMA};
use super::xml::{Doc, El};
use crate::model::{DriveModel, ModelError};

/// One place in the file: its location and a description such as `<screw length_m="0.6">`.
struct Place {
    at: Location,
    text: String,
}

/// Model leaf names whose attribute is not the leaf name plus a unit suffix.
const RENAMED: [(&str, &str, &str); 8] = [
    ("thrust_bearing", "axial_stiffness", "axial_n_per_m"),
    ("thrust_bearing", "radial_stiffness", "radial_n_per_m"),
    ("thrust_bearing", "tilting_stiffness", "tilting_nm_per_rad"),
    ("radial_bearing", "radial_stiffness", "radial_n_per_m"),
    ("coupling", "torsional_stiffness", "torsional_nm_per_rad"),
    ("coupling", "torsional_damping", "damping_nms_per_rad"),
    ("guideway", "lateral_stiffness", "lateral_n_per_m"),
    ("guideway", "vertical_stiffness", "vertical_n_per_m"),
];

fn element_text(e: &El, attrs: &[&str]) -> Place {
    let mut text = format!("<{}", e.name());
    for a in attrs {
        if let Some(v) = crate::urdf::xml::attr(e.node, a) {
            text.push_str(&format!(" {a}=\"{}\"", crate::limits::shorten(v)));
        }
    }
    text.push('>');
    let at = attrs
        .iter()
        .find(|a| crate::urdf::xml::attr(e.node, a).is_some())
        .map_or_else(|| e.at(), |a| e.attr_at(a));
    Place { at, text }
}

/// The attribute of extension element `tag` (or `ball_set`) that holds model leaf `leaf`: the
/// leaf name plus a unit suffix, or a name from [`RENAMED`]. Also used by the writer
/// ([`super::update`]), so that reading and writing share one map.
pub(crate) fn attribute(tag: &str, leaf: &str) -> Option<&'static str> {
    if let Some((_, _, a)) = RENAMED.iter().find(|(t, l, _)| *t == tag && *l == leaf) {
        return Some(a);
    }
    let attrs = if tag == "ball_set" {
        BALL_SET
    } else {
        SCHEMA.iter().find(|(t, _)| *t == tag)?.1
    };
    attrs
        .iter()
        .find(|a| **a == leaf || a.strip_prefix(leaf).is_some_and(|r| r.starts_with('_')))
        .copied()
}

/// `nut.ball_sets[2].phi_end` → ("nut", Some(("ball_sets", 2)), "phi_end").
fn split(field: &str) -> (String, Option<(String, usize)>, String) {
    let parts: Vec<&str> = field.split('.').collect();
    let head = parts[0].to_string();
    let mut indexed = None;
    let mut leaf = parts.last().copied().unwrap_or("").to_string();
    for p in &parts[1..] {
        if indexed.is_some() {
            break;
        }
        if let Some((name, rest)) = p.split_once('[') {
            let i = rest.trim_end_matches(']').parse().unwrap_or(0);
            indexed = Some((name.to_string(), i));
        }
    }
    if parts.len() == 2 && indexed.is_some() {
        leaf = String::new();
    }
    (head, indexed, leaf)
}

fn places_of(
    field: &str,
    doc: &Doc,
    fd: &El,
    model: &DriveModel,
    tree: &super::Tree,
) -> Vec<Place> {
    let (head, indexed, leaf) = split(field);
    let one = |p: Option<Place>| p.into_iter().collect::<Vec<_>>();
    let child = |tag: &str| fd.opt_child(tag).ok().flatten();
    let joint_el = |name: &str| {
        doc.doc
            .root_element()
            .children()
            .find(|n| n.has_tag_name("joint") && crate::urdf::xml::attr(*n, "name") == Some(name))
            .map(|n| doc.el(n))
    };
    let link_place = |body_link: &str, what: &str| {
        let links = tree
            .body_of(body_link)
            .map(|b| crate::limits::list(&tree.bodies[b].links))
            .unwrap_or_default();
        doc.doc
            .root_element()
            .children()
            .find(|n| {
                n.has_tag_name("link") && crate::urdf::xml::attr(*n, "name") == Some(body_link)
            })
            .map(|n| Place {
                at: doc.at(n),
                text: format!("the {what} of links [{links}]"),
            })
    };
    match (head.as_str(), indexed, leaf.as_str()) {
        ("table", _, "min" | "max" | "travel") => one(joint_el(&model.table.joint).and_then(|j| {
            let limit = j.opt_child("limit").ok().flatten()?;
            let mut p = element_text(&limit, &["lower", "upper"]);
            p.text = format!("{} of joint `{}`", p.text, model.table.joint);
            Some(p)
        })),
        ("table", _, _) => one(link_place(&model.table.link, "<inertial>")),
        ("motor", _, "inertia") => one(link_place(&model.motor.link, "<inertia ixx>")),
        ("nut", Some((_, i)), leaf) => {
            let sets = child("nut")
                .map(|n| n.children("ball_set"))
                .unwrap_or_default();
            let attrs: Vec<&str> = match attribute("ball_set", leaf) {
                Some(a) => vec![a],
                None => vec!["phi_start_deg", "phi_end_deg", "axial_offset_m"],
            };
            one(sets.get(i).map(|b| element_text(b, &attrs)))
        }
        ("nut", None, "ball_sets") => child("nut")
            .map(|n| n.children("ball_set"))
            .unwrap_or_default()
            .iter()
            .map(|b| element_text(b, &["phi_start_deg", "phi_end_deg", "axial_offset_m"]))
            .collect(),
        ("guideway", Some((_, i)), _) => one(model
            .guideway
            .carriages
            .get(i)
            .and_then(|c| tree_parent_joint(doc, &c.link))
            .map(|j| {
                let mut p = j
                    .opt_child("origin")
                    .ok()
                    .flatten()
                    .map_or_else(|| element_text(&j, &[]), |o| element_text(&o, &["xyz"]));
                p.text = format!(
                    "{} of joint `{}`",
                    p.text,
                    crate::urdf::xml::attr(j.node, "name").unwrap_or("")
                );
                p
            })),
        (tag, _, leaf) => one(child(tag).and_then(|e| {
            let a = attribute(tag, leaf)?;
            Some(element_text(&e, &[a]))
        })),
    }
}

fn tree_parent_joint<'n, 'a, 'i>(doc: &'n Doc<'a, 'i>, link: &str) -> Option<El<'n, 'a, 'i>> {
    doc.doc
        .root_element()
        .children()
        .find(|n| {
            n.has_tag_name("joint")
                && n.children().any(|c| {
                    c.has_tag_name("child") && crate::urdf::xml::attr(c, "link") == Some(link)
                })
        })
        .map(|n| doc.el(n))
}

/// A model warning with the place in the file its field comes from
/// (`drive.urdf:18:5: <screw young_modulus_pa="210">: model field …`).
pub(crate) fn located_warning(
    w: &crate::model::ModelWarning,
    doc: &Doc,
    fd: &El,
    model: &DriveModel,
    tree: &super::Tree,
) -> String {
    match places_of(&w.field, doc, fd, model, tree).first() {
        Some(p) => format!("{}: {}: {w}", p.at, p.text),
        None => format!("{}: {w}", doc.file_only()),
    }
}

/// Wrap a validation error with the places in the file its fields come from.
pub(crate) fn model_error(
    source: ModelError,
    doc: &Doc,
    fd: &El,
    model: &DriveModel,
    tree: &super::Tree,
) -> UrdfError {
    let places: Vec<Place> = source
        .fields()
        .iter()
        .flat_map(|f| places_of(f, doc, fd, model, tree))
        .collect();
    UrdfError::Model {
        at: places
            .first()
            .map_or_else(|| doc.file_only(), |p| p.at.clone()),
        from: places
            .iter()
            .map(|p| format!("{} at {}", p.text, p.at))
            .collect::<Vec<_>>()
            .into_boxed_slice(),
        source,
    }
}
