//! Every command of README.md runs as written (issue 13: "a test extracts and runs them").
//!
//! The test reads the README's `sh` blocks, one command per line (`\` continues a line, `#`
//! after two spaces starts a comment), and runs them in order in a scratch directory that holds
//! the repository's `urdf/`, `meshes/`, `data/` and `tests/data/` (the commands' relative paths work as from the
//! repository's root; what they write under `out/` stays there):
//!
//! * `cargo run --release -- ARGS` runs this build's `feeddrive ARGS` (the arguments exactly as
//!   written; the test profile instead of the release one, so the times are not the README's);
//! * a ` ```text ` block right after a command lists lines its output must contain, in that
//!   order (a line with `…` is skipped; a time `12.3 s` matches any time);
//! * `cargo run --release --example NAME` is checked to name an example of `examples/` and run
//!   only with `FEEDDRIVE_README_EXAMPLES=1` (0.02–9 s each in release, 5–10× that in the test
//!   profile: together they would double this test's time);
//! * `cargo test` is this very suite: checked to be the command `.ci/run` runs, not run.
//!
//! Usage synopses (`feeddrive modes [--model FILE] …`) are not commands: checked only to name
//! the commands `feeddrive --help` lists. The `rust` blocks are verbatim in
//! `examples/library_modes.rs` and `examples/machine_3axis.rs` (built and run as examples).
//!
//! Each command must finish within [`LIMIT`].

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Wall-time bound per command (the diagnosis takes 5–60 s in the test profile on 2 shared
/// cores).
const LIMIT: Duration = Duration::from_secs(600);

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// One command of the README and the output lines expected from it.
#[derive(Debug)]
struct Step {
    line: usize,
    command: String,
    expected: Vec<String>,
}

/// The blocks of `text` as `(language, first line number, lines)`.
fn blocks(text: &str) -> Vec<(String, usize, Vec<String>)> {
    let mut out = Vec::new();
    let mut cur: Option<(String, usize, Vec<String>)> = None;
    for (i, l) in text.lines().enumerate() {
        if let Some(rest) = l.trim_start().strip_prefix("```") {
            match cur.take() {
                Some(b) => out.push(b),
                None => cur = Some((rest.trim().to_string(), i + 2, Vec::new())),
            }
        } else if let Some(b) = cur.as_mut() {
            b.2.push(l.to_string());
        }
    }
    out
}

/// The commands of a `sh` block: continuation lines joined, comments dropped.
fn commands(first: usize, lines: &[String]) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    let mut acc = String::new();
    let mut start = first;
    for (k, l) in lines.iter().enumerate() {
        let l = match l.find("  #") {
            Some(c) => &l[..c],
            None => l.as_str(),
        };
        if acc.is_empty() {
            start = first + k;
        }
        let t = l.trim();
        if let Some(head) = t.strip_suffix('\\') {
            acc.push_str(head.trim());
            acc.push(' ');
            continue;
        }
        acc.push_str(t);
        let c = acc.trim().to_string();
        if !c.is_empty() {
            out.push((start, c));
        }
        acc.clear();
    }
    out
}

fn steps(readme: &str) -> (Vec<Step>, Vec<(usize, String)>, Vec<String>) {
    let mut steps: Vec<Step> = Vec::new();
    let mut synopses = Vec::new();
    let mut rust = Vec::new();
    for (lang, first, lines) in blocks(readme) {
        match lang.as_str() {
            "sh" => {
                // a usage synopsis: `feeddrive CMD [flags]` and indented continuation lines
                let synopsis = lines.iter().any(|l| l.starts_with("feeddrive "));
                for (line, command) in commands(first, &lines) {
                    if synopsis {
                        if command.starts_with("feeddrive ") {
                            synopses.push((line, command));
                        }
                    } else {
                        steps.push(Step {
                            line,
                            command,
                            expected: Vec::new(),
                        });
                    }
                }
            }
            "text" => {
                let last = steps.last_mut().expect("a text block follows a command");
                last.expected = lines
                    .into_iter()
                    .filter(|l| !l.contains('…') && !l.trim().is_empty())
                    .collect();
            }
            "rust" => rust.push(lines.join("\n")),
            _ => {}
        }
    }
    // `cargo run …` in the text and tables (the examples), except placeholders
    for (i, l) in readme.lines().enumerate() {
        for span in l.split('`').skip(1).step_by(2) {
            let known = steps.iter().any(|s| s.command == span);
            if span.starts_with("cargo run ")
                && !span.contains('…')
                && !span.contains("ARGS")
                && !known
            {
                steps.push(Step {
                    line: i + 1,
                    command: span.to_string(),
                    expected: Vec::new(),
                });
            }
        }
    }
    (steps, synopses, rust)
}

