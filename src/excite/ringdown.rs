//! Following a mode through a sequence of ring-downs: the short-time estimate of a frequency
//! that changes during a test (the nut moving, paper 002), one free decay at a time.
//!
//! The record holds a ring-down after each impulse. Each window (a start sample and a length,
//! chosen after the impulse has ended) is fitted with damped exponentials ([`matrix_pencil`]);
//! the mode followed is the component with the largest amplitude in a band of damped
//! frequencies, below a damping ratio (to pass over fit artefacts). A window long enough to
//! resolve the mode and short enough that the mode hardly moves in it is the whole art: the
//! frequency drift within the window, `½ω̇T²` of phase, must stay below the pencil's
//! `tolerance` (see [`matrix_pencil`]).
//!
//! A record made by a trapezoidal-rule integrator (Newmark average acceleration) carries the
//! integrator's poles, not the continuous ones: [`tustin_to_continuous`] maps a fitted pole
//! back, [`tustin_frequency_hz`] maps a physical frequency to where the integrator puts it.
//!
//! # References
//! * G. F. Franklin, J. D. Powell, M. L. Workman, *Digital Control of Dynamic Systems*, 3rd
//!   ed., Addison-Wesley 1998, §6.3.2 (the trapezoidal rule as the map
//!   `z = (1 + sh/2)/(1 − sh/2)` and its frequency warping `ω̃ = (2/h) tan(ωh/2)`).

use num_complex::Complex64;
use std::f64::consts::PI;

use super::error::{invalid, positive, sample_rate, ExciteError};
use super::pencil::{matrix_pencil, DampedExponential};

/// How to read the followed mode off each ring-down window of a record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RingDownTracker {
    /// Sample rate of the record \[Hz\].
    pub fs: f64,
    /// Samples per window (at least `3·order`).
    pub len: usize,
    /// Model order of the fit: at most this many complex exponentials ([`matrix_pencil`]).
    pub order: usize,
    /// Relative singular-value threshold of the fit, in `[0, 1)` ([`matrix_pencil`]).
    pub tolerance: f64,
    /// Band of damped frequencies `(lo, hi)` \[Hz\] the followed mode lies in, `0 ≤ lo < hi`.
    pub band_hz: (f64, f64),
    /// Largest damping ratio of a component to count as the mode (e.g. 0.1), > 0.
    pub max_damping: f64,
}

/// The followed mode in one window of the record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RingDown {
    /// First sample of the window.
    pub start: usize,
    /// The strongest component in the band with damping below the limit, its amplitude and
    /// phase at the window's first sample; `None` if the fit found none there.
    pub mode: Option<DampedExponential>,
}

impl RingDownTracker {
    /// Fits the window `y[s .. s + len]` for each `s` in `starts` and picks the followed mode
    /// in each.
    ///
    /// Errors: `fs`, `max_damping` not positive and finite; a band not `0 ≤ lo < hi` (finite);
    /// a window reaching past the end of the record ([`ExciteError::RecordTooShort`]); and
    /// [`matrix_pencil`]'s errors (order, tolerance, non-finite samples, a rank-0 window).
    pub fn track(&self, y: &[f64], starts: &[usize]) -> Result<Vec<RingDown>, ExciteError> {
        sample_rate(self.fs)?;
        positive("max_damping", self.max_damping, "damping ratio")?;
        let (lo, hi) = self.band_hz;
        if !(lo >= 0.0 && lo.is_finite()) {
            return Err(invalid(
                "band_hz.0",
                lo,
                "a finite frequency ≥ 0 [Hz]".into(),
            ));
        }
        if !(hi > lo && hi.is_finite()) {
            return Err(invalid(
                "band_hz.1",
                hi,
                format!("a finite frequency above the band's lower end {lo} Hz"),
            ));
        }
        starts
            .iter()
            .map(|&start| {
                let end = start.saturating_add(self.len);
                if end > y.len() {
                    return Err(ExciteError::RecordTooShort {
                        name: "record",
                        len: y.len(),
                        needed: end,
                        why: "a ring-down window's start + len",
                    });
                }
                let fit = matrix_pencil(&y[start..end], self.fs, self.order, self.tolerance)?;
                let mode = fit
                    .into_iter()
                    .filter(|c| (lo..=hi).contains(&c.damped_freq_hz()))
                    .filter(|c| c.damping_ratio() < self.max_damping)
                    .max_by(|a, b| a.amplitude.abs().total_cmp(&b.amplitude.abs()));
                Ok(RingDown { start, mode })
            })
            .collect()
    }
}

/// The continuous-time pole `s` \[rad/s\] of a pole `p` \[rad/s\] fitted to a record of a
/// trapezoidal-rule integrator with step `h` \[s\]: the sampled pole is `z = e^{p h}`, and the
/// trapezoidal rule maps `s` to `z = (1 + sh/2)/(1 − sh/2)`, so `s = (2/h)(z − 1)/(z + 1)`
/// (Franklin, Powell & Workman §6.3.2). At 300 Hz and h = 50 µs `|s|` is 0.07 % below `|p|`.
#[must_use]
pub fn tustin_to_continuous(p: Complex64, h: f64) -> Complex64 {
    let z = (p * h).exp();
    (z - 1.0) / (z + 1.0) * (2.0 / h)
}

