//! Writing an updated model into its URDF (issue 4: "the updated model file with the named
//! effect added and its fitted parameters written in"), checked by a round trip: for every
//! knob `diagnose` can turn (`candidates::candidates`) on the shipped drives, the model
//! `candidates::apply` gives is written into the file with `urdf::write_updated`, the text is
//! loaded again with `urdf::load_from_str`, and
//!
//! * its model equals the updated model leaf by leaf (their JSON forms) to a relative 1e-12 of
//!   each number, or of the largest entry of the vector or matrix it belongs to (rounding of
//!   the shortest-digit numbers, the degree conversion and the re-merged link inertias are
//!   ~1e-16);
//! * the text outside the written values is the source's, byte for byte: line by line, a
//!   changed line differs from the source's only inside attribute values, only those the knob
//!   acts on change (the expected set is listed per knob below, from the `<feed_drive>` schema
//!   and the files' `<inertial>`s), and the only new lines are an added effect element with
//!   its `<!-- added by feeddrive diagnose: … -->` comment.
//!
//! Effects a shipped file already has on are switched off first, as `diagnose --without` does,
//! so that every candidate exists.

use feeddrive::diagnose::candidates::{apply, candidates, Candidate, Knob, Parameter, Scale};
use feeddrive::model::{DriveModel, Effect};
use feeddrive::urdf::{self, UrdfError, UrdfOptions};
use serde_json::Value;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

const TOL: f64 = 1e-12;

fn file(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("urdf")
        .join(name)
}

fn opts() -> UrdfOptions {
    UrdfOptions::default()
}

/// First leaf where `a` and `b` differ by more than TOL (relative to the leaf, or to the
/// largest entry of its array).
fn differ(a: &Value, b: &Value, path: &str, scale: f64) -> Option<String> {
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            let keys: BTreeSet<&String> = x.keys().chain(y.keys()).collect();
            keys.into_iter().find_map(|k| {
                differ(
                    x.get(k).unwrap_or(&Value::Null),
                    y.get(k).unwrap_or(&Value::Null),
                    &format!("{path}.{k}"),
                    0.0,
                )
            })
        }
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => {
            let s = x
                .iter()
                .chain(y)
                .filter_map(Value::as_f64)
                .fold(0.0, |m: f64, v| m.max(v.abs()));
            x.iter()
                .zip(y)
                .enumerate()
                .find_map(|(i, (p, q))| differ(p, q, &format!("{path}[{i}]"), s))
        }
        (Value::Number(p), Value::Number(q)) => {
            let (p, q) = (p.as_f64().unwrap(), q.as_f64().unwrap());
            ((p - q).abs() > TOL * p.abs().max(q.abs()).max(scale))
                .then(|| format!("{path}: {p} vs {q}"))
        }
        _ => (a != b).then(|| format!("{path}: {a} vs {b}")),
    }
}

fn assert_same_model(got: &DriveModel, want: &DriveModel, what: &str) {
    let (g, w) = (
        serde_json::to_value(got).unwrap(),
        serde_json::to_value(want).unwrap(),
    );
    if let Some(d) = differ(&g, &w, "", 0.0) {
        panic!("{what}: the written file's model differs from the updated model at {d}");
    }
}

/// `(name, value)` of every `name="value"` in a line, and the line with the values blanked.
fn attributes(line: &str) -> (Vec<(String, String)>, String) {
    let (mut out, mut skeleton, mut rest) = (Vec::new(), String::new(), line);
    while let Some(eq) = rest.find("=\"") {
        let name_start = rest[..eq]
            .rfind(|c: char| !(c.is_alphanumeric() || c == '_'))
            .map_or(0, |i| i + 1);
        let value_end = eq + 2 + rest[eq + 2..].find('"').unwrap();
        out.push((
            rest[name_start..eq].to_string(),
            rest[eq + 2..value_end].to_string(),
        ));
        skeleton.push_str(&rest[..eq + 2]);
        rest = &rest[value_end..];
    }
    skeleton.push_str(rest);
    (out, skeleton)
}

