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
    // the updated model loads and carries the effect with its fitted mass
    let updated = j["updated_model"].as_str().unwrap();
    let m: feeddrive::model::DriveModel =
        serde_json::from_str(&std::fs::read_to_string(updated).unwrap()).unwrap();
    assert!(m.has(feeddrive::model::Effect::PayloadMass));
    let mass = m.payload.unwrap().mass.mass;
    assert!((mass / 5.0 - 1.0).abs() < 0.2, "fitted {mass} kg");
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
    assert!(String::from_utf8_lossy(&o2.stdout).contains("verdict: None"));
    let _ = std::fs::remove_dir_all(&dir);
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
