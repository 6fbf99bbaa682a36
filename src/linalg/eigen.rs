//! Generalised symmetric-definite eigenproblem `K φ = λ M φ`, dense.
//!
//! Method ("inverted" form): with a shift `σ ≥ 0` such that
//! `K + σM` is positive definite (a free structure has singular `K`), factor
//! `K + σM = L Lᵀ` and solve the standard problem `L⁻¹ M L⁻ᵀ y = μ y`. Then
//! `λ = 1/μ − σ` and `φ = L⁻ᵀ y / √μ` is mass-normalised (`φᵀ M φ = 1`). The lowest modes are the
//! largest `μ`, which the symmetric QR / divide-and-conquer solver resolves to full relative
//! accuracy, unlike the smallest eigenvalues of `L_M⁻¹ K L_M⁻ᵀ`.

use faer::{MatRef, Par, Side};
use nalgebra::{DMatrix, DVector};

/// Errors of the dense eigen-solvers.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum EigenError {
    /// The matrices do not have matching square shapes.
    #[error("eigenproblem: K is {k_rows}×{k_cols} and M is {m_rows}×{m_cols}; both must be square and of the same size")]
    Shape {
        /// Rows of K.
        k_rows: usize,
        /// Columns of K.
        k_cols: usize,
        /// Rows of M.
        m_rows: usize,
        /// Columns of M.
        m_cols: usize,
    },
    /// `K + σM` is not positive definite: M is singular, K indefinite, or σ too small.
    #[error("eigenproblem: K + σ·M (σ = {shift:e}) is not positive definite (a massless DOF, a negative stiffness, or a mechanism with σ = 0; or stiffness, mass or modulus values so far apart in magnitude that K + σ·M loses its digits — see the warnings of the model)")]
    NotPositiveDefinite {
        /// The shift used.
        shift: f64,
    },
    /// A matrix entry is NaN or infinite.
    #[error("eigenproblem: matrix {which} has a non-finite entry at ({row}, {col})")]
    NonFinite {
        /// "K" or "M".
        which: &'static str,
        /// Row of the entry.
        row: usize,
        /// Column of the entry.
        col: usize,
    },
    /// The eigen-solver did not converge.
    #[error("eigenproblem: the symmetric eigen-solver did not converge")]
    NoConvergence,
}

/// Solution of `K φ = λ M φ`: eigenvalues ascending, eigenvectors mass-normalised
/// (`ΦᵀMΦ = I`, `ΦᵀKΦ = diag(λ)`).
#[derive(Debug, Clone)]
pub struct GeneralizedEigen {
    /// Eigenvalues `λ = ω²` [rad²/s²], ascending. Rigid-body modes give `λ ≈ 0` (to round-off).
    pub eigenvalues: DVector<f64>,
    /// Mass-normalised eigenvectors, one per column, in the order of `eigenvalues`.
    pub eigenvectors: DMatrix<f64>,
}

impl GeneralizedEigen {
    /// Natural frequency of mode `i` in Hz (`√max(λ, 0) / 2π`).
    #[must_use]
    pub fn freq_hz(&self, i: usize) -> f64 {
        self.eigenvalues[i].max(0.0).sqrt() / (2.0 * std::f64::consts::PI)
    }
}

fn check_finite(which: &'static str, a: &DMatrix<f64>) -> Result<(), EigenError> {
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            if !a[(i, j)].is_finite() {
                return Err(EigenError::NonFinite {
                    which,
                    row: i,
                    col: j,
                });
            }
        }
    }
    Ok(())
}

