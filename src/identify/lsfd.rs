//! Least-squares frequency-domain (LSFD) estimation of residues for given poles, and a
//! variable-projection refinement of the poles themselves.
//!
//! The model of FRF `o` in the band is the pole-residue form with conjugate pairs (a real
//! impulse response) and two residual terms for the modes outside the band:
//!
//! `H_o(ω) = Σ_r [A_or/(iω − s_r) + Ā_or/(iω − s̄_r)] + (iω)^k (U_o + L_o/(iω)²)`
//!
//! (`k` the output's derivative order: for a receptance the upper residual `U` is the
//! static compliance of the modes above the band and the lower residual `−L/ω²` the mass line
//! of the modes below it). For fixed poles it is linear in `Re A`, `Im A`, `U`, `L` (real), a
//! weighted least-squares problem solved by QR (faer) on `[Re; Im]` rows with unit-norm
//! columns.
//!
//! **Refinement.** The poles from the stabilisation diagram are then polished by minimising
//! the same weighted output error over the poles, the residues being eliminated (variable
//! projection, Golub & Pereyra 1973): Levenberg–Marquardt on `(σ_r, ω_dr)` with Kaufman's
//! Jacobian `J = −P⊥ (∂A/∂θ) c`. For Gaussian noise whose standard deviation is `1/W` this is
//! the maximum-likelihood estimate of the poles (the role of the ML step after LSCF in
//! PolyMAX practice, Peeters et al. 2004, §5), and unlike the z-domain LSCF model it is exact
//! for data that are a modal sum.
//!
//! # References
//! * G. H. Golub, V. Pereyra, "The differentiation of pseudo-inverses and nonlinear least
//!   squares problems whose variables separate", SIAM J. Numer. Anal. 10 (1973) 413–432.
//! * L. Kaufman, "A variable projection method for solving separable nonlinear least squares
//!   problems", BIT 15 (1975) 49–57.
//! * D. J. Ewins, *Modal Testing*, 2nd ed., 2000, §4.4 (residual terms).

use super::lscf::BandFrf;
use faer::Mat;
use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

/// The LSFD fit of every FRF of a band.
#[derive(Debug, Clone)]
pub(crate) struct LsfdFit {
    /// `A_or` per FRF, per pole.
    pub residues: Vec<Vec<Complex64>>,
    /// Upper residual `U_o` per FRF.
    pub upper: Vec<f64>,
    /// Lower residual `L_o` per FRF.
    pub lower: Vec<f64>,
    /// Weighted sum of squared errors over all FRFs.
    pub cost: f64,
}

/// One FRF's fit: coefficients, weighted residual, thin Q (for the projection).
struct Single {
    coef: Vec<f64>,
    resid: Vec<f64>,
    q: Mat<f64>,
}

fn iw(om: f64) -> Complex64 {
    Complex64::new(0.0, om)
}

/// The basis column `j` (2 per pole, then U and L) at `ω`, unweighted.
fn basis(poles: &[Complex64], order: u8, j: usize, om: f64) -> Complex64 {
    let m = poles.len();
    let x = iw(om);
    if j < 2 * m {
        let s = poles[j / 2];
        let (g, gc) = ((x - s).inv(), (x - s.conj()).inv());
        if j.is_multiple_of(2) {
            g + gc
        } else {
            Complex64::i() * (g - gc)
        }
    } else {
        let d = x.powi(i32::from(order));
        if j == 2 * m {
            d
        } else {
            d / (x * x)
        }
    }
}

