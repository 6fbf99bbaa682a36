//! The least-squares complex-frequency-domain (LSCF) estimator in its multi-FRF,
//! common-denominator, z-domain, real-coefficient form: the fast first stage of PolyMAX.
//!
//! Each FRF `o` of one position is modelled on the lines `ω_k` of a band as a ratio of
//! polynomials in `Ω_k = e^{iω_kΔt}` (`Δt = 1/(2 f_max)`, `f_max` the top of the band) with a
//! **common denominator** (the drive's poles are the same in every channel):
//!
//! `H_o(ω_k) ≈ N_o(Ω_k)/d(Ω_k)`, `N_o = Σ_j β_oj Ω^j`, `d = Σ_j α_j Ω^j`, `j = 0..n`,
//!
//! with real `β`, `α`. The linearised (Levy) equation error `W_o(ω_k)(N_o − H_o d)` is
//! minimised in least squares. Its normal equations `Re(JᴴJ) θ = 0` have, per FRF, the blocks
//! `R_o = Re(X_oᴴX_o)`, `S_o = Re(X_oᴴY_o)`, `T_o = Re(Y_oᴴY_o)` (`X_o[k,j] = W Ω^j`,
//! `Y_o[k,j] = −W H_o Ω^j`). Eliminating each numerator, `β_o = −R_o⁻¹S_o α`, leaves the
//! **reduced normal equations** `M α = 0`, `M = Σ_o (T_o − S_oᵀR_o⁻¹S_o)`, of size n+1 whatever
//! the number of channels and lines; the constraint `α_n = 1` makes them a linear solve.
//! The blocks are built once, for the highest order: lower orders use their leading blocks
//! (see [`Lscf::new`] for the numerically stable form of `S_oᵀR_o⁻¹S_o`). The poles are the roots of `d`, the eigenvalues of its companion matrix,
//! mapped back by `s = ln(z)/Δt`.
//!
//! # References
//! * P. Guillaume, P. Verboven, S. Vanlanduit, H. Van der Auweraer, B. Peeters, "A
//!   poly-reference implementation of the least-squares complex frequency-domain estimator",
//!   Proc. IMAC XXI, 2003 (the reduced normal equations).
//! * B. Peeters, H. Van der Auweraer, P. Guillaume, J. Leuridan, "The PolyMAX
//!   frequency-domain method: a new standard for modal parameter estimation?", Shock and
//!   Vibration 11 (2004) 395–409, Eqs. 1–9 (z-domain model, real coefficients, elimination of
//!   the numerators; this is their scalar-denominator case, one denominator for all FRFs).

use super::IdentifyError;
use faer::Mat;
use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

/// One FRF restricted to the band, with its least-squares weights.
#[derive(Debug, Clone)]
pub(crate) struct BandFrf {
    /// Angular frequencies [rad/s].
    pub omega: Vec<f64>,
    /// Measured values.
    pub h: Vec<Complex64>,
    /// Weight `W(ω_k)` of each line.
    pub w: Vec<f64>,
    /// Derivative order of the output (0 displacement, 1 velocity, 2 acceleration).
    pub order: u8,
}

/// The LSCF normal-equation data of one band, built once for the highest order.
pub(crate) struct Lscf {
    dt: f64,
    /// Per FRF: `G = Q_xᵀY` and `T = YᵀY` at the highest order ((n_max+1)², column-major),
    /// with `Q_x` an orthonormal basis of the columns of `X` (thin QR).
    blocks: Vec<(Mat<f64>, Mat<f64>)>,
    /// Per FRF: the thin QR's triangle `R'` of `X` ((n_max+1)², upper), for the numerators.
    triangles: Vec<Mat<f64>>,
    /// Per FRF: `1/rms|H|` over the band, so that a pole's shape vector weighs the channels
    /// alike whatever their units.
    scales: Vec<f64>,
    n_max: usize,
    position_m: f64,
}

