//! Issue 12: bad input gives no crash, no hang, no silent garbage and overwrites nothing.
//! One test per kind of failure the black-box campaign found (crashes, the hang,
//! NaN/inf outputs, silent acceptances, atomicity, messages), each covering every case of its
//! kind: through the library loaders where the case is about a file, through the CLI binary
//! where it is about the command line, standard output or the files written.

use feeddrive::model::samples;
use feeddrive::urdf::{self, UrdfError, UrdfOptions};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn original() -> String {
    std::fs::read_to_string(samples::default_drive_path()).unwrap()
}

fn urdf_dir() -> PathBuf {
    samples::default_drive_path()
        .parent()
        .unwrap()
        .to_path_buf()
}

fn load(text: &str) -> Result<urdf::UrdfDrive, UrdfError> {
    urdf::load_from_str(
        text,
        Path::new("bad.urdf"),
        &urdf_dir(),
        &UrdfOptions::default(),
    )
}

fn load_err(text: &str) -> String {
    match load(text) {
        Ok(_) => panic!("the bad file was accepted"),
        Err(e) => e.to_string(),
    }
}

/// Replace the only occurrence of `from` by `to`.
fn edit(text: &str, from: &str, to: &str) -> String {
    assert_eq!(text.matches(from).count(), 1, "`{from}` should occur once");
    text.replacen(from, to, 1)
}

fn assert_says(msg: &str, needles: &[&str]) {
    for n in needles {
        assert!(msg.contains(n), "`{n}` missing from:\n{msg}");
    }
}

/// A fresh scratch directory for one test.
fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("feeddrive-bad-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_feeddrive"));
    c.current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

/// Run the CLI with a time bound; the output with stderr as text.
fn run(args: &[&str]) -> (Output, String) {
    let t0 = Instant::now();
    let out = bin()
        .args(args)
        .stdin(Stdio::null())
        .output()
        .expect("the binary runs");
    assert!(
        t0.elapsed() < Duration::from_secs(60),
        "{args:?} took {:?}",
        t0.elapsed()
    );
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!err.contains("panicked"), "{args:?} panicked:\n{err}");
    (out, err)
}

/// Run the CLI and expect exit code 2 with a message containing `needles`.
fn fails(args: &[&str], needles: &[&str]) -> String {
    let (out, err) = run(args);
    assert_eq!(out.status.code(), Some(2), "{args:?}:\n{err}");
    assert_says(&err, needles);
    err
}

