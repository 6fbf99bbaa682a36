//! The preloaded double nut (`nut-preload`) against the closed-form double-nut law of paper 001
//! (`../shared/papers/001_6ebe44e5e96e73bb.txt`, "Axial deformation of double-nuts with
//! preloads", Eq. 12 and Fig. 6), and the trend of its Fig. 15 in the linear model.
//!
//! The reference is written here from the paper and the model's geometry, independently of the
//! element: each contact `Q = c_h p^{3/2}` (Hertz), `N` contacts per nut with axial share
//! `a = sin β cos α` (β the contact angle from the radial direction, α the helix angle
//! `atan(lead/2πR)`), each nut preloaded by `F` (normal load `Q₀ = F/(N a)`, approach
//! `δ₀ = (Q₀/c_h)^{2/3}`), and for an axial nut deflection `δ` with `C = N a^{5/2} c_h`,
//! `δ_a0 = δ₀/a`:
//!
//! ```text
//! F(δ) = C (δ_a0 + δ)^{3/2} − C (δ_a0 − δ)^{3/2}   (|δ| ≤ δ_a0, both nuts loaded)
//! F(δ) = C (δ_a0 + δ)^{3/2}                         (δ > δ_a0, one nut unloaded)
//! ```
//!
//! `c_h` is calibrated so that each contact has half the model's ball stiffness at the
//! reference preload (the default drive's single ball set is mirrored to the other flank: each
//! of its 7 points holds one contact of nut A and one of nut B).

use feeddrive::elements::testing::check_tangent;
use feeddrive::elements::{Element, NutInterface, PreloadedNut};
use feeddrive::linear::{LinearDrive, LinearOptions};
use feeddrive::model::{samples::default_drive, DriveModel, Effect, PreloadSpec};

const F_REF: f64 = 1000.0;

/// The closed form of paper 001 for the default drive at preload `f` per nut.
struct DoubleNutLaw {
    /// `C` [N/m^{3/2}].
    c: f64,
    /// Axial approach at rest `δ_a0` [m].
    da0: f64,
    /// Contacts per nut.
    n: f64,
    /// Axial share of a contact normal.
    a: f64,
    /// Hertz constant per contact.
    ch: f64,
    /// Normal load per contact at rest.
    q0: f64,
}

fn law(m: &DriveModel, f: f64) -> DoubleNutLaw {
    let p = m.screw.lead_per_rad();
    let alpha = (p / m.nut.ball_circle_radius).atan();
    let a = m.nut.contact_angle.sin() * alpha.cos();
    let n = m.nut.ball_sets[0].count as f64;
    let k_ref = m.nut.ball_stiffness / 2.0;
    let q_ref = F_REF / (n * a);
    let ch = (k_ref / 1.5).powf(1.5) / q_ref.sqrt();
    let q0 = f / (n * a);
    let d0 = (q0 / ch).powf(2.0 / 3.0);
    DoubleNutLaw {
        c: n * a.powf(2.5) * ch,
        da0: d0 / a,
        n,
        a,
        ch,
        q0,
    }
}

impl DoubleNutLaw {
    fn thrust(&self, d: f64) -> f64 {
        let pos = |x: f64| x.max(0.0).powf(1.5);
        self.c * pos(self.da0 + d) - self.c * pos(self.da0 - d)
    }
}

fn nut(f_p: f64, f_r: f64) -> PreloadedNut {
    PreloadedNut::new(NutInterface::from_model(&default_drive()), f_p, f_r, F_REF).unwrap()
}

/// Local deflections, thrust and axial stiffness for a rigid axial nut deflection `d` [m]
/// (nut moved by `d` along +x relative to a rigid screw section, nothing else).
fn axial(e: &PreloadedNut, d: f64) -> (Vec<f64>, f64, f64) {
    let w: Vec<f64> = e.nut.rigid_section_rows().iter().map(|r| r[6]).collect();
    let dl: Vec<f64> = w.iter().map(|w| w * d).collect();
    let zero = vec![0.0; dl.len()];
    let f = e.force(&dl, &zero);
    let t = e.tangent(&dl, &zero);
    let thrust = f.iter().zip(&w).map(|(f, w)| f * w).sum();
    let k = (0..w.len()).map(|i| t.k[(i, i)] * w[i] * w[i]).sum();
    (dl, thrust, k)
}

