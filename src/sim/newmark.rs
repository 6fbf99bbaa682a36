//! Average-acceleration Newmark (γ = ½, β = ¼) for `M q̈ + f(q, q̇) = f_ext(t)`, with Newton
//! iterations on the tangent `K_t = ∂f/∂q`, `C_t = ∂f/∂q̇` for nonlinear forces.
//!
//! `q₊ = q + h q̇ + h²/4 (q̈ + q̈₊)`, `q̇₊ = q̇ + h/2 (q̈ + q̈₊)` (N. M. Newmark, J. Eng. Mech.
//! Div. ASCE 85 (1959) 67–94). Unconditionally stable; for a linear undamped system the discrete
//! energy `½q̇ᵀMq̇ + ½qᵀKq` is conserved exactly, and the discrete balance
//! `ΔT + ΔV = (q₊ − q)ᵀ f̄_ext − h q̄̇ᵀ C q̄̇` (bars: step averages) holds to round-off. The
//! frequency of a mode with ωh ≪ 1 is lowered by (ωh)²/12 (period elongation).

use nalgebra::Dyn;
use nalgebra::{DMatrix, DVector, LU};

/// Integrator state and the factorised iteration matrix.
#[derive(Debug, Clone)]
pub struct Newmark {
    /// Step \[s\] the iteration matrix was built for.
    pub h: f64,
    lu: LU<f64, Dyn, Dyn>,
    /// The iteration matrix' inverse, for the linear fast path of the time-domain drive
    /// (products instead of the two triangular solves per step).
    inv: DMatrix<f64>,
}

impl Newmark {
    /// Factor `M + h/2 C + h²/4 K` for step `h`. None if singular.
    #[must_use]
    pub fn new(m: &DMatrix<f64>, c: &DMatrix<f64>, k: &DMatrix<f64>, h: f64) -> Option<Self> {
        let a = m + c * (0.5 * h) + k * (0.25 * h * h);
        let lu = a.lu();
        let inv = lu.try_inverse()?;
        Some(Newmark { h, lu, inv })
    }

    /// Predicted position and velocity for a trial end acceleration `a1`.
    #[must_use]
    pub fn predict(
        &self,
        q: &DVector<f64>,
        v: &DVector<f64>,
        a: &DVector<f64>,
        a1: &DVector<f64>,
    ) -> (DVector<f64>, DVector<f64>) {
        let h = self.h;
        let s = a + a1;
        (q + v * h + &s * (0.25 * h * h), v + &s * (0.5 * h))
    }

    /// Solve the iteration matrix for a residual.
    #[must_use]
    pub fn solve(&self, r: &DVector<f64>) -> DVector<f64> {
        self.lu
            .solve(r)
            .unwrap_or_else(|| DVector::from_element(r.len(), f64::NAN))
    }

    /// The inverse of the iteration matrix `A = M + h/2 C + h²/4 K`.
    #[must_use]
    pub fn inverse(&self) -> &DMatrix<f64> {
        &self.inv
    }

    /// Solve the iteration matrix for a residual in place; false if the solve failed.
    #[must_use]
    pub fn solve_in_place(&self, r: &mut DVector<f64>) -> bool {
        self.lu.solve_mut(r)
    }
}