fn fit_one(frf: &BandFrf, poles: &[Complex64]) -> Option<Single> {
    let nf = frf.omega.len();
    let p = 2 * poles.len() + 2;
    if 2 * nf < p {
        return None;
    }
    let mut a = Mat::<f64>::zeros(2 * nf, p);
    let mut b = Mat::<f64>::zeros(2 * nf, 1);
    for (k, (&om, &w)) in frf.omega.iter().zip(&frf.w).enumerate() {
        for j in 0..p {
            let g = w * basis(poles, frf.order, j, om);
            a[(2 * k, j)] = g.re;
            a[(2 * k + 1, j)] = g.im;
        }
        b[(2 * k, 0)] = w * frf.h[k].re;
        b[(2 * k + 1, 0)] = w * frf.h[k].im;
    }
    let scale: Vec<f64> = (0..p)
        .map(|j| {
            let n = (0..2 * nf).map(|i| a[(i, j)].powi(2)).sum::<f64>().sqrt();
            if n > 0.0 {
                1.0 / n
            } else {
                1.0
            }
        })
        .collect();
    for j in 0..p {
        for i in 0..2 * nf {
            a[(i, j)] *= scale[j];
        }
    }
    let qr = a.qr();
    let q = qr.compute_thin_Q();
    let r = qr.thin_R();
    // c = R⁻¹ Qᵀ b
    let qtb = q.transpose() * &b;
    let mut c = vec![0.0; p];
    for i in (0..p).rev() {
        let mut v = qtb[(i, 0)];
        for j in i + 1..p {
            v -= r[(i, j)] * c[j];
        }
        let d = r[(i, i)];
        c[i] = if d.abs() > 1e-14 * r[(0, 0)].abs() {
            v / d
        } else {
            0.0
        };
    }
    let proj = &q * &qtb;
    let resid: Vec<f64> = (0..2 * nf).map(|i| b[(i, 0)] - proj[(i, 0)]).collect();
    let coef: Vec<f64> = c.iter().zip(&scale).map(|(c, s)| c * s).collect();
    coef.iter()
        .all(|v| v.is_finite())
        .then_some(Single { coef, resid, q })
}

/// LSFD: residues and residual terms of every FRF for the poles `poles` (upper half-plane).
pub(crate) fn lsfd(frfs: &[BandFrf], poles: &[Complex64]) -> Option<LsfdFit> {
    let mut out = LsfdFit {
        residues: Vec::new(),
        upper: Vec::new(),
        lower: Vec::new(),
        cost: 0.0,
    };
    let m = poles.len();
    for f in frfs {
        let s = fit_one(f, poles)?;
        out.residues.push(
            (0..m)
                .map(|r| Complex64::new(s.coef[2 * r], s.coef[2 * r + 1]))
                .collect(),
        );
        out.upper.push(s.coef[2 * m]);
        out.lower.push(s.coef[2 * m + 1]);
        out.cost += s.resid.iter().map(|v| v * v).sum::<f64>();
    }
    Some(out)
}

/// The model FRF of `frf`'s channel (index `o` in `fit`) at the angular frequencies `omega`.
pub(crate) fn synthesise(
    poles: &[Complex64],
    fit: &LsfdFit,
    o: usize,
    order: u8,
    omega: &[f64],
) -> Vec<Complex64> {
    omega
        .iter()
        .map(|&om| {
            let x = iw(om);
            let modal: Complex64 = poles
                .iter()
                .zip(&fit.residues[o])
                .map(|(&s, &a)| a / (x - s) + a.conj() / (x - s.conj()))
                .sum();
            let d = x.powi(i32::from(order));
            modal + d * (fit.upper[o] + fit.lower[o] / (x * x))
        })
        .collect()
}

