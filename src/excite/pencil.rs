//! Damped exponentials in a sampled record, by the matrix pencil method: the natural frequency
//! and damping of each mode in a short free-decay record (a ring-down after an impact), e.g. to
//! follow a mode whose frequency changes while the nut moves.
//!
//! A free response is a sum of damped exponentials, `y[k] = Σ_i a_i z_i^k` with
//! `z_i = e^{s_i/fs}`. The method (Hua & Sarkar 1990; the steps as in Sarkar & Pereira 1995,
//! §III):
//!
//! 1. the Hankel matrix `Y[i, j] = y[i + j]`, `(N − L) × (L + 1)`, with the pencil parameter
//!    `L = N/3` (between N/3 and N/2 the estimate is least sensitive to noise);
//! 2. its `M` dominant right singular vectors `V` (`M` = the model order, the number of
//!    complex exponentials; noise and weak components fall into the discarded ones);
//! 3. `z_i` = the eigenvalues of `V₁⁺ V₂`, `V₁` and `V₂` the matrix `V` without its last and
//!    without its first row (for noise-free data `V = Z T` with `Z` the Vandermonde matrix of
//!    the `z_i`, so `V₂ = V₁ T⁻¹ diag(z) T`);
//! 4. the amplitudes `a_i` by least squares on the Vandermonde system of the whole record.
//!
//! Exact for a noise-free sum of `M` exponentials; no starting values, no iterations.
//!
//! # References
//! * Y. Hua, T. K. Sarkar, "Matrix pencil method for estimating parameters of exponentially
//!   damped/undamped sinusoids in noise", IEEE Trans. Acoust. Speech Signal Process. 38(5)
//!   (1990) 814–824.
//! * T. K. Sarkar, O. Pereira, "Using the matrix pencil method to estimate the parameters of a
//!   sum of complex exponentials", IEEE Antennas Propag. Mag. 37(1) (1995) 48–55.

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
use std::f64::consts::PI;

use super::error::{finite_record, invalid, sample_rate, ExciteError};

/// One component `A e^{σt} cos(ω_d t + φ)` of a real record (a conjugate pair of exponentials),
/// or `A e^{σt}` for a real exponential (`ω_d = 0`; `ω_d = π·fs` for one alternating in sign
/// from sample to sample), t from the first sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DampedExponential {
    /// The pole `s = σ + iω_d` \[rad/s\], `ω_d ≥ 0`.
    pub pole: Complex64,
    /// Amplitude `A` at the first sample (≥ 0 for a pair; signed for a real `z`).
    pub amplitude: f64,
    /// Phase `φ` \[rad\] (0 for a real exponential).
    pub phase: f64,
}

impl DampedExponential {
    /// Natural frequency `|s|/2π` \[Hz\] (as [`crate::linear::Mode::freq_hz`]).
    #[must_use]
    pub fn freq_hz(&self) -> f64 {
        self.pole.norm() / std::f64::consts::TAU
    }

    /// Damped frequency `ω_d/2π` \[Hz\].
    #[must_use]
    pub fn damped_freq_hz(&self) -> f64 {
        self.pole.im / std::f64::consts::TAU
    }

    /// Damping ratio `−σ/|s|` (negative for a growing component; 0 for `s = 0`).
    #[must_use]
    pub fn damping_ratio(&self) -> f64 {
        let n = self.pole.norm();
        if n > 0.0 {
            -self.pole.re / n
        } else {
            0.0
        }
    }

    /// The component's value `t` \[s\] after the first sample.
    #[must_use]
    pub fn value(&self, t: f64) -> f64 {
        self.amplitude * (self.pole.re * t).exp() * (self.pole.im * t + self.phase).cos()
    }
}

