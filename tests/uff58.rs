//! UFF 58/58b reader and writer (issue 14) against files written by pyuff 2.5.8
//! (`tests/data/uff/`, made by `tools/make_uff_samples.py`; see its README): the reader gives
//! the closed form the synthetic files were made from and the same numbers from pyuff's ASCII
//! and binary files; feeddrive → UFF58 → feeddrive is exact (binary) or to the 13 digits of
//! `E20.12` (ASCII); feeddrive → UFF58 → pyuff gives the same numbers (when a Python with pyuff
//! is found: `FEEDDRIVE_PYTHON`, else `/tmp/venv/bin/python`; skipped with a note otherwise).

use feeddrive::uff::{self, Dof, Uff58Record};
use num_complex::Complex64;
use std::f64::consts::TAU;
use std::path::{Path, PathBuf};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/uff")
        .join(name)
}

/// The closed form of `tools/make_uff_samples.py::synthetic`.
fn synthetic(f: f64) -> Complex64 {
    let s = Complex64::new(0.0, TAU * f);
    [(40.0, 0.01, 1e-3), (120.0, 0.02, 2e-3)]
        .iter()
        .map(|&(fn_, z, a): &(f64, f64, f64)| {
            let wn = TAU * fn_;
            let p = Complex64::new(-z * wn, wn * (1.0 - z * z).sqrt());
            a / (s - p) + a / (s - p.conj())
        })
        .sum()
}

fn max_rel(a: &[Complex64], b: &[Complex64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let scale = b.iter().map(|z| z.norm()).fold(0.0, f64::max);
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).norm() / scale)
        .fold(0.0, f64::max)
}

#[test]
fn pyuff_synthetic_files_give_the_closed_form() {
    for name in ["synthetic_2dof_ascii.uff", "synthetic_2dof_bin.uff"] {
        let r = uff::read_uff58(&data(name)).unwrap();
        assert_eq!(r.len(), 2, "{name}");
        let frf = &r[0];
        assert_eq!(frf.function_type, uff::FUNCTION_FRF);
        assert_eq!(frf.response, Dof { node: 1, dir: 3 });
        assert_eq!(frf.reference, Dof { node: 1, dir: 3 });
        assert_eq!(frf.response_entity, "TestCase");
        assert_eq!(frf.ordinate.data_type, 8);
        assert_eq!(frf.output_order(), Some(0));
        assert_eq!(frf.denominator.data_type, 13);
        assert_eq!(frf.abscissa.data_type, 18);
        assert_eq!(frf.x.len(), 391);
        assert!((frf.x[390] - 200.0).abs() < 1e-9);
        let want: Vec<Complex64> = frf.x.iter().map(|&f| synthetic(f)).collect();
        let e = max_rel(&frf.y, &want);
        // ASCII: pyuff's %20.11e (12 digits); binary: doubles
        let tol = if name.contains("bin") { 1e-14 } else { 1e-11 };
        assert!(e < tol, "{name}: {e:e}");
        let coh = &r[1];
        assert_eq!(coh.function_type, uff::FUNCTION_COHERENCE);
        assert!(!coh.complex);
        for (f, c) in coh.x.iter().zip(&coh.y) {
            let want = 1.0 - 0.5 * (-((f - 80.0) / 10.0f64).powi(2)).exp();
            assert!((c.re - want).abs() < 1e-11 && c.im == 0.0, "{f}: {c}");
        }
    }
    let r = uff::read_uff58(&data("synthetic_uneven_ascii.uff")).unwrap();
    assert_eq!(r.len(), 1);
    assert_eq!(r[0].response.node, 2);
    assert_eq!(r[0].x.len(), 220 + 140);
    assert!((r[0].x[1] - 5.25).abs() < 1e-12 && (r[0].x[221] - 61.0).abs() < 1e-9);
    let want: Vec<Complex64> = r[0].x.iter().map(|&f| synthetic(f)).collect();
    assert!(max_rel(&r[0].y, &want) < 1e-11);
}

#[test]
fn pyuff_ascii_and_binary_beam_files_agree() {
    let a = uff::read_uff58(&data("beam_accelerance_ascii.uff")).unwrap();
    let b = uff::read_uff58(&data("beam_accelerance_bin.uff")).unwrap();
    assert_eq!((a.len(), b.len()), (3, 3));
    for (k, (ra, rb)) in a.iter().zip(&b).enumerate() {
        assert_eq!(ra.response, Dof { node: 1, dir: 3 });
        assert_eq!(
            ra.reference,
            Dof {
                node: k as i64 + 1,
                dir: 3
            }
        );
        assert_eq!(ra.output_order(), Some(2));
        assert_eq!(ra.x, rb.x);
        assert_eq!(ra.x.len(), 1001);
        assert!(max_rel(&ra.y, &rb.y) < 1e-11, "{k}");
    }
}

fn rewrite(records: &[Uff58Record], binary: bool) -> Vec<Uff58Record> {
    let bytes = uff::uff58_bytes(records, binary);
    uff::parse_uff58(&bytes, Path::new("roundtrip.uff")).unwrap()
}

