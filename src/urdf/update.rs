//! Writing an updated [`DriveModel`] back into the drive file it came from (issue 4: "the
//! updated model file with the named effect added and its fitted parameters written in").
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

use super::error::UrdfError;
use super::schema;
use super::sources::attribute;
use super::tree::link_mass;
use super::xml::Doc;
use super::{load_from_str, UrdfDrive, UrdfOptions};
use crate::model::{DriveModel, Effect, EffectSet, MassProperties, PayloadSpec};
use roxmltree::Node;
use serde_json::Value;
use std::ops::Range;
use std::path::{Component, Path, PathBuf};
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

/// A number in its shortest round-trip form: `0.25`, `1.37e8`, `32`.
pub(crate) fn number(x: f64) -> String {
    let plain = format!("{x}");
    let sci = format!("{x:e}");
    if sci.len() < plain.len() {
        sci
    } else {
        plain
    }
}

fn json(m: &DriveModel) -> Value {
    // plain data with string keys and finite numbers (validated): serialisation cannot fail
    serde_json::to_value(m).unwrap_or(Value::Null)
}

/// One step of a path into the model's JSON form.
#[derive(Debug, Clone, PartialEq)]
enum Seg {
    Key(String),
    Index(usize),
}

/// `nut.ball_sets[0].phi_end`.
fn field_name(path: &[Seg]) -> String {
    let mut s = String::new();
    for p in path {
        match p {
            Seg::Key(k) if s.is_empty() => s.push_str(k),
            Seg::Key(k) => {
                s.push('.');
                s.push_str(k);
            }
            Seg::Index(i) => s.push_str(&format!("[{i}]")),
        }
    }
    s
}

fn value_at<'v>(v: &'v Value, path: &[Seg]) -> &'v Value {
    path.iter().fold(v, |v, p| match p {
        Seg::Key(k) => v.get(k).unwrap_or(&Value::Null),
        Seg::Index(i) => v.get(i).unwrap_or(&Value::Null),
    })
}

/// The paths at which `a` and `b` differ (a whole array if the lengths differ, a whole object
/// if one side is `null`).
fn diff(a: &Value, b: &Value, path: &mut Vec<Seg>, out: &mut Vec<Vec<Seg>>) {
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            for (k, vb) in y {
                path.push(Seg::Key(k.clone()));
                diff(x.get(k).unwrap_or(&Value::Null), vb, path, out);
                path.pop();
            }
        }
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => {
            for (i, (va, vb)) in x.iter().zip(y).enumerate() {
                path.push(Seg::Index(i));
                diff(va, vb, path, out);
                path.pop();
            }
        }
        _ if a != b => out.push(path.clone()),
        _ => {}
    }
}