/// Compare the texts: returns the attributes whose values changed and the tags of the added
/// elements; panics if anything else differs.
fn text_changes(src: &str, out: &str, what: &str) -> (BTreeSet<String>, Vec<String>) {
    let mut added = Vec::new();
    let mut lines: Vec<&str> = Vec::new();
    let mut it = out.lines();
    while let Some(l) = it.next() {
        if l.trim_start()
            .starts_with("<!-- added by feeddrive diagnose: ")
        {
            let e = it.next().unwrap().trim();
            assert!(
                e.starts_with('<') && e.ends_with("/>"),
                "{what}: added `{e}`"
            );
            added.push(e[1..].split(' ').next().unwrap().to_string());
        } else {
            lines.push(l);
        }
    }
    let src_lines: Vec<&str> = src.lines().collect();
    assert_eq!(lines.len(), src_lines.len(), "{what}: lines added or lost");
    assert_eq!(out.ends_with('\n'), src.ends_with('\n'));
    let mut changed = BTreeSet::new();
    for (k, (a, b)) in src_lines.iter().zip(&lines).enumerate() {
        if a == b {
            continue;
        }
        let ((va, sa), (vb, sb)) = (attributes(a), attributes(b));
        assert_eq!(
            sa,
            sb,
            "{what}: line {} changed outside attribute values",
            k + 1
        );
        for ((n, x), (_, y)) in va.iter().zip(&vb) {
            if x != y {
                changed.insert(n.clone());
            }
        }
    }
    (changed, added)
}

/// The attributes a knob acts on, and the element it adds (files without `<preload>`).
fn expected(knob: Knob, on_in_file: bool) -> (Vec<&'static str>, Vec<&'static str>) {
    let mut attrs = match knob {
        Knob::Recalibrate(p) => match p {
            Parameter::NutStiffness => vec!["ball_stiffness_n_per_m"],
            Parameter::ThrustBearingAxial => vec!["axial_n_per_m"],
            Parameter::ThrustBearingRadial => vec!["radial_n_per_m", "tilting_nm_per_rad"],
            Parameter::RadialBearing => vec!["radial_n_per_m"],
            Parameter::Coupling => vec!["torsional_nm_per_rad"],
            Parameter::GuidewayLateral => vec!["lateral_n_per_m"],
            Parameter::GuidewayVertical => vec!["vertical_n_per_m"],
            // every link of the table body: <mass value> and the non-zero inertias
            Parameter::TableMass => vec!["value", "ixx", "iyy", "izz"],
            // motor_rotor and encoder_rotor: <inertia>, masses unchanged
            Parameter::MotorInertia => vec!["ixx", "iyy", "izz"],
            Parameter::ScrewModulus => vec!["young_modulus_pa"],
        },
        Knob::AddEffect(e) => match e {
            Effect::PayloadMass => vec!["mass_kg", "ixx_kgm2", "iyy_kgm2", "izz_kgm2"],
            Effect::NutPreload => vec![],
            Effect::ThrustTorque => vec!["coefficient_m"],
            Effect::CouplingCompliance => vec!["torsional_nm_per_rad"],
            Effect::BearingCompliance => {
                vec!["axial_n_per_m", "radial_n_per_m", "tilting_nm_per_rad"]
            }
            Effect::GuidewayCompliance => vec!["lateral_n_per_m", "vertical_n_per_m"],
            Effect::NutLateralStiffness => vec!["lateral_strength"],
            Effect::ScrewFlexibility => vec!["young_modulus_pa"],
            Effect::CoulombFriction | Effect::Backlash => unreachable!("not a candidate"),
        },
    };
    if matches!(knob, Knob::AddEffect(_)) && !on_in_file {
        attrs.push("enabled");
    }
    let added = match knob {
        Knob::AddEffect(Effect::NutPreload) => vec!["preload"],
        _ => vec![],
    };
    (attrs, added)
}

/// A value well inside the candidate's bounds, away from 1 (no change) and from round numbers.
fn value(c: &Candidate) -> f64 {
    let p = &c.params[0];
    match p.scale {
        Scale::Log => p.lo * (p.hi / p.lo).powf(0.637),
        Scale::Linear => p.lo + 0.637 * (p.hi - p.lo),
    }
}

