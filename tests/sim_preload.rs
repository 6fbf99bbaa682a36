//! The preloaded double nut (effect `nut-preload`, paper 001) in the time-domain drive. At rest
//! the nut's contact forces cancel to round-off (each ball carries its rest load `Q₀` against
//! the Hertz law's `c_h δ₀^{3/2}`), which the Newton iteration must accept: it did not, and the
//! first step failed to converge at every step size. The element has a potential (the Hertz
//! law integrated, `src/elements/preload.rs`), so the discrete energy balance
//! `T + V + D = W` of the trapezoidal rule holds for it as for a linear drive (a conservation
//! law; Newmark 1959): checked here to 1e-6 of the work put in.

use feeddrive::model::{samples::default_drive, Effect, PreloadSpec};
use feeddrive::sim::{FeedDrive, SimOptions};

#[test]
fn the_preloaded_nut_steps_from_rest_and_keeps_the_energy_balance() {
    for preload in [100.0, 1000.0] {
        let mut m = default_drive();
        m.preload = Some(PreloadSpec {
            preload,
            residual_preload: 0.0,
            reference_preload: 1000.0,
        });
        m.effects.enable(Effect::NutPreload);
        for dt in [1e-5, 5e-5, 1e-4] {
            let mut d = FeedDrive::new(&m, 0.2, &SimOptions::default()).unwrap();
            let steps = (0.02 / dt) as usize;
            for k in 0..steps {
                // a 0.5 ms torque pulse of 0.05 N·m, then the free decay
                let t = k as f64 * dt;
                d.set_input("motor.torque", if t < 5e-4 { 0.05 } else { 0.0 })
                    .unwrap();
                d.step(dt)
                    .unwrap_or_else(|e| panic!("F_p {preload} N, dt {dt:e}, step {k}: {e}"));
            }
            let e = d.energy();
            let rel = e.balance_error().abs() / e.input_work;
            println!(
                "F_p = {preload} N, dt = {dt:e}: W = {:e} J, dissipated {:e} J, balance error {rel:e}",
                e.input_work, e.dissipated
            );
            assert!(e.input_work > 0.0 && e.dissipated > 0.0);
            assert!(rel < 1e-6, "F_p {preload}, dt {dt:e}: {rel:e}");
        }
    }
}