/// `12.3 s` and `12 s` → `# s`, so that a time in the README matches any time.
fn mask_times(s: &str) -> String {
    let mut out = String::new();
    let b: Vec<char> = s.chars().collect();
    let mut i = 0;
    while i < b.len() {
        if b[i].is_ascii_digit() && (i == 0 || !b[i - 1].is_ascii_alphanumeric()) {
            let mut j = i;
            while j < b.len() && (b[j].is_ascii_digit() || b[j] == '.') {
                j += 1;
            }
            let tail: String = b[j..].iter().take(3).collect();
            if tail == " s)" || tail == " s," || (tail.starts_with(" s") && j + 2 == b.len()) {
                out.push('#');
                i = j;
                continue;
            }
        }
        out.push(b[i]);
        i += 1;
    }
    out
}

/// A scratch directory with the repository's input files, as the README's commands expect
/// them relative to the working directory.
fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("feeddrive_{tag}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    for sub in ["urdf", "meshes", "data", "tests/data"] {
        copy_dir(&root().join(sub), &dir.join(sub));
    }
    dir
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let p = e.path();
        if p.is_dir() {
            copy_dir(&p, &to.join(e.file_name()));
        } else {
            std::fs::copy(&p, to.join(e.file_name())).unwrap();
        }
    }
}

/// The example binaries of this build (`target/<profile>/examples/`).
fn example_exe(name: &str) -> PathBuf {
    let bin = PathBuf::from(env!("CARGO_BIN_EXE_feeddrive"));
    bin.parent().unwrap().join("examples").join(name)
}

/// Run `exe args` in `dir` within [`LIMIT`]; (success, stdout + stderr, seconds).
fn run(exe: &Path, args: &[String], dir: &Path) -> (bool, String, f64) {
    let t0 = Instant::now();
    let mut child = Command::new(exe)
        .args(args)
        .current_dir(dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("{}: {e}", exe.display()));
    // read the pipes on threads so that a chatty command cannot block on a full pipe
    let mut so = child.stdout.take().unwrap();
    let mut se = child.stderr.take().unwrap();
    let ho = std::thread::spawn(move || {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut so, &mut s).ok();
        s
    });
    let he = std::thread::spawn(move || {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut se, &mut s).ok();
        s
    });
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if t0.elapsed() > LIMIT {
            let _ = child.kill();
            panic!(
                "{} {:?}: still running after {LIMIT:?}",
                exe.display(),
                args
            );
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let out = format!("{}{}", ho.join().unwrap(), he.join().unwrap());
    (status.success(), out, t0.elapsed().as_secs_f64())
}