/// A small measured FRF file from `synth` (2 positions × 4 channel pairs × 101 lines).
fn synth_frf(dir: &Path) -> PathBuf {
    let p = dir.join("measured.csv");
    let (out, err) = run(&[
        "synth",
        "--positions-mm",
        "100,300",
        "--from-hz",
        "200",
        "--to-hz",
        "400",
        "--df-hz",
        "2",
        "--out",
        p.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{err}");
    p
}

/// `lines` of a CSV file, with line `k` (1-based, the header is 1) changed by `f`.
fn with_line(text: &str, k: usize, f: impl Fn(&str) -> String) -> String {
    let mut v: Vec<String> = text.lines().map(str::to_string).collect();
    v[k - 1] = f(&v[k - 1]);
    v.join("\n") + "\n"
}

#[test]
fn crashes_closed_or_full_stdout_deep_xml_and_unbounded_sizes() {
    // stdout closed by its reader (`| head -c 0`): a quiet exit, not a panic
    let mut child = bin()
        .args(["modes", "--json"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(out.status.code(), Some(0), "{err}");
    // stdout full: exit 2 with a message
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    let out = bin().args(["modes"]).stdout(full).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert_says(&err, &["cannot write to standard output", "No space left"]);

    // deeply nested XML: an error before urdf-rs recurses
    let text = original();
    let open = text.find('>').unwrap() + 1; // after the XML declaration or <robot …>
    let robot = text.find("<robot").unwrap();
    let after_robot = robot + text[robot..].find('>').unwrap() + 1;
    let deep = format!(
        "{}{}{}{}",
        &text[..after_robot],
        "<a>".repeat(100_000),
        "</a>".repeat(100_000),
        &text[after_robot..]
    );
    assert_says(
        &load_err(&deep),
        &["nested 101 elements deep", "at most 100"],
    );
    let end = text.find("</robot>").unwrap();
    let gazebo = format!(
        "{}<gazebo>{}{}</gazebo>{}",
        &text[..end],
        "<b>".repeat(20_000),
        "</b>".repeat(20_000),
        &text[end..]
    );
    assert_says(&load_err(&gazebo), &["bad.urdf:", "nested", "at most 100"]);
    let _ = open;

    // sizes with stated bounds
    let e = load_err(&edit(&text, "elements=\"40\"", "elements=\"100000\""));
    assert_says(&e, &["screw.elements", "100000", "[2, 400]", "limits"]);
    let e = load_err(&edit(&text, "count=\"7\"", "count=\"100000\""));
    assert_says(&e, &["nut.ball_sets", "[1, 2000]"]);
    fails(
        &[
            "frf",
            "--input",
            "motor.torque",
            "--output",
            "motor.angle",
            "--lines",
            "100000000",
            "--out",
            "/tmp/never.csv",
        ],
        &["--lines 100000000", "100000"],
    );
    fails(
        &["synth", "--df-hz", "1e-9", "--out", "/tmp/never.csv"],
        &["--df-hz 1e-9", "at most 100000 lines"],
    );
    for cmd in ["identify", "diagnose"] {
        let mut args = vec![cmd, "--measured", "/dev/zero"];
        if cmd == "diagnose" {
            args.extend(["--out", "/tmp/never-dir"]);
        }
        fails(&args, &["/dev/zero", "larger than 134217728 bytes"]);
    }
    assert!(!Path::new("/tmp/never.csv").exists() && !Path::new("/tmp/never-dir").exists());
}

#[test]
fn no_hang_on_absurd_frequency_ranges() {
    let d = scratch("hang");
    let (csv, svg) = (d.join("a.csv"), d.join("a.svg"));
    let t0 = Instant::now();
    fails(
        &[
            "frf",
            "--input",
            "motor.torque",
            "--output",
            "motor.angle",
            "--lines",
            "100",
            "--from-hz",
            "1e-300",
            "--to-hz",
            "1e300",
            "--log",
            "--plot",
            svg.to_str().unwrap(),
            "--out",
            csv.to_str().unwrap(),
        ],
        &["--from-hz 1e-300", "[0.001, 1e6] Hz"],
    );
    fails(
        &[
            "frf",
            "--input",
            "motor.torque",
            "--output",
            "motor.angle",
            "--to-hz",
            "1e300",
            "--out",
            csv.to_str().unwrap(),
        ],
        &["--to-hz 1e300"],
    );
    fails(&["modes", "--max-hz", "inf"], &["--max-hz inf"]);
    assert!(t0.elapsed() < Duration::from_secs(20));
    assert!(!csv.exists() && !svg.exists(), "nothing is written");
}

#[test]
fn no_nan_or_inf_in_outputs_at_the_edges_of_the_ranges() {
    let d = scratch("nan");
    let csv = d.join("wide.csv");
    // the widest band allowed, logarithmic: every row finite
    let (out, err) = run(&[
        "frf",
        "--input",
        "motor.torque",
        "--output",
        "motor.angle",
        "--lines",
        "60",
        "--from-hz",
        "1e-3",
        "--to-hz",
        "1e6",
        "--log",
        "--positions-mm",
        "50",
        "--out",
        csv.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{err}");
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(!text.contains("NaN") && !text.contains("inf"), "{text}");
    assert_eq!(feeddrive::report::read_frf_csv(&csv).unwrap().len(), 60);
    // a band with fewer lines than an FRF needs is an error, not NaN rows
    fails(
        &[
            "synth",
            "--from-hz",
            "100",
            "--to-hz",
            "100.5",
            "--df-hz",
            "0.25",
            "--out",
            d.join("tiny.csv").to_str().unwrap(),
        ],
        &["only 3 line(s)", "at least 4"],
    );
    assert!(!d.join("tiny.csv").exists());
    // a narrow band that has enough lines: finite
    let tiny = d.join("narrow.csv");
    let (out, err) = run(&[
        "synth",
        "--from-hz",
        "100",
        "--to-hz",
        "101",
        "--df-hz",
        "0.25",
        "--positions-mm",
        "200",
        "--out",
        tiny.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{err}");
    let text = std::fs::read_to_string(&tiny).unwrap();
    assert!(!text.to_lowercase().contains("nan") && !text.contains("inf"));
}

#[test]
fn silent_acceptances_are_errors_or_warnings() {
    let text = original();
    let d = scratch("silent");
    // one huge value in a measured FRF: error naming the file's line, for identify and
    // diagnose alike
    let m = synth_frf(&d);
    let csv = std::fs::read_to_string(&m).unwrap();
    let big = d.join("big.csv");
    std::fs::write(
        &big,
        with_line(&csv, 102, |l| {
            let mut f: Vec<&str> = l.split(',').collect();
            f[4] = "1e300";
            f.join(",")
        }),
    )
    .unwrap();
    let b = big.to_str().unwrap();
    fails(
        &["identify", "--measured", b],
        &["big.csv:102:", "re = `1e300`", "1e30"],
    );
    fails(
        &[
            "diagnose",
            "--measured",
            b,
            "--out",
            d.join("dg").to_str().unwrap(),
        ],
        &["big.csv:102:", "1e300"],
    );
    assert!(!d.join("dg").exists());
    // … and one merely far above the rest of its FRF
    std::fs::write(
        &big,
        with_line(&csv, 102, |l| {
            let mut f: Vec<&str> = l.split(',').collect();
            f[5] = "-1e25";
            f.join(",")
        }),
    )
    .unwrap();
    fails(
        &["identify", "--measured", b],
        &["big.csv:102:", "|H| = 1e25", "times the median"],
    );
    assert!(!d.join("dg").exists());
    // damping 1e300 on any damper, and a merely huge one (every mode overdamped)
    let e = load_err(&edit(
        &text,
        "axial_damping_ns_per_m=\"2260\"",
        "axial_damping_ns_per_m=\"1e300\"",
    ));
    assert_says(&e, &["axial_damping_ns_per_m", "1e300", "1e16"]);
    let e = load_err(&edit(
        &text,
        "ball_damping_ns_per_m=\"2740\"",
        "ball_damping_ns_per_m=\"1e12\"",
    ));
    assert_says(
        &e,
        &[
            "nut.ball_damping",
            "c/k ≤ 1 s",
            "overdamped",
            "ball_damping_ns_per_m",
        ],
    );
    // empty input to identify
    let empty = d.join("empty.csv");
    std::fs::write(&empty, "").unwrap();
    let header = d.join("header.csv");
    std::fs::write(&header, "position_m,input,output,freq_hz,re,im\n").unwrap();
    let out_dir = d.join("id");
    for (f, says) in [
        (empty.as_path(), "empty"),
        (header.as_path(), "no data rows"),
        (Path::new("/dev/null"), "empty"),
        (d.as_path(), "is a directory"),
    ] {
        fails(
            &[
                "identify",
                "--measured",
                f.to_str().unwrap(),
                "--out",
                out_dir.to_str().unwrap(),
            ],
            &[says],
        );
    }
    assert!(!out_dir.exists(), "nothing written");
    // a moving link the drive does not model
    let extra = edit(
        &text,
        "</robot>",
        "<link name=\"tool\"><inertial><mass value=\"20\"/><inertia ixx=\"1\" ixy=\"0\" \
         ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial></link>\n\
         <joint name=\"tool_joint\" type=\"revolute\"><parent link=\"table\"/><child \
         link=\"tool\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" \
         velocity=\"1\"/></joint>\n</robot>",
    );
    assert_says(
        &load_err(&extra),
        &["tool_joint", "revolute", "[tool]", "20 kg", "fixed joint"],
    );
    // impossible geometry
    let cases: [(&str, &str, &[&str]); 6] = [
        // triangle inequality: 2.5 > 0.6 + 0.1
        (
            "ixx=\"0.6\" ixy=\"0\" ixz=\"0\" iyy=\"2.0\"",
            "ixx=\"0.6\" ixy=\"0\" ixz=\"0\" iyy=\"0.1\"",
            &["triangle inequality"],
        ),
        (
            "ball_radius_m=\"0.003969\"",
            "ball_radius_m=\"0.012\"",
            &["ball radius 0.012 m is not smaller than the ball-circle radius 0.01 m"],
        ),
        (
            "ball_radius_m=\"0.003969\" length_m=\"0.06\"",
            "ball_radius_m=\"0.003969\" length_m=\"0.9\"",
            &["nut length 0.9 m exceeds the screw length 0.6 m"],
        ),
        (
            "<radial_bearing position_m=\"0.6\"",
            "<radial_bearing position_m=\"0.3\"",
            &["radial_bearing.position = 0.3 m lies inside the nut's path"],
        ),
        (
            "<thrust_bearing position_m=\"0.0\"",
            "<thrust_bearing position_m=\"0.6\"",
            &["swapped"],
        ),
        (
            "<carriage link=\"carriage_1\"/>",
            "<carriage link=\"carriage_1\"/><carriage link=\"carriage_1\"/>",
            &["carriage `carriage_1` is listed twice"],
        ),
    ];
    for (from, to, says) in cases {
        let e = load_err(&edit(&text, from, to));
        assert_says(&e, says);
        assert!(e.contains("bad.urdf:"), "{e}");
    }
    // a namespaced attribute is not the attribute
    let ns = edit(
        &edit(&text, "<robot ", "<robot xmlns:fd=\"urn:x\" "),
        "lead_m=\"0.020\"",
        "fd:lead_m=\"0.5\" lead_m=\"0.020\"",
    );
    let m = load(&ns).expect("the foreign attribute is ignored");
    assert_eq!(m.model.screw.lead, 0.020);
    // unit slips: valid, but warned about with the likely unit
    let w = |from: &str, to: &str| load(&edit(&text, from, to)).unwrap().warnings.join("\n");
    assert!(load(&text).unwrap().warnings.is_empty());
    assert_says(
        &w("young_modulus_pa=\"2.1e11\"", "young_modulus_pa=\"210\""),
        &["bad.urdf:", "young_modulus", "210 Pa", "GPa?"],
    );
    assert_says(
        &w("contact_angle_deg=\"75\"", "contact_angle_deg=\"1.309\""),
        &["nut.contact_angle", "radians?", "75.0°"],
    );
    // synth levels that diagnose would reject
    fails(
        &[
            "synth",
            "--levels",
            "1,1",
            "--hide",
            "coulomb-friction=30",
            "--out",
            d.join("l.csv").to_str().unwrap(),
        ],
        &["level 1 is given twice"],
    );
}

#[test]
fn a_600_m_screw_is_warned_about_as_millimetres() {
    let mut m = samples::default_drive();
    m.screw.length = 600.0;
    let w: Vec<String> = m.warnings().iter().map(|w| w.to_string()).collect();
    assert!(
        w.iter()
            .any(|w| w.contains("screw.length") && w.contains("millimetres")),
        "{w:?}"
    );
}

#[test]
fn failed_runs_leave_every_file_as_it_was() {
    let d = scratch("atomic");
    let model = d.join("model.urdf");
    std::fs::write(
        &model,
        original().replace(
            "../meshes/",
            &format!("{}/", urdf_dir().join("../meshes").display()),
        ),
    )
    .unwrap();
    let before = std::fs::read(&model).unwrap();
    let m = model.to_str().unwrap();
    let frf = [
        "frf",
        "--input",
        "motor.torque",
        "--output",
        "motor.angle",
        "--lines",
        "20",
    ];
    // --out is the model
    let mut a = frf.to_vec();
    a.extend(["--model", m, "--out", m]);
    fails(&a, &["--out is the input file of --model"]);
    // --out and --plot the same file, which exists
    let x = d.join("x.csv");
    std::fs::write(&x, "keep").unwrap();
    let mut a = frf.to_vec();
    a.extend([
        "--model",
        m,
        "--out",
        x.to_str().unwrap(),
        "--plot",
        x.to_str().unwrap(),
    ]);
    fails(&a, &["--plot is also --out"]);
    // --plot a directory: the CSV is not written either
    let y = d.join("y.csv");
    let mut a = frf.to_vec();
    a.extend([
        "--model",
        m,
        "--out",
        y.to_str().unwrap(),
        "--plot",
        d.to_str().unwrap(),
    ]);
    fails(&a, &["--plot is a directory"]);
    // synth over its model, identify into a directory whose name is too long
    fails(
        &["synth", "--model", m, "--out", m],
        &["--out is the input file of --model"],
    );
    let measured = synth_frf(&d);
    let long = d.join("d".repeat(300));
    fails(
        &[
            "identify",
            "--measured",
            measured.to_str().unwrap(),
            "--out",
            long.to_str().unwrap(),
        ],
        &["path component", "at most 255"],
    );
    // diagnose into the directory its model comes from, onto that model
    let dd = d.join("diag");
    std::fs::create_dir_all(&dd).unwrap();
    let again = dd.join("updated_model.urdf");
    std::fs::write(&again, &before).unwrap();
    fails(
        &[
            "diagnose",
            "--model",
            again.to_str().unwrap(),
            "--measured",
            measured.to_str().unwrap(),
            "--out",
            dd.to_str().unwrap(),
        ],
        &["--out is the input file of --model"],
    );
    assert_eq!(std::fs::read(&model).unwrap(), before);
    assert_eq!(std::fs::read(&again).unwrap(), before);
    assert_eq!(std::fs::read_to_string(&x).unwrap(), "keep");
    assert!(!y.exists() && !long.exists());
    let mut names: Vec<String> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        ["diag", "measured.csv", "model.urdf", "x.csv"],
        "no leftovers"
    );
}

#[test]
fn messages_name_file_line_and_value_once() {
    let d = scratch("messages");
    let text = original();
    // invalid UTF-8: line, column and byte, said once
    let bad = d.join("utf8.urdf");
    let mut bytes = text.as_bytes()[..500].to_vec();
    bytes.extend(b"\xff");
    bytes.extend(&text.as_bytes()[500..]);
    std::fs::write(&bad, &bytes).unwrap();
    let e = fails(
        &["modes", "--model", bad.to_str().unwrap()],
        &["utf8.urdf:", "byte 500 (0xff)"],
    );
    assert_eq!(e.matches("invalid UTF-8").count(), 1, "{e}");
    let (line, col) = feeddrive::limits::line_col(&bytes, 500);
    assert!(
        e.contains(&format!("utf8.urdf:{line}:{col}: invalid UTF-8")),
        "{e}"
    );
    // CSV errors name the file's line; shuffled rows are rejected; diagnose says it once
    let m = synth_frf(&d);
    let csv = std::fs::read_to_string(&m).unwrap();
    let dup = d.join("dup.csv");
    std::fs::write(
        &dup,
        with_line(&csv, 11, |_| csv.lines().nth(9).unwrap().to_string()),
    )
    .unwrap();
    fails(
        &["identify", "--measured", dup.to_str().unwrap()],
        &["dup.csv:11:", "repeats", "(line 10:"],
    );
    let mut rows: Vec<&str> = csv.lines().skip(1).collect();
    rows.swap(3, 40);
    let shuffled = d.join("shuffled.csv");
    std::fs::write(
        &shuffled,
        format!("{}\n{}\n", csv.lines().next().unwrap(), rows.join("\n")),
    )
    .unwrap();
    let e = fails(
        &[
            "diagnose",
            "--measured",
            shuffled.to_str().unwrap(),
            "--out",
            d.join("dg").to_str().unwrap(),
        ],
        &["shuffled.csv:", "strictly increasing"],
    );
    assert_eq!(e.matches("strictly increasing").count(), 1, "{e}");
    // a mistyped position on one row: about the row, not about the model order
    let pos = d.join("pos.csv");
    std::fs::write(
        &pos,
        with_line(&csv, 150, |l| l.replacen("0.1,", "0.25,", 1)),
    )
    .unwrap();
    let e = fails(
        &["identify", "--measured", pos.to_str().unwrap()],
        &["pos.csv:150:", "mistyped position_m"],
    );
    assert!(!e.contains("max-order"), "{e}");
    // huge values are cut when echoed
    let huge = "9".repeat(100_000);
    let e = load_err(&edit(
        &text,
        "length_m=\"0.6\"",
        &format!("length_m=\"{huge}\""),
    ));
    assert!(
        e.len() < 600,
        "{} characters: {}",
        e.len(),
        &e[..600.min(e.len())]
    );
    assert_says(&e, &["… (100000 characters)"]);
    // negative numbers reach validation; each tolerance is checked
    for (flag, value, expect) in [
        ("--model-tolerance", "-0.01", "expected a finite fraction"),
        (
            "--amplitude-tolerance",
            "NaN",
            "expected a finite fraction in [0, 2]",
        ),
    ] {
        let out = d.join("t");
        let args = [
            "diagnose",
            "--measured",
            m.to_str().unwrap(),
            flag,
            value,
            "--out",
            out.to_str().unwrap(),
        ];
        fails(&args, &[&format!("{flag} {value}"), expect]);
    }
    fails(
        &["modes", "--positions-mm", "-50,200"],
        &["--positions-mm -50", "outside the travel"],
    );
    // the eigen-solver failure names the file, the position and the likely attribute
    let soft = d.join("soft.urdf");
    std::fs::write(
        &soft,
        edit(
            &text,
            "density_kg_per_m3=\"7850\"",
            "density_kg_per_m3=\"1e-12\"",
        )
        .replace(
            "../meshes/",
            &format!("{}/", urdf_dir().join("../meshes").display()),
        ),
    )
    .unwrap();
    let e = fails(
        &["modes", "--model", soft.to_str().unwrap()],
        &[
            "soft.urdf: the linear model at x_t = 50 mm",
            "likely cause: screw.density",
            "not positive definite",
        ],
    );
    assert_says(
        &e,
        &[
            "warning: ",
            "density_kg_per_m3=\"1e-12\"",
            "far below the usual range",
        ],
    );
}