/// The damped exponentials of a record `y` sampled at `fs` \[Hz\], fitted with at most `order`
/// complex exponentials (two per oscillating mode, one per real decay or offset), sorted by
/// ascending damped frequency; each conjugate pair is returned once.
///
/// The order used is the number of singular values of the Hankel matrix above `tolerance`
/// times the largest (Hua & Sarkar's choice of M), at most `order`: set `tolerance` to the
/// relative size of what is not a sum of exponentials in the record — noise, or the slow
/// drift of a mode whose frequency changes during the record (1e-4 … 1e-3) — or near 0 for
/// exact data (values below 1e-13 count as 1e-13). Directions below that level would turn into
/// spurious, often growing, exponentials that spoil the fit of the others.
///
/// Errors: `fs` not positive and finite; `tolerance` outside `[0, 1)`; an empty record or a
/// non-finite sample; `order` zero or larger than a third of the record (`3·order ≤ y.len()` is needed for the pencil); an
/// all-zero record, or one the solves fail on, as an invalid `order`.
///
/// ```
/// use feeddrive::excite::matrix_pencil;
/// let fs = 1000.0;
/// let y: Vec<f64> = (0..200)
///     .map(|k| {
///         let t = k as f64 / fs;
///         2.0 * (-3.0 * t).exp() * (std::f64::consts::TAU * 60.0 * t + 0.5).cos()
///     })
///     .collect();
/// let c = matrix_pencil(&y, fs, 2, 0.0).unwrap();
/// assert_eq!(c.len(), 1);
/// assert!((c[0].damped_freq_hz() - 60.0).abs() < 1e-9);
/// assert!((c[0].pole.re + 3.0).abs() < 1e-7 && (c[0].amplitude - 2.0).abs() < 1e-9);
/// ```
pub fn matrix_pencil(
    y: &[f64],
    fs: f64,
    order: usize,
    tolerance: f64,
) -> Result<Vec<DampedExponential>, ExciteError> {
    sample_rate(fs)?;
    finite_record("record", y)?;
    if !(0.0..1.0).contains(&tolerance) {
        return Err(invalid(
            "tolerance",
            tolerance,
            "a relative singular-value threshold in [0, 1)".into(),
        ));
    }
    let n = y.len();
    if order == 0 || 3 * order > n {
        return Err(invalid(
            "order",
            order as f64,
            format!(
                "a model order between 1 and a third of the record's {n} samples (the pencil \
                 parameter L = N/3 must be at least the order)"
            ),
        ));
    }
    let l = n / 3;
    let hankel = DMatrix::from_fn(n - l, l + 1, |i, j| y[i + j]);
    let svd = hankel.svd(false, true);
    let v_t = svd.v_t.ok_or_else(|| rank_error(order))?;
    let s_max = svd.singular_values.max();
    // the significant singular values set the order (at most `order`)
    let order = svd
        .singular_values
        .iter()
        .take(order)
        .filter(|&&s| s > tolerance.max(1e-13) * s_max)
        .count();
    if order == 0 {
        return Err(rank_error(order));
    }
    // V (L+1 × M): the M dominant right singular vectors as columns
    let v = v_t.rows(0, order).transpose();
    let v1 = v.rows(0, l).into_owned();
    let v2 = v.rows(1, l).into_owned();
    let pencil = v1
        .svd(true, true)
        .solve(&v2, 1e-14)
        .map_err(|_| rank_error(order))?;
    let z = pencil.complex_eigenvalues();
    // amplitudes: least squares on the Vandermonde system of the whole record
    let vander = DMatrix::from_fn(n, order, |k, i| z[i].powi(k as i32));
    let rhs = DVector::from_iterator(n, y.iter().map(|&v| Complex64::new(v, 0.0)));
    let a = vander
        .svd(true, true)
        .solve(&rhs, 1e-14)
        .map_err(|_| rank_error(order))?;
    let mut out: Vec<DampedExponential> = z
        .iter()
        .zip(a.iter())
        .filter(|(z, _)| z.im >= 0.0)
        .map(|(z, a)| {
            let pole = z.ln() * fs;
            if z.im > 0.0 {
                DampedExponential {
                    pole,
                    amplitude: 2.0 * a.norm(),
                    phase: a.arg(),
                }
            } else {
                // a real z: a decay (z > 0), or one alternating at fs/2 (z < 0, Im s = π fs)
                DampedExponential {
                    pole: Complex64::new(pole.re, if z.re < 0.0 { PI * fs } else { 0.0 }),
                    amplitude: a.re,
                    phase: 0.0,
                }
            }
        })
        .collect();
    if out
        .iter()
        .any(|c| !(c.pole.re.is_finite() && c.pole.im.is_finite() && c.amplitude.is_finite()))
    {
        return Err(rank_error(order));
    }
    out.sort_by(|a, b| a.pole.im.total_cmp(&b.pole.im));
    Ok(out)
}

