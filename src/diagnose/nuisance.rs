//! The nuisance model: what the data may differ by without any effect missing.
//!
//! A real model's unmeasured parameters (stiffnesses, masses) are off by a few per cent,
//! **the same offset at every position and for every mode**. Their effect on the features is
//! therefore correlated: a 2 % softer nut lowers every axial–torsional mode at every position
//! together. Treating it as an independent tolerance per mode (as before) makes a common
//! shift look like a significant, structured discrepancy, and a real one look like noise.
//!
//! With the features' sensitivities `S = ∂ ln f / ∂ ln q` to the nuisance parameters `q`
//! (each scattered uniformly in ±a, so with standard deviation `a/√3`), linearised at the
//! baseline, the features' covariance is
//!
//! ```text
//! C = diag(σ_meas² + σ_form²) + S Σ_q Sᵀ,        Σ_q = (a²/3)·I
//! ```
//!
//! (the Gauss–Markov marginalisation of linear nuisance parameters: Kennedy & O'Hagan 2001,
//! §2; Tarantola 2005, *Inverse Problem Theory*, Eq. 3.40). Residuals are whitened with the
//! Cholesky factor `C = L Lᵀ`: `χ² = rᵀ C⁻¹ r = ‖L⁻¹ r‖²`, χ²(n)-distributed when the model
//! form is right. A candidate's fit then only has to explain what a ±a scatter of the known
//! parameters cannot.

use nalgebra::{DMatrix, DVector};

/// The features' covariance and its Cholesky factor.
#[derive(Debug, Clone)]
pub struct Covariance {
    /// `C` (relative-log units²).
    c: DMatrix<f64>,
    /// Lower Cholesky factor of `C`.
    l: DMatrix<f64>,
}

impl Covariance {
    /// `C = diag(independent²) + S·(scatter_sd²)·Sᵀ`; `sensitivities` has one row per feature
    /// and one column per nuisance parameter. `None` if `C` is not positive definite (a zero
    /// independent σ with fewer parameters than features).
    #[must_use]
    pub fn new(independent: &[f64], sensitivities: &DMatrix<f64>, scatter_sd: f64) -> Option<Self> {
        let n = independent.len();
        let mut c = sensitivities * sensitivities.transpose() * (scatter_sd * scatter_sd);
        for i in 0..n {
            c[(i, i)] += independent[i] * independent[i];
        }
        let l = c.clone().cholesky()?.l();
        Some(Covariance { c, l })
    }

    /// Number of features.
    #[must_use]
    pub fn len(&self) -> usize {
        self.c.nrows()
    }

    /// No features.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.c.nrows() == 0
    }

    /// Marginal standard deviation of feature `i`, `√C_ii`.
    #[must_use]
    pub fn sd(&self, i: usize) -> f64 {
        self.c[(i, i)].sqrt()
    }

    /// Whitened residuals `L⁻¹ r`.
    #[must_use]
    pub fn whiten(&self, r: &DVector<f64>) -> DVector<f64> {
        self.l
            .solve_lower_triangular(r)
            .unwrap_or_else(|| DVector::from_element(r.len(), f64::NAN))
    }

    /// The covariance of the features `idx` alone (a subset of positions).
    #[must_use]
    pub fn subset(&self, idx: &[usize]) -> Option<Covariance> {
        let c = DMatrix::from_fn(idx.len(), idx.len(), |i, j| self.c[(idx[i], idx[j])]);
        let l = c.clone().cholesky()?.l();
        Some(Covariance { c, l })
    }
}

/// Standard deviation of a uniform scatter in ±`half_width`: `half_width/√3`.
#[must_use]
pub fn uniform_sd(half_width: f64) -> f64 {
    half_width / 3f64.sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A common shift of all features by the nuisance direction costs almost nothing, the
    /// same size alternating in sign costs its full independent χ²: the correlated model
    /// tells a parameter offset from a structured discrepancy.
    #[test]
    fn a_common_shift_is_cheap_a_pattern_is_not() {
        let n = 6;
        let s = DMatrix::from_element(n, 1, 1.0); // every feature moves with the parameter
        let indep = vec![0.001; n];
        let cov = Covariance::new(&indep, &s, 0.02).unwrap();
        let common = DVector::from_element(n, 0.01);
        let pattern = DVector::from_fn(n, |i, _| if i % 2 == 0 { 0.01 } else { -0.01 });
        let chi_c = cov.whiten(&common).norm_squared();
        let chi_p = cov.whiten(&pattern).norm_squared();
        // closed form: rᵀ(σ²I + s²11ᵀ)⁻¹r = (|r|² − s²(1ᵀr)²/(σ² + n s²))/σ²
        let (s2, sig2) = (0.02f64.powi(2), 0.001f64.powi(2));
        let expect_c = (6.0 * 1e-4 - s2 * (0.06f64).powi(2) / (sig2 + 6.0 * s2)) / sig2;
        assert!(
            (chi_c - expect_c).abs() < 1e-6 * expect_c.max(1.0),
            "{chi_c} vs {expect_c}"
        );
        assert!((chi_p - 6.0 * 1e-4 / sig2).abs() < 1e-6 * chi_p);
        assert!(chi_c < 0.01 * chi_p);
        // a subset keeps the correlation
        let sub = cov.subset(&[0, 2, 4]).unwrap();
        assert_eq!(sub.len(), 3);
        assert!((sub.sd(1) - (sig2 + s2).sqrt()).abs() < 1e-15);
    }

    #[test]
    fn no_independent_part_and_too_few_parameters_is_refused() {
        let s = DMatrix::from_element(3, 1, 1.0);
        assert!(Covariance::new(&[0.0; 3], &s, 0.02).is_none());
        assert!((uniform_sd(0.03) - 0.017_320_508).abs() < 1e-9);
    }
}
