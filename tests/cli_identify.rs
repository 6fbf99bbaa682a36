//! `feeddrive identify` on an FRF CSV written from a closed-form modal sum (two positions,
//! two channels, modes known exactly): it prints the modal table, writes the modal-table CSV,
//! the JSON and one stabilisation diagram per position; bad input exits with code 2 and a
//! message that names the problem.

use feeddrive::identify::read_modal_table;
use feeddrive::report::{frf_csv, frf_rows};
use num_complex::Complex64;
use std::f64::consts::TAU;
use std::path::PathBuf;
use std::process::Command;

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_feeddrive"));
    c.current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("feeddrive-cli-ident-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Receptance of real modes `(f [Hz], ζ, φ²)` (Ewins, Modal Testing, Eq. 2.70).
fn receptance(modes: &[(f64, f64, f64)], f: &[f64]) -> Vec<Complex64> {
    f.iter()
        .map(|&fk| {
            let w = TAU * fk;
            modes
                .iter()
                .map(|&(fr, z, a)| {
                    let wr = TAU * fr;
                    a / Complex64::new(wr * wr - w * w, 2.0 * z * wr * w)
                })
                .sum()
        })
        .collect()
}

#[test]
fn identify_prints_and_writes_the_modal_table() {
    let d = dir("ok");
    let f: Vec<f64> = (0..=1600).map(|k| 50.0 + k as f64 * 0.25).collect();
    let mut rows = Vec::new();
    // the modes move with the table position, as a drive's do
    let truth = [(0.05, [130.0, 250.0, 380.0]), (0.35, [125.0, 262.0, 371.0])];
    for (x, fr) in truth {
        let m = [
            (fr[0], 0.012, 1.0),
            (fr[1], 0.018, 0.5),
            (fr[2], 0.015, 0.8),
        ];
        rows.extend(frf_rows(
            x,
            "table.force.x",
            "table.disp.x",
            &f,
            &receptance(&m, &f),
        ));
        let m = [
            (fr[0], 0.012, 0.2),
            (fr[1], 0.018, 1.0),
            (fr[2], 0.015, 0.0),
        ];
        rows.extend(frf_rows(
            x,
            "motor.torque",
            "motor.angle",
            &f,
            &receptance(&m, &f),
        ));
    }
    let csv = d.join("frf.csv");
    std::fs::write(&csv, frf_csv(&rows)).unwrap();
    let out = bin()
        .args(["identify", "--measured"])
        .arg(&csv)
        .args(["--from-hz", "60", "--to-hz", "440", "--out"])
        .arg(d.join("out"))
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    println!("{stdout}");
    assert!(stdout.contains("table at 50.0 mm") && stdout.contains("table at 350.0 mm"));
    let table = read_modal_table(&d.join("out/modal_table.csv")).unwrap();
    assert_eq!(table.len(), 6);
    for r in &table {
        let want = if r.position_m < 0.1 {
            truth[0].1
        } else {
            truth[1].1
        };
        let f_true = want[r.mode as usize - 1];
        assert!((r.freq_hz / f_true - 1.0).abs() < 5e-4, "{r:?}");
        let z_true = [0.012, 0.018, 0.015][r.mode as usize - 1];
        assert!(
            (r.damping_ratio.unwrap() / z_true - 1.0).abs() < 0.03,
            "{r:?}"
        );
    }
    // the third mode is absent from motor.angle: its row says so
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("out/identify.json")).unwrap()).unwrap();
    let ch = &json[0]["modes"][2]["channels"];
    assert_eq!(ch[0]["shows"], true);
    assert_eq!(ch[1]["shows"], false);
    for mm in ["50.0", "350.0"] {
        let svg = std::fs::read_to_string(d.join(format!("out/stabilisation_{mm}mm.svg"))).unwrap();
        assert!(svg.contains("<svg") && svg.contains("stabilisation diagram"));
    }
}

#[test]
fn identify_bad_input_exits_2_with_a_located_message() {
    let d = dir("bad");
    let out = bin()
        .args(["identify", "--measured", "no/such/file.csv"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(e.contains("no/such/file.csv"), "{e}");
    let csv = d.join("nan.csv");
    std::fs::write(
        &csv,
        "position_m,input,output,freq_hz,re,im\n0.1,a,b,10,1,0\n0.1,a,b,11,NaN,0\n",
    )
    .unwrap();
    let out = bin()
        .args(["identify", "--measured"])
        .arg(&csv)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(e.contains("nan.csv:3:") && e.contains("re = `NaN`"), "{e}");
    // too few lines for the order
    let rows: String = (0..20)
        .map(|k| format!("0.1,a,b,{},1,0.5\n", 10 + k))
        .collect();
    std::fs::write(
        &csv,
        format!("position_m,input,output,freq_hz,re,im\n{rows}"),
    )
    .unwrap();
    let out = bin()
        .args(["identify", "--measured"])
        .arg(&csv)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(e.contains("20 lines") && e.contains("max-order"), "{e}");
}
