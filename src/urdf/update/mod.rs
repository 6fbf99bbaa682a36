//! Writing an updated [`DriveModel`] back into the drive file it came from: the updated model
//! file with the named effect added and its fitted parameters written in.
//!
//! The file's text is kept byte for byte (comments, layout, links, other tools' tags); only the
//! fields in which the updated model differs from the file's own model are written:
//!
//! * a `<feed_drive>` parameter: its attribute value is replaced in place (units as the
//!   attribute's name says: `_deg` attributes in degrees), an optional attribute the element
//!   lacks is added after its last attribute;
//! * an effect switched on or off: its id is appended to, or removed from, `<effects enabled>`;
//! * an effect element the file lacks (`<payload>`, `<preload>`, `<thrust_torque>`, …): written
//!   with all its attributes before `<effects>`, after a comment
//!   `<!-- added by feeddrive diagnose: … -->`;
//! * `table.mass` (the merged mass properties of the links fixed to the table): only a uniform
//!   scaling (mass and inertia by one factor, centre of mass unchanged) is written, as `<mass
//!   value>` and `<inertia>` of every link of the table body scaled by that factor;
//! * `motor.inertia` (polar inertia of the links fixed to the rotor): the `<inertia>` of each of
//!   those links scaled by the factor that gives the new value (their masses stay).
//!
//! Mesh file names relative to the source file are rewritten to name the same files from
//! where the result is saved (nothing changes when it replaces the source).
//!
//! Numbers are written in Rust's shortest round-trip form (`{}` or `{:e}`, whichever is
//! shorter). Every result is checked before it is returned: the edited text is loaded again and
//! its model must equal the updated one leaf by leaf to a relative [`ROUND_TRIP_TOLERANCE`].
//! Anything that cannot be written exactly (a link renamed, the carriages moved, the table's
//! centre of mass shifted, a ball set added, …) is a [`UrdfError::CannotWrite`] naming the field,
//! its value and what can be written; nothing else is ever written instead.

mod compare;
mod effects;
mod inertial;
mod meshes;

use super::error::UrdfError;
use super::sources::attribute;
use super::xml::Doc;
use super::{load_from_str, UrdfDrive, UrdfOptions};
use crate::model::{DriveModel, Effect};
use compare::{diff, field_name, json, mismatch, number, short, value_at, Seg};
use roxmltree::Node;
use serde_json::Value;
use std::ops::Range;
use std::path::Path;
use std::sync::Arc;

/// Relative tolerance of the read-back check: a number of the written file's model may differ
/// from the updated model's by this fraction of the larger of the two, or of the largest entry
/// of the vector or matrix it belongs to.
pub const ROUND_TRIP_TOLERANCE: f64 = 1e-12;

/// The text of drive file `source` with `updated` written in (see the module doc), to be saved
/// as `target` (which may be `source` itself); `updated` is compared with the model `source`
/// gives. Nothing is written to disk. `target`'s directory must exist: the result is checked by
/// loading it as if it were there.
pub fn write_updated(
    source: impl AsRef<Path>,
    target: impl AsRef<Path>,
    updated: &DriveModel,
    opts: &UrdfOptions,
) -> Result<String, UrdfError> {
    let path = source.as_ref();
    let text = std::fs::read_to_string(path).map_err(|source| UrdfError::Io {
        file: path.to_path_buf(),
        source,
    })?;
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let target_dir = target
        .as_ref()
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_default();
    update_str(&text, path, &dir, &target_dir, updated, opts)
}