/// Solves `K φ = λ M φ` for all modes.
///
/// `k` and `m` must be symmetric (only the lower triangles are read by the factorisation, but
/// both are used whole in `L⁻¹ M L⁻ᵀ`); `m` positive definite; `k` positive semi-definite.
/// `shift` (σ ≥ 0, [rad²/s²]) must make `K + σM` positive definite; pass `0.0` for a grounded
/// structure and something near the lowest elastic `λ` (e.g. `(2π·1 Hz)²`) for one with
/// rigid-body modes.
///
/// # Example
/// ```
/// use nalgebra::DMatrix;
/// use feeddrive::linalg::generalized_symmetric_eigen;
/// // two equal masses joined by a spring, free in space: λ = 0 and λ = 2k/m
/// let (k, m) = (4.0e6, 2.0);
/// let kk = DMatrix::from_row_slice(2, 2, &[k, -k, -k, k]);
/// let mm = DMatrix::from_row_slice(2, 2, &[m, 0.0, 0.0, m]);
/// let e = generalized_symmetric_eigen(&kk, &mm, 100.0).unwrap();
/// assert!(e.eigenvalues[0].abs() < 1e-6 * 2.0 * k / m);
/// assert!((e.eigenvalues[1] / (2.0 * k / m) - 1.0).abs() < 1e-10);
/// ```
pub fn generalized_symmetric_eigen(
    k: &DMatrix<f64>,
    m: &DMatrix<f64>,
    shift: f64,
) -> Result<GeneralizedEigen, EigenError> {
    let n = k.nrows();
    if k.ncols() != n || m.nrows() != n || m.ncols() != n {
        return Err(EigenError::Shape {
            k_rows: k.nrows(),
            k_cols: k.ncols(),
            m_rows: m.nrows(),
            m_cols: m.ncols(),
        });
    }
    check_finite("K", k)?;
    check_finite("M", m)?;
    if n == 0 {
        return Ok(GeneralizedEigen {
            eigenvalues: DVector::zeros(0),
            eigenvectors: DMatrix::zeros(0, 0),
        });
    }
    faer::set_global_parallelism(Par::Seq);
    let shifted = k + m * shift;
    let ks = MatRef::from_column_major_slice(shifted.as_slice(), n, n);
    let mf = MatRef::from_column_major_slice(m.as_slice(), n, n);
    let llt = ks
        .llt(Side::Lower)
        .map_err(|_| EigenError::NotPositiveDefinite { shift })?;
    let l = llt.L();
    // C = L⁻¹ M L⁻ᵀ
    let mut x = mf.to_owned();
    l.solve_lower_triangular_in_place(x.as_mut());
    let mut c = x.transpose().to_owned();
    l.solve_lower_triangular_in_place(c.as_mut());
    // symmetrise against round-off before the symmetric solver
    let c = faer::Mat::<f64>::from_fn(n, n, |i, j| 0.5 * (c[(i, j)] + c[(j, i)]));
    let e = c
        .self_adjoint_eigen(Side::Lower)
        .map_err(|_| EigenError::NoConvergence)?;
    let mut phi = e.U().to_owned();
    l.transpose().solve_upper_triangular_in_place(phi.as_mut());
    let mu = e.S().column_vector();
    // μ ascending ⇒ λ descending; reverse to get λ ascending.
    let mut eigenvalues = DVector::zeros(n);
    let mut eigenvectors = DMatrix::zeros(n, n);
    for j in 0..n {
        let src = n - 1 - j;
        let muj = mu[src];
        if muj <= 0.0 || !muj.is_finite() {
            return Err(EigenError::NotPositiveDefinite { shift });
        }
        eigenvalues[j] = 1.0 / muj - shift;
        let s = 1.0 / muj.sqrt();
        for i in 0..n {
            eigenvectors[(i, j)] = phi[(i, src)] * s;
        }
    }
    Ok(GeneralizedEigen {
        eigenvalues,
        eigenvectors,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Spring-mass chain fixed at one end: eigenvalues known in closed form,
    /// λ_j = (4k/m) sin²((2j−1)π / (2(2n+1))) (e.g. Meirovitch, *Fundamentals of Vibrations*, §8).
    #[test]
    fn fixed_free_chain_matches_closed_form() {
        let n = 40;
        let (k, m) = (1.0e8, 0.5);
        let mut kk = DMatrix::zeros(n, n);
        for i in 0..n {
            kk[(i, i)] += k;
            if i + 1 < n {
                kk[(i, i)] += k;
                kk[(i, i + 1)] -= k;
                kk[(i + 1, i)] -= k;
            }
        }
        let mm = DMatrix::identity(n, n) * m;
        let e = generalized_symmetric_eigen(&kk, &mm, 0.0).unwrap();
        for j in 1..=n {
            let exact = 4.0 * k / m
                * ((2 * j - 1) as f64 * std::f64::consts::PI / (2.0 * (2 * n + 1) as f64))
                    .sin()
                    .powi(2);
            assert!(
                (e.eigenvalues[j - 1] / exact - 1.0).abs() < 1e-10,
                "mode {j}"
            );
        }
        let orth = e.eigenvectors.transpose() * &mm * &e.eigenvectors;
        assert!((orth - DMatrix::identity(n, n)).amax() < 1e-10);
    }

    #[test]
    fn rejects_nan_and_shape() {
        let mut k = DMatrix::identity(3, 3);
        let m = DMatrix::identity(3, 3);
        k[(1, 2)] = f64::NAN;
        assert_eq!(
            generalized_symmetric_eigen(&k, &m, 0.0).unwrap_err(),
            EigenError::NonFinite {
                which: "K",
                row: 1,
                col: 2
            }
        );
        let m2 = DMatrix::identity(2, 2);
        assert!(matches!(
            generalized_symmetric_eigen(&DMatrix::identity(3, 3), &m2, 0.0),
            Err(EigenError::Shape { .. })
        ));
    }

    #[test]
    fn mechanism_without_shift_is_an_error() {
        let k = DMatrix::from_row_slice(2, 2, &[1.0, -1.0, -1.0, 1.0]);
        let m = DMatrix::identity(2, 2);
        assert!(generalized_symmetric_eigen(&k, &m, 0.0).is_err());
        assert!(generalized_symmetric_eigen(&k, &m, 0.1).is_ok());
    }
}