#[test]
fn axial_force_deflection_is_the_double_nut_law_of_paper001() {
    let m = default_drive();
    for f in [50.0, 400.0, 1000.0, 2500.0] {
        let e = nut(f, 0.0);
        let r = law(&m, f);
        assert_eq!(e.n_local(), 14, "7 points × two nuts");
        let scale = r.thrust(r.da0);
        for i in -300..=300 {
            let d = r.da0 * f64::from(i) / 100.0;
            let (_, thrust, _) = axial(&e, d);
            assert!(
                (thrust - r.thrust(d)).abs() <= 1e-12 * scale,
                "F = {f} N, δ = {d:e} m: {thrust} vs {}",
                r.thrust(d)
            );
        }
    }
}

/// `K(0) = 2 · 1.5 · C^{2/3} F^{1/3}` = `2 · N · a² · 1.5 c_h^{2/3} Q₀^{1/3}` with N = 7 contacts
/// per nut (14 in all), and at the reference preload the linear interface's axial stiffness.
#[test]
fn stiffness_at_rest_counts_both_nuts() {
    let m = default_drive();
    for f in [10.0, 300.0, F_REF, 3000.0] {
        let r = law(&m, f);
        let (_, _, k) = axial(&nut(f, 0.0), 0.0);
        let k_law = 2.0 * 1.5 * r.c.powf(2.0 / 3.0) * f.powf(1.0 / 3.0);
        let k_contacts = 2.0 * r.n * r.a * r.a * 1.5 * r.ch.powf(2.0 / 3.0) * r.q0.powf(1.0 / 3.0);
        assert_eq!(r.n, 7.0);
        assert!((k / k_law - 1.0).abs() < 1e-12, "{k} vs {k_law}");
        assert!((k / k_contacts - 1.0).abs() < 1e-12);
    }
    let (_, _, k) = axial(&nut(F_REF, 0.0), 0.0);
    let linear = NutInterface::from_model(&m).axial_stiffness();
    assert!((k / linear - 1.0).abs() < 1e-12, "{k} vs {linear}");
}

/// Lift-off at `δ = δ_a0`, thrust `C (2 δ_a0)^{3/2} = 2^{3/2} F` (exact for the 3/2 law);
/// beyond it the single-nut stiffness `1.5 C^{2/3} F^{1/3}`, continuous at lift-off where it is
/// `√2/2` of the stiffness at rest.
#[test]
fn lift_off_at_two_to_the_three_halves_preload() {
    let m = default_drive();
    let f = 600.0;
    let e = nut(f, 0.0);
    let r = law(&m, f);
    let (_, thrust, _) = axial(&e, r.da0);
    assert!(
        (thrust / (2f64.powf(1.5) * f) - 1.0).abs() < 1e-12,
        "{thrust}"
    );
    assert!((e.lift_off_thrust() / (2f64.powf(1.5) * f) - 1.0).abs() < 1e-12);
    // just beyond: the contacts of one nut carry nothing, the others all the thrust
    let (dl, thrust, k) = axial(&e, r.da0 * (1.0 + 1e-9));
    let q: Vec<f64> = (0..dl.len())
        .map(|i| e.contact_force(i, dl[i], 0.0))
        .collect();
    let flanks: Vec<f64> = e.nut.contacts.iter().map(|c| c.flank).collect();
    let unloaded = flanks.iter().zip(&q).filter(|(s, _)| **s > 0.0);
    assert!(unloaded.clone().all(|(_, q)| *q == 0.0), "{q:?}");
    assert_eq!(unloaded.count(), 7);
    let carried: f64 = flanks
        .iter()
        .zip(&q)
        .filter(|(s, _)| **s < 0.0)
        .map(|(_, q)| q * r.a)
        .sum();
    assert!((carried / thrust - 1.0).abs() < 1e-9);
    let (_, _, k0) = axial(&e, 0.0);
    assert!(
        (k / (0.5 * 2f64.sqrt() * k0) - 1.0).abs() < 1e-6,
        "{k} vs {k0}"
    );
    for x in [1.5, 2.0, 4.0] {
        let (_, thrust, k) = axial(&e, x * r.da0);
        let single = 1.5 * r.c.powf(2.0 / 3.0) * thrust.powf(1.0 / 3.0);
        assert!((k / single - 1.0).abs() < 1e-12, "{k} vs {single}");
    }
}