/// Weighted cost and Kaufman Jacobian (columns: σ_r, ω_dr per pole, each scaled by `scale_r`)
/// of the variable-projection problem.
fn cost_and_jacobian(
    frfs: &[BandFrf],
    poles: &[Complex64],
    scale: &[f64],
) -> Option<(f64, DMatrix<f64>, DVector<f64>)> {
    let m = poles.len();
    let rows: usize = frfs.iter().map(|f| 2 * f.omega.len()).sum();
    let mut jac = DMatrix::<f64>::zeros(rows, 2 * m);
    let mut res = DVector::<f64>::zeros(rows);
    let mut row0 = 0;
    for f in frfs {
        let s = fit_one(f, poles)?;
        let nf = f.omega.len();
        for (i, v) in s.resid.iter().enumerate() {
            res[row0 + i] = *v;
        }
        for r in 0..m {
            let a = Complex64::new(s.coef[2 * r], s.coef[2 * r + 1]);
            let p = poles[r];
            // ∂(model)/∂σ and ∂/∂ω_d at fixed residues (s = −σ + iω_d)
            let mut dv = [Mat::<f64>::zeros(2 * nf, 1), Mat::<f64>::zeros(2 * nf, 1)];
            for (k, (&om, &w)) in f.omega.iter().zip(&f.w).enumerate() {
                let x = iw(om);
                let (g2, gc2) = ((x - p).powi(-2), (x - p.conj()).powi(-2));
                let d_sigma = -(a * g2 + a.conj() * gc2);
                let d_omega = Complex64::i() * (a * g2 - a.conj() * gc2);
                for (t, d) in [d_sigma, d_omega].iter().enumerate() {
                    dv[t][(2 * k, 0)] = w * d.re * scale[r];
                    dv[t][(2 * k + 1, 0)] = w * d.im * scale[r];
                }
            }
            for (t, v) in dv.iter().enumerate() {
                // J = −P⊥ v = −(v − Q Qᵀ v)
                let proj = &s.q * (s.q.transpose() * v);
                for i in 0..2 * nf {
                    jac[(row0 + i, 2 * r + t)] = -(v[(i, 0)] - proj[(i, 0)]);
                }
            }
        }
        row0 += 2 * nf;
    }
    Some((res.norm_squared(), jac, res))
}

/// Refine `poles` by Levenberg–Marquardt on the variable-projection cost (at most `max_iter`
/// iterations). Poles stay stable (σ > 0) and within `ω_max`; returns the refined poles and
/// the number of accepted steps, or `None` if the first fit fails.
pub(crate) fn refine(
    frfs: &[BandFrf],
    poles: &[Complex64],
    omega_max: f64,
    max_iter: usize,
) -> Option<(Vec<Complex64>, usize)> {
    refine_some(frfs, poles, &vec![false; poles.len()], omega_max, max_iter)
}

