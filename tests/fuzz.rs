//! Fuzz suite (issue 12), bounded in time so that it runs with the normal `cargo test`:
//! structure-aware mutations of both shipped URDFs and of FRF / modal-table CSVs through the
//! library loaders, and a black-box pass over the CLI binary.
//!
//! The mutator is home-made with fixed seeds (no proptest: its compile cost on 2 cores is
//! more than this whole suite's run time, and a fixed case list is reproducible by its seed).
//! A mutation edits what the formats are made of: an attribute value or a CSV field replaced
//! by an interesting value (empty, zero, negative, 1e300, NaN, inf, a word, a 50 000-character
//! string, the value ×1000 or /1000, an integer overflow), an element or row deleted,
//! duplicated or swapped, the text truncated or bytes inserted.
//!
//! Asserted for every case: no panic, no hang (each case runs under a time bound), no NaN
//! or inf in any output (models, modes, FRF rows, identified modes, CLI files and standard
//! output), and for the CLI: the exit code is 0 or 2, a failed run leaves no partial output
//! and the files that existed before are untouched. `FUZZ_CASES=n` scales the case counts.

use feeddrive::identify::{self, IdentifyOptions};
use feeddrive::linear::{LinearDrive, LinearOptions};
use feeddrive::model::samples;
use feeddrive::report::{self, FrfRow};
use feeddrive::urdf::{self, UrdfOptions};
use num_complex::Complex64;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// SplitMix64: a small, seedable generator.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// How many cases per group: the default keeps the suite well under a minute in a debug
/// build; `FUZZ_CASES` overrides it.
fn cases(default: usize) -> usize {
    std::env::var("FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// Run `f` on another thread and fail if it panics or takes longer than `limit`.
fn bounded<T: Send + 'static>(
    what: &str,
    limit: Duration,
    f: impl FnOnce() -> T + Send + 'static,
) -> T {
    let (tx, rx) = mpsc::channel();
    std::thread::Builder::new()
        .stack_size(8 << 20)
        .spawn(move || {
            let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f));
            let _ = tx.send(r);
        })
        .unwrap();
    match rx.recv_timeout(limit) {
        Ok(Ok(v)) => v,
        Ok(Err(p)) => {
            let msg = p
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            panic!("{what}: panicked: {msg}")
        }
        Err(_) => panic!("{what}: no answer within {limit:?} (a hang)"),
    }
}

/// The start and end of a long message.
fn short(s: &str) -> String {
    let c: Vec<char> = s.chars().collect();
    if c.len() <= 400 {
        return s.to_string();
    }
    format!(
        "{} […] {}",
        c[..300].iter().collect::<String>(),
        c[c.len() - 100..].iter().collect::<String>()
    )
}

fn interesting(rng: &mut Rng, old: &str) -> String {
    let scaled = |k: f64| {
        old.trim()
            .parse::<f64>()
            .map(|v| format!("{}", v * k))
            .unwrap_or_else(|_| "1".into())
    };
    match rng.below(18) {
        0 => String::new(),
        1 => "0".into(),
        2 => "-1".into(),
        3 => "1e300".into(),
        4 => "-1e300".into(),
        5 => "NaN".into(),
        6 => "inf".into(),
        7 => "1e-300".into(),
        8 => "abc".into(),
        9 => "1 2 3 4".into(),
        10 => "7".repeat(50_000),
        11 => scaled(1000.0),
        12 => scaled(1e-3),
        13 => "18446744073709551616".into(),
        14 => "-0".into(),
        // plausible changes, so that some mutants load and reach the linear analysis
        15 => scaled(1.5),
        16 => scaled(0.7),
        _ => format!("{old}{old}"),
    }
}