fn round_trip(name: &str) {
    let path = file(name);
    let src = std::fs::read_to_string(&path).unwrap();
    let dir = path.parent().unwrap();
    let model = urdf::load(&path, &opts()).unwrap().model;
    // unchanged model: unchanged text
    assert_eq!(
        urdf::write_updated(&path, &path, &model, &opts()).unwrap(),
        src
    );
    let mut seen = BTreeSet::new();
    // every candidate of the file's model, and each effect the file has on, switched off first
    // (the `--without` route) so that it is a candidate too
    let mut baselines = vec![(None, model.clone())];
    for e in model.effects.0.iter() {
        let mut b = model.clone();
        b.effects.disable(*e);
        baselines.push((Some(*e), b));
    }
    for (off, baseline) in &baselines {
        for c in candidates(baseline) {
            if off.is_some() && !matches!(c.knob, Knob::AddEffect(e) if Some(e) == *off) {
                continue; // the file's other candidates are covered by the first baseline
            }
            let v = value(&c);
            let updated = apply(baseline, &c, &[v]);
            let what = format!("{name}: {} = {v}", c.id);
            let out = urdf::write_updated(&path, &path, &updated, &opts())
                .unwrap_or_else(|e| panic!("{what}: {e}"));
            let back = urdf::load_from_str(&out, &path, dir, &opts())
                .unwrap_or_else(|e| panic!("{what}: the written file does not load: {e}"));
            assert_same_model(&back.model, &updated, &what);
            let on_in_file = matches!(c.knob, Knob::AddEffect(e) if model.has(e));
            let (changed, added) = text_changes(&src, &out, &what);
            let (want, want_added) = expected(c.knob, on_in_file);
            let want: BTreeSet<String> = want.into_iter().map(String::from).collect();
            assert_eq!(changed, want, "{what}: changed attributes");
            assert_eq!(added, want_added, "{what}: added elements");
            if let Knob::AddEffect(e) = c.knob {
                if !on_in_file {
                    assert!(
                        out.contains(&format!(" {}\"/>", e.id())),
                        "{what}: {e} appended"
                    );
                }
            }
            seen.insert(c.id.clone());
        }
    }
    // every knob was turned: the ten parameters and the eight linear effects
    let mut all: BTreeSet<String> = Parameter::ALL
        .iter()
        .map(|p| format!("parameter:{}", p.name()))
        .collect();
    all.extend(
        Effect::ALL
            .iter()
            .filter(|e| !feeddrive::diagnose::candidates::NONLINEAR.contains(e))
            .map(|e| e.id().to_string()),
    );
    assert_eq!(seen, all, "{name}: knobs covered");
}

#[test]
fn every_candidate_round_trips_through_the_default_drive_file() {
    round_trip("feed_drive.urdf");
}

#[test]
fn every_candidate_round_trips_through_the_y_axis_file() {
    round_trip("feed_drive_y_axis.urdf");
}

#[test]
fn an_effect_element_the_file_lacks_is_added_before_effects() {
    // the default drive without its <payload> element: diagnose's payload-mass then has the
    // table's own mass distribution (candidates::apply), written as a new <payload>
    let path = file("feed_drive.urdf");
    let src = std::fs::read_to_string(&path).unwrap();
    let start = src.find("    <payload ").unwrap();
    let end = start + src[start..].find("/>\n").unwrap() + 3;
    let text = format!("{}{}", &src[..start], &src[end..]);
    let dir = path.parent().unwrap();
    let model = urdf::load_from_str(&text, &path, dir, &opts())
        .unwrap()
        .model;
    assert!(model.payload.is_none());
    let c = candidates(&model)
        .into_iter()
        .find(|c| c.id == "payload-mass")
        .unwrap();
    let updated = apply(&model, &c, &[7.3]);
    let out = urdf::update_str(&text, &path, dir, dir, &updated, &opts()).unwrap();
    let back = urdf::load_from_str(&out, &path, dir, &opts())
        .unwrap()
        .model;
    assert_same_model(&back, &updated, "added payload");
    // 7.3 kg distributed like the 20 kg table: inertia scaled by 7.3/20 (apply's rule)
    let p = back.payload.unwrap().mass;
    assert!((p.mass - 7.3).abs() < 1e-12);
    let s = 7.3 / model.table.mass.mass;
    assert!((p.inertia[(0, 0)] / (s * model.table.mass.inertia[(0, 0)]) - 1.0).abs() < TOL);
    let (changed, added) = text_changes(&text, &out, "added payload");
    assert_eq!(changed, BTreeSet::from(["enabled".to_string()]));
    assert_eq!(added, ["payload"]);
    // the comment and the element sit on their own lines just before <effects>, indented as it
    let at = out.find("    <!-- added by feeddrive diagnose: ").unwrap();
    let next = &out[at..];
    let lines: Vec<&str> = next.lines().take(3).collect();
    assert!(lines[0].ends_with("payload-mass -->"), "{}", lines[0]);
    assert!(lines[1].starts_with("    <payload mass_kg=\"7.3\" com_x_m="));
    assert!(lines[2].starts_with("    <effects enabled="));
}