/// Where a trapezoidal-rule integrator with step `h` \[s\] puts the physical frequency `f`
/// \[Hz\]: its discrete-time transfer function at `f` is the continuous one at
/// `tan(πfh)/(πh)` (frequency warping, Franklin, Powell & Workman §6.3.2); `f < 1/(2h)`.
#[must_use]
pub fn tustin_frequency_hz(f: f64, h: f64) -> f64 {
    (PI * f * h).tan() / (PI * h)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::excite::error::param_name;
    use std::f64::consts::TAU;

    /// A chain of ring-downs every `period` samples, ring-down `k` of a mode at
    /// `f0 + k·df` Hz (ζ = 1 %) and a weaker, faster-decaying one at 3·f0 (ζ = 3 %).
    fn chain(fs: f64, period: usize, count: usize, f0: f64, df: f64) -> Vec<f64> {
        (0..period * count)
            .map(|i| {
                let (k, j) = (i / period, i % period);
                let t = j as f64 / fs;
                let decay = |a: f64, f: f64, z: f64| {
                    let w = TAU * f;
                    a * (-z * w * t).exp() * (w * (1.0 - z * z).sqrt() * t).sin()
                };
                decay(1.0, f0 + k as f64 * df, 0.01) + decay(0.3, 3.0 * f0, 0.03)
            })
            .collect()
    }

    #[test]
    fn follows_a_mode_that_changes_from_one_ring_down_to_the_next() {
        let fs = 20_000.0;
        let (period, count) = (500, 6);
        let y = chain(fs, period, count, 300.0, -5.0);
        let tracker = RingDownTracker {
            fs,
            len: 300,
            order: 8,
            tolerance: 1e-10,
            band_hz: (20.0, 800.0),
            max_damping: 0.1,
        };
        let starts: Vec<usize> = (0..count).map(|k| k * period + 20).collect();
        let r = tracker.track(&y, &starts).unwrap();
        assert_eq!(r.len(), count);
        for (k, w) in r.iter().enumerate() {
            let m = w.mode.unwrap();
            let f = 300.0 - 5.0 * k as f64;
            // exact for a noise-free sum of exponentials (matrix pencil)
            assert!((m.freq_hz() - f).abs() < 1e-6 * f, "{k}: {m:?}");
            assert!((m.damping_ratio() - 0.01).abs() < 1e-7, "{k}: {m:?}");
            assert_eq!(w.start, starts[k]);
        }
        // a band that holds only the weaker mode picks that one; one that holds none, none
        let upper = RingDownTracker {
            band_hz: (850.0, 1000.0),
            ..tracker
        };
        let m = upper.track(&y, &starts[..1]).unwrap()[0].mode.unwrap();
        assert!((m.freq_hz() - 900.0).abs() < 1e-6 * 900.0, "{m:?}");
        let stiff = RingDownTracker {
            max_damping: 0.005,
            ..tracker
        };
        assert_eq!(stiff.track(&y, &starts[..1]).unwrap()[0].mode, None);
    }

    /// The trapezoidal rule on `ẏ = s·y`, `y_{k+1} = y_k + (h/2)(s y_k + s y_{k+1})`, has the
    /// sampled pole `ln(y_{k+1}/y_k)/h`; mapping it back gives `s`.
    #[test]
    fn the_tustin_map_inverts_the_trapezoidal_rule() {
        let h = 5e-5;
        let s = Complex64::new(-0.02 * TAU * 300.0, TAU * 300.0);
        let ratio = (1.0 + s * h / 2.0) / (1.0 - s * h / 2.0);
        let p = ratio.ln() / h;
        let back = tustin_to_continuous(p, h);
        assert!((back - s).norm() < 1e-9 * s.norm(), "{back} vs {s}");
        // an undamped pole: |ratio| = 1 and arg(ratio) = 2 atan(ωh/2), so a physical
        // frequency f appears at the sampled frequency f_s with tan(π f_s h)/(π h) = f
        let w = TAU * 300.0;
        let f_sampled = 2.0 * (w * h / 2.0).atan() / h / TAU;
        assert!((tustin_frequency_hz(f_sampled, h) - 300.0).abs() < 1e-9);
        assert!(f_sampled < 300.0 && (300.0 - f_sampled) / 300.0 < 1e-3);
    }

    #[test]
    fn bad_input_is_an_error() {
        let y = chain(20_000.0, 500, 2, 300.0, 0.0);
        let ok = RingDownTracker {
            fs: 20_000.0,
            len: 300,
            order: 8,
            tolerance: 1e-10,
            band_hz: (20.0, 800.0),
            max_damping: 0.1,
        };
        assert!(ok.track(&y, &[0, 500]).is_ok());
        assert!(matches!(
            ok.track(&y, &[701]),
            Err(ExciteError::RecordTooShort { needed: 1001, .. })
        ));
        let name = |t: RingDownTracker| param_name(t.track(&y, &[0]).unwrap_err());
        assert_eq!(name(RingDownTracker { fs: 0.0, ..ok }), "fs");
        assert_eq!(
            name(RingDownTracker {
                max_damping: f64::NAN,
                ..ok
            }),
            "max_damping"
        );
        assert_eq!(
            name(RingDownTracker {
                band_hz: (-1.0, 800.0),
                ..ok
            }),
            "band_hz.0"
        );
        assert_eq!(
            name(RingDownTracker {
                band_hz: (800.0, 800.0),
                ..ok
            }),
            "band_hz.1"
        );
        assert_eq!(name(RingDownTracker { order: 101, ..ok }), "order");
    }
}
