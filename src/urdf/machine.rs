//! A machine's own URDF with ball-screw drives declared on its prismatic joints.
//!
//! A machine file is a plain URDF (links, joints, inertials of the whole machine) plus one
//! `<feed_drive joint="…">` element per driven axis. Such an element turns the named prismatic
//! joint into a ball-screw drive: its parameters are the children of the stand-alone drive
//! file's `<feed_drive>` (same schema: `<screw>`, `<nut>`, `<thrust_bearing>`,
//! `<radial_bearing>`, `<coupling>`, `<guideway>`, `<servo>`, effects …), but without the link
//! and joint names, because the drive's motor rotor, screw, nut and carriages are generated:
//!
//! * the **frame** is the joint's parent link; the drive frame (screw axis = x, origin at the
//!   thrust bearing) lies on the joint axis through the joint origin, `table_position_at_zero_m`
//!   behind it, so that the nut centre's distance from the thrust bearing is
//!   `x_t = q + table_position_at_zero_m` for the joint value `q`;
//! * the **table** is the joint's child link with everything fixed to it (links joined by fixed
//!   joints, merged as in the stand-alone loader), its mass and inertia from their inertials;
//! * the motor rotor (`motor_inertia_kgm2`, `motor_mass_kg`), the screw (its mass from
//!   `<screw>`'s density and nominal diameter), the nut and four carriages
//!   (`carriage_spacing_m` along the axis, `rail_spacing_m` across, `carriage_height_m` above
//!   the screw axis) are generated.
//!
//! Attributes of `<feed_drive>` in a machine file (defaults in brackets): `joint` (required),
//! `version` ["1"], `table_position_at_zero_m` [the joint's range centred on the screw:
//! `L/2 − (lower + upper)/2`], `motor_inertia_kgm2` [1.815e-4, the default drive's rotor and
//! encoder], `motor_mass_kg` [1.5], `carriage_spacing_m` [0.12], `rail_spacing_m` [0.18],
//! `carriage_height_m` [0.02].
//!
//! The joint's limits are the travel: they must keep the nut on the screw
//! (`nut length/2 ≤ x_t ≤ L − nut length/2`); anything else is an error that names the file,
//! the joint, its limits, the nut positions they give and what was expected. Each drive is
//! then loaded as a stand-alone drive file generated from these parts, with the `<feed_drive>`
//! element's text placed on its own line numbers, so that an error in its parameters names the
//! machine file's line.
//!
//! The rest of the machine (links and joints that are no drive) is described by [`Machine::tree`]
//! and [`Machine::robot`]; [`crate::sim::MachineSim`] builds the whole machine in one Rapier
//! f64 world. (`rapier3d-urdf` 0.36 builds f32 bodies only, and its dependency would have to
//! be renamed to the f64 crate; the machine reuses this crate's own parsing, checks and located
//! errors instead, on `urdf-rs` and `roxmltree`.)

use super::error::{Location, UrdfError};
use super::tree::{pose, Tree};
use super::xml::{attr, Doc, El};
use super::{UrdfDrive, UrdfOptions};
use crate::model::{MassProperties, Range};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Attributes of `<feed_drive>` in a machine file.
const ROOT_ATTRIBUTES: &[&str] = &[
    "joint",
    "version",
    "table_position_at_zero_m",
    "motor_inertia_kgm2",
    "motor_mass_kg",
    "carriage_spacing_m",
    "rail_spacing_m",
    "carriage_height_m",
];

/// Names of the generated parts in each drive's model (and in its Rapier handles).
pub mod parts {
    /// The frame (the joint's parent link).
    pub const FRAME: &str = "frame";
    /// The motor rotor.
    pub const MOTOR: &str = "motor_rotor";
    /// The motor's revolute joint.
    pub const MOTOR_JOINT: &str = "motor_joint";
    /// The screw.
    pub const SCREW: &str = "screw";
    /// The screw's revolute joint.
    pub const SCREW_JOINT: &str = "screw_joint";
    /// The table (the joint's child link and what is fixed to it).
    pub const TABLE: &str = "table";
    /// The table's prismatic joint (the machine's joint).
    pub const TABLE_JOINT: &str = "table_joint";
    /// The nut (fixed to the table).
    pub const NUT: &str = "nut";
}