#[test]
fn an_effect_switched_off_is_removed_from_the_list() {
    // `diagnose --without bearing-compliance` with verdict `none`: the updated model is the
    // baseline, which lacks the effect
    let path = file("feed_drive.urdf");
    let src = std::fs::read_to_string(&path).unwrap();
    let mut m = urdf::load(&path, &opts()).unwrap().model;
    m.effects.disable(Effect::BearingCompliance);
    let out = urdf::write_updated(&path, &path, &m, &opts()).unwrap();
    let back = urdf::load_from_str(&out, &path, path.parent().unwrap(), &opts()).unwrap();
    assert_same_model(&back.model, &m, "bearing-compliance off");
    assert!(!out.contains("bearing-compliance"));
    let (changed, _) = text_changes(&src, &out, "bearing-compliance off");
    assert_eq!(changed, BTreeSet::from(["enabled".to_string()]));
}

fn cannot_write(m: &DriveModel) -> (String, String) {
    match urdf::write_updated(file("feed_drive.urdf"), file("feed_drive.urdf"), m, &opts()) {
        Err(e @ UrdfError::CannotWrite { .. }) => {
            let UrdfError::CannotWrite { field, .. } = &e else {
                unreachable!()
            };
            (field.clone(), e.to_string())
        }
        other => panic!("expected CannotWrite, got {other:?}"),
    }
}

#[test]
fn a_change_the_file_cannot_hold_is_an_error_naming_the_field() {
    let base = urdf::load(file("feed_drive.urdf"), &opts()).unwrap().model;
    // the carriages' positions come from joint origins
    let mut m = base.clone();
    m.guideway.carriages[0].position.x += 0.01;
    let (field, msg) = cannot_write(&m);
    assert!(field.starts_with("guideway.carriages"), "{msg}");
    assert!(
        msg.contains("feed_drive.urdf") && msg.contains("<origin>"),
        "{msg}"
    );
    // the table's centre of mass moved: not a uniform scaling of its links
    let mut m = base.clone();
    m.table.mass.com.z += 0.01;
    let (field, msg) = cannot_write(&m);
    assert_eq!(field, "table.mass.com", "{msg}");
    // mass scaled without the inertia
    let mut m = base.clone();
    m.table.mass.mass *= 1.5;
    let (field, msg) = cannot_write(&m);
    assert_eq!(field, "table.mass.inertia", "{msg}");
    // a renamed link
    let mut m = base.clone();
    m.nut.link = "nut_2".into();
    let (field, msg) = cannot_write(&m);
    assert_eq!(field, "nut.link", "{msg}");
    assert!(msg.contains("renaming"), "{msg}");
    // a payload with products of inertia: <payload> holds ixx iyy izz only
    let mut m = base.clone();
    let p = m.payload.as_mut().unwrap();
    p.mass.inertia[(0, 1)] = 0.01;
    p.mass.inertia[(1, 0)] = 0.01;
    let (field, msg) = cannot_write(&m);
    assert_eq!(field, "payload.mass", "{msg}");
    assert!(msg.contains("diagonal"), "{msg}");
    // an invalid model is refused before anything is written
    let mut m = base;
    m.nut.ball_stiffness = -1.0;
    let e = urdf::write_updated(
        file("feed_drive.urdf"),
        file("feed_drive.urdf"),
        &m,
        &opts(),
    )
    .unwrap_err();
    assert!(matches!(e, UrdfError::Model { .. }), "{e}");
}

