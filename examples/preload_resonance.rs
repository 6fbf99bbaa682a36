//! Paper 001's headline result with our model: the first axial–torsional resonance of the
//! default drive vs the preload of its double nut, for the proposed nut model and simpler ones.
//!
//! Paper 001 (*Dynamic model of a ball screw drive with thrust-induced torque*, Fig. 15) measures the first
//! resonance of a preloaded ball screw drive for preloads of 0–900 N and compares it with its
//! proposed model (Hertzian double nut + thrust/torque transmission), a discrete (lumped) model
//! and a hybrid (FE screw + linear nut spring) model: the frequency rises with preload and the
//! rise slows down; at low preload all models err because of an unmeasured residual preload.
//!
//! Curves computed here (linear analysis at the nut's rest state, `x_t` = 200 mm):
//! * **ball-by-ball Hertz double nut** on the flexible screw (effect `nut-preload`, our proposed
//!   model), with residual preload 0 N and 50 N;
//! * **linear nut** at the catalogue (Table 1) stiffness (`nut-preload` off): what a model without
//!   a preload law predicts, the same at every preload;
//! * **lumped** (discrete): the same Hertz double nut on a rigid screw (`screw-flexibility` off:
//!   paper 001's 4-DOF structure).
//!
//! And a check that owes nothing to our assembly: for a nut much softer than the rest of the
//! axial chain the resonance scales as `f ∝ K_n^{1/2} ∝ F^{1/6}` (Hertz: `K_n ∝ F^{1/3}`), and in
//! general as the series spring `1/k = 1/k_rest + 1/k_n(F)`; `k_rest` is fitted from two
//! preloads and the other preloads are predicted (printed next to the model).
//!
//! Writes `out/preload_resonance/preload_resonance.csv` and `.svg`.
//!
//! `cargo run --release --example preload_resonance`

use feeddrive::linear::{LinearDrive, LinearOptions, Mode};
use feeddrive::model::{samples, DriveModel, Effect, PreloadSpec};
use feeddrive::report::{self, XySeries};
use std::path::Path;

/// Reference preload [N] at which the Hertz contacts have Table 1's ball stiffness (assumed:
/// the middle of paper 001's 0–900 N range).
const F_REF: f64 = 500.0;
const X_T: f64 = 0.2;

/// The lowest mode in which the axial–torsional chain (motor rotation, screw torsion and axial
/// motion, table x and pitch) carries more than 30 % of the kinetic energy.
fn first_axial_torsional(modes: &[Mode]) -> Option<f64> {
    modes
        .iter()
        .find(|m| {
            m.share(&[
                "motor.rotation",
                "screw.torsion",
                "screw.axial",
                "table.x",
                "table.pitch",
            ]) > 0.3
        })
        .map(|m| m.freq_hz)
}

fn first_resonance(model: &DriveModel) -> Result<f64, Box<dyn std::error::Error>> {
    let lin = LinearDrive::new(model, &LinearOptions::default())?;
    let a = lin.at(X_T)?.modes_below(1500.0)?;
    first_axial_torsional(&a.modes).ok_or_else(|| "no axial-torsional mode below 1.5 kHz".into())
}