/// The first path at which `got` and `want` differ by more than the tolerance, with the value
/// read back.
fn mismatch(got: &Value, want: &Value, path: &mut Vec<Seg>, scale: f64) -> Option<String> {
    match (got, want) {
        (Value::Object(x), Value::Object(y)) => y.iter().find_map(|(k, vw)| {
            path.push(Seg::Key(k.clone()));
            let r = mismatch(x.get(k).unwrap_or(&Value::Null), vw, path, 0.0);
            if r.is_none() {
                path.pop();
            }
            r
        }),
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => {
            let s = x
                .iter()
                .chain(y)
                .filter_map(Value::as_f64)
                .fold(0.0, |m: f64, v| m.max(v.abs()));
            x.iter().zip(y).enumerate().find_map(|(i, (vg, vw))| {
                path.push(Seg::Index(i));
                let r = mismatch(vg, vw, path, s);
                if r.is_none() {
                    path.pop();
                }
                r
            })
        }
        (Value::Number(p), Value::Number(q)) => {
            let (p, q) = (p.as_f64()?, q.as_f64()?);
            let tol = ROUND_TRIP_TOLERANCE * p.abs().max(q.abs()).max(scale);
            ((p - q).abs() > tol).then(|| got.to_string())
        }
        _ => (got != want).then(|| got.to_string()),
    }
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

/// A value for a message (long arrays cut).
fn short(v: &Value) -> String {
    let s = v.to_string();
    if s.chars().count() > 120 {
        format!("{}…", s.chars().take(120).collect::<String>())
    } else {
        s
    }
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

/// `<payload>`'s attributes (it holds a diagonal inertia only).
fn payload_attrs(p: &PayloadSpec) -> Result<[(&'static str, f64); 7], String> {
    let (m, i) = (&p.mass, &p.mass.inertia);
    let big = i.amax();
    for (r, c) in [(0, 1), (0, 2), (1, 2)] {
        let off = i[(r, c)].abs().max(i[(c, r)].abs());
        if off > ROUND_TRIP_TOLERANCE * big {
            return Err(format!(
                "<payload> holds a diagonal inertia (ixx_kgm2 iyy_kgm2 izz_kgm2) only; this one \
                 has a product of inertia {} kg·m² (entry ({r}, {c})); expected a payload with \
                 principal axes along the table's",
                i[(r, c)]
            ));
        }
    }
    Ok([
        ("mass_kg", m.mass),
        ("com_x_m", m.com.x),
        ("com_y_m", m.com.y),
        ("com_z_m", m.com.z),
        ("ixx_kgm2", i[(0, 0)]),
        ("iyy_kgm2", i[(1, 1)]),
        ("izz_kgm2", i[(2, 2)]),
    ])
}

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
    fn cannot(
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

    fn child(&self, parent: Node<'a, 'i>, tag: &str) -> Option<Node<'a, 'i>> {
        parent
            .children()
            .find(|n| n.is_element() && n.has_tag_name(tag))
    }

    fn link(&self, name: &str) -> Option<Node<'a, 'i>> {
        self.doc
            .doc
            .root_element()
            .children()
            .find(|n| n.has_tag_name("link") && n.attribute("name") == Some(name))
    }

    /// Set attribute `attr` of `node` to `value` (in place, or added after the last attribute).
    fn set(&mut self, node: Node, attr: &str, value: String) {
        match node.attributes().find(|a| a.name() == attr) {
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

    /// A file's `<preload>` without `reference_preload_n` has the reference `preload_n +
    /// residual_preload_n` (extension.rs); if the updated values break that, write it.
    fn preload_reference(&mut self, up: &DriveModel, upj: &Value) {
        let (Some(node), Some(p)) = (self.child(self.fd, "preload"), &up.preload) else {
            return;
        };
        if node.attribute("reference_preload_n").is_none()
            && p.reference_preload != p.preload + p.residual_preload
        {
            let v = value_at(
                upj,
                &[
                    Seg::Key("preload".into()),
                    Seg::Key("reference_preload".into()),
                ],
            );
            if let Some(text) = attr_text("reference_preload_n", v) {
                self.set(node, "reference_preload_n", text);
            }
        }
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

    /// Switch effects on (appended to the list) or off (removed from it).
    fn effects(&mut self, base: &EffectSet, up: &EffectSet) -> Result<(), UrdfError> {
        let Some(node) = self.child(self.fd, "effects") else {
            return Err(self.cannot(None, "effects", &Value::Null, "no <effects> element"));
        };
        let old = node.attribute("enabled").unwrap_or("");
        let tokens: Vec<&str> = old
            .split(|c: char| c == ',' || c.is_whitespace())
            .filter(|t| !t.is_empty())
            .collect();
        let kept: Vec<&str> = tokens
            .iter()
            .copied()
            .filter(|t| t.parse::<Effect>().is_ok_and(|e| up.has(e)))
            .collect();
        let added: Vec<&str> =
            up.0.iter()
                .filter(|e| !base.has(**e))
                .map(|e| e.id())
                .collect();
        let new = if kept.len() == tokens.len() {
            let old = old.trim_end();
            let sep = if old.trim().is_empty() { "" } else { " " };
            format!("{old}{sep}{}", added.join(" "))
        } else {
            kept.into_iter().chain(added).collect::<Vec<_>>().join(" ")
        };
        self.set(node, "enabled", new);
        Ok(())
    }

    /// Scale `<mass value>` by `mass_factor` and the six `<inertia>` attributes by
    /// `inertia_factor` in link `name`'s `<inertial>`.
    fn scale_inertial(
        &mut self,
        name: &str,
        mass_factor: f64,
        inertia_factor: f64,
    ) -> Result<(), UrdfError> {
        let Some(link) = self.link(name) else {
            return Ok(());
        };
        let Some(inertial) = self.child(link, "inertial") else {
            return Ok(()); // no mass, nothing to scale
        };
        let mut todo: Vec<(Node, &str, f64)> = Vec::new();
        if let Some(m) = self.child(inertial, "mass") {
            todo.push((m, "value", mass_factor));
        }
        if let Some(t) = self.child(inertial, "inertia") {
            for a in ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"] {
                todo.push((t, a, inertia_factor));
            }
        }
        for (node, attr, f) in todo {
            let Some(raw) = node.attribute(attr) else {
                continue;
            };
            // checked by the loader
            let x: f64 = raw.trim().parse().map_err(|_| {
                self.cannot(
                    Some(node),
                    &format!("link {name} <{} {attr}>", node.tag_name().name()),
                    &Value::String(raw.into()),
                    "not a number",
                )
            })?;
            if x * f != x {
                self.set(node, attr, number(x * f));
            }
        }
        Ok(())
    }

    /// `table.mass`: a uniform scaling of the links fixed to the table.
    fn table_mass(
        &mut self,
        base: &MassProperties,
        up: &MassProperties,
        upj: &Value,
    ) -> Result<(), UrdfError> {
        let model = &self.drive.model;
        let f = up.mass / base.mass;
        let gyration = (base.inertia.trace() / base.mass).sqrt();
        let length = gyration.max(base.com.norm());
        let node = self.link(&model.table.link);
        let bad = |field: &str, what: &str| {
            self.cannot(
                node,
                field,
                value_at(upj, &[Seg::Key("table".into()), Seg::Key("mass".into())]),
                format!(
                    "the table's mass properties are those of its links' <inertial>s; only a \
                     uniform scaling (mass and inertia by one factor, here {f}, the centre of \
                     mass unchanged) can be written, but the {what}"
                ),
            )
        };
        if (up.com - base.com).norm() > ROUND_TRIP_TOLERANCE * length {
            return Err(bad("table.mass.com", "centre of mass moved"));
        }
        if (up.inertia - base.inertia * f).norm() > ROUND_TRIP_TOLERANCE * up.inertia.norm() {
            return Err(bad(
                "table.mass.inertia",
                "inertia is not the old one times the mass ratio",
            ));
        }
        let b = self.drive.tree.body_of(&model.table.link);
        let links = b.map_or_else(Vec::new, |b| self.drive.tree.bodies[b].links.clone());
        for l in &links {
            self.scale_inertial(l, f, f)?;
        }
        Ok(())
    }

    /// `motor.inertia`: the `<inertia>` of the links fixed to the rotor, scaled by one factor.
    fn motor_inertia(&mut self, target: f64) -> Result<(), UrdfError> {
        let (tree, model) = (&self.drive.tree, &self.drive.model);
        let links = tree
            .body_of(&model.motor.link)
            .map_or_else(Vec::new, |b| tree.bodies[b].links.clone());
        // polar inertia about the body's x axis = Σ own inertia + Σ m·(y² + z²)
        // (the parallel-axis theorem, as the loader computes it in assemble.rs)
        let (mut own, mut offset) = (0.0, 0.0);
        for l in &links {
            let (Some(link), Some((_, pose))) = (
                self.drive.robot.links.iter().find(|k| &k.name == l),
                tree.link_in_body.get(l),
            ) else {
                continue;
            };
            let r = pose.rotation.to_rotation_matrix().into_inner();
            let mp = link_mass(link).transformed(&r, &pose.translation.vector);
            own += mp.inertia[(0, 0)];
            offset += mp.mass * (mp.com.y.powi(2) + mp.com.z.powi(2));
        }
        let g = (target - offset) / own;
        if !(own > 0.0 && g.is_finite() && g > 0.0) {
            return Err(self.cannot(
                self.link(&model.motor.link),
                "motor.inertia",
                &Value::from(target),
                format!(
                    "it is written by scaling the <inertia> of the rotor's links [{}] (their \
                     masses stay): their own polar inertia is {own} kg·m² and their masses off \
                     the axis add {offset} kg·m², so {target} kg·m² needs a factor {g}; \
                     expected a factor > 0",
                    links.join(", ")
                ),
            ));
        }
        for l in &links {
            self.scale_inertial(l, 1.0, g)?;
        }
        Ok(())
    }

    /// Edit the attributes of the file's `<payload>` that changed.
    fn payload(
        &mut self,
        base: &PayloadSpec,
        up: &PayloadSpec,
        upj: &Value,
    ) -> Result<(), UrdfError> {
        let node = self.child(self.fd, "payload");
        let v = value_at(upj, &[Seg::Key("payload".into())]);
        let (Some(node), Ok(old)) = (node, payload_attrs(base)) else {
            return Err(self.cannot(node, "payload", v, "the file's <payload> is unusable"));
        };
        let new = payload_attrs(up).map_err(|p| self.cannot(Some(node), "payload.mass", v, p))?;
        for ((attr, x), (_, y)) in new.iter().zip(old) {
            if *x != y {
                self.set(node, attr, number(*x));
            }
        }
        Ok(())
    }

    /// Write effect element `tag`, which the file lacks, before `<effects>`.
    fn insert_element(&mut self, tag: &str, up: &DriveModel, upj: &Value) -> Result<(), UrdfError> {
        let v = value_at(upj, &[Seg::Key(tag.into())]);
        let mut attrs: Vec<(&str, String)> = Vec::new();
        if tag == "payload" {
            if let Some(p) = &up.payload {
                let a = payload_attrs(p).map_err(|p| self.cannot(None, "payload.mass", v, p))?;
                attrs.extend(a.iter().map(|(k, x)| (*k, number(*x))));
            }
        } else if let Value::Object(o) = v {
            for (leaf, x) in o {
                let field = format!("{tag}.{leaf}");
                let attr = attribute(tag, leaf)
                    .ok_or_else(|| self.cannot(None, &field, x, "no attribute holds it"))?;
                let text = attr_text(attr, x).ok_or_else(|| {
                    self.cannot(
                        None,
                        &field,
                        x,
                        format!("not a value <{tag} {attr}> can hold"),
                    )
                })?;
                attrs.push((attr, text));
            }
        }
        let order = schema::attributes_of(tag);
        attrs.sort_by_key(|(a, _)| order.iter().position(|o| o == a));
        let what = match EFFECT_ELEMENTS.iter().find(|(t, _)| *t == tag) {
            Some((_, Some(e))) => format!("the parameters of {}", e.id()),
            _ => format!("<{tag}>"),
        };
        let element = format!(
            "<{tag} {}/>",
            attrs
                .iter()
                .map(|(a, t)| format!("{a}=\"{t}\""))
                .collect::<Vec<_>>()
                .join(" ")
        );
        let Some(effects) = self.child(self.fd, "effects") else {
            return Err(self.cannot(None, tag, v, "no <effects> element to write it before"));
        };
        let start = effects.range().start;
        let line = self.text[..start].rfind('\n').map_or(0, |i| i + 1);
        let indent = &self.text[line..start];
        let comment = format!("<!-- added by feeddrive diagnose: {what} -->");
        let edit = if indent.trim().is_empty() {
            Edit {
                at: line..line,
                text: format!("{indent}{comment}\n{indent}{element}\n"),
            }
        } else {
            Edit {
                at: start..start,
                text: format!("{comment}{element}"),
            }
        };
        self.edits.push(edit);
        Ok(())
    }

    /// Mesh file names relative to the source's directory `dir`, rewritten relative to
    /// `target_dir` (absolute if the two share no root), so that they name the same files.
    fn rebase_meshes(&mut self, dir: &Path, target_dir: &Path) -> Result<(), UrdfError> {
        let here = |d: &Path| {
            if d.as_os_str().is_empty() {
                PathBuf::from(".")
            } else {
                d.to_path_buf()
            }
        };
        let canonical = |d: &Path| {
            d.canonicalize().map_err(|source| UrdfError::Io {
                file: d.to_path_buf(),
                source,
            })
        };
        let (from, to) = (canonical(&here(dir))?, canonical(&here(target_dir))?);
        if from == to {
            return Ok(());
        }
        let meshes: Vec<Node> = self
            .doc
            .doc
            .descendants()
            .filter(|n| n.has_tag_name("mesh"))
            .collect();
        for m in meshes {
            let Some(name) = m.attribute("filename") else {
                continue;
            };
            let (scheme, f) = match name.strip_prefix("file://") {
                Some(f) => ("file://", f),
                None if name.contains("://") => continue, // not a file (rejected by the loader)
                None => ("", name),
            };
            if Path::new(f).is_absolute() {
                continue;
            }
            let abs = from.join(f);
            let abs = abs.canonicalize().unwrap_or(abs);
            let new = relative(&abs, &to).unwrap_or(abs);
            let Some(new) = new.to_str() else {
                return Err(self.cannot(
                    Some(m),
                    "mesh filename",
                    &Value::String(name.into()),
                    format!("{} is not a UTF-8 path", new.display()),
                ));
            };
            let new = format!("{scheme}{}", new.replace(std::path::MAIN_SEPARATOR, "/"));
            if new != name {
                self.set(m, "filename", new);
            }
        }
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

/// `path` relative to directory `from` (both absolute); `None` if they share no root.
fn relative(path: &Path, from: &Path) -> Option<PathBuf> {
    let p: Vec<Component> = path.components().collect();
    let d: Vec<Component> = from.components().collect();
    let common = p.iter().zip(&d).take_while(|(a, b)| a == b).count();
    if common == 0 {
        return None;
    }
    let mut r = PathBuf::new();
    for _ in common..d.len() {
        r.push("..");
    }
    for c in &p[common..] {
        r.push(c);
    }
    Some(r)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_round_trip_in_their_shortest_form() {
        // Rust's `{}` and `{:e}` print the shortest digits that parse back to the same f64
        // (core::fmt, Grisu/Ryu); the shorter of the two is written
        for x in [
            0.25,
            1.37e8,
            32.0,
            9.65e-5,
            1.0 / 3.0,
            6.02214076e23,
            -0.0,
            1e-300,
        ] {
            let s = number(x);
            assert_eq!(
                s.parse::<f64>().unwrap().to_bits(),
                x.to_bits(),
                "{x} -> {s}"
            );
        }
        assert_eq!(number(0.25), "0.25");
        assert_eq!(number(1.37e8), "1.37e8");
        assert_eq!(number(32.0), "32");
    }

    #[test]
    fn relative_paths_climb_to_the_common_directory() {
        let r = relative(Path::new("/a/b/meshes/nut.obj"), Path::new("/a/c/d")).unwrap();
        assert_eq!(r, Path::new("../../b/meshes/nut.obj"));
        let r = relative(Path::new("/a/b/x.obj"), Path::new("/a/b")).unwrap();
        assert_eq!(r, Path::new("x.obj"));
    }

    #[test]
    fn diff_and_mismatch_name_the_leaf() {
        let a: Value = serde_json::json!({"nut": {"k": 1.0, "sets": [{"phi": 2.0}]}, "e": ["a"]});
        let b: Value =
            serde_json::json!({"nut": {"k": 1.0, "sets": [{"phi": 2.5}]}, "e": ["a", "b"]});
        let mut out = Vec::new();
        diff(&a, &b, &mut Vec::new(), &mut out);
        let names: Vec<String> = out.iter().map(|p| field_name(p)).collect();
        assert_eq!(names, ["e", "nut.sets[0].phi"]);
        let mut path = Vec::new();
        assert_eq!(mismatch(&a, &b, &mut path, 0.0).as_deref(), Some("[\"a\"]"));
        // within an array, the tolerance is relative to its largest entry
        let (m1, m2) = (
            serde_json::json!([1.0, 1e-20]),
            serde_json::json!([1.0, 2e-20]),
        );
        assert!(mismatch(&m1, &m2, &mut Vec::new(), 0.0).is_none());
        let m3 = serde_json::json!([1.0, 1e-11]);
        assert!(mismatch(&m1, &m3, &mut Vec::new(), 0.0).is_some());
    }
}
