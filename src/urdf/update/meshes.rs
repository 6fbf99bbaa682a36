//! Mesh file names of a drive file saved somewhere else: rebased so that they name the same
//! files.

use super::Writer;
use crate::urdf::error::UrdfError;
use roxmltree::Node;
use serde_json::Value;
use std::path::{Component, Path, PathBuf};

impl Writer<'_, '_, '_> {
    /// Mesh file names relative to the source's directory `dir`, rewritten relative to
    /// `target_dir` (absolute if the two share no root), so that they name the same files.
    pub(super) fn rebase_meshes(&mut self, dir: &Path, target_dir: &Path) -> Result<(), UrdfError> {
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
            let Some(name) = crate::urdf::xml::attr(m, "filename") else {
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
    pub(super) fn relative_paths_climb_to_the_common_directory() {
        let r = relative(Path::new("/a/b/meshes/nut.obj"), Path::new("/a/c/d")).unwrap();
        assert_eq!(r, Path::new("../../b/meshes/nut.obj"));
        let r = relative(Path::new("/a/b/x.obj"), Path::new("/a/b")).unwrap();
        assert_eq!(r, Path::new("x.obj"));
    }
}
