//! Backlash (lost motion in the nut, paper 002 §4) as a dead band of total axial width `w` on
//! the ball-by-ball interface of the default drive.
//!
//! References:
//! * the dead-zone law: no force for `|δ| < w/2`, `k_ax (δ ∓ w/2)` outside, `k_ax` the
//!   interface's axial stiffness (`Σ k n_x²`, paper 000 §3.3);
//! * the backlash (play) operator of a drive whose output is held by Coulomb friction `F_c`
//!   (e.g. Nordin & Gutman, Automatica 38 (2002) 1633, §2): after each reversal the input
//!   travels `w + 2F_c/k_ax` before the output moves (the band plus the elastic spring-back
//!   from `+F_c` to `−F_c`), so a sine of amplitude `A` gives an output of peak-to-peak
//!   `2A − w − 2F_c/k_ax`.

use feeddrive::elements::testing::check_tangent;
use feeddrive::elements::{Backlash, Element, NutInterface};
use feeddrive::linear::{LinearDrive, LinearOptions};
use feeddrive::model::{samples::default_drive, BacklashSpec, Effect};

const W: f64 = 10e-6; // total dead band [m]

fn backlash(lateral: bool) -> Backlash {
    let mut nut = NutInterface::from_model(&default_drive());
    nut.lateral = if lateral { 1.0 } else { 0.0 };
    Backlash::new(nut, W).unwrap()
}

/// Local deflections and axial force `Σ f_i n_{i,x}` for a rigid axial relative deflection
/// `d` of nut and screw (velocity `v`).
fn axial(e: &Backlash, d: f64, v: f64) -> (Vec<f64>, f64) {
    axial_with(e, &weights(e), d, v)
}

/// `n_{i,x}`: the rows of the ball deflections on the nut's axial motion.
fn weights(e: &Backlash) -> Vec<f64> {
    e.nut.rigid_section_rows().iter().map(|r| r[6]).collect()
}

fn axial_with(e: &Backlash, w: &[f64], d: f64, v: f64) -> (Vec<f64>, f64) {
    let dl: Vec<f64> = w.iter().map(|w| w * d).collect();
    let vl: Vec<f64> = w.iter().map(|w| w * v).collect();
    let f = e.force(&dl, &vl);
    (dl, f.iter().zip(w).map(|(f, w)| f * w).sum())
}

#[test]
fn dead_band_is_exactly_w_wide_and_linear_outside() {
    for lateral in [true, false] {
        let e = backlash(lateral);
        let k_ax = e.nut.axial_stiffness();
        for i in -3000..=3000 {
            let d = 3.0 * W * f64::from(i) / 3000.0;
            let (_, f) = axial(&e, d, 0.0);
            let expected = if d.abs() < W / 2.0 {
                0.0
            } else {
                k_ax * (d - W / 2.0 * d.signum())
            };
            assert!(
                (f - expected).abs() <= 1e-9 * k_ax * W,
                "δ = {d:e}: {f} vs {expected}"
            );
        }
        // exactly zero just inside the edges, continuous across them
        for s in [1.0, -1.0] {
            assert_eq!(axial(&e, s * W / 2.0 * (1.0 - 1e-12), 0.0).1, 0.0);
            let eps = 1e-12;
            let (_, f) = axial(&e, s * (W / 2.0 + eps), 0.0);
            assert!(f.abs() <= 1.001 * k_ax * eps, "{f}");
        }
        // a moving nut inside the band feels no damping either
        assert_eq!(axial(&e, 0.3 * W, 0.1).1, 0.0);
    }
}