/// One structure-aware mutation of an XML text: attribute values, elements (lines), bytes.
fn mutate_xml(rng: &mut Rng, text: &str) -> String {
    let lines: Vec<&str> = text.lines().collect();
    match rng.below(10) {
        // an attribute value (most mutations: that is where the numbers are)
        0..=5 => {
            let spans: Vec<(usize, usize)> = text
                .match_indices("=\"")
                .filter_map(|(i, _)| {
                    let s = i + 2;
                    text[s..].find('"').map(|e| (s, s + e))
                })
                .collect();
            let (s, e) = spans[rng.below(spans.len())];
            let v = interesting(rng, &text[s..e]).replace('"', "");
            format!("{}{v}{}", &text[..s], &text[e..])
        }
        // delete, duplicate or swap lines (elements, mostly one per line)
        6 => {
            let k = rng.below(lines.len());
            let mut v = lines.clone();
            v.remove(k);
            v.join("\n")
        }
        7 => {
            let k = rng.below(lines.len());
            let mut v = lines.clone();
            v.insert(k, lines[k]);
            v.join("\n")
        }
        8 => {
            let (a, b) = (rng.below(lines.len()), rng.below(lines.len()));
            let mut v = lines.clone();
            v.swap(a, b);
            v.join("\n")
        }
        // truncate at a character boundary
        _ => {
            let mut k = rng.below(text.len());
            while !text.is_char_boundary(k) {
                k -= 1;
            }
            text[..k].to_string()
        }
    }
}

fn shipped_urdfs() -> Vec<(PathBuf, String)> {
    let dir = samples::default_drive_path()
        .parent()
        .unwrap()
        .to_path_buf();
    ["feed_drive.urdf", "feed_drive_y_axis.urdf"]
        .iter()
        .map(|n| {
            let p = dir.join(n);
            let t = std::fs::read_to_string(&p).unwrap();
            (p, t)
        })
        .collect()
}

/// Every number of a loaded model's linear analysis is finite (or the analysis is an error).
fn check_model(model: &feeddrive::model::DriveModel, what: &str) {
    model
        .validate()
        .unwrap_or_else(|e| panic!("{what}: accepted but invalid: {e}"));
    let Ok(d) = LinearDrive::new(model, &LinearOptions::default()) else {
        return;
    };
    let x = 0.5 * (model.table.travel.0 + model.table.travel.1);
    if let Ok(r) = d.modes_report(&[x], 2000.0) {
        for m in &r.positions[0].modes {
            assert!(
                m.freq_hz.is_finite() && m.damping_ratio.is_finite(),
                "{what}: mode {} Hz, ζ {}",
                m.freq_hz,
                m.damping_ratio
            );
        }
    }
}

#[test]
fn fuzz_urdf_loader_on_both_shipped_drives() {
    let t0 = Instant::now();
    let n = cases(400);
    let mut accepted = 0;
    for (path, text) in shipped_urdfs() {
        let dir = path.parent().unwrap().to_path_buf();
        for seed in 0..n as u64 {
            let mut rng = Rng(seed * 7919 + 1);
            let mut m = text.clone();
            for _ in 0..1 + rng.below(3) {
                m = mutate_xml(&mut rng, &m);
            }
            let what = format!("{} seed {seed}", path.display());
            let dir = dir.clone();
            let w2 = what.clone();
            let ok = bounded(
                &what,
                Duration::from_secs(30),
                move || match urdf::load_from_str(
                    &m,
                    Path::new("mutant.urdf"),
                    &dir,
                    &UrdfOptions::default(),
                ) {
                    Ok(d) => {
                        check_model(&d.model, &w2);
                        true
                    }
                    Err(e) => {
                        let s = e.to_string();
                        assert!(
                            s.contains("mutant.urdf"),
                            "{w2}: the error names no file: {s}"
                        );
                        assert!(
                            s.len() < 4000,
                            "{w2}: a {} character message: {}",
                            s.len(),
                            short(&s)
                        );
                        false
                    }
                },
            );
            accepted += usize::from(ok);
        }
    }
    eprintln!(
        "fuzz_urdf: {} mutants, {accepted} accepted, {:.1} s",
        2 * n,
        t0.elapsed().as_secs_f64()
    );
}

/// A small FRF table: two modes, two positions, two channel pairs, 80 lines.
fn frf_text() -> String {
    let mut rows = Vec::new();
    for (x, f1) in [(0.1, 120.0), (0.3, 135.0)] {
        for (i, o, g) in [
            ("motor.torque", "motor.angle", 1e-3),
            ("table.force.x", "table.disp.x", 1e-8),
        ] {
            let f: Vec<f64> = (0..80).map(|k| 80.0 + 2.5 * k as f64).collect();
            let h: Vec<Complex64> = f
                .iter()
                .map(|&fk| {
                    let s = Complex64::new(0.0, std::f64::consts::TAU * fk);
                    [(f1, 0.02), (f1 * 1.6, 0.015)]
                        .iter()
                        .map(|&(fm, z)| {
                            let w = std::f64::consts::TAU * fm;
                            Complex64::new(g * w * w, 0.0) / (s * s + 2.0 * z * w * s + w * w)
                        })
                        .sum()
                })
                .collect();
            rows.extend(report::frf_rows(x, i, o, &f, &h));
        }
    }
    report::frf_csv(&rows)
}

