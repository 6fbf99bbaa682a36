//! Paper 003's headline result with our model: how the natural frequencies move with the
//! carriage (table) position and with a heavy payload on the table.
//!
//! Paper 003 (*Hybrid model for the analysis of the modal properties of a ball screw vibration
//! system*, Table 2 and Fig. 9, a different and
//! larger drive with a 300–500 kg carriage) finds: the first (axial) frequency rises as the
//! carriage comes closer to the motor-side (fixed) bearing and falls as the load grows (about
//! 10 %); the coupled axial–torsional frequency depends strongly on position and weakly on
//! load; torsion hardly depends on position; a load-dominated mode falls fastest with load
//! where the screw is weakest (mid-span).
//!
//! Here: the default drive (paper 000's) from 50 to 350 mm with payloads of 0, 100 and 300 kg
//! (steel blocks on the table top, effect `payload-mass`). Mode families are picked by their
//! kinetic-energy shares, not by index (a payload reorders modes):
//! * **table axial–pitch**: the lowest mode with > 35 % of the kinetic energy in table x and
//!   pitch (the carriage mass on the axial spring chain; the nut sits below the table's centre
//!   of mass, so axial motion pitches the table on its carriages): paper 003's "first axial";
//! * **motor axial–torsional**: the mode below 700 Hz with the largest motor-rotation share
//!   (where two modes veer, the one the motor takes part in more; without payload the same
//!   mode as the previous one; a payload splits them: the table-dominated mode falls
//!   with the mass, the motor-dominated one rises towards the motor side's anti-resonance);
//! * **torsional**: above 700 Hz, the mode with the largest motor-rotation + screw-torsion share;
//! * **screw bending**: the lowest mode with > 50 % in screw lateral motion;
//! * **table vertical**: the lowest mode with > 50 % in table z (the carriages' vertical spring).
//!
//! Writes `out/payload_modes/payload_modes.csv` and one SVG per family.
//!
//! `cargo run --release --example payload_modes`

use feeddrive::linear::{LinearDrive, LinearOptions, Mode};
use feeddrive::model::{samples, DriveModel, Effect, MassProperties, PayloadSpec};
use feeddrive::report::{self, XySeries};
use nalgebra::{Matrix3, Vector3};
use rayon::prelude::*;
use std::path::Path;

/// A steel block (7850 kg/m³) of `mass` on the table top (z = 75 mm above the screw axis in
/// the table frame), 0.4 m × 0.3 m footprint, height from the mass.
fn steel_block(mass: f64) -> MassProperties {
    let (a, b) = (0.4, 0.3);
    let h = mass / (7850.0 * a * b);
    let i = |p: f64, q: f64| mass * (p * p + q * q) / 12.0;
    MassProperties {
        mass,
        com: Vector3::new(0.0, 0.0, 0.075 + h / 2.0),
        inertia: Matrix3::from_diagonal(&Vector3::new(i(b, h), i(a, h), i(a, b))),
    }
}

const FAMILIES: [&str; 5] = [
    "table axial-pitch",
    "motor axial-torsional",
    "torsional",
    "screw bending",
    "table vertical",
];

fn family(modes: &[Mode], k: usize) -> f64 {
    let pick = match k {
        0 => modes
            .iter()
            .find(|m| m.share(&["table.x", "table.pitch"]) > 0.35),
        1 => modes.iter().filter(|m| m.freq_hz < 700.0).max_by(|a, b| {
            a.share(&["motor.rotation"])
                .total_cmp(&b.share(&["motor.rotation"]))
        }),
        2 => modes.iter().filter(|m| m.freq_hz > 700.0).max_by(|a, b| {
            let s = |m: &Mode| m.share(&["motor.rotation", "screw.torsion"]);
            s(a).total_cmp(&s(b))
        }),
        3 => modes
            .iter()
            .find(|m| m.share(&["screw.lateral-y", "screw.lateral-z"]) > 0.5),
        _ => modes.iter().find(|m| m.share(&["table.z"]) > 0.5),
    };
    pick.map_or(f64::NAN, |m| m.freq_hz)
}