/// Stiffness at rest ∝ F^{1/3}: rising with preload, ever more slowly (paper 001, Fig. 14/15:
/// "the increasing speed slows down").
#[test]
fn stiffness_rises_with_preload_ever_more_slowly() {
    let k: Vec<f64> = (0..=16)
        .map(|i| axial(&nut(250.0 * f64::from(i), 0.0), 0.0).2)
        .collect();
    assert_eq!(
        k[0], 0.0,
        "no preload: the Hertz stiffness at rest is zero (paper 001)"
    );
    for w in k.windows(3) {
        assert!(w[1] > w[0] && w[2] > w[1], "{k:?}");
        assert!(w[2] - w[1] < w[1] - w[0], "concave: {k:?}");
    }
    // eight times the preload, twice the stiffness
    assert!((k[16] / k[2] - 2.0).abs() < 1e-12);
}

/// Residual preload (paper 001, "Vibration tests"): at zero nominal preload the nut keeps the
/// stiffness of its residual preload, and `F_r` simply adds to `F_p`.
#[test]
fn residual_preload_adds_to_the_nominal_preload() {
    let k = |f_p, f_r| axial(&nut(f_p, f_r), 0.0).2;
    assert_eq!(k(0.0, 0.0), 0.0);
    assert!(k(0.0, 80.0) > 0.0);
    assert!((k(0.0, 80.0) / k(80.0, 0.0) - 1.0).abs() < 1e-14);
    assert!((k(500.0, 80.0) / k(580.0, 0.0) - 1.0).abs() < 1e-14);
    let e = nut(500.0, 80.0);
    assert_eq!(e.effective_preload(), 580.0);
}

#[test]
fn tangent_matches_central_differences() {
    let m = default_drive();
    for lateral in [true, false] {
        let mut base = NutInterface::from_model(&m);
        base.lateral = if lateral { 1.0 } else { 0.0 };
        let e = PreloadedNut::new(base, 700.0, 30.0, F_REF).unwrap();
        let d0 = e.approach()[0];
        let n = e.n_local();
        // both nuts loaded, one lifted off, several lifted off; per-contact scatter as from a
        // lateral or tilting motion, rates as from vibration
        for (axial_share, scatter) in [(0.0, 0.2), (0.4, 0.3), (-0.7, 0.2), (1.6, 0.1), (-2.5, 0.5)]
        {
            let w: Vec<f64> = e.nut.rigid_section_rows().iter().map(|r| r[6]).collect();
            let d: Vec<f64> = (0..n)
                .map(|i| {
                    w[i] * axial_share * d0 / w[i].abs() + scatter * d0 * ((i as f64) * 1.7).sin()
                })
                .collect();
            let v: Vec<f64> = (0..n).map(|i| 1e-4 * ((i as f64) * 0.9).cos()).collect();
            // kinks (lift-off, damping clamp) excluded
            for ((d, v), ch) in d.iter().zip(&v).zip(e.hertz()) {
                let p = d0 - d;
                assert!(p.abs() > 1e-3 * d0, "state at lift-off");
                let q = ch * p.max(0.0).powf(1.5) - e.contact_damping() * v;
                assert!(p < 0.0 || q > 0.1, "state at the damping clamp");
            }
            let err = check_tangent(&e, &d, &v, 1e-12);
            println!("lateral {lateral}, axial {axial_share}: tangent error {err:.1e}");
            assert!(err < 1e-6, "axial {axial_share}: {err:e}");
        }
    }
}

/// `potential` = ∫ f dδ along an axial path through both lift-offs (composite Simpson).
#[test]
fn potential_is_the_integral_of_the_force() {
    let m = default_drive();
    let f = 900.0;
    let e = nut(f, 0.0);
    let r = law(&m, f);
    let v_of = |d: f64| e.potential(&axial(&e, d).0).unwrap();
    assert_eq!(v_of(0.0), 0.0);
    for end in [0.5, 1.0, 2.5, -1.3, -3.0] {
        let x1 = end * r.da0;
        let n = 20_000;
        let h = x1 / f64::from(n);
        let mut s = 0.0;
        for i in 0..=n {
            let w = if i == 0 || i == n {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            s += w * axial(&e, h * f64::from(i)).1;
        }
        let integral = s * h / 3.0;
        let pot = v_of(x1);
        assert!(
            (pot - integral).abs() <= 1e-9 * pot.abs(),
            "{end}: {pot} vs {integral}"
        );
    }
}

/// The axial–torsional subsystem of the default drive (lateral effects and guide compliance
/// off, as in paper 001's 4-DOF model) with `nut-preload` at preload `f_p`, residual `f_r`.
fn preloaded_model(f_p: f64, f_r: f64, lateral: bool) -> DriveModel {
    let mut m = default_drive();
    if !lateral {
        m.effects.disable(Effect::NutLateralStiffness);
        m.effects.disable(Effect::GuidewayCompliance);
    }
    m.preload = Some(PreloadSpec {
        preload: f_p,
        residual_preload: f_r,
        reference_preload: F_REF,
    });
    m.effects.enable(Effect::NutPreload);
    m
}

/// First mode whose kinetic energy is mostly axial + torsional (`min_share`), below `max_hz`;
/// the one with the largest share if several.
fn first_axial_torsional_hz(m: &DriveModel, min_share: f64, max_hz: f64) -> Option<f64> {
    let d = LinearDrive::new(m, &LinearOptions::default()).unwrap();
    let modes = d.at(0.2).unwrap().modes_below(max_hz).unwrap();
    modes
        .modes
        .iter()
        .map(|md| {
            (
                md.directions["axial"] + md.directions["torsional"],
                md.freq_hz,
            )
        })
        .filter(|(share, _)| *share >= min_share)
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, f)| f)
}

