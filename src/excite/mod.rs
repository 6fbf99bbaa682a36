//! Excitation signals and FRF estimation from sampled input/output records.
//!
//! Pure signal processing: nothing here knows about the drive. Feed it the force (or torque)
//! record and the response record of a test, measured or simulated, and get
//! [`FrfEstimate`]s: H1, H2 and coherence from Welch-averaged spectra ([`Welch`]), or the FRF
//! of a stepped-sine test ([`stepped_sine_frf`]). [`half_power_damping`] reads f_n and ζ off
//! a peak, and [`Sdof`] is an exactly discretised single-DOF oscillator to plan and check
//! tests with.
//!
//! * `signals.rs`: [`Excitation`], [`HalfSinePulse`] (impact hammer), [`Chirp`] (linear, log;
//!   burst or periodic);
//! * `multisine.rs`: [`Multisine`] (Schroeder phases), [`BandLimitedRandom`],
//!   [`crest_factor`]; `rng.rs`: [`SplitMix64`];
//! * `stepped_sine.rs`: [`SteppedSine`] with [`Span`] and [`SineStep`], and its estimator
//!   [`stepped_sine_frf`] ([`SineFit`]);
//! * `window.rs`: [`Window`] (rectangular, Hann, exponential) and the exponential window's
//!   damping correction;
//! * `estimate.rs`: [`Welch`], [`CrossSpectra`], [`FrfEstimate`], [`Detrend`];
//! * `damping.rs`: [`half_power_damping`];
//! * `pencil.rs`: [`matrix_pencil`] ([`DampedExponential`]): frequencies and damping of the
//!   modes in a short free-decay record (e.g. a ring-down while the nut moves);
//! * `ringdown.rs`: [`RingDownTracker`] ([`RingDown`]): one mode followed through a sequence
//!   of ring-downs (the short-time estimate of a changing frequency); [`tustin_to_continuous`]
//!   and [`tustin_frequency_hz`] for records of a trapezoidal-rule integrator;
//! * `sdof.rs`: [`Sdof`], [`ZohSdof`]; `error.rs`: [`ExciteError`].
//!
//! # Which excitation, which window
//!
//! | excitation | window | segments | what you get |
//! |---|---|---|---|
//! | [`Multisine`] on the grid, or [`BandLimitedRandom`] of one period repeated ("periodic random") | rectangular | one period each, after the transient | leakage-free: exact at every excited line, coherence 1 without noise; the best choice for a simulated test |
//! | [`Chirp`] burst (or [`HalfSinePulse`]) with the ring-down recorded | rectangular | one, the whole record | exact wherever the input has power, as long as the response has died out by the end of the record |
//! | periodic [`Chirp`] | rectangular | one sweep each, after the transient | as periodic random, with a lower crest factor and a less even spectrum |
//! | [`BandLimitedRandom`], a long record | Hann, 50 % overlap | many (≥ 30 for a few % random error) | robust to nonlinearity and noise (averages), but leakage biases lightly damped peaks unless Δf is fine |
//! | [`HalfSinePulse`], response cut off by the record end | exponential (τ) | one | extra damping 1/(τω_n), removed by [`Window::corrected_damping`] |
//! | [`SteppedSine`] | — | — | highest signal-to-noise per line and a clean look at nonlinearity; slow: every step must settle |
//!
//! H1 (`S_xy/S_xx`) is the estimator when the noise is on the output (the usual case: force
//! measured well, response noisy); H2 (`S_yy/S_yx`) when it is on the input (force drop-outs
//! at resonance). Their ratio is the coherence: `H1 = γ² H2`.
//!
//! # Known traps (each has a test in `tests/excite_estimation.rs`)
//!
//! * **Resolution.** With random excitation and a Hann window the FRF is the true FRF
//!   smoothed by the window's spectral kernel |W|², whose second moment is Δf²/3. At a peak of
//!   half-power bandwidth B = 2ζf_n (`H ∝ 1/(B/2 + i(f − f_n))`) that makes the peak bias
//!   about −(4/3)(Δf/B)² and the coherence about 1 − (4/3)(Δf/B)², for Δf well below B.
//!   Measured on a 1 %-damped mode with no noise (100 averages): Δf = B/1.7 cuts the peak by
//!   21–23 % with coherence 0.75–0.80 (22 % and 0.78 expected); Δf = B/5 still leaves
//!   4–5 % and coherence 0.955; Δf = B/10 leaves 1.1 % and 0.99. So the rule "Δf ≤ B/5" holds
//!   for leakage-free (periodic) excitation, where only the line falling beside the peak
//!   matters (−1.8 % at Δf = B/5 with the peak midway between lines); random excitation with
//!   a Hann window needs Δf ≈ B/10 for 2 %.
//! * **Impact record too short.** A response cut off before it decays (σT = π: 4 % of the
//!   amplitude left) and looked at on lines finer than 1/T (zero padding) has a broadened
//!   peak: ζ comes out 17 % high. On the record's own lines Δf = 1/T an isolated mode hides
//!   the cut: there the DFT of the cut response is `(1 − e^{pT})·G`, so ζ is right but the
//!   amplitude (the modal constant, hence stiffness) is off by up to `e^{−σT}`; several modes
//!   each get their own factor, which distorts the FRF between them. Record ≥ 4/(ζω_n), or
//!   apply an exponential window (τ = T/4: the window ends at e^{−4}) and subtract its
//!   damping, `ζ_true = ζ_measured − 1/(τω_n)` ([`Window::corrected_damping`] does it
//!   exactly): 0.7 % off after correcting +128 %.
//! * **Stepped sine read too early.** The transient decays as `e^{−ζω_n t}`; read at once over
//!   about one `1/(ζω_n)` the estimate near resonance is wrong by 59 % (2 % damping), read
//!   after `8/(ζω_n)` it is within 1e-4. The fit quality ([`FrfEstimate::coherence`] of a
//!   stepped sine) drops when the transient is still there.
//! * **Coherence with one average** is 1 at every line whatever the data.
//! * **Noise.** Output noise leaves H1 unbiased and lowers the coherence, while H2 is biased
//!   high by `1/γ²`; input noise biases H1 low and leaves H2 unbiased (Bendat & Piersol).
//! * **Sampling.** A force applied as a zero-order hold (a simulation step, a DAC) delays the
//!   response by half a sample, a phase lag of `πf/fs` (1 % of a complex value at
//!   `f = fs/300`), and lowers its magnitude by about `(πf/fs)²/6` (0.24 % at fs/26, 6 % at
//!   fs/5). [`ZohSdof::receptance`] is the exact discrete-time FRF to compare with.
//!
//! # References
//! * J. S. Bendat, A. G. Piersol, *Random Data: Analysis and Measurement Procedures*, 4th ed.,
//!   Wiley 2010 (bias errors of spectral estimates, H1/H2, coherence).
//! * D. J. Ewins, *Modal Testing: Theory, Practice and Application*, 2nd ed., Research
//!   Studies Press 2000 (excitation signals, windows, impact testing).

mod damping;
mod error;
mod estimate;
mod multisine;
mod pencil;
mod ringdown;
mod rng;
mod sdof;
mod signals;
mod stepped_sine;
mod window;

pub use damping::half_power_damping;
pub use error::ExciteError;
pub use estimate::{CrossSpectra, Detrend, FrfEstimate, Welch};
pub use multisine::{crest_factor, BandLimitedRandom, Multisine};
pub use pencil::{matrix_pencil, DampedExponential};
pub use ringdown::{tustin_frequency_hz, tustin_to_continuous, RingDown, RingDownTracker};
pub use rng::SplitMix64;
pub use sdof::{Sdof, ZohSdof};
pub use signals::{Chirp, Excitation, HalfSinePulse};
pub use stepped_sine::{stepped_sine_frf, SineFit, SineStep, Span, SteppedSine};
pub use window::Window;
