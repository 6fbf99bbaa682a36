//! URDF + `<feed_drive>` extension → a validated [`DriveModel`] and Rapier bodies.
//!
//! The standard part (links, inertials, joints, geometry) is parsed by `urdf-rs`; the file is
//! first checked for well-formedness with `roxmltree`, which also reads the `<feed_drive>`
//! extension (urdf-rs drops unknown elements) and gives line:column positions for errors
//! (urdf-rs alone cannot).
//!
//! Links joined by fixed joints are merged into one rigid body (mass properties combined by the
//! parallel-axis theorem): the default drive's ten links become four bodies (frame, motor rotor
//! with encoder, screw, table with nut and four carriages).
//!
//! Ignored URDF content: `<material>`, `<transmission>`, `<gazebo>`, joint `<dynamics>`,
//! `<calibration>`, `<mimic>`, `<safety_controller>`. Mesh files are checked for existence
//! (relative to the URDF file; `package://` URIs are not supported and are reported).
//! Joint types `floating`, `planar` and `spherical` are rejected. A revolute or prismatic joint
//! needs its `<limit>` (URDF requires it; urdf-rs would lock the joint at `[0, 0]`).
//!
//! [`write_updated`] goes the other way: it writes a changed model (what `diagnose` found) back
//! into the file it came from, keeping the rest of the text byte for byte.
//!
//! Every error on bad input is a [`UrdfError`] that names the file, line:column (where the
//! element is known), the element or attribute, the value and what was expected; nothing in the
//! loader panics on user input (`tests/urdf_errors.rs` has one test per case).

mod assemble;
mod error;
mod extension;
pub mod machine;
mod mesh;
pub mod rapier;
mod schema;
mod sources;
mod standard;
mod tree;
mod update;
mod xml;

pub use error::{Location, UrdfError};
pub use machine::{load_machine, load_machine_from_str, JointDrive, Machine};
pub use rapier::{RapierHandles, RapierOptions};
pub(crate) use tree::pose as urdf_pose;
pub use tree::{Body, Tree};
pub use update::{update_str, write_updated, ROUND_TRIP_TOLERANCE};

use crate::model::DriveModel;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use xml::Doc;

/// Options of the URDF loader.
#[derive(Debug, Clone)]
pub struct UrdfOptions {
    /// Check that every mesh file a link names exists, and that collision meshes are readable
    /// .obj or .stl files (default: true).
    pub check_meshes: bool,
}

impl Default for UrdfOptions {
    fn default() -> Self {
        UrdfOptions { check_meshes: true }
    }
}

/// A loaded drive file: the model plus what the Rapier builder needs.
#[derive(Debug, Clone)]
pub struct UrdfDrive {
    /// The validated model.
    pub model: DriveModel,
    /// The standard URDF content.
    pub robot: urdf_rs::Robot,
    /// Links grouped into rigid bodies.
    pub tree: Tree,
    /// The file it came from.
    pub file: PathBuf,
    /// Directory against which mesh file names are resolved.
    pub dir: PathBuf,
    /// Values that are valid but implausible ([`DriveModel::warnings`]), each located in
    /// the file, e.g. `drive.urdf:18:5: <screw young_modulus_pa="210">: … given in GPa?`.
    pub warnings: Vec<String>,
}

impl DriveModel {
    /// Load and validate a drive from a URDF file with a `<feed_drive>` extension.
    pub fn from_urdf_file(path: impl AsRef<Path>, opts: &UrdfOptions) -> Result<Self, UrdfError> {
        Ok(load(path, opts)?.model)
    }
}

/// Load a drive file.
pub fn load(path: impl AsRef<Path>, opts: &UrdfOptions) -> Result<UrdfDrive, UrdfError> {
    let path = path.as_ref();
    let (text, dir) = read_drive_text(path)?;
    load_from_str(&text, path, &dir, opts)
}

/// The text of drive or machine file `path` (within [`crate::limits::MAX_DRIVE_FILE_BYTES`])
/// and the directory its relative mesh paths start from.
pub(crate) fn read_drive_text(path: &Path) -> Result<(String, PathBuf), UrdfError> {
    let text = crate::limits::read_text(
        path,
        crate::limits::MAX_DRIVE_FILE_BYTES,
        "the bound on drive files",
    )
    .map_err(|problem| match problem {
        crate::limits::ReadTextError::Io(source) => UrdfError::Io {
            file: path.to_path_buf(),
            source,
        },
        problem => UrdfError::Read {
            file: path.to_path_buf(),
            problem,
        },
    })?;
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    Ok((text, dir))
}

