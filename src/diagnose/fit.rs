//! Bounded least squares: a coarse grid over the box, then Levenberg–Marquardt (Marquardt
//! 1963: `(JᵀJ + μ·diag(JᵀJ)) δ = −Jᵀr`) with steps projected onto the bounds and a
//! forward-difference Jacobian, on our own nalgebra matrices (no second nalgebra version
//! through an optimisation crate: the maintained ones pin another nalgebra).

use super::candidates::{Param, Scale};
use nalgebra::{DMatrix, DVector};

/// Result of a fit.
#[derive(Debug, Clone)]
pub struct FitResult {
    /// Fitted values (model units).
    pub values: Vec<f64>,
    /// Standard uncertainties (model units, linearised: `(JᵀJ)⁻¹` of the normalised
    /// residuals, scaled by the reduced χ² when it exceeds 1).
    pub sigma: Vec<f64>,
    /// `Σ r²` at the optimum.
    pub chi2: f64,
    /// Residuals at the optimum.
    pub residuals: DVector<f64>,
    /// Number of model evaluations.
    pub evaluations: usize,
    /// Some parameter ended on a bound.
    pub at_bound: bool,
}

/// The value of `p` at `u` in its search coordinate (0: `lo`, 1: `hi`; log or linear).
pub(super) fn from_unit(p: &Param, u: f64) -> f64 {
    let u = u.clamp(0.0, 1.0);
    match p.scale {
        Scale::Log => (p.lo.ln() + u * (p.hi.ln() - p.lo.ln())).exp(),
        Scale::Linear => p.lo + u * (p.hi - p.lo),
    }
}

/// Minimise `Σ r(x)²` over the box of `params`; `residuals` returns None where the model
/// cannot be evaluated (treated as an infinitely bad point).
pub fn fit<F>(params: &[Param], grid: usize, residuals: F) -> Option<FitResult>
where
    F: FnMut(&[f64]) -> Option<DVector<f64>>,
{
    fit_from(params, grid, None, residuals)
}

/// Half-width (in the unit search coordinate) over which a one-parameter fit's χ² curvature
/// gives its σ: 1 % of the search range, several times any pairing jitter of the frequencies.
const CURVATURE_STEP: f64 = 0.01;

/// The χ² change below which a fit has converged: the decisions taken on χ² (BIC gains of
/// [`super::DiagnoseOptions::min_bic_gain`], ambiguity within a few units) are on differences
/// four orders of magnitude larger, so further iterations would change no verdict.
const CHI2_TOLERANCE: f64 = 1e-3;

/// The search coordinate of value `v` of `p` (inverse of [`from_unit`]).
pub(super) fn to_unit(p: &Param, v: f64) -> f64 {
    match p.scale {
        Scale::Log => (v.ln() - p.lo.ln()) / (p.hi.ln() - p.lo.ln()),
        Scale::Linear => (v - p.lo) / (p.hi - p.lo),
    }
}

