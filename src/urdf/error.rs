//! Errors of the URDF loader: each names the file, the place (line:column where known), the
//! element or attribute, the value and what was expected.

use crate::model::ModelError;
use std::fmt;
use std::path::PathBuf;
use std::sync::Arc;

/// A place in an input file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Location {
    /// The file (as given by the user). A thin shared pointer, to keep [`UrdfError`] small
    /// (clippy's `result_large_err` fires at 128 bytes, in this crate and in callers' code).
    pub file: Arc<PathBuf>,
    /// 1-based line, 0 if unknown.
    pub line: u32,
    /// 1-based column, 0 if unknown.
    pub col: u32,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.line > 0 {
            write!(f, "{}:{}:{}", self.file.display(), self.line, self.col)
        } else {
            write!(f, "{}", self.file.display())
        }
    }
}

/// Everything that can be wrong with a drive file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum UrdfError {
    /// The file cannot be read.
    #[error("{file}: cannot read the file: {source}")]
    Io {
        /// The file.
        file: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The file cannot be read as text: a directory, larger than its bound, not UTF-8.
    #[error("{}", read_message(file, problem))]
    Read {
        /// The file.
        file: PathBuf,
        /// What is wrong (line and column for invalid UTF-8).
        problem: crate::limits::ReadTextError,
    },
    /// Not well-formed XML.
    #[error("{at}: malformed XML: {message}; expected {expected}")]
    Xml {
        /// Where.
        at: Location,
        /// The parser's message.
        message: String,
        /// What the file should have held there.
        expected: &'static str,
    },
    /// The standard URDF part is not valid URDF (the kinematic tree, or what urdf-rs reports).
    #[error("{at}: invalid URDF: {message}")]
    Urdf {
        /// Where (file only when urdf-rs reports it: it gives no position).
        at: Location,
        /// What is wrong and what was expected.
        message: String,
    },
    /// A required element is absent.
    #[error("{at}: missing element <{element}> inside <{parent}>; expected {expected}")]
    MissingElement {
        /// Where the parent element is.
        at: Location,
        /// The missing element.
        element: &'static str,
        /// Its parent.
        parent: String,
        /// What the element should hold.
        expected: String,
    },
    /// An element that does not belong where it is (unknown, or repeated).
    #[error("{at}: unexpected element <{element}> inside <{parent}>; expected {expected}")]
    UnexpectedElement {
        /// Where the element is.
        at: Location,
        /// The element.
        element: String,
        /// Its parent.
        parent: String,
        /// What may be there.
        expected: String,
    },
    /// A required attribute is absent.
    #[error("{at}: <{element}> has no attribute `{attribute}`; expected {expected}")]
    MissingAttribute {
        /// Where the element is.
        at: Location,
        /// The element.
        element: String,
        /// The attribute.
        attribute: String,
        /// What it should hold.
        expected: String,
    },
    /// An attribute the schema does not know (probably misspelt).
    #[error(
        "{at}: <{element}> has an unknown attribute `{attribute}`; expected one of: {expected}"
    )]
    UnknownAttribute {
        /// Where the element is.
        at: Location,
        /// The element.
        element: String,
        /// The attribute.
        attribute: String,
        /// The attributes the element may have.
        expected: String,
    },
    /// An attribute has an unusable value (not a number, NaN, negative stiffness, …).
    #[error("{at}: <{element}> attribute `{attribute}` = \"{value}\": expected {expected}")]
    BadValue {
        /// Where the element is.
        at: Location,
        /// The element.
        element: String,
        /// The attribute.
        attribute: String,
        /// The value as written.
        value: String,
        /// What was expected.
        expected: String,
    },
    /// A link named in the file does not exist.
    #[error("{at}: link `{link}` named by {referenced_by} does not exist; expected one of the file's links: {available}")]
    MissingLink {
        /// Where the reference is.
        at: Location,
        /// The missing name.
        link: String,
        /// What names it.
        referenced_by: String,
        /// The links that exist.
        available: String,
    },
    /// A joint named in the file does not exist, has the wrong type or sits in the wrong place.
    #[error("{at}: joint `{joint}` named by {referenced_by}: {problem}")]
    BadJoint {
        /// Where the joint (or the reference to it) is.
        at: Location,
        /// The joint.
        joint: String,
        /// What names it.
        referenced_by: String,
        /// What is wrong and what was expected.
        problem: String,
    },
    /// A link's mass properties are unusable (zero mass on a moving body, inertia not positive).
    #[error("{at}: link `{link}`: {problem}")]
    BadInertial {
        /// Where the link is.
        at: Location,
        /// The link.
        link: String,
        /// What is wrong and what was expected.
        problem: String,
    },
    /// A mesh file referenced by a link does not exist.
    #[error("{at}: link `{link}` uses <mesh filename=\"{filename}\">, but {resolved} does not exist; expected an existing .obj or .stl file (relative to the URDF file)")]
    MissingMesh {
        /// Where the `<mesh>` element is.
        at: Location,
        /// The link.
        link: String,
        /// The file name as written.
        filename: String,
        /// Where it was looked for.
        resolved: PathBuf,
    },
    /// A mesh file exists but cannot be used as collision geometry.
    #[error("{at}: link `{link}` uses <mesh filename=\"{filename}\"> ({path}): {problem}")]
    BadMesh {
        /// Where the `<mesh>` element is (file only when unknown).
        at: Location,
        /// The link.
        link: String,
        /// The file name as written.
        filename: String,
        /// The mesh file.
        path: PathBuf,
        /// What is wrong and what was expected.
        problem: String,
    },
    /// An effect id that is not in the vocabulary.
    #[error("{at}: <effects> attribute `enabled` names unknown effect `{id}`; expected one of: {expected}")]
    UnknownEffect {
        /// Where the `<effects>` element is.
        at: Location,
        /// The id.
        id: String,
        /// The valid ids.
        expected: String,
    },
    /// An effect is switched on but the element with its parameters is absent.
    #[error("{at}: <effects enabled> switches on `{effect}`, but <feed_drive> has no <{element}> element; expected <{element} {attributes}/> inside <feed_drive>")]
    EffectWithoutElement {
        /// Where the `<effects>` element is.
        at: Location,
        /// The effect id.
        effect: String,
        /// The element it needs.
        element: &'static str,
        /// That element's attributes.
        attributes: &'static str,
    },
    /// A model field that cannot be written into the drive file exactly (see
    /// [`super::write_updated`]); nothing is written then.
    #[error("{at}: cannot write model field `{field}` = {value} into the file: {problem}")]
    CannotWrite {
        /// The element that would hold the field (file only if there is none).
        at: Location,
        /// Dotted model field, e.g. `table.mass.com`.
        field: String,
        /// The value that was to be written (JSON).
        value: String,
        /// Why it cannot be written and what can be.
        problem: String,
    },
    /// The assembled model fails validation.
    #[error("{at}: {source}{}", from_list(.from))]
    Model {
        /// The place in the file of the first value involved (file only if not known).
        at: Location,
        /// Where in the file the values involved come from, e.g.
        /// `<screw length_m="0.6"> at drive.urdf:12:5`.
        from: Box<[String]>,
        /// The validation error.
        source: ModelError,
    },
}

fn read_message(file: &std::path::Path, problem: &crate::limits::ReadTextError) -> String {
    match problem {
        // `file:line:col: invalid UTF-8 …`
        crate::limits::ReadTextError::Utf8 { .. } => format!("{}:{problem}", file.display()),
        _ => format!("{}: {problem}", file.display()),
    }
}

fn from_list(from: &[String]) -> String {
    if from.is_empty() {
        String::new()
    } else {
        format!(" (from {})", from.join("; "))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn error_is_small() {
        // clippy's `result_large_err` fires from 128 bytes on, in our code and in callers'
        assert!(
            std::mem::size_of::<UrdfError>() <= 128,
            "{}",
            std::mem::size_of::<UrdfError>()
        );
    }
}