/// A ball-screw drive on one prismatic joint of a machine.
#[derive(Debug, Clone)]
pub struct JointDrive {
    /// The machine's joint it drives.
    pub joint: String,
    /// The joint's parent link: the drive's frame.
    pub parent_link: String,
    /// The joint's child link: the drive's table.
    pub child_link: String,
    /// The generated stand-alone drive (model, its own small tree of frame, motor rotor, screw
    /// and table).
    pub drive: UrdfDrive,
    /// The drive frame (screw axis = x, origin at the thrust bearing) in the parent link's
    /// frame.
    pub frame_in_parent: Isometry3<f64>,
    /// The drive's table frame (nut centre) in the child link's frame: a rotation only (the
    /// child link's origin is the nut centre).
    pub table_in_child: UnitQuaternion<f64>,
    /// The nut centre's distance from the thrust bearing at joint value 0 \[m\].
    pub table_position_at_zero: f64,
    /// The joint's limits (lower, upper) \[m\].
    pub limits: (f64, f64),
}

impl JointDrive {
    /// The table position `x_t` \[m\] (nut centre from the thrust bearing) at joint value `q`.
    #[must_use]
    pub fn table_position(&self, q: f64) -> f64 {
        q + self.table_position_at_zero
    }

    /// The joint value at table position `x_t` \[m\].
    #[must_use]
    pub fn joint_value(&self, x_t: f64) -> f64 {
        x_t - self.table_position_at_zero
    }

    /// World pose of the drive frame with the parent link at `parent_world`.
    #[must_use]
    pub fn frame_pose(&self, parent_world: &Isometry3<f64>) -> Isometry3<f64> {
        parent_world * self.frame_in_parent
    }
}

/// A machine file: the whole machine's URDF and the drives declared on its joints.
#[derive(Debug, Clone)]
pub struct Machine {
    /// The standard URDF content of the whole machine.
    pub robot: urdf_rs::Robot,
    /// The machine's links grouped into rigid bodies (fixed joints merged).
    pub tree: Tree,
    /// The drives, in the order of the file.
    pub drives: Vec<JointDrive>,
    /// The file it came from.
    pub file: PathBuf,
    /// Directory against which mesh file names are resolved.
    pub dir: PathBuf,
}

impl Machine {
    /// The drive on joint `joint`, if there is one.
    #[must_use]
    pub fn drive(&self, joint: &str) -> Option<&JointDrive> {
        self.drives.iter().find(|d| d.joint == joint)
    }
}

/// Load a machine file.
pub fn load_machine(path: impl AsRef<Path>, opts: &UrdfOptions) -> Result<Machine, UrdfError> {
    let path = path.as_ref();
    let (text, dir) = super::read_drive_text(path)?;
    load_machine_from_str(&text, path, &dir, opts)
}

/// Load a machine from text; `file` names it in errors, `dir` resolves mesh files.
pub fn load_machine_from_str(
    text: &str,
    file: &Path,
    dir: &Path,
    opts: &UrdfOptions,
) -> Result<Machine, UrdfError> {
    if text.len() as u64 > crate::limits::MAX_DRIVE_FILE_BYTES {
        return Err(UrdfError::Read {
            file: file.to_path_buf(),
            problem: crate::limits::ReadTextError::TooLarge {
                limit: crate::limits::MAX_DRIVE_FILE_BYTES,
                what: "the bound on drive files",
            },
        });
    }
    let xdoc = super::parse_xml(text, file)?;
    let doc = Doc {
        doc: &xdoc,
        file: Arc::new(file.to_path_buf()),
    };
    super::xml::check_depth(&doc, crate::limits::MAX_XML_DEPTH)?;
    super::xml::check_attribute_lengths(&doc)?;
    let root = doc.el(xdoc.root_element());
    if root.name() != "robot" {
        return Err(UrdfError::Urdf {
            at: root.at(),
            message: format!("the root element is <{}>; expected <robot>", root.name()),
        });
    }
    let index = super::standard::check(&root, dir, opts)?;
    let file_loc = doc.file_only();
    let link_loc = |l: &str| {
        index
            .links
            .get(l)
            .map_or_else(|| file_loc.clone(), |n| doc.at(*n))
    };
    let joint_loc = |j: &str| {
        index
            .joints
            .get(j)
            .map_or_else(|| file_loc.clone(), |n| doc.at(*n))
    };
    let robot = urdf_rs::read_from_string(text).map_err(|e| UrdfError::Urdf {
        at: file_loc.clone(),
        message: e.to_string(),
    })?;
    let tree = Tree::build(&robot, &file_loc, &link_loc, &joint_loc)?;
    let fds = root.children("feed_drive");
    if fds.is_empty() {
        return Err(UrdfError::MissingElement {
            at: root.at(),
            element: "feed_drive",
            parent: "robot".into(),
            expected: "at least one <feed_drive joint=\"…\"> on a prismatic joint of the machine"
                .into(),
        });
    }
    let mut drives: Vec<JointDrive> = Vec::new();
    for fd in &fds {
        let d = joint_drive(text, fd, &robot, &tree, file, dir, &joint_loc)?;
        if let Some(first) = drives.iter().find(|o| o.joint == d.joint) {
            return Err(fd.bad(
                "joint",
                &d.joint,
                format!(
                    "a joint no other <feed_drive> drives (joint `{}` already has one)",
                    first.joint
                ),
            ));
        }
        drives.push(d);
    }
    Ok(Machine {
        robot,
        tree,
        drives,
        file: file.to_path_buf(),
        dir: dir.to_path_buf(),
    })
}

