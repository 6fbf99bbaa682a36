//! `feeddrive synth` → `feeddrive diagnose` end to end on FRF data (modes identified by LSCF
//! from three channel pairs at three positions), and the interface fields of
//! `diagnosis.json` (issue 4).

use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_feeddrive"))
}

#[test]
fn a_payload_hidden_in_frfs_is_named_and_written_out() {
    let dir = std::env::temp_dir().join(format!("feeddrive_cli_diag_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let data = dir.join("measured.csv");
    let root = env!("CARGO_MANIFEST_DIR");
    let model = format!("{root}/urdf/feed_drive.urdf");
    let st = bin()
        .args([
            "synth",
            "--model",
            &model,
            "--hide",
            "payload-mass=5",
            "--noise",
            "0.01",
        ])
        .args(["--out", data.to_str().unwrap()])
        .status()
        .unwrap();
    assert!(st.success());
    let out = dir.join("diag");
    let o = bin()
        .args([
            "diagnose",
            "--model",
            &model,
            "--measured",
            data.to_str().unwrap(),
        ])
        .args(["--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    println!("{stdout}{}", String::from_utf8_lossy(&o.stderr));
    assert!(o.status.success());
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("diagnosis.json")).unwrap())
            .unwrap();
    assert_eq!(j["verdict"], "named");
    assert_eq!(j["effect"], "payload-mass");
    for field in [
        "gap_metric",
        "gap_before",
        "gap_after",
        "candidates",
        "findings",
        "updated_model",
    ] {
        assert!(!j[field].is_null(), "diagnosis.json lacks `{field}`");
    }
    let (before, after) = (
        j["gap_before"].as_f64().unwrap(),
        j["gap_after"].as_f64().unwrap(),
    );
    assert!(after < 0.3 * before, "gap {before} -> {after}");
    let f = &j["findings"][0];
    for field in ["position_m", "mode", "measured_hz", "model_hz"] {
        assert!(!f[field].is_null(), "a finding lacks `{field}`");
    }
    // the updated model is the drive file with the effect and its fitted mass written in
    // (issue 4); it loads from DIR (meshes found) and agrees with the JSON copy
    let updated = j["updated_model"].as_str().unwrap();
    assert!(updated.ends_with("updated_model.urdf"), "{updated}");
    let from_urdf = feeddrive::urdf::load(updated, &Default::default())
        .unwrap()
        .model;
    let json_path = j["updated_model_json"].as_str().unwrap();
    let m: feeddrive::model::DriveModel =
        serde_json::from_str(&std::fs::read_to_string(json_path).unwrap()).unwrap();
    assert!(m.has(feeddrive::model::Effect::PayloadMass));
    let mass = m.payload.as_ref().unwrap().mass.mass;
    assert!((mass / 5.0 - 1.0).abs() < 0.2, "fitted {mass} kg");
    assert_eq!(from_urdf.effects, m.effects);
    let (a, b) = (
        serde_json::to_value(&from_urdf).unwrap(),
        serde_json::to_value(&m).unwrap(),
    );
    assert!(
        same(&a, &b),
        "updated_model.urdf and updated_model.json differ"
    );
    let text = std::fs::read_to_string(updated).unwrap();
    assert!(text.contains(" payload-mass\"/>") && text.contains("<robot name="));
    assert!(out.join("report.md").exists() && out.join("frequencies.svg").exists());
    // FRF level: per octave band, the updated model is closer to the data than the baseline
    // where the baseline was furthest off, and a Bode overlay exists per position and pair
    let bands = j["frf_bands"].as_array().unwrap();
    assert!(!bands.is_empty());
    let worst = bands
        .iter()
        .max_by(|a, b| {
            a["rms_db_before"]
                .as_f64()
                .unwrap()
                .total_cmp(&b["rms_db_before"].as_f64().unwrap())
        })
        .unwrap();
    let (b, a) = (
        worst["rms_db_before"].as_f64().unwrap(),
        worst["rms_db_after"].as_f64().unwrap(),
    );
    assert!(b > 3.0 && a < 0.3 * b, "worst band {b} dB -> {a} dB");
    assert!(out.join("frf_200mm_motor_torque_motor_angle.svg").exists());
    // and a diagnosis from the updated model finds nothing left
    let o2 = bin()
        .args([
            "diagnose",
            "--model",
            updated,
            "--measured",
            data.to_str().unwrap(),
        ])
        .args(["--out", dir.join("diag2").to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o2.status.success());
    assert!(String::from_utf8_lossy(&o2.stdout).contains("verdict: none"));
    // from a model JSON, only the JSON is written, and the report says so
    let diag3 = dir.join("diag3");
    let o3 = bin()
        .args([
            "diagnose",
            "--model",
            json_path,
            "--measured",
            data.to_str().unwrap(),
        ])
        .args(["--out", diag3.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o3.status.success());
    assert!(String::from_utf8_lossy(&o3.stdout).contains("verdict: none"));
    assert!(!diag3.join("updated_model.urdf").exists());
    let report = std::fs::read_to_string(diag3.join("report.md")).unwrap();
    assert!(report.contains("came from a model JSON"), "{report}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Leaf-by-leaf equality of two JSON values, numbers to a relative 1e-12 (of the number, or of
/// the largest entry of its array).
fn same(a: &serde_json::Value, b: &serde_json::Value) -> bool {
    use serde_json::Value::*;
    fn go(a: &serde_json::Value, b: &serde_json::Value, scale: f64) -> bool {
        match (a, b) {
            (Object(x), Object(y)) => {
                x.len() == y.len()
                    && x.iter()
                        .all(|(k, v)| y.get(k).is_some_and(|w| go(v, w, 0.0)))
            }
            (Array(x), Array(y)) => {
                let s = x
                    .iter()
                    .chain(y)
                    .filter_map(|v| v.as_f64())
                    .fold(0.0, |m: f64, v| m.max(v.abs()));
                x.len() == y.len() && x.iter().zip(y).all(|(v, w)| go(v, w, s))
            }
            (Number(p), Number(q)) => {
                let (p, q) = (p.as_f64().unwrap(), q.as_f64().unwrap());
                (p - q).abs() <= 1e-12 * p.abs().max(q.abs()).max(scale)
            }
            _ => a == b,
        }
    }
    go(a, b, 0.0)
}

#[test]
fn bad_measured_input_is_a_clear_error() {
    let dir = std::env::temp_dir().join(format!("feeddrive_cli_diag_bad_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.csv");
    std::fs::write(&bad, "position_m,mode,freq_hz\n0.2,1,-5\n").unwrap();
    let o = bin()
        .args(["diagnose", "--measured", bad.to_str().unwrap(), "--out"])
        .arg(dir.join("o"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("bad.csv") && err.contains("freq_hz") && err.contains("-5"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