#[test]
fn feeddrive_round_trip_is_exact_in_binary_and_13_digits_in_ascii() {
    let mut recs = uff::read_uff58(&data("synthetic_2dof_bin.uff")).unwrap();
    recs.extend(uff::read_uff58(&data("synthetic_uneven_ascii.uff")).unwrap());
    // an abscissa step that six digits cannot hold is written uneven
    let f: Vec<f64> = (0..50).map(|k| 3.0 + k as f64 / 3.0).collect();
    let h: Vec<Complex64> = f.iter().map(|&f| synthetic(f)).collect();
    recs.push(Uff58Record::frf(
        Dof { node: 7, dir: -2 },
        Dof { node: 3, dir: 1 },
        11,
        f,
        h,
    ));
    let back = rewrite(&recs, true);
    assert_eq!(back.len(), recs.len());
    for (a, b) in recs.iter().zip(&back) {
        assert_eq!(a.x, b.x);
        assert_eq!(a.y, b.y);
        assert_eq!((a.response, a.reference), (b.response, b.reference));
        assert_eq!(a.function_type, b.function_type);
        assert_eq!(a.ordinate.data_type, b.ordinate.data_type);
    }
    let back = rewrite(&recs, false);
    for (a, b) in recs.iter().zip(&back) {
        for (x, y) in a.x.iter().zip(&b.x) {
            assert!((x - y).abs() <= 1e-12 * x.abs(), "{x} {y}");
        }
        let e = max_rel(&b.y, &a.y);
        assert!(e < 1e-12, "{e:e}");
        assert_eq!(a.ordinate, b.ordinate);
        assert_eq!(a.ids, b.ids);
    }
    assert_eq!(back[3].response.name(), "7-y");
    assert_eq!(back[3].output_order(), Some(1));
}