fn modal_text() -> String {
    "position_m,mode,freq_hz,damping_ratio\n0.05,1,122,0.01\n0.05,2,210,\n0.2,1,123,0.012\n\
     0.2,2,211,0.02\n0.35,1,124,\n0.35,2,215,0.015\n"
        .to_string()
}

/// One mutation of a CSV text: a field, a row (delete, duplicate, swap), the header, bytes.
fn mutate_csv(rng: &mut Rng, text: &str) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    match rng.below(9) {
        0..=4 => {
            let k = rng.below(lines.len());
            let mut f: Vec<String> = lines[k].split(',').map(str::to_string).collect();
            let j = rng.below(f.len());
            f[j] = interesting(rng, &f[j]).replace([',', '\n'], "");
            lines[k] = f.join(",");
        }
        5 => {
            let k = rng.below(lines.len());
            lines.remove(k);
        }
        6 => {
            let k = rng.below(lines.len());
            let l = lines[k].clone();
            lines.insert(rng.below(lines.len()), l);
        }
        7 => {
            let (a, b) = (rng.below(lines.len()), rng.below(lines.len()));
            lines.swap(a, b);
        }
        _ => {
            let t = lines.join("\n");
            let mut k = rng.below(t.len());
            while !t.is_char_boundary(k) {
                k -= 1;
            }
            return t[..k].to_string();
        }
    }
    lines.join("\n") + "\n"
}

fn finite_rows(rows: &[FrfRow]) -> bool {
    rows.iter().all(|r| {
        r.position_m.is_finite() && r.freq_hz.is_finite() && r.re.is_finite() && r.im.is_finite()
    })
}

#[test]
fn fuzz_frf_and_modal_csv_loaders() {
    let t0 = Instant::now();
    let dir = std::env::temp_dir().join(format!("feeddrive-fuzz-csv-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let n = cases(400);
    let (frf, modal) = (frf_text(), modal_text());
    let mut accepted = 0;
    for seed in 0..n as u64 {
        let mut rng = Rng(seed * 104_729 + 3);
        let (base, kind) = if seed % 3 == 2 {
            (&modal, "modal")
        } else {
            (&frf, "frf")
        };
        let mut m = base.clone();
        for _ in 0..1 + rng.below(2) {
            m = mutate_csv(&mut rng, &m);
        }
        let p = dir.join(format!("{kind}_{seed}.csv"));
        std::fs::write(&p, &m).unwrap();
        let what = format!("{kind} CSV seed {seed}");
        let w2 = what.clone();
        let ok = bounded(&what, Duration::from_secs(30), move || {
            let opts = IdentifyOptions {
                max_order: 12,
                ..Default::default()
            };
            let mut ok = false;
            if kind == "frf" {
                if let Ok((rows, lines)) = report::read_frf_csv_lines(&p) {
                    assert!(finite_rows(&rows), "{w2}: non-finite rows accepted");
                    assert_eq!(rows.len(), lines.len());
                    if let Ok(groups) = identify::group_frf_rows(&rows) {
                        for g in &groups {
                            if let Ok(r) = identify::identify_position(g, &opts) {
                                for md in &r.modes {
                                    assert!(
                                        md.freq_hz.is_finite() && md.damping_ratio.is_finite(),
                                        "{w2}"
                                    );
                                }
                            }
                        }
                    }
                    ok = true;
                }
            } else if let Ok(rows) = identify::read_modal_table(&p) {
                for r in &rows {
                    assert!(r.freq_hz.is_finite() && r.position_m.is_finite(), "{w2}");
                }
                ok = true;
            }
            // the diagnosis reader over the same file: the same verdict on readability
            match feeddrive::diagnose::measured::load(std::slice::from_ref(&p), &opts) {
                Ok(mm) => {
                    for md in &mm.modes {
                        assert!(md.freq_hz.is_finite(), "{w2}: mode {} Hz", md.freq_hz);
                    }
                }
                Err(e) => {
                    let s = e.to_string();
                    assert!(
                        s.contains(&format!("{kind}_{seed}.csv")),
                        "{w2}: no file named: {s}"
                    );
                    assert!(
                        s.len() < 4000,
                        "{w2}: {} characters: {}",
                        s.len(),
                        short(&s)
                    );
                }
            }
            ok
        });
        accepted += usize::from(ok);
    }
    let _ = std::fs::remove_dir_all(&dir);
    eprintln!(
        "fuzz_csv: {n} mutants, {accepted} read, {:.1} s",
        t0.elapsed().as_secs_f64()
    );
}

/// Does `text` hold a NaN or an infinity as a number (a token of its own, not "dominant")?
fn has_non_finite(text: &str) -> bool {
    text.split(|c: char| c.is_whitespace() || ",:;[]{}()\"=".contains(c))
        .any(|t| {
            let t = t.to_ascii_lowercase();
            let t = t.trim_start_matches(['+', '-']);
            t == "nan" || t == "inf" || t == "infinity"
        })
}

/// Everything under `dir`: relative path → contents.
fn snapshot(dir: &Path) -> std::collections::BTreeMap<PathBuf, Vec<u8>> {
    let mut out = std::collections::BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            let p = e.path();
            if p.is_dir() && !p.is_symlink() {
                stack.push(p);
            } else if !p.is_symlink() {
                out.insert(
                    p.strip_prefix(dir).unwrap().to_path_buf(),
                    std::fs::read(&p).unwrap_or_default(),
                );
            }
        }
    }
    out
}