/// [`write_updated`] on a drive file's text; `file` names it in errors, `dir` resolves its
/// mesh files (as in [`super::load_from_str`]), `target_dir` is where the result will be saved.
pub fn update_str(
    text: &str,
    file: &Path,
    dir: &Path,
    target_dir: &Path,
    updated: &DriveModel,
    opts: &UrdfOptions,
) -> Result<String, UrdfError> {
    let drive = load_from_str(text, file, dir, opts)?;
    // parsed once already by the loader: this cannot fail
    let xdoc = roxmltree::Document::parse(text).map_err(|e| UrdfError::Urdf {
        at: super::Location {
            file: Arc::new(file.to_path_buf()),
            line: 0,
            col: 0,
        },
        message: e.to_string(),
    })?;
    let doc = Doc {
        doc: &xdoc,
        file: Arc::new(file.to_path_buf()),
    };
    updated.validate().map_err(|source| UrdfError::Model {
        at: doc.file_only(),
        from: Box::new([]),
        source,
    })?;
    let fd = xdoc
        .root_element()
        .children()
        .find(|n| n.has_tag_name("feed_drive"))
        .ok_or_else(|| UrdfError::Urdf {
            at: doc.file_only(),
            message: "no <feed_drive> element".into(),
        })?;
    let mut w = Writer {
        text,
        doc: &doc,
        drive: &drive,
        fd,
        edits: Vec::new(),
    };
    let (a, b) = (json(&drive.model), json(updated));
    let mut paths = Vec::new();
    diff(&a, &b, &mut Vec::new(), &mut paths);
    w.write(&paths, updated, &b)?;
    w.rebase_meshes(dir, target_dir)?;
    let out = w.apply()?;
    read_back(&out, file, target_dir, updated, opts, &doc)?;
    Ok(out)
}

/// Load the edited text and compare its model with `updated`.
fn read_back(
    out: &str,
    file: &Path,
    dir: &Path,
    updated: &DriveModel,
    opts: &UrdfOptions,
    doc: &Doc,
) -> Result<(), UrdfError> {
    let back = load_from_str(out, file, dir, opts).map_err(|e| UrdfError::CannotWrite {
        at: doc.file_only(),
        field: "(the whole model)".into(),
        value: "…".into(),
        problem: format!("the edited file does not load: {e}"),
    })?;
    let want = json(updated);
    let mut path = Vec::new();
    if let Some(got) = mismatch(&json(&back.model), &want, &mut path, 0.0) {
        return Err(UrdfError::CannotWrite {
            at: doc.file_only(),
            field: field_name(&path),
            value: short(value_at(&want, &path)),
            problem: format!(
                "written into the file, it reads back as {got}; expected the same value to a \
                 relative {ROUND_TRIP_TOLERANCE:e}"
            ),
        });
    }
    Ok(())
}

/// An attribute value for `attr` from the model's JSON value (degrees for `_deg` attributes).
fn attr_text(attr: &str, v: &Value) -> Option<String> {
    match v {
        Value::Number(n) if n.is_i64() || n.is_u64() => Some(n.to_string()),
        Value::Number(n) => {
            let x = n.as_f64()?;
            Some(number(if attr.ends_with("_deg") {
                x.to_degrees()
            } else {
                x
            }))
        }
        Value::Null if attr == "velocity_integral_time_s" => Some("none".into()),
        Value::String(s) => Some(s.clone()),
        _ => None,
    }
}

/// The optional effect elements, with the effect each one holds the parameters of.
const EFFECT_ELEMENTS: [(&str, Option<Effect>); 6] = [
    ("preload", Some(Effect::NutPreload)),
    ("thrust_torque", Some(Effect::ThrustTorque)),
    ("payload", Some(Effect::PayloadMass)),
    ("friction", Some(Effect::CoulombFriction)),
    ("backlash", Some(Effect::Backlash)),
    ("servo", None),
];

/// Required elements whose attributes hold model sections of the same name.
const SECTIONS: [&str; 7] = [
    "screw",
    "motor",
    "thrust_bearing",
    "radial_bearing",
    "coupling",
    "nut",
    "guideway",
];

/// One text edit: replace `at` (empty: insert) by `text`.
struct Edit {
    at: Range<usize>,
    text: String,
}