impl Lscf {
    /// The normal-equation blocks of every FRF in `frfs` for orders up to `n_max`, with
    /// `Δt = 1/(2 f_max)` \[s\].
    ///
    /// `S_oᵀR_o⁻¹S_o` is formed as `G_oᵀG_o` with `G_o = Q_oᵀY_o` (`X_o = Q_oR'_o`, thin QR of
    /// the real-stacked `[Re X_o; Im X_o]`): the same matrix, without inverting `R_o`, whose
    /// condition grows exponentially with the order when the band starts well above 0 Hz
    /// (1.6e16 at order 40 for 270–700 Hz). Because the columns of `X` and `Y` of order `n`
    /// are the leading columns of those of `n_max`, and a QR's leading columns of `Q` span
    /// the leading columns of `X`, every lower order uses the leading blocks of `G` and `T`.
    pub fn new(frfs: &[BandFrf], f_max_hz: f64, n_max: usize, position_m: f64) -> Self {
        let dt = 1.0 / (2.0 * f_max_hz);
        let m1 = n_max + 1;
        let mut triangles = Vec::with_capacity(frfs.len());
        let blocks = frfs
            .iter()
            .map(|c| {
                let nf = c.omega.len();
                let mut x = Mat::<f64>::zeros(2 * nf, m1);
                let mut y = Mat::<f64>::zeros(2 * nf, m1);
                for (k, ((&om, &h), &w)) in c.omega.iter().zip(&c.h).zip(&c.w).enumerate() {
                    let step = Complex64::from_polar(1.0, om * dt);
                    // powers Ω^j by recurrence (round-off ~ j·ε)
                    let mut z = Complex64::new(w, 0.0);
                    for j in 0..m1 {
                        let yz = -h * z;
                        x[(2 * k, j)] = z.re;
                        x[(2 * k + 1, j)] = z.im;
                        y[(2 * k, j)] = yz.re;
                        y[(2 * k + 1, j)] = yz.im;
                        z *= step;
                    }
                }
                let qr = x.qr();
                let q = qr.compute_thin_Q();
                triangles.push(qr.thin_R().to_owned());
                let g = q.transpose() * &y;
                let t = y.transpose() * &y;
                (g, t)
            })
            .collect();
        let scales = frfs
            .iter()
            .map(|c| {
                let n = c.h.len().max(1) as f64;
                let rms = (c.h.iter().map(|z| z.norm_sqr()).sum::<f64>() / n).sqrt();
                if rms > 0.0 && rms.is_finite() {
                    1.0 / rms
                } else {
                    0.0
                }
            })
            .collect();
        Self {
            dt,
            blocks,
            triangles,
            scales,
            n_max,
            position_m,
        }
    }

    /// The denominator coefficients `α_0..α_n` (`α_n = 1`) at order `n` (1 ≤ n ≤ n_max).
    pub fn denominator(&self, n: usize) -> Result<Vec<f64>, IdentifyError> {
        assert!(n >= 1 && n <= self.n_max, "order within 1..=n_max");
        let singular = |what: String| IdentifyError::Singular {
            position_m: self.position_m,
            what,
        };
        let m1 = n + 1;
        let mut m = DMatrix::<f64>::zeros(m1, m1);
        for (g, t) in &self.blocks {
            // T_n − G_nᵀG_n, with G_n, T_n the leading (n+1)×(n+1) blocks
            let gn = g.as_ref().submatrix(0, 0, m1, m1);
            let gtg = gn.transpose() * gn;
            for j in 0..m1 {
                for l in 0..m1 {
                    m[(j, l)] += t[(j, l)] - gtg[(j, l)];
                }
            }
        }
        // α_n = 1: M[0..n, 0..n] α_a = −M[0..n, n]
        let maa = m.view((0, 0), (n, n)).into_owned();
        let mab: DVector<f64> = -m.view((0, n), (n, 1)).column(0).into_owned();
        let a = match maa.clone().cholesky() {
            Some(c) => c.solve(&mab),
            None => maa.lu().solve(&mab).ok_or_else(|| {
                singular(format!("the LSCF reduced normal equations at order {n}"))
            })?,
        };
        if a.iter().any(|v| !v.is_finite()) {
            return Err(singular(format!(
                "the LSCF reduced normal equations at order {n}"
            )));
        }
        let mut alpha: Vec<f64> = a.iter().copied().collect();
        alpha.push(1.0);
        Ok(alpha)
    }

    /// All continuous-time poles `s = ln(z)/Δt` \[rad/s\] at order `n`, one per root of the
    /// denominator with `Im z ≥ 0` (the conjugates are implied by the real coefficients).
    #[cfg(test)]
    pub fn poles(&self, n: usize) -> Result<Vec<Complex64>, IdentifyError> {
        Ok(self
            .poles_and_shapes(n)?
            .into_iter()
            .map(|(s, _)| s)
            .collect())
    }