/// The rotation that turns the x axis into `axis` (unit): the shortest one, or half a turn
/// about z for `−x`.
fn axis_rotation(axis: &Vector3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::rotation_between(&Vector3::x(), axis).unwrap_or_else(|| {
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI)
    })
}

/// Reject an attribute that the generated parts supply.
fn generated(e: &El, attrs: &[&str]) -> Result<(), UrdfError> {
    for a in attrs {
        if let Some(v) = attr(e.node, a) {
            return Err(e.bad(
                a,
                v,
                format!(
                    "no `{a}` on <{}> in a machine file: a drive on a joint generates its motor, \
                     screw, nut, table and carriages (remove the attribute)",
                    e.name()
                ),
            ));
        }
    }
    Ok(())
}

/// One `<feed_drive joint="…">`: checks against the machine, generated drive file, loaded.
fn joint_drive(
    text: &str,
    fd: &El,
    robot: &urdf_rs::Robot,
    tree: &Tree,
    file: &Path,
    dir: &Path,
    joint_loc: &dyn Fn(&str) -> Location,
) -> Result<JointDrive, UrdfError> {
    use Range::*;
    fd.only_attributes(ROOT_ATTRIBUTES)?;
    if let Some(v) = attr(fd.node, "version") {
        if v.trim() != "1" {
            return Err(fd.bad("version", v, "1 (the only version of the extension)"));
        }
    }
    let jname = fd.str(
        "joint",
        "the name of the machine's prismatic joint this drive moves (a stand-alone drive file \
         with its own links loads with urdf::load)",
    )?;
    let Some(j) = robot.joints.iter().find(|j| j.name == jname) else {
        let mut names: Vec<&str> = robot
            .joints
            .iter()
            .filter(|j| matches!(j.joint_type, urdf_rs::JointType::Prismatic))
            .map(|j| j.name.as_str())
            .collect();
        names.sort_unstable();
        return Err(fd.bad(
            "joint",
            jname,
            format!(
                "the name of a prismatic joint of this file (prismatic joints: [{}])",
                crate::limits::list(&names)
            ),
        ));
    };
    if !matches!(j.joint_type, urdf_rs::JointType::Prismatic) {
        return Err(UrdfError::BadJoint {
            at: joint_loc(jname),
            joint: jname.to_string(),
            referenced_by: format!("<feed_drive joint=\"{jname}\"> at line {}", fd.at().line),
            problem: format!(
                "type = \"{}\"; expected prismatic (a ball-screw drive moves its table along a line)",
                super::assemble::type_name(&j.joint_type)
            ),
        });
    }
    let axis = Vector3::from(j.axis.xyz.0);
    let axis = axis
        .try_normalize(1e-12)
        .ok_or_else(|| UrdfError::BadJoint {
            at: joint_loc(jname),
            joint: jname.to_string(),
            referenced_by: format!("<feed_drive joint=\"{jname}\">"),
            problem: "axis (0, 0, 0); expected a direction".into(),
        })?;
    let (lo, hi) = (j.limit.lower, j.limit.upper);
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        return Err(UrdfError::BadJoint {
            at: joint_loc(jname),
            joint: jname.to_string(),
            referenced_by: format!("<feed_drive joint=\"{jname}\">"),
            problem: format!(
                "limits [{lo}, {hi}] m; expected finite limits lower < upper: they are the \
                 drive's travel"
            ),
        });
    }
    // the parameters that the generated parts need
    for e in fd.elements() {
        match e.name().as_str() {
            "screw" => generated(&e, &["link", "joint"])?,
            "motor" => generated(&e, &["link", "joint"])?,
            "nut" => generated(&e, &["link"])?,
            "table" => generated(&e, &["link", "joint"])?,
            "guideway" => {
                if let Some(c) = e.elements().first() {
                    return Err(UrdfError::UnexpectedElement {
                        at: c.at(),
                        element: c.name(),
                        parent: "guideway".into(),
                        expected: "no children: a drive on a joint generates its four carriages \
                                   (carriage_spacing_m, rail_spacing_m, carriage_height_m on \
                                   <feed_drive>)"
                            .into(),
                    });
                }
            }
            _ => {}
        }
    }
    let screw = fd.child(
        "screw",
        "<screw length_m=\"…\" lead_m=\"…\" …/> (the drive's screw)",
    )?;
    let length = screw.f64("length_m", Positive)?;
    let d_nom = screw.f64("nominal_diameter_m", Positive)?;
    let rho = screw.f64("density_kg_per_m3", Positive)?;
    let nut = fd.child("nut", "<nut length_m=\"…\" …> (the drive's nut)")?;
    let nut_len = nut.f64("length_m", Positive)?;
    let x_off = match fd.opt_f64("table_position_at_zero_m", Finite)? {
        Some(x) => x,
        None => 0.5 * length - 0.5 * (lo + hi),
    };
    let (t_lo, t_hi) = (lo + x_off, hi + x_off);
    let (min, max) = (0.5 * nut_len, length - 0.5 * nut_len);
    if t_lo < min || t_hi > max {
        return Err(UrdfError::BadJoint {
            at: joint_loc(jname),
            joint: jname.to_string(),
            referenced_by: format!("<feed_drive joint=\"{jname}\"> at line {}", fd.at().line),
            problem: format!(
                "limits [{lo}, {hi}] m put the nut centre at [{t_lo:.4}, {t_hi:.4}] m from the \
                 thrust bearing (table_position_at_zero_m = {x_off}); expected within \
                 [{min:.4}, {max:.4}] m (the {length} m screw less half the {nut_len} m nut at \
                 each end): shorten the limits, lengthen <screw length_m>, or move the screw \
                 with table_position_at_zero_m"
            ),
        });
    }
    let motor_j = fd
        .opt_f64("motor_inertia_kgm2", Positive)?
        .unwrap_or(1.815e-4);
    let motor_m = fd.opt_f64("motor_mass_kg", Positive)?.unwrap_or(1.5);
    let c_sp = fd.opt_f64("carriage_spacing_m", Positive)?.unwrap_or(0.12);
    let r_sp = fd.opt_f64("rail_spacing_m", Positive)?.unwrap_or(0.18);
    let c_h = fd.opt_f64("carriage_height_m", Finite)?.unwrap_or(0.02);
    // the table: the child link's body (it and what is fixed to it), in the table frame
    let child = j.child.link.clone();
    let body = tree
        .body_of(&child)
        .map(|b| &tree.bodies[b])
        .ok_or_else(|| UrdfError::BadJoint {
            at: joint_loc(jname),
            joint: jname.to_string(),
            referenced_by: "the machine's tree".into(),
            problem: format!("child link `{child}` is not in the tree"),
        })?;
    let rot = axis_rotation(&axis);
    let table_mass = body.mass.transformed(
        &rot.inverse().to_rotation_matrix().into_inner(),
        &Vector3::zeros(),
    );
    let gen = drive_text(
        text,
        fd,
        &Generated {
            name: jname,
            table: &table_mass,
            travel: (t_lo, t_hi),
            screw_length: length,
            screw_mass: rho * std::f64::consts::PI / 4.0 * d_nom * d_nom * length,
            screw_diameter: d_nom,
            motor_inertia: motor_j,
            motor_mass: motor_m,
            carriages: (c_sp, r_sp, c_h),
        },
    )?;
    let drive = super::load_from_str(
        &gen,
        file,
        dir,
        &UrdfOptions {
            check_meshes: false,
        },
    )?;
    let origin = pose(&j.origin);
    Ok(JointDrive {
        joint: jname.to_string(),
        parent_link: j.parent.link.clone(),
        child_link: child,
        drive,
        frame_in_parent: origin
            * Isometry3::from_parts(Translation3::identity(), rot)
            * Translation3::new(-x_off, 0.0, 0.0),
        table_in_child: rot,
        table_position_at_zero: x_off,
        limits: (lo, hi),
    })
}

