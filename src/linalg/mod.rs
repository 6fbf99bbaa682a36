//! Small dense numeric kernels shared by the screw reduction, the linear analysis and the
//! time-domain step ([`matvec`]: the step's matrix–vector products).
//!
//! nalgebra 0.35 matrices are the currency of the crate; faer 0.24 does the heavy factorisations
//! behind these functions (faer's divide-and-conquer
//! eigen-solver loses the low modes of graded beam matrices on the Cholesky-of-M form, so the
//! *inverted* form, Cholesky of a shifted K, is used here).

pub mod eigen;
pub mod matvec;

pub use eigen::{generalized_symmetric_eigen, EigenError, GeneralizedEigen};
pub use matvec::gemv;

use nalgebra::DMatrix;

/// Half bandwidth of assembled screw matrices: an element couples 12 consecutive DOFs, so
/// entries more than 11 off the diagonal vanish (also for sub-matrices on a subset of DOFs
/// taken in order).
pub const SCREW_HALF_BAND: usize = 11;

/// `A·B` for a square matrix `A` whose entries vanish beyond `half_band` off the diagonal.
pub fn banded_mul(a: &DMatrix<f64>, b: &DMatrix<f64>, half_band: usize) -> DMatrix<f64> {
    let n = a.nrows();
    let mut out = DMatrix::zeros(n, b.ncols());
    for j in 0..b.ncols() {
        let bj = b.column(j);
        let mut oj = out.column_mut(j);
        for k in 0..n {
            let bk = bj[k];
            if bk == 0.0 {
                continue;
            }
            let lo = k.saturating_sub(half_band);
            let hi = (k + half_band + 1).min(n);
            let ak = a.column(k);
            for i in lo..hi {
                oj[i] += ak[i] * bk;
            }
        }
    }
    out
}
