//! Atomic output: each file is written to a temporary file next to its target and renamed,
//! so a failed run never leaves a half-written file; an [`OutputGroup`] extends that to all
//! the files of one command (all renamed at the end, or none), and [`check_outputs`] rejects
//! output paths that would overwrite an input or each other before anything is computed.

use super::ReportError;
use std::cell::RefCell;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Staged files of the open group of this thread: (temporary file, target).
struct Staged {
    files: Vec<(PathBuf, PathBuf)>,
    /// Directories created for the group's files (removed again if empty on rollback).
    dirs: Vec<PathBuf>,
}

thread_local! {
    static GROUP: RefCell<Option<Staged>> = const { RefCell::new(None) };
}

/// All files written by [`write_atomic`] on this thread while the group is open are staged as
/// temporary files and renamed onto their targets by [`OutputGroup::commit`]; dropped without
/// a commit (an error on the way), the group removes them, and the directories it created,
/// so that no target is touched.
#[must_use = "an output group that is not committed writes nothing"]
pub struct OutputGroup {
    _private: (),
}

impl OutputGroup {
    /// Open a group on this thread (one at a time; a second one joins the first's files).
    pub fn begin() -> Self {
        GROUP.with(|g| {
            let mut g = g.borrow_mut();
            if g.is_none() {
                *g = Some(Staged {
                    files: Vec::new(),
                    dirs: Vec::new(),
                });
            }
        });
        OutputGroup { _private: () }
    }

    /// Rename every staged file onto its target.
    pub fn commit(self) -> Result<(), ReportError> {
        let staged = GROUP.with(|g| g.borrow_mut().take());
        std::mem::forget(self);
        let Some(staged) = staged else {
            return Ok(());
        };
        let mut result = Ok(());
        for (tmp, target) in &staged.files {
            if result.is_err() {
                let _ = std::fs::remove_file(tmp);
                continue;
            }
            if let Err(source) = std::fs::rename(tmp, target) {
                let _ = std::fs::remove_file(tmp);
                result = Err(ReportError::Write {
                    file: target.clone(),
                    source,
                });
            }
        }
        result
    }
}

impl Drop for OutputGroup {
    fn drop(&mut self) {
        if let Some(staged) = GROUP.with(|g| g.borrow_mut().take()) {
            for (tmp, _) in &staged.files {
                let _ = std::fs::remove_file(tmp);
            }
            for d in staged.dirs.iter().rev() {
                // only if empty
                let _ = std::fs::remove_dir(d);
            }
        }
    }
}

/// Directories `dir` and its missing ancestors that `create_dir_all` would create, outermost
/// last.
fn missing_dirs(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut d = Some(dir);
    while let Some(p) = d.filter(|p| !p.as_os_str().is_empty() && !p.exists()) {
        out.push(p.to_path_buf());
        d = p.parent();
    }
    out
}

/// Write `contents` to `path` atomically (temporary file in the same directory, then rename).
/// Inside an [`OutputGroup`] the rename waits for the group's commit.
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<(), ReportError> {
    let err = |source| ReportError::Write {
        file: path.to_path_buf(),
        source,
    };
    if path.is_dir() {
        return Err(ReportError::Output {
            file: path.to_path_buf(),
            problem: "is a directory; expected a file name".into(),
        });
    }
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let created = missing_dirs(dir);
    std::fs::create_dir_all(dir).map_err(err)?;
    let grouped = GROUP.with(|g| {
        if let Some(s) = g.borrow_mut().as_mut() {
            s.dirs.extend(created.iter().rev().cloned());
            true
        } else {
            false
        }
    });
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    let tmp = dir.join(format!(".{name}.tmp{}", std::process::id()));
    if grouped {
        let twice = GROUP.with(|g| {
            g.borrow()
                .as_ref()
                .is_some_and(|s| s.files.iter().any(|(_, t)| t == path))
        });
        if twice {
            // the same target twice in one group: the staged first version stays staged
            return Err(ReportError::Output {
                file: path.to_path_buf(),
                problem: "is written twice by this command; expected distinct output files".into(),
            });
        }
    }
    let write = || -> std::io::Result<()> {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(contents)?;
        f.sync_all()
    };
    if let Err(e) = write() {
        let _ = std::fs::remove_file(&tmp);
        return Err(err(e));
    }
    if grouped {
        GROUP.with(|g| {
            if let Some(s) = g.borrow_mut().as_mut() {
                s.files.push((tmp.clone(), path.to_path_buf()));
            }
        });
        return Ok(());
    }
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        err(e)
    })
}

/// A path made absolute and with its existing part resolved (symlinks, `..`), so that two
/// spellings of one file compare equal.
fn resolved(p: &Path) -> PathBuf {
    if let Ok(c) = p.canonicalize() {
        return c;
    }
    let abs = if p.is_absolute() {
        p.to_path_buf()
    } else {
        std::env::current_dir().unwrap_or_default().join(p)
    };
    match (abs.parent(), abs.file_name()) {
        (Some(d), Some(n)) => resolved(d).join(n),
        _ => abs,
    }
}