fn python() -> Option<PathBuf> {
    let p = std::env::var_os("FEEDDRIVE_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("/tmp/venv/bin/python"));
    let ok = std::process::Command::new(&p)
        .args(["-c", "import pyuff"])
        .output()
        .is_ok_and(|o| o.status.success());
    ok.then_some(p)
}

#[test]
fn feeddrive_files_read_back_by_pyuff_give_the_same_numbers() {
    let Some(py) = python() else {
        eprintln!("skipped: no Python with pyuff (set FEEDDRIVE_PYTHON)");
        return;
    };
    let recs = uff::read_uff58(&data("synthetic_2dof_bin.uff")).unwrap();
    let dir = std::env::temp_dir().join(format!("feeddrive_uff_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for binary in [false, true] {
        let path = dir.join(format!("fd_{binary}.uff"));
        std::fs::write(&path, uff::uff58_bytes(&recs, binary)).unwrap();
        let script = "import sys, pyuff, numpy as np\n\
            s = pyuff.UFF(sys.argv[1]).read_sets()\n\
            for d in (s if isinstance(s, list) else [s]):\n\
            \x20   y = np.asarray(d['data'], dtype=complex)\n\
            \x20   print(d['func_type'], d['rsp_node'], d['rsp_dir'], d['ordinate_spec_data_type'], len(y))\n\
            \x20   for x, v in zip(d['x'], y): print(repr(float(x)), repr(float(v.real)), repr(float(v.imag)))\n";
        let out = std::process::Command::new(&py)
            .args(["-c", script, path.to_str().unwrap()])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let text = String::from_utf8(out.stdout).unwrap();
        let mut lines = text.lines();
        for r in &recs {
            let head: Vec<i64> = lines
                .next()
                .unwrap()
                .split_whitespace()
                .map(|t| t.parse::<f64>().unwrap() as i64)
                .collect();
            assert_eq!(
                head,
                vec![
                    i64::from(r.function_type),
                    r.response.node,
                    i64::from(r.response.dir),
                    i64::from(r.ordinate.data_type),
                    r.x.len() as i64
                ]
            );
            let mut got = Vec::new();
            for (x, _) in r.x.iter().zip(&r.y) {
                let v: Vec<f64> = lines
                    .next()
                    .unwrap()
                    .split_whitespace()
                    .map(|t| t.parse().unwrap())
                    .collect();
                assert!((v[0] - x).abs() <= 1e-9 * x, "{} {x}", v[0]);
                got.push(Complex64::new(v[1], v[2]));
            }
            let e = max_rel(&got, &r.y);
            let tol = if binary { 0.0 } else { 1e-12 };
            assert!(e <= tol, "binary {binary}: {e:e}");
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}

fn err_of(text: &[u8]) -> String {
    match uff::parse_uff58(text, Path::new("bad.uff")) {
        Ok(r) => panic!("accepted: {} records", r.len()),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_files_name_data_set_record_line_value_and_expectation() {
    let good = std::fs::read(data("synthetic_2dof_ascii.uff")).unwrap();
    let text = String::from_utf8(good.clone()).unwrap();
    // a value that is not a number: line 20 of the file
    let bad = text.replacen("1.97327186569e-07", "1.97327x86569e-07", 1);
    let e = err_of(bad.as_bytes());
    assert!(
        e.contains("bad.uff") && e.contains("data set #1") && e.contains("record 12"),
        "{e}"
    );
    assert!(
        e.contains("line 17") && e.contains("1.97327x86569e-07") && e.contains("real number"),
        "{e}"
    );
    // fixed-width values with no blank between them are split at the sign
    let glued = text.replacen(
        "   1.90063658828e-07   1.23155064243e-06",
        "  1.90063658828e-07-1.23155064243e-006",
        1,
    );
    let r = uff::parse_uff58(glued.as_bytes(), Path::new("glued.uff")).unwrap();
    assert!((r[0].y[0] - Complex64::new(1.90063658828e-7, -1.23155064243e-6)).norm() < 1e-18);
    // unknown ordinate type
    let e = err_of(
        text.replacen("         6       391", "         7       391", 1)
            .as_bytes(),
    );
    assert!(
        e.contains("record 7") && e.contains("line 9") && e.contains("\"7\""),
        "{e}"
    );
    // truncated: missing values and the closing -1
    let cut_at = good.len() / 4;
    let cut_at = cut_at + good[cut_at..].iter().position(|&b| b == b'\n').unwrap() + 1;
    let e = err_of(&good[..cut_at]);
    assert!(e.contains("closing -1"), "{e}");
    // values missing before the -1
    let cut: Vec<&str> = text.lines().collect();
    let short = [&cut[..100], &cut[200..]].concat().join("\n");
    let e = err_of(short.as_bytes());
    assert!(e.contains("number of values") && e.contains("782"), "{e}");
    // binary: fewer points in record 7 than bytes before the closing -1
    let bin = std::fs::read(data("synthetic_2dof_bin.uff")).unwrap();
    let at = bin.windows(10).position(|w| w == b"       391").unwrap();
    let mut b2 = bin.clone();
    b2[at..at + 10].copy_from_slice(b"       390");
    let e = err_of(&b2);
    assert!(e.contains("closing -1") && e.contains("record 12"), "{e}");
    // every prefix of both files: an error or fewer records, never a panic
    for file in [&good, &bin] {
        for cut in (0..file.len()).step_by(97) {
            let _ = uff::parse_uff58(&file[..cut], Path::new("cut.uff"));
        }
    }
}

#[test]
fn feeddrive_uff55_modes_read_by_pyuff() {
    let Some(py) = python() else {
        eprintln!("skipped: no Python with pyuff (set FEEDDRIVE_PYTHON)");
        return;
    };
    let modes = vec![
        uff::Uff55Mode {
            number: 1,
            pole: Complex64::new(-2.5, 314.0),
            shape: vec![
                (
                    1,
                    [
                        Complex64::new(0.0, 0.0),
                        Complex64::new(0.0, 0.0),
                        Complex64::new(0.25, -0.01),
                    ],
                ),
                (
                    7,
                    [
                        Complex64::new(0.5, 0.0),
                        Complex64::new(-1.5e-3, 2e-4),
                        Complex64::new(-0.75, 0.02),
                    ],
                ),
            ],
        },
        uff::Uff55Mode {
            number: 2,
            pole: Complex64::new(-8.0, 1200.0),
            shape: vec![
                (1, [Complex64::new(1.0, 0.0); 3]),
                (7, [Complex64::new(-1.0, 0.5); 3]),
            ],
        },
    ];
    let path = std::env::temp_dir().join(format!("feeddrive_uff55_{}.uff", std::process::id()));
    std::fs::write(&path, uff::uff55_bytes(&modes, "test")).unwrap();
    let script = "import sys, pyuff\n\
        for d in pyuff.UFF(sys.argv[1]).read_sets():\n\
        \x20   print(d['type'], d['analysis_type'], d['mode_n'], repr(float(d['eig'].real)), repr(float(d['eig'].imag)))\n\
        \x20   for n, a, b, c in zip(d['node_nums'], d['r1'], d['r2'], d['r3']):\n\
        \x20       print(int(n), *[repr(float(v)) for z in (a, b, c) for v in (z.real, z.imag)])\n";
    let out = std::process::Command::new(&py)
        .args(["-c", script, path.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let mut lines = text.lines();
    for m in &modes {
        let head: Vec<f64> = lines
            .next()
            .unwrap()
            .split_whitespace()
            .map(|t| t.parse().unwrap())
            .collect();
        assert_eq!(&head[..3], &[55.0, 3.0, m.number as f64]);
        assert!((head[3] - m.pole.re).abs() < 1e-5 * m.pole.norm());
        assert!((head[4] / m.pole.im - 1.0).abs() < 1e-5);
        for (node, v) in &m.shape {
            let got: Vec<f64> = lines
                .next()
                .unwrap()
                .split_whitespace()
                .map(|t| t.parse().unwrap())
                .collect();
            assert_eq!(got[0] as i64, *node);
            for (k, z) in v.iter().enumerate() {
                // E13.5: six significant digits
                assert!((got[1 + 2 * k] - z.re).abs() <= 5e-6 * z.re.abs().max(1e-300) + 1e-300);
                assert!((got[2 + 2 * k] - z.im).abs() <= 5e-6 * z.im.abs().max(1e-300) + 1e-300);
            }
        }
    }
    std::fs::remove_file(&path).ok();
}