/// At the reference preload the double nut has the linear interface's axial–torsional
/// stiffness: the axial–torsional model's frequencies do not change when the effect is
/// switched on.
#[test]
fn linear_model_at_the_reference_preload_is_the_linear_interface() {
    let on = preloaded_model(F_REF, 0.0, false);
    let mut off = on.clone();
    off.effects.disable(Effect::NutPreload);
    let hz = |m: &DriveModel| {
        LinearDrive::new(m, &LinearOptions::default())
            .unwrap()
            .at(0.2)
            .unwrap()
            .undamped_hz()
            .unwrap()
    };
    let (a, b) = (hz(&on), hz(&off));
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b).filter(|(_, y)| **y > 1.0) {
        assert!((x / y - 1.0).abs() < 1e-9, "{x} vs {y}");
    }
}

/// Paper 001, Fig. 15: "the first resonant frequency shows an increasing trend and the
/// increasing speed slows down as the preload of the double-nut increases" — in the
/// axial–torsional subsystem and in the full default drive (where the axial–torsional mode is
/// mixed with table pitch: the mode with the largest axial + torsional share below 400 Hz).
#[test]
fn first_axial_torsional_frequency_rises_with_preload_ever_more_slowly() {
    for (lateral, min_share, max_hz) in [(false, 0.9, 1000.0), (true, 0.3, 400.0)] {
        let f: Vec<f64> = (1..=8)
            .map(|i| {
                first_axial_torsional_hz(
                    &preloaded_model(250.0 * f64::from(i), 0.0, lateral),
                    min_share,
                    max_hz,
                )
                .unwrap()
            })
            .collect();
        println!("lateral {lateral}: first axial-torsional mode [Hz] at 250…2000 N: {f:.2?}");
        for w in f.windows(3) {
            assert!(w[1] > w[0] && w[2] > w[1], "rises: {f:?}");
            assert!(w[2] - w[1] < w[1] - w[0], "ever more slowly: {f:?}");
        }
    }
}

/// Without preload and residual preload the Hertz nut has no stiffness at rest (paper 001: "the
/// theoretical double-nut stiffness is zero when there is no preload"): the table is a free
/// body in the linear model (a second rigid-body mode). A residual preload restores the
/// axial–torsional mode, below the one at a real preload.
#[test]
fn residual_preload_gives_the_zero_preload_drive_its_axial_mode() {
    let zero_modes = |m: &DriveModel| {
        LinearDrive::new(m, &LinearOptions::default())
            .unwrap()
            .at(0.2)
            .unwrap()
            .undamped_hz()
            .unwrap()
            .iter()
            .filter(|f| **f < 1.0)
            .count()
    };
    assert_eq!(zero_modes(&preloaded_model(0.0, 0.0, false)), 2);
    assert_eq!(zero_modes(&preloaded_model(0.0, 50.0, false)), 1);
    let residual = first_axial_torsional_hz(&preloaded_model(0.0, 50.0, false), 0.9, 1000.0);
    let real = first_axial_torsional_hz(&preloaded_model(250.0, 0.0, false), 0.9, 1000.0);
    println!("zero preload + 50 N residual: {residual:?} Hz; 250 N preload: {real:?} Hz");
    assert!(residual.unwrap() > 100.0 && residual.unwrap() < real.unwrap());
}
