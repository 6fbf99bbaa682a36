//! Identification of UFF data of any structure (issue 14): mode shapes scaled to unit modal
//! mass against a closed form, FRF types, and `feeddrive identify --measured file.uff` on the
//! measured beam accelerances shipped from pyuff (`tests/data/uff/README.md`), against the
//! peaks of the data and sdypy-EMA 0.31's LSCF/LSFD on the same file
//! (`tools/crosscheck_uff_sdypy.py`, `docs/identify_vs_sdypy.md`).

use feeddrive::identify::{self, ChannelMap, IdentifyOptions};
use feeddrive::uff::{self, Dof, Uff58Record};
use num_complex::Complex64;
use std::f64::consts::TAU;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Mass-normalised real modes of a 2-DOF system: (f [Hz], ζ, φ at DOF 1, φ at DOF 2).
const MODES: [(f64, f64, f64, f64); 2] = [(40.0, 0.01, 0.5, 0.3), (120.0, 0.02, 0.4, -0.6)];

/// `H_ij(ω) = Σ φ_i φ_j / (ω_r² − ω² + 2iζ_r ω_r ω)`, times `(iω)^order`.
fn h(i: usize, j: usize, f: f64, order: i32) -> Complex64 {
    let w = TAU * f;
    let r: Complex64 = MODES
        .iter()
        .map(|&(fr, z, a, b)| {
            let phi = [a, b];
            let wr = TAU * fr;
            phi[i] * phi[j] / Complex64::new(wr * wr - w * w, 2.0 * z * wr * w)
        })
        .sum();
    r * Complex64::new(0.0, w).powi(order)
}

fn records(order: i32, spec: i32) -> Vec<Uff58Record> {
    let f: Vec<f64> = (20..=800).map(|k| k as f64 * 0.25).collect();
    (0..2)
        .map(|i| {
            Uff58Record::frf(
                Dof {
                    node: i as i64 + 1,
                    dir: 3,
                },
                Dof { node: 1, dir: 3 },
                spec,
                f.clone(),
                f.iter().map(|&f| h(i, 0, f, order)).collect(),
            )
        })
        .collect()
}

#[test]
fn shapes_are_unit_modal_mass_for_every_frf_type() {
    for (order, spec) in [(0, 8), (1, 11), (2, 12)] {
        // through the file format: binary UFF58 written and read back
        let bytes = uff::uff58_bytes(&records(order, spec), true);
        let recs = uff::parse_uff58(&bytes, Path::new("2dof.uff")).unwrap();
        let u = identify::frfs_from_uff(&recs, None, &ChannelMap::default(), "2dof.uff").unwrap();
        assert_eq!(u.types[0].order(), order as u8);
        let opts = IdentifyOptions {
            max_order: 16,
            ..Default::default()
        };
        let r = identify::identify_position(&u.data, &opts).unwrap();
        assert_eq!(r.modes.len(), 2, "order {order}: {:?}", r.modes);
        assert_eq!(r.label, "measured structure");
        let sh = identify::mode_shapes(&r, &u.data).unwrap();
        assert_eq!(sh.dofs, vec!["1+z", "2+z"]);
        assert_eq!(sh.fixed_dof, "1+z");
        assert_eq!(sh.driving_point, Some(0));
        assert!(sh.roving_responses);
        for (k, &(f, z, a, b)) in MODES.iter().enumerate() {
            let m = &sh.modes[k];
            assert!((m.freq_hz / f - 1.0).abs() < 1e-7, "{order}: {}", m.freq_hz);
            assert!(
                (m.damping_ratio / z - 1.0).abs() < 1e-5,
                "{order}: {}",
                m.damping_ratio
            );
            let phi = sh.shape(k);
            // the driving point's square root fixes the sign only up to ±
            let sign = phi[0].re.signum();
            for (got, want) in phi.iter().zip([a, b]) {
                // LSFD's residues of noise-free data: 1e-6 (mode 1) to 1e-3 (mode 2, near the
                // band's upper residual); a wrong scaling would be off by ζ-free factors
                let e = (got * sign - want).norm();
                assert!(
                    e < 2e-3 * want.abs(),
                    "order {order} mode {k}: {got} vs {want}"
                );
            }
            assert!(m.mpc > 0.9999 && m.mpd_deg < 0.5, "{} {}", m.mpc, m.mpd_deg);
        }
        // orthogonal shapes with these components: MAC(1,2) = (0.2-0.18)²/(0.34·0.52)
        let want = (0.5f64 * 0.4 - 0.3 * 0.6).powi(2) / (0.34 * 0.52);
        assert!(
            (sh.auto_mac[0][1] - want).abs() < 1e-4,
            "{}",
            sh.auto_mac[0][1]
        );
        assert!((sh.auto_mac[1][1] - 1.0).abs() < 1e-12);
    }
}