#[test]
fn other_parameters_round_trip_too() {
    // fields no candidate turns, through the same writer: angles (written in degrees), a ball
    // set, integers, an optional attribute the file lacks, the servo's `none`, and effect
    // elements written whole
    use feeddrive::model::{BacklashSpec, FrictionSpec};
    let path = file("feed_drive.urdf");
    let src = std::fs::read_to_string(&path).unwrap();
    let base = urdf::load(&path, &opts()).unwrap().model;
    let mut m = base.clone();
    m.nut.helix_angle = 17.9f64.to_radians();
    m.nut.ball_sets[0].phi_end = 261.5f64.to_radians();
    m.nut.ball_sets[0].count = 9;
    m.screw.elements = 36;
    m.motor.damping = 1.25e-3;
    m.servo.as_mut().unwrap().velocity_integral_time = None;
    m.friction = Some(FrictionSpec {
        guideway_coulomb: 12.5,
        bearing_coulomb: 0.04,
        guideway_viscous: 30.0,
        bearing_viscous: 0.0,
        guideway_presliding: 2e-6,
        bearing_presliding: FrictionSpec::DEFAULT_BEARING_PRESLIDING,
        guideway_bristle_damping: 0.0,
        bearing_bristle_damping: 0.0,
    });
    m.backlash = Some(BacklashSpec { width: 3e-6 });
    m.effects.enable(Effect::Backlash);
    let out = urdf::write_updated(&path, &path, &m, &opts()).unwrap();
    let back = urdf::load_from_str(&out, &path, path.parent().unwrap(), &opts()).unwrap();
    assert_same_model(&back.model, &m, "other parameters");
    let (changed, added) = text_changes(&src, &out, "other parameters");
    let want: BTreeSet<String> = [
        "helix_angle_deg",
        "phi_end_deg",
        "count",
        "elements",
        "damping_nms_per_rad",
        "velocity_integral_time_s",
        "enabled",
    ]
    .into_iter()
    .map(String::from)
    .collect();
    assert_eq!(changed, want);
    assert_eq!(added, ["friction", "backlash"]);
    assert!(out.contains(" helix_angle_deg=\"17.9\""), "degrees written");
    assert!(out.contains(" velocity_integral_time_s=\"none\""));
    // `motor.damping` went to <motor>, not to <coupling>'s attribute of the same name
    assert!(out.contains(
        "<motor link=\"motor_rotor\" joint=\"motor_joint\" damping_nms_per_rad=\"0.00125\"/>"
    ));
}

#[test]
fn written_elsewhere_the_meshes_are_still_found() {
    // diagnose writes DIR/updated_model.urdf: the relative mesh names are rebased onto DIR
    // (checked by loading the file there, with its meshes read)
    let path = file("feed_drive.urdf");
    let src = std::fs::read_to_string(&path).unwrap();
    let dir = std::env::temp_dir().join(format!("feeddrive_urdf_update_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let target = dir.join("updated_model.urdf");
    let mut m = urdf::load(&path, &opts()).unwrap().model;
    m.coupling.torsional_stiffness *= 0.61;
    let out = urdf::write_updated(&path, &target, &m, &opts()).unwrap();
    std::fs::write(&target, &out).unwrap();
    let back = urdf::load(&target, &opts()).unwrap();
    assert_same_model(&back.model, &m, "written elsewhere");
    let (changed, _) = text_changes(&src, &out, "written elsewhere");
    assert_eq!(
        changed,
        BTreeSet::from(["torsional_nm_per_rad".to_string(), "filename".to_string()])
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_preload_without_its_reference_keeps_it() {
    // `<preload preload_n="500"/>`: the reference preload defaults to 500 N (preload +
    // residual). diagnose's nut-preload keeps the reference and fits the preload, so the
    // written element must now state the reference, which it lacked
    let path = file("feed_drive.urdf");
    let src = std::fs::read_to_string(&path).unwrap();
    let at = src.find("    <effects enabled=").unwrap();
    let text = format!(
        "{}    <preload preload_n=\"500\"/>\n{}",
        &src[..at],
        &src[at..]
    );
    let dir = path.parent().unwrap();
    let model = urdf::load_from_str(&text, &path, dir, &opts())
        .unwrap()
        .model;
    assert_eq!(model.preload.as_ref().unwrap().reference_preload, 500.0);
    let c = candidates(&model)
        .into_iter()
        .find(|c| c.id == "nut-preload")
        .unwrap();
    let updated = apply(&model, &c, &[230.0]);
    let out = urdf::update_str(&text, &path, dir, dir, &updated, &opts()).unwrap();
    let back = urdf::load_from_str(&out, &path, dir, &opts())
        .unwrap()
        .model;
    assert_same_model(&back, &updated, "preload without reference");
    assert!(out.contains("<preload preload_n=\"230\" reference_preload_n=\"500\"/>"));
}
