//! A periodic-random FRF test of the time-domain drive, as a modal test on a machine does it:
//! one period of band-limited noise at an input channel, repeated; the drive held in place by
//! a weak position loop on the motor (so that its rigid-body mode does not wander out of the
//! travel, as a servo holds an axis during a test); the noise faded in; once the transient has
//! died out, H1 (Welch) over whole periods with a rectangular window — leakage-free, every
//! line exact for a linear drive (`tests/sim_acceptance.rs`).
//!
//! With nonlinear elements on (friction, backlash, a preloaded double nut) the FRF depends on
//! the excitation level: the test at two levels is how [`crate::diagnose`] checks a
//! level-dependent discrepancy, and how its test data with a hidden nonlinear effect are made.

use super::{FeedDrive, SimError, SimOptions};
use crate::excite::{BandLimitedRandom, Excitation, ExciteError, FrfEstimate, Welch, Window};
use crate::model::DriveModel;

/// Why a random test could not run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RandomTestError {
    /// The drive failed.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// The excitation or the estimate failed.
    #[error(transparent)]
    Excite(#[from] ExciteError),
}

/// A periodic-random FRF test of the time-domain drive: what is excited, how strongly, and how
/// long. One period of band-limited noise (`n_fft` samples) at `input`, repeated; the drive
/// held by a weak position loop on the motor (`hold_hz`, as a servo holds an axis in a test);
/// the noise faded in over `fade_s`; after `settle` periods, H1 (Welch) over `averaged` whole
/// periods with a rectangular window — leakage-free, every line exact for a linear drive. With
/// nonlinear elements on, the estimate depends on `rms`: the excitation level.
///
/// ```no_run
/// use feeddrive::model::samples::default_drive;
/// use feeddrive::sim::RandomTest;
/// let test = RandomTest {
///     input: "motor.torque".into(),
///     output: "motor.angle".into(),
///     rms: 0.3,
///     band_hz: (20.0, 1500.0),
///     dt: 2e-5,
///     n_fft: 1 << 15,
///     settle: 3,
///     averaged: 2,
///     hold_hz: 3.0,
///     fade_s: 0.2,
///     seed: 7,
/// };
/// let frf = test.run(&default_drive(), 0.2, &|_| {}).unwrap();
/// assert!((frf.freq_hz[1] - frf.freq_hz[0] - test.resolution_hz()).abs() < 1e-9);
/// ```
#[derive(Debug, Clone)]
pub struct RandomTest {
    /// Input channel (a force or torque channel, e.g. `motor.torque`, `table.force.x`).
    pub input: String,
    /// Output channel (e.g. `motor.angle`, `table.disp.x`).
    pub output: String,
    /// rms of the noise at the input (SI units): the excitation level.
    pub rms: f64,
    /// Band of the noise \[Hz\].
    pub band_hz: (f64, f64),
    /// Time step \[s\].
    pub dt: f64,
    /// Samples per period (and per Welch segment): Δf = 1/(dt·n_fft).
    pub n_fft: usize,
    /// Periods run before recording (the transient).
    pub settle: usize,
    /// Periods averaged.
    pub averaged: usize,
    /// Bandwidth of the holding position loop on the motor \[Hz\] (ζ = 0.7).
    pub hold_hz: f64,
    /// Fade-in time of the noise \[s\].
    pub fade_s: f64,
    /// Noise seed.
    pub seed: u64,
}

impl RandomTest {
    /// Lines of the estimate \[Hz\] (`k / (dt·n_fft)`).
    #[must_use]
    pub fn resolution_hz(&self) -> f64 {
        1.0 / (self.dt * self.n_fft as f64)
    }

    /// Run the test on `model` with the table at `x` \[m\]; `progress(steps)` is called every
    /// 4096 steps. The estimate covers `band_hz`.
    pub fn run(
        &self,
        model: &DriveModel,
        x: f64,
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<FrfEstimate, RandomTestError> {
        for (name, v) in [("settle", self.settle), ("averaged", self.averaged)] {
            if v == 0 {
                return Err(ExciteError::InvalidParameter {
                    name,
                    value: 0.0,
                    expected: "at least one period".into(),
                }
                .into());
            }
        }
        for (name, v) in [
            ("dt", self.dt),
            ("hold_hz", self.hold_hz),
            ("fade_s", self.fade_s),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(ExciteError::InvalidParameter {
                    name,
                    value: v,
                    expected: "a finite value > 0".into(),
                }
                .into());
            }
        }
        let fs = 1.0 / self.dt;
        let n = self.n_fft * (self.settle + self.averaged);
        let noise = BandLimitedRandom::new(self.band_hz.0, self.band_hz.1, self.rms, self.seed)?
            .generate(fs, self.n_fft)?
            .repeat(self.settle + self.averaged);
        let mut d = FeedDrive::new(model, x, &SimOptions::default())?;
        // the holding loop: ω_c on the rotor + reflected table inertia J = J_m + m p²
        let p = model.screw.lead_per_rad();
        let j = model.motor.inertia + model.table.mass.mass * p * p;
        let wc = std::f64::consts::TAU * self.hold_hz;
        let (kp, kd) = (j * wc * wc, 2.0 * 0.7 * wc * j);
        let on_motor = self.input == "motor.torque";
        let (mut u, mut y) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for (k, &nk) in noise.iter().enumerate() {
            let fade = (k as f64 * self.dt / self.fade_s).min(1.0);
            let hold = -kp * d.output("motor.angle")? - kd * d.output("motor.angvel")?;
            let uk = fade * nk;
            y.push(d.output(&self.output)?);
            if on_motor {
                d.set_input("motor.torque", uk + hold)?;
            } else {
                d.set_input("motor.torque", hold)?;
                d.set_input(&self.input, uk)?;
            }
            d.step(self.dt)?;
            // H1 from the applied input: on the motor that includes the hold, so the estimate
            // is the open-loop FRF
            u.push(if on_motor { uk + hold } else { uk });
            if k % 4096 == 4095 {
                progress(4096);
            }
        }
        // input u[k] is reached at the end of step k: the output one sample later
        let skip = self.settle * self.n_fft;
        Ok(Welch::new(self.n_fft)
            .with_window(Window::Rectangular)
            .with_overlap(0.0)
            .h1(fs, &u[skip - 1..n - 1], &y[skip..])?
            .band(self.band_hz.0, self.band_hz.1))
    }
}