/// What the generated parts are made of.
struct Generated<'a> {
    name: &'a str,
    table: &'a MassProperties,
    travel: (f64, f64),
    screw_length: f64,
    screw_mass: f64,
    screw_diameter: f64,
    motor_inertia: f64,
    motor_mass: f64,
    /// Carriage spacing along the axis, rail spacing, height above the screw axis \[m\].
    carriages: (f64, f64, f64),
}

fn inertial(m: &MassProperties) -> String {
    let i = &m.inertia;
    format!(
        "<inertial><origin xyz=\"{:e} {:e} {:e}\" rpy=\"0 0 0\"/><mass value=\"{:e}\"/>\
         <inertia ixx=\"{:e}\" ixy=\"{:e}\" ixz=\"{:e}\" iyy=\"{:e}\" iyz=\"{:e}\" izz=\"{:e}\"/>\
         </inertial>",
        m.com.x,
        m.com.y,
        m.com.z,
        m.mass,
        i[(0, 0)],
        i[(0, 1)],
        i[(0, 2)],
        i[(1, 1)],
        i[(1, 2)],
        i[(2, 2)]
    )
}

/// `text[a..b]`, or an error located at `fd` where the element's text cannot be cut there (an
/// element written in a way the generator does not expect, e.g. with a namespace prefix).
fn sub<'t>(text: &'t str, a: usize, b: usize, fd: &El) -> Result<&'t str, UrdfError> {
    text.get(a..b).ok_or_else(|| UrdfError::Urdf {
        at: fd.at(),
        message: "the <feed_drive> element's text could not be rewritten into the drive's \
                  generated file; expected plain elements without namespace prefixes"
            .into(),
    })
}

