//! The time-domain drive through contacts that open and close under strong random excitation:
//! a backlash band the balls cross many times per period, and a preloaded double nut driven far
//! past lift-off. Both used to end with `NoConvergence` (the modified Newton iteration
//! two-cycled across the contact kink, and the contact damping made the force jump at first
//! touch): now every step converges, with the energy balance checked every step.

use feeddrive::model::{samples::default_drive, BacklashSpec, DriveModel, Effect, PreloadSpec};
use feeddrive::sim::RandomTest;

fn test_at(rms: f64) -> RandomTest {
    RandomTest {
        input: "motor.torque".into(),
        output: "motor.angle".into(),
        rms,
        band_hz: (20.0, 1000.0),
        dt: 1e-4,
        n_fft: 1024,
        settle: 2,
        averaged: 1,
        hold_hz: 3.0,
        fade_s: 0.02,
        seed: 7,
    }
}

fn run(model: &DriveModel, rms: f64) {
    let frf = test_at(rms)
        .run(model, 0.2, &|_| {})
        .unwrap_or_else(|e| panic!("rms {rms}: {e}"));
    assert!(frf.freq_hz.len() > 50);
    assert!(frf.h.iter().all(|h| h.re.is_finite() && h.im.is_finite()));
}

/// A 5 µm band, 0.3 and 3 N·m rms motor torque (the nut's axial force swings through the band
/// hundreds of times per second): without the fix, no convergence at t = 6.4 ms.
#[test]
fn backlash_band_crossed_under_random_excitation_converges() {
    let mut m = default_drive();
    m.backlash = Some(BacklashSpec { width: 5e-6 });
    m.effects.enable(Effect::Backlash);
    for rms in [0.3, 3.0] {
        run(&m, rms);
    }
}

/// A 100 N double nut driven with 1 and 3 N·m rms (thrust peaks far above the 2^{3/2}·100 =
/// 283 N lift-off): without the fix, no convergence at t = 23 ms.
#[test]
fn preloaded_nut_past_lift_off_under_random_excitation_converges() {
    let mut m = default_drive();
    m.preload = Some(PreloadSpec {
        preload: 100.0,
        residual_preload: 0.0,
        reference_preload: 1000.0,
    });
    m.effects.enable(Effect::NutPreload);
    for rms in [1.0, 3.0] {
        run(&m, rms);
    }
}