    /// The poles of [`Lscf::poles`], each with its **shape vector** over the FRFs: the
    /// numerators at the pole's root, `N_o(z_r)·/rms|H_o|`. Near `z_r`,
    /// `H_o ≈ N_o(z_r)/(d'(z_r)(Ω − z_r))`, so the vector is the pole's residues over the
    /// channels up to the common factor `1/d'(z_r)`, which a MAC ignores: the quantity
    /// PolyMAX diagrams check between orders ("vector-stable", Peeters et al. 2004 §3).
    /// The numerators are those of the least-squares solution, `β_o = −R'_o⁻¹G_o α`
    /// (`X_o = Q_oR'_o`, leading blocks at order `n`).
    pub fn poles_and_shapes(
        &self,
        n: usize,
    ) -> Result<Vec<(Complex64, Vec<Complex64>)>, IdentifyError> {
        let alpha = self.denominator(n)?;
        let roots = companion_roots(&alpha).ok_or_else(|| IdentifyError::Singular {
            position_m: self.position_m,
            what: format!("the companion matrix at order {n}"),
        })?;
        let m1 = n + 1;
        let a = Mat::<f64>::from_fn(m1, 1, |j, _| alpha[j]);
        let numerators: Vec<Vec<f64>> = self
            .blocks
            .iter()
            .zip(&self.triangles)
            .map(|((g, _), r)| {
                let ga = g.as_ref().submatrix(0, 0, m1, m1) * &a;
                back_substitute(r.as_ref().submatrix(0, 0, m1, m1), &ga)
            })
            .collect();
        Ok(roots
            .into_iter()
            .filter(|z| z.im > 0.0 && z.norm() > 0.0)
            .map(|z| {
                let shape = numerators
                    .iter()
                    .zip(&self.scales)
                    .map(|(beta, &sc)| {
                        let v = beta
                            .iter()
                            .rev()
                            .fold(Complex64::new(0.0, 0.0), |acc, &b| acc * z + b);
                        if v.re.is_finite() && v.im.is_finite() {
                            v * sc
                        } else {
                            Complex64::new(0.0, 0.0)
                        }
                    })
                    .collect();
                (z.ln() / self.dt, shape)
            })
            .collect())
    }
}

/// `−R⁻¹b` for an upper-triangular `R` (back substitution); a zero pivot gives zeros from there
/// on, which the MAC then reads as "no shape".
fn back_substitute(r: faer::MatRef<'_, f64>, b: &Mat<f64>) -> Vec<f64> {
    let n = r.nrows();
    let mut x = vec![0.0; n];
    for i in (0..n).rev() {
        let s: f64 = (i + 1..n).map(|j| r[(i, j)] * x[j]).sum();
        let d = r[(i, i)];
        x[i] = if d != 0.0 { (-b[(i, 0)] - s) / d } else { 0.0 };
    }
    x
}

/// Roots of the monic polynomial `Σ α_j z^j` (`α_n = 1`), as the eigenvalues of its
/// companion matrix (faer's real Schur form).
pub(crate) fn companion_roots(alpha: &[f64]) -> Option<Vec<Complex64>> {
    let n = alpha.len() - 1;
    let mut c = faer::Mat::<f64>::zeros(n, n);
    for i in 0..n - 1 {
        c[(i + 1, i)] = 1.0;
    }
    for i in 0..n {
        c[(i, n - 1)] = -alpha[i];
    }
    let ev = c.eigenvalues().ok()?;
    let out: Vec<Complex64> = ev.into_iter().map(|z| Complex64::new(z.re, z.im)).collect();
    out.iter()
        .all(|z| z.re.is_finite() && z.im.is_finite())
        .then_some(out)
}

/// Natural frequency `|s|/2π` \[Hz\] of a pole.
pub(crate) fn pole_freq_hz(s: Complex64) -> f64 {
    s.norm() / std::f64::consts::TAU
}

/// Damping ratio `−Re s/|s|` of a pole.
pub(crate) fn pole_damping(s: Complex64) -> f64 {
    -s.re / s.norm()
}