/// What the file should have held where a roxmltree error occurred.
fn xml_expectation(e: &roxmltree::Error) -> &'static str {
    use roxmltree::Error::*;
    match e {
        NoRootNode => "a <robot> element (is the file empty?)",
        NodesLimitReached => "at most 1 000 000 XML nodes (see docs/limits.md)",
        UnclosedRootNode => "the file to end with </robot> (is it truncated?)",
        UnexpectedEndOfStream => "the file to go on (is it truncated?)",
        UnexpectedCloseTag(..) => "each element closed by its own end tag",
        DuplicatedAttribute(..) => "each attribute once per element",
        _ => "well-formed XML (https://www.w3.org/TR/xml/)",
    }
}

/// Load a drive from text; `file` names it in errors, `dir` resolves mesh files.
///
/// The stages, each with located errors: XML well-formedness (roxmltree), the standard URDF part
/// (links, inertials, geometry, meshes, joints), the `<feed_drive>` extension against its schema,
/// the names it uses, the kinematic tree (merging fixed links), the drive's structure (joint
/// types, parents, axes, what hangs on the table) and finally [`DriveModel::validate`], whose
/// errors are traced back to the file's elements and attributes.
pub fn load_from_str(
    text: &str,
    file: &Path,
    dir: &Path,
    opts: &UrdfOptions,
) -> Result<UrdfDrive, UrdfError> {
    if text.len() as u64 > crate::limits::MAX_DRIVE_FILE_BYTES {
        return Err(UrdfError::Read {
            file: file.to_path_buf(),
            problem: crate::limits::ReadTextError::TooLarge {
                limit: crate::limits::MAX_DRIVE_FILE_BYTES,
                what: "the bound on drive files",
            },
        });
    }
    let xdoc = parse_xml(text, file)?;
    let doc = Doc {
        doc: &xdoc,
        file: Arc::new(file.to_path_buf()),
    };
    // before urdf-rs, which reads nested elements recursively
    xml::check_depth(&doc, crate::limits::MAX_XML_DEPTH)?;
    xml::check_attribute_lengths(&doc)?;
    let root = doc.el(xdoc.root_element());
    if root.name() != "robot" {
        return Err(UrdfError::Urdf {
            at: root.at(),
            message: format!("the root element is <{}>; expected <robot>", root.name()),
        });
    }
    let index = standard::check(&root, dir, opts)?;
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
    let fd = root.child(
        "feed_drive",
        "the feeddrive extension <feed_drive version=\"1\" base_link=\"…\"> (see the crate docs)",
    )?;
    let ext = extension::parse(&fd)?;
    // urdf-rs reads the standard part; what it could complain about was checked above.
    let robot = urdf_rs::read_from_string(text).map_err(|e| UrdfError::Urdf {
        at: file_loc.clone(),
        message: e.to_string(),
    })?;
    assemble::check_names(&ext, &robot)?;
    let tree = Tree::build(&robot, &file_loc, &link_loc, &joint_loc)?;
    let places = assemble::Places { joint: &joint_loc };
    let model = assemble::model(ext, &robot, &tree, &places)?;
    model
        .validate()
        .map_err(|e| sources::model_error(e, &doc, &fd, &model, &tree))?;
    let warnings = model
        .warnings()
        .iter()
        .map(|w| sources::located_warning(w, &doc, &fd, &model, &tree))
        .collect();
    Ok(UrdfDrive {
        warnings,
        model,
        robot,
        tree,
        file: file.to_path_buf(),
        dir: dir.to_path_buf(),
    })
}

/// Parse `text` as XML with the crate's bounds, errors located in `file`.
pub(crate) fn parse_xml<'i>(
    text: &'i str,
    file: &Path,
) -> Result<roxmltree::Document<'i>, UrdfError> {
    let parse_opts = roxmltree::ParsingOptions {
        nodes_limit: crate::limits::MAX_XML_NODES,
        ..Default::default()
    };
    roxmltree::Document::parse_with_options(text, parse_opts).map_err(|e| {
        use roxmltree::Error::{UnclosedRootNode, UnexpectedEndOfStream};
        let (line, col) = match e {
            // roxmltree reports these at 1:1; the problem is at the end of the text
            UnclosedRootNode | UnexpectedEndOfStream => {
                let last = text.rsplit('\n').next().unwrap_or("");
                (
                    text.matches('\n').count() as u32 + 1,
                    last.chars().count() as u32 + 1,
                )
            }
            _ => (e.pos().row, e.pos().col),
        };
        UrdfError::Xml {
            at: Location {
                file: Arc::new(file.to_path_buf()),
                line,
                col,
            },
            message: e.to_string(),
            expected: xml_expectation(&e),
        }
    })
}

/// Resolve a mesh file name against the URDF directory.
pub(crate) fn resolve_mesh(dir: &Path, filename: &str) -> PathBuf {
    let f = filename.strip_prefix("file://").unwrap_or(filename);
    let p = Path::new(f);
    if p.is_absolute() {
        p.to_path_buf()
    } else {
        dir.join(p)
    }
}