#[test]
fn frf_type_option_overrides_and_unknown_type_is_an_error() {
    let recs = records(0, 0);
    let e = identify::frfs_from_uff(&recs, None, &ChannelMap::default(), "x.uff").unwrap_err();
    let s = e.to_string();
    assert!(
        s.contains("x.uff") && s.contains("record 1") && s.contains("--frf-type"),
        "{s}"
    );
    let u = identify::frfs_from_uff(
        &recs,
        Some(identify::FrfType::Receptance),
        &ChannelMap::default(),
        "x.uff",
    )
    .unwrap();
    assert_eq!(u.data.channels[1].output, "2+z.disp");
    let map = ChannelMap::parse(
        "dof,input,output\n1+z,table.force.x,table.disp.x\n",
        "map.csv",
    )
    .unwrap();
    let u =
        identify::frfs_from_uff(&recs, Some(identify::FrfType::Receptance), &map, "x.uff").unwrap();
    assert_eq!(u.data.channels[0].name(), "table.force.x→table.disp.x");
    assert_eq!(u.data.channels[1].name(), "table.force.x→2+z.disp");
    assert!(ChannelMap::parse("1+z,a\n", "m.csv").is_err());
    // a map to a drive channel of another quantity than the file's
    let map = ChannelMap::parse("2+z,,table.accel.x\n", "map.csv").unwrap();
    let e = identify::frfs_from_uff(&recs, Some(identify::FrfType::Receptance), &map, "x.uff")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("table.accel.x") && e.contains("receptance"),
        "{e}"
    );
}

fn bin() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_feeddrive"))
}

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/uff")
        .join(name)
}

/// sdypy-EMA 0.31.0 on `beam_accelerance_bin.uff` (10–1000 Hz, order 60, poles picked at
/// 51.5, 142, 279, 460, 687, 958 Hz, f_window 4): natural frequencies [Hz] and damping [%], a
/// documented run of `tools/crosscheck_uff_sdypy.py`.
const SDYPY: [(f64, f64); 6] = [
    (51.517, 0.0573),
    (142.176, 0.0366),
    (278.663, 0.0192),
    (460.395, 0.0188),
    (687.166, 0.0165),
    (958.533, 0.0147),
];