fn model_with_payload(base: &DriveModel, mass: f64) -> DriveModel {
    let mut m = base.clone();
    if mass > 0.0 {
        m.payload = Some(PayloadSpec {
            mass: steel_block(mass),
        });
        m.effects.enable(Effect::PayloadMass);
    }
    m
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let base = samples::default_drive();
    let payloads = [0.0, 100.0, 300.0];
    let positions: Vec<f64> = (0..=12).map(|i| 0.05 + 0.025 * f64::from(i)).collect();
    // rows[p][x] = [f per family]
    let rows: Vec<Vec<[f64; 5]>> = payloads
        .par_iter()
        .map(|&mass| -> Result<Vec<[f64; 5]>, String> {
            let lin = LinearDrive::new(&model_with_payload(&base, mass), &LinearOptions::default())
                .map_err(|e| e.to_string())?;
            positions
                .iter()
                .map(|&x| {
                    let a = lin
                        .at(x)
                        .and_then(|s| s.modes_below(1500.0))
                        .map_err(|e| e.to_string())?;
                    Ok([0, 1, 2, 3, 4].map(|k| family(&a.modes, k)))
                })
                .collect()
        })
        .collect::<Result<_, _>>()?;
    let mut csv = String::from("payload_kg,position_m,family,freq_hz\n");
    for (k, fam) in FAMILIES.iter().enumerate() {
        println!("\n{fam} [Hz]");
        print!("{:>10}", "x_t [mm]");
        for p in &payloads {
            print!("{:>12}", format!("{p:.0} kg"));
        }
        println!();
        for (ix, x) in positions.iter().enumerate() {
            print!("{:>10.0}", x * 1e3);
            for (ip, p) in payloads.iter().enumerate() {
                let f = rows[ip][ix][k];
                print!("{f:>12.1}");
                csv += &format!("{p},{x},{fam},{f}\n");
            }
            println!();
        }
    }
    // the trends paper 003 states, measured on our model
    let first = |ip: usize, ix: usize| rows[ip][ix][0];
    let n = positions.len() - 1;
    println!(
        "\ntable axial-pitch, motor end → far end: {:+.1} % (0 kg), {:+.1} % (300 kg)",
        (first(0, n) / first(0, 0) - 1.0) * 100.0,
        (first(2, n) / first(2, 0) - 1.0) * 100.0
    );
    println!(
        "table axial-pitch, 0 → 300 kg at 200 mm: {:+.1} %",
        (first(2, 6) / first(0, 6) - 1.0) * 100.0
    );
    let motor = |ip: usize, ix: usize| rows[ip][ix][1];
    println!(
        "motor axial-torsional, 0 → 300 kg at 200 mm: {:+.1} %",
        (motor(2, 6) / motor(0, 6) - 1.0) * 100.0
    );
    let tors = |ip: usize, ix: usize| rows[ip][ix][2];
    println!(
        "torsional, motor end → far end: {:+.1} % (0 kg)",
        (tors(0, n) / tors(0, 0) - 1.0) * 100.0
    );
    let out = Path::new("out/payload_modes");
    std::fs::create_dir_all(out)?;
    report::write_atomic(&out.join("payload_modes.csv"), csv.as_bytes())?;
    for (k, fam) in FAMILIES.iter().enumerate() {
        let series: Vec<XySeries> = payloads
            .iter()
            .enumerate()
            .map(|(ip, p)| XySeries {
                label: format!("payload {p:.0} kg"),
                points: positions
                    .iter()
                    .enumerate()
                    .map(|(ix, x)| (x * 1e3, rows[ip][ix][k]))
                    .collect(),
                dashed: false,
                markers: true,
            })
            .collect();
        let file = format!("{}.svg", fam.replace(' ', "_"));
        report::xy_svg(
            &out.join(file),
            &format!("{fam} mode vs table position (default drive)"),
            "table position x_t [mm] (thrust bearing and motor at 0)",
            "frequency [Hz]",
            &series,
        )?;
    }
    println!("wrote {}", out.display());
    Ok(())
}