struct Writer<'d, 'a, 'i> {
    text: &'i str,
    doc: &'d Doc<'a, 'i>,
    drive: &'d UrdfDrive,
    fd: Node<'a, 'i>,
    edits: Vec<Edit>,
}

impl<'a, 'i> Writer<'_, 'a, 'i> {
    pub(super) fn cannot(
        &self,
        node: Option<Node>,
        field: &str,
        value: &Value,
        problem: impl Into<String>,
    ) -> UrdfError {
        UrdfError::CannotWrite {
            at: node.map_or_else(|| self.doc.file_only(), |n| self.doc.at(n)),
            field: field.to_string(),
            value: short(value),
            problem: problem.into(),
        }
    }

    pub(super) fn child(&self, parent: Node<'a, 'i>, tag: &str) -> Option<Node<'a, 'i>> {
        parent
            .children()
            .find(|n| n.is_element() && n.has_tag_name(tag))
    }

    pub(super) fn link(&self, name: &str) -> Option<Node<'a, 'i>> {
        self.doc
            .doc
            .root_element()
            .children()
            .find(|n| n.has_tag_name("link") && crate::urdf::xml::attr(*n, "name") == Some(name))
    }

    /// Set attribute `attr` of `node` to `value` (in place, or added after the last attribute).
    pub(super) fn set(&mut self, node: Node, attr: &str, value: String) {
        match node
            .attributes()
            .find(|a| a.namespace().is_none() && a.name() == attr)
        {
            Some(a) => self.edits.push(Edit {
                at: a.range_value(),
                text: value,
            }),
            None => {
                let end = node.attributes().next_back().map_or_else(
                    || node.range().start + 1 + node.tag_name().name().len(),
                    |a| a.range().end,
                );
                self.edits.push(Edit {
                    at: end..end,
                    text: format!(" {attr}=\"{value}\""),
                });
            }
        }
    }

    /// Write every differing path.
    fn write(&mut self, paths: &[Vec<Seg>], up: &DriveModel, upj: &Value) -> Result<(), UrdfError> {
        let base = &self.drive.model;
        let (mut effects, mut table, mut motor, mut payload) = (false, false, false, false);
        let mut inserted: Vec<&str> = Vec::new();
        for path in paths {
            let field = field_name(path);
            let v = value_at(upj, path);
            let Some(Seg::Key(head)) = path.first() else {
                return Err(self.cannot(None, &field, v, "not a model field"));
            };
            let rest = &path[1..];
            let key = |i: usize| match rest.get(i) {
                Some(Seg::Key(k)) => Some(k.as_str()),
                _ => None,
            };
            match head.as_str() {
                "effects" => effects = true,
                "table" if key(0) == Some("mass") => table = true,
                "motor" if key(0) == Some("inertia") => motor = true,
                "nut" if key(0) == Some("ball_sets") => {
                    let nut = self.child(self.fd, "nut");
                    let sets: Vec<Node> = nut.map_or_else(Vec::new, |n| {
                        n.children()
                            .filter(|c| c.has_tag_name("ball_set"))
                            .collect()
                    });
                    let (Some(Seg::Index(i)), Some(Seg::Key(leaf)), 3) =
                        (rest.get(1), rest.get(2), rest.len())
                    else {
                        return Err(self.cannot(
                            nut,
                            &field,
                            v,
                            "the number of ball sets changed; only the attributes of the \
                             file's <ball_set> elements are written",
                        ));
                    };
                    let Some(node) = sets.get(*i).copied() else {
                        return Err(self.cannot(nut, &field, v, "no such <ball_set>"));
                    };
                    self.leaf("ball_set", node, leaf, v, &field)?;
                }
                tag if SECTIONS.contains(&tag)
                    && rest.len() == 1
                    && key(0) != Some("carriages") =>
                {
                    let node = self.child(self.fd, tag);
                    let (Some(node), Some(leaf)) = (node, key(0)) else {
                        return Err(self.cannot(None, &field, v, "not held by the file"));
                    };
                    self.leaf(tag, node, leaf, v, &field)?;
                }
                tag if EFFECT_ELEMENTS.iter().any(|(t, _)| *t == tag) => {
                    let node = self.child(self.fd, tag);
                    match (node, rest.is_empty()) {
                        (None, _) => {
                            if !inserted.contains(&tag) {
                                inserted.push(tag);
                            }
                        }
                        (Some(n), true) => {
                            return Err(self.cannot(
                                Some(n),
                                &field,
                                v,
                                format!(
                                    "removing <{tag}> is not written; switch its effect off in \
                                     <effects enabled> instead"
                                ),
                            ))
                        }
                        (Some(_), false) if tag == "payload" => payload = true,
                        (Some(n), false) => match (key(0), rest.len()) {
                            (Some(leaf), 1) => self.leaf(tag, n, leaf, v, &field)?,
                            _ => {
                                return Err(self.cannot(Some(n), &field, v, "not held by the file"))
                            }
                        },
                    }
                }
                _ => {
                    let problem = match (head.as_str(), key(0)) {
                        ("table", Some("travel")) => {
                            "the travel comes from the <limit> of the table's joint; writing it \
                             is not supported"
                        }
                        ("guideway", Some("carriages")) => {
                            "the carriages' positions come from the <origin> of their joints; \
                             writing them is not supported"
                        }
                        _ => {
                            "a name or a structural field; only parameters, effect switches and \
                             effect elements are written"
                        }
                    };
                    return Err(self.cannot(None, &field, v, problem));
                }
            }
        }
        if effects {
            self.effects(&base.effects, &up.effects)?;
        }
        if table {
            self.table_mass(&base.table.mass, &up.table.mass, upj)?;
        }
        if motor {
            self.motor_inertia(up.motor.inertia)?;
        }
        if payload {
            if let (Some(b), Some(u)) = (&base.payload, &up.payload) {
                self.payload(b, u, upj)?;
            }
        }
        self.preload_reference(up, upj);
        // in the schema's order
        inserted.sort_by_key(|t| EFFECT_ELEMENTS.iter().position(|(e, _)| e == t));
        for tag in inserted {
            self.insert_element(tag, up, upj)?;
        }
        Ok(())
    }

    /// Write model leaf `leaf` of element `tag` into `node`.
    fn leaf(
        &mut self,
        tag: &str,
        node: Node,
        leaf: &str,
        v: &Value,
        field: &str,
    ) -> Result<(), UrdfError> {
        let attr = match attribute(tag, leaf) {
            Some("link" | "joint") => {
                return Err(self.cannot(
                    Some(node),
                    field,
                    v,
                    "a link or joint name; renaming is not written",
                ))
            }
            Some(a) => a,
            None => {
                return Err(self.cannot(
                    Some(node),
                    field,
                    v,
                    format!("<{tag}> has no attribute for it"),
                ))
            }
        };
        let text = attr_text(attr, v).ok_or_else(|| {
            self.cannot(
                Some(node),
                field,
                v,
                format!("not a value <{tag} {attr}> can hold"),
            )
        })?;
        self.set(node, attr, text);
        Ok(())
    }

    /// The text with every edit applied (edits never overlap: each one is an attribute value,
    /// or an insertion between attributes or before `<effects>`).
    fn apply(mut self) -> Result<String, UrdfError> {
        self.edits.sort_by_key(|e| (e.at.start, e.at.end));
        let mut out = String::with_capacity(self.text.len() + 256);
        let mut pos = 0;
        for e in &self.edits {
            if e.at.start < pos {
                return Err(UrdfError::CannotWrite {
                    at: self.doc.file_only(),
                    field: "(two fields)".into(),
                    value: e.text.clone(),
                    problem: "two changes fall on the same attribute".into(),
                });
            }
            out.push_str(&self.text[pos..e.at.start]);
            out.push_str(&e.text);
            pos = e.at.end;
        }
        out.push_str(&self.text[pos..]);
        Ok(out)
    }
}