fn rank_error(order: usize) -> ExciteError {
    invalid(
        "order",
        order as f64,
        "a record holding at least one exponential (the Hankel matrix has rank 0 or the \
         least-squares solves failed, e.g. an all-zero record)"
            .into(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::excite::error::param_name;
    use std::f64::consts::TAU;

    /// Two modes of a structure (60 Hz at ζ = 2 %, 170 Hz at ζ = 0.5 %) and an offset.
    fn two_modes(fs: f64, n: usize) -> Vec<f64> {
        (0..n)
            .map(|k| {
                let t = k as f64 / fs;
                let mode = |a: f64, f: f64, z: f64, p: f64| {
                    let w = TAU * f;
                    a * (-z * w * t).exp() * (w * (1.0 - z * z).sqrt() * t + p).cos()
                };
                mode(3.0, 60.0, 0.02, 0.3) + mode(1.0, 170.0, 0.005, -1.0) + 0.5
            })
            .collect()
    }

    #[test]
    fn recovers_the_modes_of_an_analytic_free_decay() {
        let fs = 1000.0;
        let c = matrix_pencil(&two_modes(fs, 300), fs, 5, 0.0).unwrap();
        assert_eq!(c.len(), 3, "{c:?}");
        // the offset: a real exponential with s = 0
        assert!(c[0].pole.norm() < 1e-8 && (c[0].amplitude - 0.5).abs() < 1e-9);
        for (got, (a, f, z, p)) in c[1..]
            .iter()
            .zip([(3.0, 60.0, 0.02, 0.3), (1.0, 170.0, 0.005, -1.0)])
        {
            assert!((got.freq_hz() - f).abs() < 1e-9 * f, "{got:?}");
            assert!((got.damping_ratio() - z).abs() < 1e-9, "{got:?}");
            assert!((got.amplitude - a).abs() < 1e-9 && (got.phase - p).abs() < 1e-9);
        }
        let t = 123.0 / fs;
        let y: f64 = c.iter().map(|c| c.value(t)).sum();
        let exact = two_modes(fs, 124)[123];
        assert!((y - exact).abs() < 1e-9);
    }

    #[test]
    fn a_higher_order_leaves_the_modes_and_adds_only_negligible_components() {
        let fs = 1000.0;
        let c = matrix_pencil(&two_modes(fs, 300), fs, 9, 0.0).unwrap();
        let real: Vec<_> = c.iter().filter(|c| c.amplitude.abs() > 1e-6).collect();
        assert_eq!(real.len(), 3, "{c:?}");
        assert!((real[1].freq_hz() - 60.0).abs() < 1e-6);
        assert!((real[2].freq_hz() - 170.0).abs() < 1e-6);
    }

    #[test]
    fn bad_input_is_an_error() {
        let y = two_modes(1000.0, 30);
        assert_eq!(
            param_name(matrix_pencil(&y, 1000.0, 0, 0.0).unwrap_err()),
            "order"
        );
        assert_eq!(
            param_name(matrix_pencil(&y, 1000.0, 11, 0.0).unwrap_err()),
            "order"
        );
        assert_eq!(
            param_name(matrix_pencil(&y, 0.0, 2, 0.0).unwrap_err()),
            "fs"
        );
        assert_eq!(
            param_name(matrix_pencil(&y, 1000.0, 2, 1.0).unwrap_err()),
            "tolerance"
        );
        assert_eq!(
            param_name(matrix_pencil(&y, 1000.0, 2, f64::NAN).unwrap_err()),
            "tolerance"
        );
        assert_eq!(
            param_name(matrix_pencil(&[0.0; 30], 1000.0, 2, 0.0).unwrap_err()),
            "order"
        );
        let mut bad = y.clone();
        bad[3] = f64::NAN;
        assert!(matches!(
            matrix_pencil(&bad, 1000.0, 2, 0.0),
            Err(ExciteError::NonFiniteSample { index: 3, .. })
        ));
        assert!(matches!(
            matrix_pencil(&[], 1000.0, 2, 0.0),
            Err(ExciteError::Empty { .. })
        ));
    }
}