fn with_preload(base: &DriveModel, fp: f64, fr: f64, flexible: bool) -> DriveModel {
    let mut m = base.clone();
    m.preload = Some(PreloadSpec {
        preload: fp,
        residual_preload: fr,
        reference_preload: F_REF,
    });
    m.effects.enable(Effect::NutPreload);
    if !flexible {
        m.effects.disable(Effect::ScrewFlexibility);
    }
    m
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let base = samples::default_drive();
    let preloads = [
        10.0, 25.0, 50.0, 100.0, 150.0, 200.0, 300.0, 400.0, 500.0, 600.0, 700.0, 800.0, 900.0,
    ];
    let linear_nut = first_resonance(&base)?;
    let mut rows = Vec::new();
    for &fp in &preloads {
        let hertz = first_resonance(&with_preload(&base, fp, 0.0, true))?;
        let residual = first_resonance(&with_preload(&base, fp, 50.0, true))?;
        let lumped = first_resonance(&with_preload(&base, fp, 0.0, false))?;
        rows.push((fp, hertz, residual, lumped));
    }
    // series-spring check: f² ∝ 1/(1/k_rest + 1/(k_ref (F/F_ref)^{1/3})); fit k_rest/k_ref and
    // the scale from the 100 N and 900 N points, predict the others
    let (fa, fb) = (rows[3], rows[12]);
    let g = |f: f64| (f / F_REF).powf(1.0 / 3.0);
    // 1/f² = s (r + 1/g(F)), with r = k_ref/k_rest: two equations, two unknowns
    let (ya, yb) = (1.0 / (fa.1 * fa.1), 1.0 / (fb.1 * fb.1));
    let (ia, ib) = (1.0 / g(fa.0), 1.0 / g(fb.0));
    let r = (ya * ib - yb * ia) / (yb - ya);
    let s = ya / (r + ia);
    let series = |f: f64| 1.0 / (s * (r + 1.0 / g(f))).sqrt();

    println!(
        "first axial-torsional resonance at x_t = {:.0} mm [Hz] (F_ref = {F_REF} N)",
        X_T * 1e3
    );
    println!(
        "{:>8} {:>12} {:>14} {:>12} {:>12} {:>14}",
        "F_p [N]", "Hertz nut", "Hertz+50N res", "lumped", "linear nut", "series spring"
    );
    let mut csv = String::from(
        "preload_n,hertz_flexible_hz,hertz_residual50_hz,hertz_lumped_hz,linear_nut_hz,series_spring_hz\n",
    );
    let mut worst_series: f64 = 0.0;
    for &(fp, h, hr, l) in &rows {
        let sp = series(fp);
        worst_series = worst_series.max((sp / h - 1.0).abs());
        println!("{fp:>8.0} {h:>12.1} {hr:>14.1} {l:>12.1} {linear_nut:>12.1} {sp:>14.1}");
        csv += &format!("{fp},{h},{hr},{l},{linear_nut},{sp}\n");
    }
    println!(
        "series-spring law (k_rest/k_ref = {:.2}, fitted at 100 and 900 N) vs model: worst {:.2} %",
        1.0 / r,
        worst_series * 100.0
    );
    let rise = |i: usize, j: usize| (rows[j].1 / rows[i].1 - 1.0) * 100.0;
    println!(
        "rise 100→500 N: {:.1} %, 500→900 N: {:.1} % (slowing, as paper 001 Fig. 15)",
        rise(3, 8),
        rise(8, 12)
    );
    let out = Path::new("out/preload_resonance");
    std::fs::create_dir_all(out)?;
    report::write_atomic(&out.join("preload_resonance.csv"), csv.as_bytes())?;
    let curve = |label: &str, k: usize, dashed: bool, markers: bool| XySeries {
        label: label.into(),
        points: rows.iter().map(|r| (r.0, [r.1, r.2, r.3][k])).collect(),
        dashed,
        markers,
    };
    let series_pts = XySeries {
        label: "series-spring law k_n ∝ F^(1/3) (fit at 100, 900 N)".into(),
        points: preloads.iter().map(|&f| (f, series(f))).collect(),
        dashed: true,
        markers: false,
    };
    let flat = XySeries {
        label: "linear nut, Table 1 stiffness (no preload law)".into(),
        points: vec![(preloads[0], linear_nut), (900.0, linear_nut)],
        dashed: true,
        markers: false,
    };
    report::xy_svg(
        &out.join("preload_resonance.svg"),
        "First axial-torsional resonance vs double-nut preload (default drive, x_t = 200 mm)",
        "preload F_p [N]",
        "frequency [Hz]",
        &[
            curve(
                "Hertz double nut, flexible screw (proposed)",
                0,
                false,
                true,
            ),
            curve("same, residual preload 50 N", 1, false, true),
            curve("Hertz double nut, rigid screw (lumped)", 2, false, true),
            flat,
            series_pts,
        ],
    )?;
    println!("wrote {}", out.display());
    Ok(())
}