/// Check the output paths of one command before anything is computed or written: no output
/// is one of the `inputs` (the same file by any spelling, or a hard link to it), no two
/// outputs are the same file, no output is an existing directory, an existing file's parent
/// is a directory, and each file name fits the file system (255 bytes). `outputs` and
/// `inputs` are (option, path) pairs, e.g. `("--plot", "a.svg")`.
pub fn check_outputs(
    outputs: &[(&str, &Path)],
    inputs: &[(&str, &Path)],
) -> Result<(), ReportError> {
    let bad = |p: &Path, problem: String| {
        Err(ReportError::Output {
            file: p.to_path_buf(),
            problem,
        })
    };
    #[cfg(unix)]
    let same_inode = |a: &Path, b: &Path| {
        use std::os::unix::fs::MetadataExt;
        match (std::fs::metadata(a), std::fs::metadata(b)) {
            (Ok(x), Ok(y)) => x.dev() == y.dev() && x.ino() == y.ino(),
            _ => false,
        }
    };
    #[cfg(not(unix))]
    let same_inode = |_: &Path, _: &Path| false;
    for (k, (opt, p)) in outputs.iter().enumerate() {
        let rp = resolved(p);
        for (iopt, i) in inputs {
            if resolved(i) == rp || same_inode(i, p) {
                return bad(
                    p,
                    format!(
                        "{opt} is the input file of {iopt}; expected an output that does not \
                         overwrite an input"
                    ),
                );
            }
        }
        for (opt2, p2) in &outputs[..k] {
            if resolved(p2) == rp {
                return bad(
                    p,
                    format!("{opt} is also {opt2}; expected a different file for each output"),
                );
            }
        }
        if p.is_dir() {
            return bad(p, format!("{opt} is a directory; expected a file name"));
        }
        match p.file_name() {
            None => return bad(p, format!("{opt} has no file name; expected a file")),
            // the temporary file adds ~16 bytes
            Some(n) if n.len() + 16 > 255 => {
                return bad(
                    p,
                    format!(
                        "{opt}: the file name is {} bytes long; expected at most 239 (file \
                         systems allow 255, the temporary file adds 16)",
                        n.len()
                    ),
                )
            }
            Some(_) => {}
        }
        if let Some(c) = p.components().find(|c| c.as_os_str().len() > 255) {
            return bad(
                p,
                format!(
                    "{opt}: the path component `{}` is {} bytes long; expected at most 255 (the \
                     file system's limit)",
                    crate::limits::shorten(&c.as_os_str().to_string_lossy()),
                    c.as_os_str().len()
                ),
            );
        }
        let mut anc = p.parent();
        while let Some(a) = anc.filter(|a| !a.as_os_str().is_empty()) {
            if a.exists() {
                if !a.is_dir() {
                    return bad(
                        p,
                        format!(
                            "{opt}: {} is not a directory; expected the output's directory",
                            a.display()
                        ),
                    );
                }
                break;
            }
            anc = a.parent();
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d =
            std::env::temp_dir().join(format!("feeddrive-atomic-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn a_group_writes_all_files_or_none() {
        let d = dir("group");
        let a = d.join("a.txt");
        std::fs::write(&a, "old").unwrap();
        {
            let _g = OutputGroup::begin();
            write_atomic(&a, b"new").unwrap();
            write_atomic(&d.join("sub/b.txt"), b"b").unwrap();
            // dropped without commit: nothing changes, the created directory goes again
        }
        assert_eq!(std::fs::read_to_string(&a).unwrap(), "old");
        assert!(!d.join("sub").exists());
        assert_eq!(
            std::fs::read_dir(&d).unwrap().count(),
            1,
            "no temporary file left"
        );
        let g = OutputGroup::begin();
        write_atomic(&a, b"new").unwrap();
        write_atomic(&d.join("sub/b.txt"), b"b").unwrap();
        assert!(write_atomic(&a, b"again").is_err());
        g.commit().unwrap();
        assert_eq!(std::fs::read_to_string(&a).unwrap(), "new");
        assert_eq!(std::fs::read_to_string(d.join("sub/b.txt")).unwrap(), "b");
    }

    #[test]
    fn outputs_that_overwrite_inputs_or_each_other_are_rejected() {
        let d = dir("check");
        let m = d.join("model.urdf");
        std::fs::write(&m, "x").unwrap();
        let again = d.join(".").join("model.urdf");
        let e = check_outputs(&[("--out", &again)], &[("--model", &m)]).unwrap_err();
        assert!(
            e.to_string().contains("--out is the input file of --model"),
            "{e}"
        );
        let o = d.join("o.csv");
        let e = check_outputs(&[("--out", &o), ("--plot", &o)], &[]).unwrap_err();
        assert!(e.to_string().contains("--plot is also --out"), "{e}");
        let e = check_outputs(&[("--plot", &d)], &[]).unwrap_err();
        assert!(e.to_string().contains("is a directory"), "{e}");
        let e = check_outputs(&[("--out", &m.join("x.csv"))], &[]).unwrap_err();
        assert!(e.to_string().contains("is not a directory"), "{e}");
        let long = d.join("x".repeat(250));
        assert!(check_outputs(&[("--out", &long)], &[]).is_err());
        check_outputs(
            &[("--out", &o), ("--plot", &d.join("new/o.svg"))],
            &[("--model", &m)],
        )
        .unwrap();
    }
}