/// The pole of natural frequency `f_hz` and damping ratio `zeta` (upper half-plane).
pub(crate) fn pole_from(f_hz: f64, zeta: f64) -> Complex64 {
    let wn = std::f64::consts::TAU * f_hz;
    Complex64::new(-zeta * wn, wn * (1.0 - zeta * zeta).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn companion_roots_of_a_known_polynomial() {
        // (z − 0.5)(z² − z + 0.5) = z³ − 1.5 z² + z − 0.25, roots 0.5 and 0.5 ± 0.5i
        let r = companion_roots(&[-0.25, 1.0, -1.5, 1.0]).unwrap();
        let mut want = [
            Complex64::new(0.5, 0.0),
            Complex64::new(0.5, 0.5),
            Complex64::new(0.5, -0.5),
        ];
        for z in r {
            let k = (0..3)
                .min_by(|&a, &b| (want[a] - z).norm().total_cmp(&(want[b] - z).norm()))
                .unwrap();
            assert!((want[k] - z).norm() < 1e-12, "{z}");
            want[k] = Complex64::new(1e9, 0.0);
        }
    }

    /// Top of the band of [`discrete_frf`] \[Hz\] (`Δt = 1/(2 f_max)`).
    const DISCRETE_F_MAX: f64 = 400.0;

    /// `b/((Ω − z)(Ω − z̄))` with `z = e^{sΔt}`, `Ω = e^{iωΔt}`, on lines every 0.25 Hz from
    /// 10 to 400 Hz, weights 1: a discrete-time second-order system, which LSCF at order 2
    /// describes exactly.
    fn discrete_frf(s: Complex64, b: f64) -> BandFrf {
        let dt = 1.0 / (2.0 * DISCRETE_F_MAX);
        let z = (s * dt).exp();
        let omega: Vec<f64> = (40..1600)
            .map(|k| k as f64 * 0.25 * std::f64::consts::TAU)
            .collect();
        let h = omega
            .iter()
            .map(|&om| {
                let q = Complex64::from_polar(1.0, om * dt);
                Complex64::new(b, 0.0) / ((q - z) * (q - z.conj()))
            })
            .collect();
        BandFrf {
            w: vec![1.0; omega.len()],
            omega,
            h,
            order: 0,
        }
    }

    /// Two FRFs of one discrete-time pole pair with numerators 3 and −1.5: the shape vector
    /// of the pole is the numerators at the root over each FRF's rms, `(3, −1.5)/rms`, whose
    /// ratio is −1 exactly (the second FRF is −1/2 of the first, so is its rms).
    #[test]
    fn shape_vector_is_the_numerators_at_the_pole_over_the_rms() {
        let (f_max, s) = (DISCRETE_F_MAX, pole_from(120.0, 0.02));
        let l = Lscf::new(
            &[discrete_frf(s, 3.0), discrete_frf(s, -1.5)],
            f_max,
            4,
            0.0,
        );
        let p = l.poles_and_shapes(2).unwrap();
        assert_eq!(p.len(), 1);
        let v = &p[0].1;
        assert!((v[1] / v[0] + 1.0).norm() < 1e-8, "{v:?}");
        assert!(
            (crate::identify::mac(v, &[Complex64::new(1.0, 0.0), Complex64::new(-1.0, 0.0)]) - 1.0)
                .abs()
                < 1e-12
        );
        // N(z_r) = 3 (the numerator is the constant b) times 1/rms
        let rms = (l.scales[0]).recip();
        assert!((v[0] * rms - 3.0).norm() < 1e-6, "{}", v[0] * rms);
    }

    /// A single-DOF receptance sampled exactly from a discrete-time system
    /// `b/(z² + a₁z + a₀)` is a rational function of `Ω = e^{iωΔt}` of order 2, so LSCF at
    /// order 2 recovers its poles `z = e^{sΔt}` to round-off.
    #[test]
    fn exact_for_a_discrete_time_second_order_system() {
        let (f_max, s) = (DISCRETE_F_MAX, pole_from(120.0, 0.02));
        let frf = discrete_frf(s, 3.0);
        let l = Lscf::new(&[frf], f_max, 4, 0.0);
        let p = l.poles(2).unwrap();
        assert_eq!(p.len(), 1);
        assert!((p[0] / s - 1.0).norm() < 1e-10, "{} vs {s}", p[0]);
        assert!((pole_freq_hz(p[0]) / 120.0 - 1.0).abs() < 1e-10);
        assert!((pole_damping(p[0]) / 0.02 - 1.0).abs() < 1e-8);
    }
}