#[test]
fn cli_identifies_the_measured_beam_from_pyuff_files_without_conversion() {
    let dir = std::env::temp_dir().join(format!("feeddrive_beam_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let mut tables = Vec::new();
    for (k, file) in ["beam_accelerance_bin.uff", "beam_accelerance_ascii.uff"]
        .iter()
        .enumerate()
    {
        let out = dir.join(k.to_string());
        let o = Command::new(bin())
            .args(["identify", "--measured"])
            .arg(data(file))
            .args([
                "--from-hz",
                "10",
                "--max-order",
                "60",
                "--damping-tol",
                "0.5",
                "--poles",
                "51.5,142,279,460,687,958",
                "--out",
            ])
            .arg(&out)
            .output()
            .unwrap();
        let stdout = String::from_utf8_lossy(&o.stdout).into_owned();
        let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
        assert!(o.status.success(), "{stderr}");
        assert!(
            stderr.contains("3 lines at or below 0 Hz left out"),
            "{stderr}"
        );
        assert!(
            stdout.contains(&format!("{file} (3 FRFs, accel)")),
            "{stdout}"
        );
        assert!(!stdout.contains("table at"), "{stdout}");
        let rows = std::fs::read_to_string(out.join("modal_table.csv")).unwrap();
        let modes: Vec<(f64, f64)> = rows
            .lines()
            .skip(1)
            .map(|l| {
                let f: Vec<&str> = l.split(',').collect();
                (f[2].parse().unwrap(), f[3].parse().unwrap())
            })
            .collect();
        assert_eq!(modes.len(), 6, "{rows}");
        // the peaks of the data (1 Hz lines) and sdypy-EMA on the same file
        for ((f, z), (fs, zs)) in modes.iter().zip(SDYPY) {
            assert!((f - fs).abs() < 0.02, "{f} vs sdypy {fs}");
            assert!((f - f.round()).abs() < 0.6, "{f}: not at a peak line");
            // under-resolved modes (half-power bandwidth < 0.3 line, one or two lines per
            // peak): the lines hardly determine the damping. Within a factor of 2 of
            // sdypy-EMA's (measured: the 51.5 Hz mode at 0.050 % before the sub-bands held
            // their neighbours' modes, 0.033 % since, sdypy 0.057 %; the others within 35 %)
            assert!(
                (z * 100.0 / zs).ln().abs() < 2f64.ln(),
                "{f}: ζ {} vs sdypy {zs} %",
                z * 100.0
            );
        }
        for f in [
            "identify.json",
            "stabilisation.svg",
            "mode_shapes.csv",
            "mode_shapes.json",
            "mac.csv",
            "mac.svg",
            "modes.uff",
        ] {
            assert!(out.join(f).is_file(), "{f} missing");
        }
        let shapes = std::fs::read_to_string(out.join("mode_shapes.csv")).unwrap();
        assert_eq!(shapes.lines().count(), 1 + 6 * 3);
        let mac = std::fs::read_to_string(out.join("mac.csv")).unwrap();
        assert_eq!(mac.lines().count(), 7);
        tables.push((modes, shapes));
    }
    // the ASCII file holds pyuff's 12 digits of the binary file's doubles; on these
    // under-resolved peaks that moves the cluster medians by up to 5 mHz and 10 % in ζ (460 Hz)
    for (a, b) in tables[0].0.iter().zip(&tables[1].0) {
        assert!(
            (a.0 - b.0).abs() < 1e-2 && (a.1 / b.1 - 1.0).abs() < 0.15,
            "{a:?} {b:?}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The beam at the default options (issue 14: "default options find none of the beam's
/// modes" before): the analyst tolerances (0.5 %, 5 %, MAC 0.98) with vector-stable poles,
/// and the order rising from 40 while the fit is far above the noise (380–720× at order 40,
/// ~1.4× at the order it stops at). Every mode sdypy-EMA found is found, within a tenth of the
/// line spacing (these peaks are 0.2 lines wide: their frequency is not known better), and at
/// most one more mode (a weak one added from the residual).
#[test]
fn cli_finds_the_beams_modes_at_the_default_options() {
    let dir = std::env::temp_dir().join(format!("feeddrive_beam_default_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let o = Command::new(bin())
        .args(["identify", "--measured"])
        .arg(data("beam_accelerance_bin.uff"))
        .args(["--from-hz", "10", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("identify.json")).unwrap()).unwrap();
    let p = &json[0];
    let top = p["diagram"]["orders"].as_array().unwrap().last().unwrap();
    assert!(top.as_u64().unwrap() > 40, "the order did not rise: {top}");
    for fit in p["fit"].as_array().unwrap() {
        let r = fit["rms_over_noise"].as_f64().unwrap();
        assert!(r < 3.0, "{fit}");
    }
    let modes: Vec<f64> = p["modes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["freq_hz"].as_f64().unwrap())
        .collect();
    for (fs, _) in SDYPY {
        assert!(
            modes.iter().any(|f| (f - fs).abs() < 0.1),
            "sdypy's {fs} Hz not found in {modes:?}"
        );
    }
    assert!(modes.len() <= SDYPY.len() + 1, "{modes:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn cli_bad_uff_names_file_data_set_and_line() {
    let dir = std::env::temp_dir().join(format!("feeddrive_baduff_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(data("synthetic_2dof_ascii.uff")).unwrap();
    let p = dir.join("bad.uff");
    std::fs::write(&p, text.replacen("1.97327186569e-07", "1.9732718656x", 1)).unwrap();
    let o = Command::new(bin())
        .args(["identify", "--measured"])
        .arg(&p)
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(
        e.contains("bad.uff") && e.contains("data set #1") && e.contains("line 17"),
        "{e}"
    );
    assert!(
        e.contains("1.9732718656x") && e.contains("expected a real number"),
        "{e}"
    );
    assert!(!e.contains("panicked"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// An impact test's exponential window `e^{−t/τ}` multiplies the impulse response, so every
/// pole of the measured FRF is `s − 1/τ`; `correct_exponential_window` (which is
/// `excite::Window::corrected_damping`) gives the structure's damping back.
#[test]
fn exponential_window_damping_is_removed() {
    let tau = 0.5;
    let (fr, zeta) = (60.0, 0.004);
    let wr = TAU * fr;
    let s = Complex64::new(-zeta * wr, wr * (1.0 - zeta * zeta).sqrt());
    let sw = s - 1.0 / tau;
    let f: Vec<f64> = (80..=400).map(|k| k as f64 * 0.25).collect();
    let a = Complex64::new(0.0, -1e-3);
    let h: Vec<Complex64> = f
        .iter()
        .map(|&f| {
            let x = Complex64::new(0.0, TAU * f);
            a / (x - sw) + a.conj() / (x - sw.conj())
        })
        .collect();
    let rec = Uff58Record::frf(Dof { node: 1, dir: 3 }, Dof { node: 1, dir: 3 }, 8, f, h);
    let u = identify::frfs_from_uff(&[rec], None, &ChannelMap::default(), "w.uff").unwrap();
    let opts = IdentifyOptions {
        max_order: 12,
        ..Default::default()
    };
    let mut r = identify::identify_position(&u.data, &opts).unwrap();
    assert_eq!(r.modes.len(), 1);
    let measured = r.modes[0].damping_ratio;
    // the window's damping 1/(τω) = 0.0053 is more than the structure's
    assert!(
        (measured - (zeta + 1.0 / (tau * wr))).abs() < 2e-5,
        "{measured}"
    );
    identify::correct_exponential_window(&mut r, tau);
    let m = &r.modes[0];
    assert!(
        (m.damping_ratio / zeta - 1.0).abs() < 1e-4,
        "{}",
        m.damping_ratio
    );
    assert!((m.freq_hz / fr - 1.0).abs() < 1e-7, "{}", m.freq_hz);
    assert!(r.warnings.is_empty(), "{:?}", r.warnings);
}

/// `--frf-type` for a CSV whose channels are not the drive's: the outputs get the type, the
/// title is the file's name, not a table position.
#[test]
fn cli_frf_type_for_csv_data_of_any_structure() {
    let dir = std::env::temp_dir().join(format!("feeddrive_anycsv_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut csv = String::from("position_m,input,output,freq_hz,re,im\n");
    for k in 20..=800 {
        let f = k as f64 * 0.25;
        for (i, o) in [(0, "p1"), (1, "p2")] {
            let z = h(i, 0, f, 2);
            csv.push_str(&format!("0,hammer,{o},{f},{:e},{:e}\n", z.re, z.im));
        }
    }
    let p = dir.join("plate.csv");
    std::fs::write(&p, csv).unwrap();
    let o = Command::new(bin())
        .args(["identify", "--measured"])
        .arg(&p)
        .args(["--frf-type", "accelerance", "--max-order", "16", "--out"])
        .arg(dir.join("out"))
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        out.contains("plate.csv, band 5.0-200.0 Hz, 2 modes"),
        "{out}"
    );
    assert!(out.contains("hammer→p2.accel"), "{out}");
    assert!(dir.join("out/stabilisation.svg").is_file());
    assert!(dir.join("out/mac.svg").is_file());
    let bad = Command::new(bin())
        .args(["identify", "--measured"])
        .arg(&p)
        .args(["--frf-type", "inertance"])
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&bad.stderr);
    assert_eq!(bad.status.code(), Some(2));
    assert!(
        e.contains("inertance") && e.contains("receptance, mobility or accelerance"),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