#[test]
fn fuzz_cli_black_box() {
    let t0 = Instant::now();
    let root = std::env::temp_dir().join(format!("feeddrive-fuzz-cli-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    std::fs::create_dir_all(root.join("urdf")).unwrap();
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    #[cfg(unix)]
    std::os::unix::fs::symlink(repo.join("meshes"), root.join("meshes")).unwrap();
    for (p, t) in shipped_urdfs() {
        std::fs::write(root.join("urdf").join(p.file_name().unwrap()), t).unwrap();
    }
    std::fs::write(root.join("frf.csv"), frf_text()).unwrap();
    std::fs::write(root.join("modal.csv"), modal_text()).unwrap();
    // pre-existing outputs that a failed run must leave alone
    std::fs::write(root.join("out.csv"), "before").unwrap();
    std::fs::write(root.join("out.svg"), "before").unwrap();
    let s = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<String>>();
    let frf = s(&[
        "frf",
        "--input",
        "motor.torque",
        "--output",
        "motor.angle",
        "--lines",
        "40",
        "--out",
        "out.csv",
        "--plot",
        "out.svg",
    ]);
    let mut cmds: Vec<Vec<String>> = vec![
        s(&["modes", "--max-hz", "1200", "--positions-mm", "60,300"]),
        s(&["modes", "--json", "--positions-mm", "100"]),
        frf.clone(),
        s(&[
            "identify",
            "--measured",
            "frf.csv",
            "--max-order",
            "12",
            "--out",
            "id",
        ]),
        s(&["diagnose", "--measured", "modal.csv", "--out", "dg"]),
        s(&["synth", "--format", "modal", "--out", "synth.csv"]),
    ];
    // option values
    let values = [
        "-1",
        "0",
        "1e300",
        "-1e300",
        "NaN",
        "inf",
        "1e-300",
        "abc",
        "",
        "1,2",
        "-0.01",
        "99999999999999999999",
    ];
    let opts: [(&str, usize); 8] = [
        ("--from-hz", 0),
        ("--to-hz", 0),
        ("--lines", 0),
        ("--positions-mm", 0),
        ("--max-hz", 1),
        ("--max-order", 3),
        ("--model-tolerance", 4),
        ("--df-hz", 5),
    ];
    let n = cases(60);
    let mut rng = Rng(12);
    for _ in 0..n {
        let (opt, k) = opts[rng.below(opts.len())];
        let mut c = cmds[k].clone();
        if k == 0 || k == 1 {
            c = frf.clone();
            if opt == "--max-hz" {
                c = s(&["modes", "--positions-mm", "100"]);
            }
        }
        c.push(opt.to_string());
        c.push(values[rng.below(values.len())].to_string());
        cmds.push(c);
    }
    // mutated model and data files
    let urdfs = shipped_urdfs();
    for seed in 0..cases(30) as u64 {
        let mut rng = Rng(seed + 500);
        let (_, t) = &urdfs[(seed % 2) as usize];
        let m = mutate_xml(&mut rng, t);
        let name = format!("urdf/m{seed}.urdf");
        std::fs::write(root.join(&name), m).unwrap();
        let mut c = frf.clone();
        c.extend(s(&["--model", &name, "--positions-mm", "200"]));
        cmds.push(c);
        let mut rng2 = Rng(seed + 900);
        let d = mutate_csv(&mut rng2, &frf_text());
        let dn = format!("d{seed}.csv");
        std::fs::write(root.join(&dn), d).unwrap();
        cmds.push(s(&[
            "identify",
            "--measured",
            &dn,
            "--max-order",
            "12",
            "--out",
            "id",
        ]));
    }
    let mut failed = 0;
    for c in &cmds {
        let before = snapshot(&root);
        let t = Instant::now();
        let mut child = Command::new(env!("CARGO_BIN_EXE_feeddrive"))
            .args(c)
            .current_dir(&root)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let limit = Duration::from_secs(60);
        let status = loop {
            if let Some(st) = child.try_wait().unwrap() {
                break st;
            }
            if t.elapsed() > limit {
                let _ = child.kill();
                panic!("{c:?}: no exit within {limit:?} (a hang)");
            }
            std::thread::sleep(Duration::from_millis(20));
        };
        let out = child.wait_with_output().unwrap();
        let (stdout, stderr) = (
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr),
        );
        assert!(!stderr.contains("panicked"), "{c:?} panicked:\n{stderr}");
        let code = status.code();
        assert!(
            code == Some(0) || code == Some(2),
            "{c:?}: exit {code:?}\n{stderr}"
        );
        assert!(
            !has_non_finite(&stdout),
            "{c:?}: NaN/inf on stdout:\n{stdout}"
        );
        let after = snapshot(&root);
        if code == Some(2) {
            failed += 1;
            assert!(
                stderr.starts_with("error: ")
                    || stderr.contains("\nerror: ")
                    || stderr.contains("error:"),
                "{c:?}: {stderr}"
            );
            assert_eq!(before, after, "{c:?} failed but changed files:\n{stderr}");
        } else {
            for (p, v) in &after {
                if before.get(p) != Some(v) {
                    let text = String::from_utf8_lossy(v);
                    let name = p.to_string_lossy();
                    assert!(!name.contains(".tmp"), "{c:?}: leftover {name}");
                    if name.ends_with(".csv") || name.ends_with(".json") {
                        assert!(!has_non_finite(&text), "{c:?}: NaN/inf in {name}");
                    }
                }
            }
        }
    }
    let _ = std::fs::remove_dir_all(&root);
    eprintln!(
        "fuzz_cli: {} runs, {failed} exit 2, {:.1} s",
        cmds.len(),
        t0.elapsed().as_secs_f64()
    );
}

/// One mutation of a UFF file: a blank-separated field of a line replaced by an interesting
/// value, a line deleted, duplicated or swapped, the bytes truncated or a byte changed (which
/// also hits 58b binary data).
fn mutate_uff(rng: &mut Rng, bytes: &[u8]) -> Vec<u8> {
    if rng.below(4) == 0 {
        let mut b = bytes.to_vec();
        match rng.below(3) {
            0 => b.truncate(rng.below(b.len())),
            1 => {
                let k = rng.below(b.len());
                b[k] = (rng.next() & 0xff) as u8;
            }
            _ => {
                let k = rng.below(b.len());
                b.insert(k, b"-1\n "[rng.below(4)]);
            }
        }
        return b;
    }
    let text = String::from_utf8_lossy(bytes).into_owned();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let k = rng.below(lines.len());
    match rng.below(6) {
        0..=2 => {
            let mut f: Vec<String> = lines[k].split_whitespace().map(str::to_string).collect();
            if !f.is_empty() {
                let j = rng.below(f.len());
                f[j] = interesting(rng, &f[j]).replace('\n', "");
                lines[k] = format!("  {}", f.join("  "));
            }
        }
        3 => {
            lines.remove(k);
        }
        4 => {
            let l = lines[k].clone();
            lines.insert(rng.below(lines.len()), l);
        }
        _ => {
            let j = rng.below(lines.len());
            lines.swap(k, j);
        }
    }
    (lines.join("\n") + "\n").into_bytes()
}

#[test]
fn fuzz_uff58_reader_and_identification() {
    let t0 = Instant::now();
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/uff");
    let files: Vec<Vec<u8>> = ["synthetic_2dof_ascii.uff", "synthetic_2dof_bin.uff"]
        .iter()
        .map(|f| std::fs::read(root.join(f)).unwrap())
        .collect();
    let n = cases(300);
    let mut accepted = 0;
    for seed in 0..n as u64 {
        let mut rng = Rng(seed * 7919 + 11);
        let mut m = files[seed as usize % 2].clone();
        for _ in 0..1 + rng.below(2) {
            m = mutate_uff(&mut rng, &m);
        }
        let what = format!("UFF seed {seed}");
        let w2 = what.clone();
        let ok = bounded(&what, Duration::from_secs(30), move || {
            let recs = match feeddrive::uff::parse_uff58(&m, Path::new("fuzz.uff")) {
                Ok(r) => r,
                Err(e) => {
                    let s = e.to_string();
                    assert!(s.contains("fuzz.uff") && s.contains("line"), "{w2}: {s}");
                    assert!(s.len() < 1000, "{w2}: {}", short(&s));
                    return false;
                }
            };
            for r in &recs {
                assert!(
                    r.x.iter().all(|v| v.is_finite())
                        && r.y.iter().all(|z| z.re.is_finite() && z.im.is_finite()),
                    "{w2}: non-finite values accepted"
                );
            }
            let map = identify::ChannelMap::default();
            if let Ok(u) = identify::frfs_from_uff(&recs, None, &map, "fuzz.uff") {
                let opts = IdentifyOptions {
                    max_order: 8,
                    ..Default::default()
                };
                if let Ok(r) = identify::identify_position(&u.data, &opts) {
                    for md in &r.modes {
                        assert!(
                            md.freq_hz.is_finite() && md.damping_ratio.is_finite(),
                            "{w2}"
                        );
                    }
                    let _ = identify::mode_shapes(&r, &u.data);
                }
            }
            true
        });
        accepted += usize::from(ok);
    }
    eprintln!(
        "fuzz_uff: {n} mutants, {accepted} read, {:.1} s",
        t0.elapsed().as_secs_f64()
    );
    assert!(accepted > 0 && accepted < n, "{accepted} of {n} read");
}

/// The machine loader (`urdf::load_machine_from_str`, issue 11) on mutants of
/// `urdf/machine_3axis.urdf`: no panic, no hang, every error names the file; an accepted
/// machine's drive models are valid and its whole Rapier world builds and steps without a
/// panic (an error is fine).
#[test]
fn fuzz_machine_loader() {
    use feeddrive::sim::{MachineOptions, MachineSim, MotionPoint};
    let t0 = Instant::now();
    let n = cases(200);
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("urdf/machine_3axis.urdf");
    let text = std::fs::read_to_string(&path).unwrap();
    let dir = path.parent().unwrap().to_path_buf();
    let mut accepted = 0;
    for seed in 0..n as u64 {
        let mut rng = Rng(seed * 104_729 + 3);
        let mut m = text.clone();
        for _ in 0..1 + rng.below(3) {
            m = mutate_xml(&mut rng, &m);
        }
        let what = format!("machine seed {seed}");
        let (dir, w2) = (dir.clone(), what.clone());
        let ok = bounded(
            &what,
            Duration::from_secs(60),
            move || match urdf::load_machine_from_str(
                &m,
                Path::new("mutant.urdf"),
                &dir,
                &UrdfOptions::default(),
            ) {
                Ok(machine) => {
                    for d in &machine.drives {
                        check_model(&d.drive.model, &w2);
                    }
                    if let Ok(mut sim) = MachineSim::new(&machine, &MachineOptions::default()) {
                        let cmds: Vec<MotionPoint> =
                            sim.start.iter().map(|&q| MotionPoint::at_rest(q)).collect();
                        for _ in 0..20 {
                            if sim.step(&cmds).is_err() {
                                break;
                            }
                        }
                    }
                    true
                }
                Err(e) => {
                    let s = e.to_string();
                    assert!(
                        s.contains("mutant.urdf"),
                        "{w2}: the error names no file: {s}"
                    );
                    assert!(s.len() < 4000, "{w2}: a {} character message", s.len());
                    false
                }
            },
        );
        accepted += usize::from(ok);
    }
    eprintln!(
        "fuzz_machine: {n} mutants, {accepted} accepted, {:.1} s",
        t0.elapsed().as_secs_f64()
    );
}