/// A sine through the band with the table held by Coulomb friction (quasi-static): the table
/// stays while the nut force is within ±F_c, else it moves so that the force is ±F_c (found by
/// bisection on the element's force).
fn play(e: &Backlash, amplitude: f64, f_c: f64, n: usize) -> Vec<(f64, f64)> {
    let w = weights(e);
    let force = |d: f64| axial_with(e, &w, d, 0.0).1;
    let mut y: f64 = 0.0;
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let x = amplitude * (std::f64::consts::TAU * 2.0 * i as f64 / n as f64).sin();
        let f = force(y - x);
        if f.abs() > f_c {
            let target = f_c * f.signum();
            let (mut lo, mut hi) = (-10.0 * amplitude, 10.0 * amplitude);
            for _ in 0..80 {
                let mid = 0.5 * (lo + hi);
                if force(mid) < target {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            y = x + 0.5 * (lo + hi);
        }
        out.push((x, y));
    }
    out
}

#[test]
fn sine_through_the_band_loses_the_expected_motion() {
    let e = backlash(true);
    let k_ax = e.nut.axial_stiffness();
    let a = 20e-6;
    let n = 200_000; // two periods
    for f_c in [50.0, 1e-3] {
        let run = play(&e, a, f_c, n);
        let lost_expected = W + 2.0 * f_c / k_ax;
        let second = &run[n / 2..];
        let y_max = second.iter().map(|s| s.1).fold(f64::MIN, f64::max);
        let y_min = second.iter().map(|s| s.1).fold(f64::MAX, f64::min);
        let pp = y_max - y_min;
        // after the input's maximum (t = 1.25 periods), the input travel until the table moves
        let top = n * 5 / 8;
        let moved = (top..n).find(|&i| run[i].1 < run[top].1).unwrap();
        let lost = a - run[moved].0;
        println!(
            "F_c = {f_c} N: lost motion {lost:.4e} m (expected {lost_expected:.4e}), \
             output p-p {pp:.4e} m (expected {:.4e})",
            2.0 * a - lost_expected
        );
        assert!(
            (pp - (2.0 * a - lost_expected)).abs() < 1e-6 * a,
            "p-p {pp:e}"
        );
        // resolution: one input sample at mid-stroke, 2π·A/(n/2) ≈ 1.3e-9 m
        assert!((lost - lost_expected).abs() < 2e-9, "lost {lost:e}");
    }
}

#[test]
fn tangent_matches_central_differences_off_the_kinks() {
    for lateral in [true, false] {
        let e = backlash(lateral);
        let n = e.n_local();
        let h: Vec<f64> = e.clearance().to_vec();
        // balls inside the band, pressed on either side, with rates (pressing and receding)
        for (shift, scatter, rate) in [(0.0, 0.5, 1e-3), (1.8, 0.6, 1e-2), (-2.5, 0.4, -5e-3)] {
            let d: Vec<f64> = (0..n)
                .map(|i| h[i] * (shift + scatter * ((i as f64) * 2.3).sin() * 3.0))
                .collect();
            let v: Vec<f64> = (0..n).map(|i| rate * ((i as f64) * 1.1).cos()).collect();
            for i in 0..n {
                let e_i = d[i].abs() - h[i];
                assert!(e_i.abs() > 1e-3 * h[i], "state at the band edge");
                let q = e.nut.k_ball * e_i + e.nut.c_ball * d[i].signum() * v[i];
                assert!(
                    e_i < 0.0 || q.abs() > 1e-3 * e.nut.k_ball * h[i],
                    "at the clamp"
                );
            }
            let err = check_tangent(&e, &d, &v, 1e-13);
            println!("lateral {lateral}, shift {shift}: tangent error {err:.1e}");
            assert!(err < 1e-6, "{err:e}");
        }
        // inside the band the tangent is zero
        let t = e.tangent(&vec![0.0; n], &vec![0.0; n]);
        assert_eq!((t.k.amax(), t.c.amax()), (0.0, 0.0));
    }
}

/// `potential` = ∫ F dδ along the axial path (trapezoid on the piecewise-linear force).
#[test]
fn potential_is_the_integral_of_the_force() {
    let e = backlash(true);
    let w = weights(&e);
    let axial = |d: f64, v: f64| axial_with(&e, &w, d, v);
    for end in [0.3, 0.5, 1.2, -2.0, 3.0] {
        let d1 = end * W;
        let m = 100_000;
        let h = d1 / f64::from(m);
        let integral: f64 = (0..m)
            .map(|i| {
                let a = h * f64::from(i);
                0.5 * h * (axial(a, 0.0).1 + axial(a + h, 0.0).1)
            })
            .sum();
        let pot = e.potential(&axial(d1, 0.0).0).unwrap();
        let scale = e.nut.axial_stiffness() * W * W;
        assert!(
            (pot - integral).abs() <= 1e-9 * scale,
            "{end}: {pot} vs {integral}"
        );
        if end.abs() <= 0.5 {
            assert_eq!(pot, 0.0);
        }
    }
}

#[test]
fn new_rejects_a_negative_width() {
    let e = Backlash::new(NutInterface::from_model(&default_drive()), -1e-6).unwrap_err();
    assert_eq!(
        (e.element, e.parameter, e.value),
        ("backlash", "width", -1e-6)
    );
    assert_eq!(
        e.to_string(),
        "element `backlash`: parameter `width` = -0.000001: expected a finite number ≥ 0"
    );
}

/// At d = 0 every ball is inside its clearance: the linear model has no nut, and the table's
/// axial motion becomes a second rigid-body mode (beside the drive's free rotation).
#[test]
fn linear_model_inside_the_band_has_no_nut() {
    let zero_modes = |backlash_on: bool| {
        let mut m = default_drive();
        m.backlash = Some(BacklashSpec { width: W });
        if backlash_on {
            m.effects.enable(Effect::Backlash);
        }
        let d = LinearDrive::new(&m, &LinearOptions::default()).unwrap();
        let hz = d.at(0.2).unwrap().undamped_hz().unwrap();
        hz.iter().filter(|f| **f < 1.0).count()
    };
    assert_eq!(zero_modes(false), 1);
    assert_eq!(zero_modes(true), 2);
}
