//! Options of the identification, with their defaults.

use super::IdentifyError;

/// How the frequency lines of each FRF are weighted in LSCF and LSFD.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Weighting {
    /// `W = 1/σ(|H|)` with `σ² = r²|H|² + f²` the channel's noise, relative part and absolute
    /// floor, estimated from the data (`noise.rs`): every channel by its own noise, the
    /// maximum-likelihood weighting. The default.
    #[default]
    Noise,
    /// `W = 1/rms|H|` per FRF: every line of a channel alike, every channel with the same
    /// total weight whatever its unit. Measured on the three-mode case of
    /// `tests/identify_lscf.rs` (1 % noise proportional to |H|) it gives LSCF frequencies
    /// within 0.005 % and damping within 0.4 %, but it lets a channel with a floor far above
    /// its weak modes hide them.
    Uniform,
    /// `W = 1/|H(ω_k)|` (measured |H|): relative errors. On the same data LSCF frequencies come
    /// out up to 0.05 % and damping 1.5 % off, because the weight is computed from the noisy
    /// value and so correlates with the noise.
    InverseMagnitude,
}

/// Options of [`identify_position`](super::identify_position).
#[derive(Debug, Clone, PartialEq)]
pub struct IdentifyOptions {
    /// Frequency band `(from, to)` \[Hz\], `to` may be `f64::MAX` (default: `None`, all lines
    /// of the data).
    pub band: Option<(f64, f64)>,
    /// Highest LSCF model order of the first attempt; orders `2..=max_order` are computed
    /// (default: 40). Each channel needs at least `max_order + 1` lines in the band.
    pub max_order: usize,
    /// Highest order the identification may rise to where the fit stays above the noise
    /// (default: 120; `max_order` or less: never raised). See
    /// [`identify_position`](super::identify_position).
    pub order_limit: usize,
    /// A pole is stable if its frequency changed by less than this (relative) since the
    /// previous order (default: 0.01) …
    pub freq_tol: f64,
    /// … its damping ratio by less than this (relative; default: 0.2) …
    pub damping_tol: f64,
    /// … and the MAC of its shape vector over the channels with the previous order's is at
    /// least this (default: 0.98; not checked with one channel).
    ///
    /// These are the tolerances of the automatic selection. The diagram's markers use the
    /// analysts' 0.5 % / 5 % / 0.98 ([`super::DISPLAY_TOLERANCES`]). Measured against
    /// selecting by those: on 20 realistic draws (`tests/identify_realistic.rs`) 0.5 % / 5 %
    /// finds 96.2 % of the modes ≥ 4× the floor, these 97 %+; on time-domain data at two
    /// excitation levels (`tests/diagnose_levels.rs`) 0.5 % / 5 % loses the friction's trend
    /// (a mode paired with another between the levels) and the backlash (the time-domain
    /// check finds no mode), because the damping of noisy single-channel estimates moves by
    /// more than 5 % between orders.
    pub min_mac: f64,
    /// Largest physical damping ratio (default: 0.2).
    pub max_damping: f64,
    /// Stable poles of different orders within this relative distance in frequency are one
    /// mode (default: 0.005; below the spacing of the closest modes to be told apart).
    pub cluster_tol: f64,
    /// A mode needs stable poles in at least this fraction of the orders (default: 0.3).
    pub min_stable_fraction: f64,
    /// Line weighting (default: [`Weighting::Uniform`]).
    pub weighting: Weighting,
    /// Refine the poles by variable-projection least squares on the pole-residue model after
    /// LSCF in every sub-band (default: false; a sub-band where a mode was added from the
    /// residual is always refined). Exact when the band's modes plus the two residual terms describe
    /// the data; with a mode just above the band (720 Hz for a 50–450 Hz band) that model is
    /// short and the refinement moved ζ by up to 1 % on noise-free data, while the LSCF
    /// clusters were exact to 1e-8, so it is off unless asked for.
    pub refine: bool,
    /// A mode shows in a channel if its peak contribution `|A|/σ` is at least this fraction
    /// of the fitted `|H|` at the mode (default: 0.05) …
    pub visibility_threshold: f64,
    /// … and at least this multiple of the channel's estimated noise there (default: 3; the
    /// issue-10 criterion asks for every mode ≥ 4× the floor).
    pub min_peak_over_noise: f64,
    /// The cross-check flags a mode whose half-power or real-part damping differs from the
    /// identified one by more than this (relative) (default: 0.1).
    pub crosscheck_tol: f64,
}

impl Default for IdentifyOptions {
    fn default() -> Self {
        Self {
            band: None,
            max_order: 40,
            order_limit: 120,
            freq_tol: 0.01,
            damping_tol: 0.2,
            min_mac: 0.98,
            max_damping: 0.2,
            cluster_tol: 0.005,
            min_stable_fraction: 0.3,
            weighting: Weighting::default(),
            refine: false,
            visibility_threshold: 0.05,
            min_peak_over_noise: 3.0,
            crosscheck_tol: 0.1,
        }
    }
}

impl IdentifyOptions {
    /// Check the ranges of every option.
    pub fn validate(&self) -> Result<(), IdentifyError> {
        let bad = |name: &'static str, value: String, expected: &str| {
            Err(IdentifyError::InvalidOption {
                name,
                value,
                expected: expected.into(),
            })
        };
        if let Some((a, b)) = self.band {
            if !(a.is_finite() && !b.is_nan() && a >= 0.0 && b > a) {
                return bad("band", format!("{a}..{b} Hz"), "0 ≤ from < to [Hz]");
            }
        }
        if !(2..=200).contains(&self.max_order) {
            return bad(
                "max_order",
                self.max_order.to_string(),
                "an order in 2..=200",
            );
        }
        if self.order_limit > 200 {
            return bad(
                "order_limit",
                self.order_limit.to_string(),
                "an order ≤ 200",
            );
        }
        for (name, v) in [
            ("freq_tol", self.freq_tol),
            ("damping_tol", self.damping_tol),
            ("cluster_tol", self.cluster_tol),
            ("visibility_threshold", self.visibility_threshold),
            ("crosscheck_tol", self.crosscheck_tol),
            ("min_mac", self.min_mac),
        ] {
            if !(v > 0.0 && v < 1.0) {
                return bad(name, v.to_string(), "a fraction in (0, 1)");
            }
        }
        if !(self.min_peak_over_noise.is_finite() && self.min_peak_over_noise >= 0.0) {
            return bad(
                "min_peak_over_noise",
                self.min_peak_over_noise.to_string(),
                "a finite ratio ≥ 0",
            );
        }
        if !(self.max_damping > 0.0 && self.max_damping < 1.0) {
            return bad(
                "max_damping",
                self.max_damping.to_string(),
                "a damping ratio in (0, 1)",
            );
        }
        if !(self.min_stable_fraction > 0.0 && self.min_stable_fraction <= 1.0) {
            return bad(
                "min_stable_fraction",
                self.min_stable_fraction.to_string(),
                "a fraction in (0, 1]",
            );
        }
        Ok(())
    }
}