/// [`fit`], started at `start` (model units) instead of a grid search when given (a refit
/// on a subset of the data, from the full fit's optimum).
pub fn fit_from<F>(
    params: &[Param],
    grid: usize,
    start: Option<&[f64]>,
    mut residuals: F,
) -> Option<FitResult>
where
    F: FnMut(&[f64]) -> Option<DVector<f64>>,
{
    let n = params.len();
    let mut evals = 0usize;
    let mut eval = |u: &[f64], evals: &mut usize| -> Option<(DVector<f64>, f64)> {
        *evals += 1;
        let x: Vec<f64> = params
            .iter()
            .zip(u)
            .map(|(p, &u)| from_unit(p, u))
            .collect();
        let r = residuals(&x)?;
        let c = r.norm_squared();
        c.is_finite().then_some((r, c))
    };
    // coarse grid (full factorial; one parameter per candidate here, so `grid` points)
    let mut best: Option<(Vec<f64>, DVector<f64>, f64)> = None;
    let total = if start.is_some() {
        0
    } else {
        grid.pow(u32::try_from(n).unwrap_or(1))
    };
    if let Some(x0) = start {
        let u0: Vec<f64> = params
            .iter()
            .zip(x0)
            .map(|(p, &x)| to_unit(p, x).clamp(0.0, 1.0))
            .collect();
        if let Some((r, c)) = eval(&u0, &mut evals) {
            best = Some((u0, r, c));
        }
    }
    for k in 0..total {
        let mut idx = k;
        let u: Vec<f64> = (0..n)
            .map(|_| {
                let i = idx % grid;
                idx /= grid;
                (i as f64 + 0.5) / grid as f64
            })
            .collect();
        if let Some((r, c)) = eval(&u, &mut evals) {
            if best.as_ref().is_none_or(|b| c < b.2) {
                best = Some((u, r, c));
            }
        }
    }
    let (mut u, mut r, mut c) = best?;
    let mut mu = 1e-3;
    let h = 1e-4;
    let mut jac = DMatrix::zeros(r.len(), n);
    for _ in 0..30 {
        // forward differences inside the box
        for j in 0..n {
            let mut up = u.clone();
            let step = if u[j] + h <= 1.0 { h } else { -h };
            up[j] += step;
            match eval(&up, &mut evals) {
                Some((rp, _)) if rp.len() == r.len() => {
                    jac.set_column(j, &((rp - &r) / step));
                }
                _ => jac.column_mut(j).fill(0.0),
            }
        }
        let jtj = jac.transpose() * &jac;
        let g = jac.transpose() * &r;
        let mut improved = false;
        // at most 5 tries: μ then is 10⁵ times larger and the step as many times smaller,
        // no longer a move (a residual that jumps there is a change of mode partner)
        for _ in 0..5 {
            let mut a = jtj.clone();
            for i in 0..n {
                a[(i, i)] += mu * jtj[(i, i)].max(1e-12);
            }
            let Some(delta) = a.lu().solve(&(-&g)) else {
                mu *= 10.0;
                continue;
            };
            let un: Vec<f64> = u
                .iter()
                .zip(delta.iter())
                .map(|(a, d)| (a + d).clamp(0.0, 1.0))
                .collect();
            // the decrease the linearised model predicts for the (clamped) step: below the
            // tolerance the optimum is reached, and no evaluation is spent on trying
            let step = DVector::from_fn(n, |i, _| un[i] - u[i]);
            let predicted = -(2.0 * g.dot(&step) + (&jac * &step).norm_squared());
            if predicted < CHI2_TOLERANCE {
                break;
            }
            match eval(&un, &mut evals) {
                Some((rn, cn)) if cn < c && rn.len() == r.len() => {
                    let gain = c - cn;
                    u = un;
                    r = rn;
                    c = cn;
                    mu = (mu / 3.0).max(1e-9);
                    improved = gain > CHI2_TOLERANCE;
                    break;
                }
                _ => mu *= 10.0,
            }
        }
        if !improved {
            break;
        }
    }
    // uncertainty in model units through the chain rule of the unit scaling
    let dof = r.len().saturating_sub(n).max(1) as f64;
    let s2 = (c / dof).max(1.0);
    let jtj = jac.transpose() * &jac;
    let cov = jtj.clone().try_inverse();
    let values: Vec<f64> = params
        .iter()
        .zip(&u)
        .map(|(p, &u)| from_unit(p, u))
        .collect();
    // one parameter: also the width of the χ² valley itself, from its curvature over
    // ±CURVATURE_STEP (a pairing that changes within the forward difference's tiny step
    // makes the Jacobian's slope, and so its σ, meaningless); the larger of the two counts
    let var_curvature = if n == 1 {
        let d = CURVATURE_STEP;
        let (a, b) = if u[0] - d < 0.0 {
            (u[0] + d, u[0] + 2.0 * d)
        } else if u[0] + d > 1.0 {
            (u[0] - d, u[0] - 2.0 * d)
        } else {
            (u[0] - d, u[0] + d)
        };
        let mut chi2_at = |x: f64, evals: &mut usize| eval(&[x], evals).map(|(_, c)| c);
        let ca = chi2_at(a, &mut evals);
        let cb = chi2_at(b, &mut evals);
        match (ca, cb) {
            (Some(ca), Some(cb)) => {
                // second difference through (u, a, b): equal spacing either way
                let curv = if (a - u[0]) * (b - u[0]) < 0.0 {
                    (ca + cb - 2.0 * c) / (d * d)
                } else {
                    (cb - 2.0 * ca + c) / (d * d)
                };
                (curv > 0.0).then(|| 2.0 / curv * s2)
            }
            _ => None,
        }
    } else {
        None
    };
    let sigma = (0..n)
        .map(|j| {
            let var_j = cov.as_ref().map_or(f64::INFINITY, |c| c[(j, j)] * s2);
            let var_u = var_curvature.map_or(var_j, |v| v.max(var_j));
            let p = &params[j];
            let dxdu = match p.scale {
                Scale::Log => values[j] * (p.hi.ln() - p.lo.ln()),
                Scale::Linear => p.hi - p.lo,
            };
            var_u.max(0.0).sqrt() * dxdu.abs()
        })
        .collect();
    let at_bound = u.iter().any(|&x| x <= 1e-6 || x >= 1.0 - 1e-6);
    Some(FitResult {
        values,
        sigma,
        chi2: c,
        residuals: r,
        evaluations: evals,
        at_bound,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A linear least-squares problem with a known solution (normal equations by hand):
    /// r = a·x − y over points t = 1..5 with y = 2.5 t → x = 2.5 exactly.
    #[test]
    fn recovers_the_least_squares_solution_and_its_uncertainty() {
        let p = [Param {
            name: "x".into(),
            lo: 0.1,
            hi: 10.0,
            plausible: (0.1, 10.0),
            scale: Scale::Log,
        }];
        let t: Vec<f64> = (1..=5).map(f64::from).collect();
        let res = fit(&p, 9, |x| {
            Some(DVector::from_iterator(
                5,
                t.iter().map(|&t| x[0] * t - 2.5 * t - 0.01 * (t - 3.0)),
            ))
        })
        .unwrap();
        // closed form: x = Σ t y / Σ t² with y = 2.5 t + 0.01 (t − 3): Σ t(t−3) = 55 − 45 = 10
        let exact = 2.5 + 0.01 * 10.0 / 55.0;
        // converged to χ² within CHI2_TOLERANCE of its minimum: Δχ² = Σt²·Δx², so
        // |Δx| ≤ √(tol/55) ≈ 0.004, a few hundredths of σ_x = 0.135
        let dx_max = (CHI2_TOLERANCE / 55.0).sqrt();
        assert!(
            (res.values[0] - exact).abs() <= dx_max,
            "{:?} vs {exact}",
            res.values
        );
        let chi2_min: f64 = t
            .iter()
            .map(|&t| (exact * t - 2.5 * t - 0.01 * (t - 3.0)).powi(2))
            .sum();
        assert!(
            res.chi2 - chi2_min <= CHI2_TOLERANCE,
            "{} vs {chi2_min}",
            res.chi2
        );
        // σ_x = 1/√(Σ t²) with unit-variance residuals (reduced χ² < 1 → not scaled up)
        assert!(
            (res.sigma[0] - 1.0 / 55f64.sqrt()).abs() < 1e-3,
            "{:?}",
            res.sigma
        );
        assert!(!res.at_bound);
    }

    #[test]
    fn stops_on_the_bound_when_the_optimum_is_outside() {
        let p = [Param {
            name: "x".into(),
            lo: 0.0,
            hi: 1.0,
            plausible: (0.0, 1.0),
            scale: Scale::Linear,
        }];
        let res = fit(&p, 5, |x| Some(DVector::from_element(1, x[0] - 3.0))).unwrap();
        assert!((res.values[0] - 1.0).abs() < 1e-9);
        assert!(res.at_bound);
    }
}