/// [`refine`] with the poles marked in `fixed` held where they are (they shape the fit, as
/// modes known from elsewhere, but are not parameters).
pub(crate) fn refine_some(
    frfs: &[BandFrf],
    poles: &[Complex64],
    fixed: &[bool],
    omega_max: f64,
    max_iter: usize,
) -> Option<(Vec<Complex64>, usize)> {
    let m = poles.len();
    // the free poles' parameter columns
    let free: Vec<usize> = (0..m)
        .filter(|&r| !fixed.get(r).copied().unwrap_or(false))
        .flat_map(|r| [2 * r, 2 * r + 1])
        .collect();
    if free.is_empty() {
        return Some((poles.to_vec(), 0));
    }
    let n = free.len();
    let select = |j: DMatrix<f64>| DMatrix::from_fn(j.nrows(), n, |i, k| j[(i, free[k])]);
    // parameter unit per pole: its decay rate σ (the natural scale of a pole's uncertainty)
    let scale: Vec<f64> = poles.iter().map(|p| (-p.re).max(1e-3 * p.norm())).collect();
    let mut cur = poles.to_vec();
    let (mut cost, jac, mut res) = cost_and_jacobian(frfs, &cur, &scale)?;
    let mut jac = select(jac);
    let mut lambda = 1e-3;
    let mut accepted = 0;
    for _ in 0..max_iter {
        let jtj = jac.transpose() * &jac;
        let jtr = jac.transpose() * &res;
        let mut improved = false;
        for _ in 0..12 {
            let mut a = jtj.clone();
            for i in 0..n {
                a[(i, i)] += lambda * jtj[(i, i)].max(1e-30);
            }
            let Some(step) = a.cholesky().map(|c| c.solve(&(-&jtr))) else {
                lambda *= 10.0;
                continue;
            };
            let mut full = vec![0.0; 2 * m];
            for (k, &j) in free.iter().enumerate() {
                full[j] = step[k];
            }
            let trial: Vec<Complex64> = (0..m)
                .map(|r| {
                    let sigma = -cur[r].re + full[2 * r] * scale[r];
                    let wd = cur[r].im + full[2 * r + 1] * scale[r];
                    Complex64::new(-sigma, wd)
                })
                .collect();
            if trial
                .iter()
                .any(|p| !(p.re < 0.0 && p.im > 0.0 && p.norm() < omega_max))
            {
                lambda *= 10.0;
                continue;
            }
            // the cost alone first (a rejected step needs no Jacobian)
            match lsfd(frfs, &trial).map(|f| f.cost) {
                Some(c) if c < cost => {
                    let Some((c, j, r)) = cost_and_jacobian(frfs, &trial, &scale) else {
                        lambda *= 10.0;
                        continue;
                    };
                    let rel = (cost - c) / cost.max(1e-300);
                    cur = trial;
                    cost = c;
                    jac = select(j);
                    res = r;
                    lambda = (lambda * 0.3).max(1e-12);
                    accepted += 1;
                    improved = rel > 1e-12;
                    break;
                }
                _ => lambda *= 10.0,
            }
        }
        if !improved {
            break;
        }
    }
    Some((cur, accepted))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::identify::lscf::pole_from;

    fn sample(poles: &[Complex64], res: &[Complex64], u: f64, l: f64) -> BandFrf {
        let omega: Vec<f64> = (200..1200)
            .map(|k| k as f64 * 0.25 * std::f64::consts::TAU)
            .collect();
        let fit = LsfdFit {
            residues: vec![res.to_vec()],
            upper: vec![u],
            lower: vec![l],
            cost: 0.0,
        };
        let h = synthesise(poles, &fit, 0, 0, &omega);
        BandFrf {
            w: vec![1.0 / h.iter().map(|z| z.norm()).fold(0.0, f64::max); omega.len()],
            omega,
            h,
            order: 0,
        }
    }

    /// The model is linear in the residues: exact data give them back to round-off.
    #[test]
    fn lsfd_recovers_residues_of_an_exact_modal_sum() {
        let poles = [pole_from(100.0, 0.01), pole_from(180.0, 0.02)];
        let res = [Complex64::new(0.0, -2e-3), Complex64::new(1e-4, -5e-4)];
        let frf = sample(&poles, &res, 1e-6, -3e-2);
        let fit = lsfd(&[frf], &poles).unwrap();
        for (a, b) in fit.residues[0].iter().zip(&res) {
            assert!((a - b).norm() < 1e-9 * b.norm(), "{a} vs {b}");
        }
        assert!((fit.upper[0] / 1e-6 - 1.0).abs() < 1e-6);
        assert!((fit.lower[0] / -3e-2 - 1.0).abs() < 1e-6);
    }

    /// From poles 0.3 % and 10 % off (frequency, damping), the projection refines them to the
    /// exact poles of the data.
    #[test]
    fn refinement_converges_to_the_exact_poles() {
        let poles = [pole_from(100.0, 0.01), pole_from(180.0, 0.02)];
        let res = [Complex64::new(0.0, -2e-3), Complex64::new(1e-4, -5e-4)];
        let frf = sample(&poles, &res, 1e-6, -3e-2);
        let start = [pole_from(100.3, 0.011), pole_from(179.6, 0.018)];
        let (out, it) = refine(&[frf], &start, 1e5, 50).unwrap();
        assert!(it > 0);
        for (a, b) in out.iter().zip(&poles) {
            assert!((a / b - 1.0).norm() < 1e-9, "{a} vs {b}");
        }
    }
}