/// The words of a command line (the README's commands quote nothing but `"…"`).
fn words(s: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut quoted = false;
    for c in s.chars() {
        match c {
            '"' => quoted = !quoted,
            c if c.is_whitespace() && !quoted => {
                if !cur.is_empty() {
                    out.push(std::mem::take(&mut cur));
                }
            }
            c => cur.push(c),
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

#[test]
fn every_readme_command_runs_as_written() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let (steps, synopses, rust) = steps(&readme);
    assert!(steps.len() >= 5, "found only {} commands", steps.len());
    let dir = scratch("readme");
    let feeddrive = PathBuf::from(env!("CARGO_BIN_EXE_feeddrive"));
    let examples = std::env::var("FEEDDRIVE_README_EXAMPLES").is_ok_and(|v| v == "1");
    let mut ran = 0;
    for s in &steps {
        let w = words(&s.command);
        let at = format!("README.md:{}: `{}`", s.line, s.command);
        let (exe, args): (PathBuf, Vec<String>) =
            match w.iter().map(String::as_str).collect::<Vec<_>>()[..] {
                ["cargo", "test"] => {
                    let ci = std::fs::read_to_string(root().join(".ci/run")).unwrap();
                    assert!(
                        ci.lines().any(|l| l.trim() == "cargo test"),
                        "{at}: .ci/run does not run the README's test command"
                    );
                    continue;
                }
                ["cargo", "run", "--release", "--", ..] => (feeddrive.clone(), w[4..].to_vec()),
                ["cargo", "run", "--release", "--example", name, ..] => {
                    assert!(
                        root().join("examples").join(format!("{name}.rs")).exists(),
                        "{at}: no example `{name}`"
                    );
                    if !examples {
                        eprintln!("skipped (set FEEDDRIVE_README_EXAMPLES=1 to run): {at}");
                        continue;
                    }
                    (example_exe(name), w[5..].to_vec())
                }
                _ => panic!("{at}: not a command this test knows how to run"),
            };
        let (ok, out, secs) = run(&exe, &args, &dir);
        assert!(ok, "{at} failed after {secs:.1} s:\n{out}");
        eprintln!("ran in {secs:.1} s: {at}");
        ran += 1;
        // the expected lines, in order
        let got: Vec<String> = out.lines().map(mask_times).collect();
        let mut from = 0;
        for e in &s.expected {
            let e = mask_times(e);
            match got[from..]
                .iter()
                .position(|g| g.trim_end() == e.trim_end())
            {
                Some(k) => from += k + 1,
                None => panic!(
                    "{at}: expected the line\n{e}\nin its output (after line {from}):\n{out}"
                ),
            }
        }
    }
    assert!(ran >= 5);
    // the synopses name real commands
    let (_, help, _) = run(&feeddrive, &["--help".to_string()], &dir);
    for (line, syn) in &synopses {
        let cmd = words(syn)[1].clone();
        assert!(
            help.lines()
                .any(|l| l.trim_start().starts_with(&format!("{cmd} "))),
            "README.md:{line}: `feeddrive {cmd}` is not a command of `feeddrive --help`:\n{help}"
        );
    }
    // each library snippet is part of an example that builds and runs it (the library
    // snippet: library_modes.rs; the embedding snippet: machine_3axis.rs)
    let examples: Vec<String> = ["library_modes", "machine_3axis"]
        .iter()
        .map(|e| std::fs::read_to_string(root().join(format!("examples/{e}.rs"))).unwrap())
        .collect();
    for r in &rust {
        assert!(
            examples.iter().any(|e| e.contains(r.as_str())),
            "README's rust block is not verbatim in examples/library_modes.rs or \
             examples/machine_3axis.rs:\n{r}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_extraction_reads_continuations_comments_and_times() {
    let c = commands(
        1,
        &[
            "cargo run --release -- modes     # the main job".to_string(),
            "cargo run --release -- diagnose --measured a.csv \\".to_string(),
            "    --out d".to_string(),
        ],
    );
    assert_eq!(
        c,
        vec![
            (1, "cargo run --release -- modes".to_string()),
            (
                2,
                "cargo run --release -- diagnose --measured a.csv --out d".to_string()
            ),
        ]
    );
    assert_eq!(
        mask_times("gap 9.60 % -> 0.47 % (18 modes at 3 positions, 38.5 s)"),
        "gap 9.60 % -> 0.47 % (18 modes at 3 positions, # s)"
    );
    assert_eq!(
        words(r#"a --channels "x>y" b"#),
        vec!["a", "--channels", "x>y", "b"]
    );
}

/// `--help` examples that do not run as written, each with the reason; the test checks that
/// they still fail, so that a fix shows up here (and the entry is removed).
const KNOWN_BROKEN_HELP: [(&str, &str); 1] = [(
    "coupling-compliance=0.6",
    "the default drive has coupling-compliance switched on, so it is no candidate to hide; \
     works with --without coupling-compliance (the help should say so)",
)];

/// The `id=value` examples of `feeddrive help synth` (the `--hide` flag) run: each hides its
/// effect in a small modal table.
#[test]
fn every_hide_example_of_the_synth_help_runs() {
    let dir = scratch("help");
    let feeddrive = PathBuf::from(env!("CARGO_BIN_EXE_feeddrive"));
    let (ok, help, _) = run(&feeddrive, &["help".into(), "synth".into()], &dir);
    assert!(ok, "{help}");
    let mut examples: Vec<String> = Vec::new();
    for w in help.split(|c: char| c.is_whitespace() || c == ',' || c == '(' || c == ')') {
        let w = w.trim_matches(|c: char| c == '`' || c == '.');
        if let Some((id, v)) = w.split_once('=') {
            let id_ok = !id.is_empty()
                && id
                    .chars()
                    .all(|c| c.is_ascii_lowercase() || "-_:.".contains(c));
            if id_ok && v.parse::<f64>().is_ok() && !examples.contains(&w.to_string()) {
                examples.push(w.to_string());
            }
        }
    }
    assert!(examples.len() >= 4, "found only {examples:?} in:\n{help}");
    for e in &examples {
        // the level-dependent ones need time-domain data (--levels), minutes each: checked
        // for the message that says so instead
        let level_dependent = e.starts_with("coulomb-friction") || e.starts_with("backlash");
        let args: Vec<String> = [
            "synth",
            "--hide",
            e,
            "--format",
            "modal",
            "--positions-mm",
            "200",
            "--out",
            "out/hide.csv",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        let (ok, out, _) = run(&feeddrive, &args, &dir);
        let broken = KNOWN_BROKEN_HELP.iter().find(|(k, _)| k == e);
        match (broken, level_dependent) {
            (Some((_, why)), _) => assert!(
                !ok,
                "`--hide {e}` runs now: remove it from KNOWN_BROKEN_HELP ({why})"
            ),
            (None, true) => assert!(!ok && out.contains("--levels"), "`--hide {e}`: {out}"),
            (None, false) => assert!(ok, "`feeddrive synth --hide {e}` of the help fails:\n{out}"),
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