/// The stand-alone drive file of one joint drive: the generated links and joints on the first
/// line, the machine's `<feed_drive>` text (with the generated link names inserted, no new
/// lines) on its own line numbers.
fn drive_text(text: &str, fd: &El, g: &Generated) -> Result<String, UrdfError> {
    use parts::*;
    let diag = |m: f64, ixx: f64, iyy: f64, com_x: f64| MassProperties {
        mass: m,
        com: Vector3::new(com_x, 0.0, 0.0),
        inertia: nalgebra::Matrix3::from_diagonal(&Vector3::new(ixx, iyy, iyy)),
    };
    let (l, ms, d) = (g.screw_length, g.screw_mass, g.screw_diameter);
    let screw = diag(ms, ms * d * d / 8.0, ms * l * l / 12.0, 0.5 * l);
    // a rotor of 0.1 m length: lateral inertia of a cylinder with the polar inertia given
    let rotor = diag(
        g.motor_mass,
        g.motor_inertia,
        0.5 * g.motor_inertia + g.motor_mass * 0.01 / 12.0,
        0.0,
    );
    let lim = "<limit lower=\"-1e6\" upper=\"1e6\" effort=\"10\" velocity=\"350\"/>";
    let mut head = String::new();
    let _ = write!(
        head,
        "<?xml version=\"1.0\"?><robot name=\"{name}_drive\"><link name=\"{FRAME}\"/>\
         <link name=\"{MOTOR}\">{}</link><link name=\"{SCREW}\">{}</link>\
         <link name=\"{TABLE}\">{}</link><link name=\"{NUT}\"/>",
        inertial(&rotor),
        inertial(&screw),
        inertial(g.table),
        name = g.name,
    );
    for k in 1..=4 {
        let _ = write!(head, "<link name=\"carriage_{k}\"/>");
    }
    let _ = write!(
        head,
        "<joint name=\"{MOTOR_JOINT}\" type=\"revolute\"><parent link=\"{FRAME}\"/>\
         <child link=\"{MOTOR}\"/><origin xyz=\"-0.08 0 0\"/><axis xyz=\"1 0 0\"/>{lim}</joint>\
         <joint name=\"{SCREW_JOINT}\" type=\"revolute\"><parent link=\"{FRAME}\"/>\
         <child link=\"{SCREW}\"/><axis xyz=\"1 0 0\"/>{lim}</joint>\
         <joint name=\"{TABLE_JOINT}\" type=\"prismatic\"><parent link=\"{FRAME}\"/>\
         <child link=\"{TABLE}\"/><axis xyz=\"1 0 0\"/><limit lower=\"{:e}\" upper=\"{:e}\" \
         effort=\"1e5\" velocity=\"10\"/></joint>\
         <joint name=\"nut_joint\" type=\"fixed\"><parent link=\"{TABLE}\"/>\
         <child link=\"{NUT}\"/></joint>",
        g.travel.0, g.travel.1
    );
    let (cs, rs, ch) = g.carriages;
    for (k, (sx, sy)) in [(1.0, 1.0), (-1.0, 1.0), (1.0, -1.0), (-1.0, -1.0)]
        .iter()
        .enumerate()
    {
        let _ = write!(
            head,
            "<joint name=\"carriage_{}_joint\" type=\"fixed\"><parent link=\"{TABLE}\"/>\
             <child link=\"carriage_{}\"/><origin xyz=\"{:e} {:e} {:e}\"/></joint>",
            k + 1,
            k + 1,
            sx * cs / 2.0,
            sy * rs / 2.0,
            ch
        );
    }
    // the machine's <feed_drive> text with the generated names inserted
    let range = fd.node.range();
    let mut edits: Vec<(usize, usize, String)> = Vec::new();
    // the opening tag: replaced, its line breaks kept
    let open_end = {
        let from = fd
            .node
            .attributes()
            .map(|a| a.range().end)
            .max()
            .unwrap_or(range.start + 1);
        from + sub(text, from, range.end, fd)?.find('>').unwrap_or(0)
    };
    let breaks = "\n".repeat(sub(text, range.start, open_end, fd)?.matches('\n').count());
    let mut open = format!("<feed_drive version=\"1\" base_link=\"{FRAME}\"{breaks}>");
    let has = |t: &str| fd.elements().iter().any(|e| e.name() == t);
    if !has("motor") {
        let _ = write!(open, "<motor link=\"{MOTOR}\" joint=\"{MOTOR_JOINT}\"/>");
    }
    if !has("table") {
        let _ = write!(open, "<table link=\"{TABLE}\" joint=\"{TABLE_JOINT}\"/>");
    }
    edits.push((range.start, open_end + 1, open));
    let carriages: String = (1..=4)
        .map(|k| format!("<carriage link=\"carriage_{k}\"/>"))
        .collect();
    for e in fd.elements() {
        let tag = e.name();
        let at = e.node.range().start + 1 + tag.len();
        let names = match tag.as_str() {
            "screw" => format!(" link=\"{SCREW}\" joint=\"{SCREW_JOINT}\""),
            "motor" => format!(" link=\"{MOTOR}\" joint=\"{MOTOR_JOINT}\""),
            "table" => format!(" link=\"{TABLE}\" joint=\"{TABLE_JOINT}\""),
            "nut" => format!(" link=\"{NUT}\""),
            "guideway" => {
                let r = e.node.range();
                let slice = sub(text, r.start, r.end, fd)?;
                if slice.ends_with("/>") {
                    edits.push((r.end - 2, r.end, format!(">{carriages}</guideway>")));
                } else if let Some(p) = slice.rfind("</") {
                    edits.push((r.start + p, r.start + p, carriages.clone()));
                }
                continue;
            }
            _ => continue,
        };
        edits.push((at, at, names));
    }
    edits.sort_by_key(|e| e.0);
    let mut body = String::new();
    let mut pos = range.start;
    for (a, b, s) in edits {
        body.push_str(sub(text, pos, a, fd)?);
        body.push_str(&s);
        pos = b;
    }
    body.push_str(sub(text, pos, range.end, fd)?);
    // on the machine file's line numbers
    let at = fd.at();
    let mut out = head;
    out.push_str(&"\n".repeat(at.line.max(1) as usize - 1));
    out.push_str(&" ".repeat(at.col.max(1) as usize - 1));
    out.push_str(&body);
    out.push_str("</robot>\n");
    Ok(out)
}
