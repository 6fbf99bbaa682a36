//! Frequency response functions between channels, from the modal model of the drive.
//!
//! `H(ω) = (iω)^k · c (K − ω²M + iωC)⁻¹ b` with `b` the input channel's load row and `c` the
//! output's row (`k` = 0/1/2 for displacement/velocity/acceleration). It is evaluated by
//! partial fractions of the first-order form in modal coordinates,
//! `H = (iω)^k Σ_j (c_z v_j)(w_j B) / (iω − s_j)` — exact, O(n) per line — or, if the
//! eigenvector matrix is ill-conditioned (a defective rigid-body mode without any damping to
//! ground), by a direct solve per line.

use super::{Channel, LinearError, LinearSystem, ModalAnalysis};
use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

/// The residues of each listed mode of a [`ModalAnalysis`] in one FRF
/// ([`ModalAnalysis::mode_residues`]), one entry per mode.
#[derive(Debug, Clone)]
pub struct ModeResidues {
    /// `|A|` (the FRF's unit × rad/s); NaN without partial fractions.
    pub abs: Vec<f64>,
    /// `A = r·s^order` of the pole-residue form; NaN without partial fractions.
    pub complex: Vec<Complex64>,
    /// Visibility (as [`ModalAnalysis::mode_visibility`]).
    pub visibility: Vec<f64>,
}

impl ModalAnalysis {
    /// FRF of reduced output row `c_r` (derivative order `order`) to reduced input row `b_r` at
    /// `freqs_hz`.
    ///
    /// The partial-fraction result is checked against a direct solve at the first, middle and
    /// last line; if they differ by more than 1e-6 (relative), e.g. for a rigid-body mode with
    /// no damping to ground (a defective eigenvalue), every line is solved directly.
    pub fn frf_rows(
        &self,
        b_r: &DVector<f64>,
        c_r: &DVector<f64>,
        order: u8,
        freqs_hz: &[f64],
    ) -> Result<Vec<Complex64>, LinearError> {
        let n = self.phi.ncols();
        let b_eta = self.phi.transpose() * b_r;
        let c_eta = self.phi.transpose() * c_r;
        let deriv = |om: f64| Complex64::new(0.0, om).powi(i32::from(order));
        let omega = |f: f64| 2.0 * std::f64::consts::PI * f;
        let direct = |f: f64| -> Option<Complex64> {
            let om = omega(f);
            let a = DMatrix::from_fn(n, n, |i, j| {
                Complex64::new(
                    self.k_eta[(i, j)] - if i == j { om * om } else { 0.0 },
                    om * self.c_eta[(i, j)],
                )
            });
            let x = a.lu().solve(&b_eta.map(|x| Complex64::new(x, 0.0)))?;
            let h: Complex64 = (0..n).map(|i| c_eta[i] * x[i]).sum();
            let h = h * deriv(om);
            (h.re.is_finite() && h.im.is_finite()).then_some(h)
        };
        if let Some(residues) = self.residues(&b_eta, &c_eta) {
            let pf = |f: f64| {
                let iw = Complex64::new(0.0, omega(f));
                let h: Complex64 = residues
                    .iter()
                    .zip(&self.s)
                    .map(|(r, s)| r / (iw - s))
                    .sum();
                h * deriv(omega(f))
            };
            let probes = [0, freqs_hz.len() / 2, freqs_hz.len().saturating_sub(1)];
            let ok = probes.iter().filter(|&&i| i < freqs_hz.len()).all(|&i| {
                let f = freqs_hz[i];
                match direct(f) {
                    Some(hd) => (pf(f) - hd).norm() <= 1e-6 * hd.norm() + 1e-300,
                    None => true,
                }
            });
            if ok {
                return Ok(freqs_hz.iter().map(|&f| pf(f)).collect());
            }
        }
        freqs_hz
            .iter()
            .map(|&f| {
                direct(f).ok_or(LinearError::Eigen {
                    x_t: self.x_t,
                    message: format!(
                        "the FRF is singular at {f} Hz (an undamped resonance, or 0 Hz with a rigid-body mode)"
                    ),
                })
            })
            .collect()
    }
}

impl ModalAnalysis {
    /// Residues `r_j = (c_z v_j)(V⁻¹ B)_j`, `B = [0; b_η]`, of every state-space eigenvalue for
    /// modal input/output rows (None without partial fractions).
    fn residues(&self, b_eta: &DVector<f64>, c_eta: &DVector<f64>) -> Option<Vec<Complex64>> {
        let lu = self.lu.as_ref()?;
        let n = self.phi.ncols();
        let bz = faer::Mat::<Complex64>::from_fn(2 * n, 1, |i, _| {
            if i < n {
                Complex64::new(0.0, 0.0)
            } else {
                Complex64::new(b_eta[i - n], 0.0)
            }
        });
        let y = faer::linalg::solvers::Solve::solve(lu, bz);
        Some(
            (0..2 * n)
                .map(|j| {
                    let cv: Complex64 = (0..n)
                        .map(|i| self.v[(i, j)] * (c_eta[i] / self.d[i]))
                        .sum();
                    cv * y[(j, 0)]
                })
                .collect(),
        )
    }

    /// How strongly each listed mode shows in the FRF of reduced output row `c_r`
    /// (derivative order `order`) to input row `b_r`: the magnitude of the mode's own term at
    /// its resonance, `|r_j|·|s_j|^order / |Re s_j|` (the height of its peak above the others),
    /// in the FRF's unit; one value per entry of `modes`. Without partial fractions (an
    /// ill-conditioned eigenvector matrix) the modal-coordinate estimate
    /// `|c_η,j b_η,j|·ω^order / (2ζω²)` of the nearest real mode is used.
    #[must_use]
    pub fn mode_peaks(&self, b_r: &DVector<f64>, c_r: &DVector<f64>, order: u8) -> Vec<f64> {
        self.peaks_and_residues(b_r, c_r, order).0
    }

    /// Each listed mode's visibility in the FRF of `c_r` to `b_r`: its own term at its
    /// resonance ([`ModalAnalysis::mode_peaks`]) over the whole FRF there, at most 1 (1: the
    /// mode makes the response; ≪ 1: hidden by other modes). One residue computation serves
    /// both (partial fractions); without them the FRF is solved directly.
    pub fn mode_visibility(
        &self,
        b_r: &DVector<f64>,
        c_r: &DVector<f64>,
        order: u8,
    ) -> Result<Vec<f64>, LinearError> {
        self.residues_and_visibility(b_r, c_r, order).map(|r| r.1)
    }

    /// Each listed mode's residue magnitude in the FRF of `c_r` to `b_r` (derivative order
    /// `order`): `|r_j|·|s_j|^order`, the `|A|` of the pole-residue form
    /// `H = Σ A/(iω − s) + Ā/(iω − s̄)` an LSFD fit of that FRF estimates (in the FRF's unit ×
    /// rad/s), and [`ModalAnalysis::mode_visibility`] from the same residues. Without partial
    /// fractions (an ill-conditioned eigenvector matrix) the residues are NaN.
    pub fn residues_and_visibility(
        &self,
        b_r: &DVector<f64>,
        c_r: &DVector<f64>,
        order: u8,
    ) -> Result<(Vec<f64>, Vec<f64>), LinearError> {
        self.mode_residues(b_r, c_r, order)
            .map(|r| (r.abs, r.visibility))
    }

    /// Each listed mode's residue in the FRF of `c_r` to `b_r` (derivative order `order`),
    /// magnitude and complex, with its visibility: what
    /// [`ModalAnalysis::residues_and_visibility`] gives, plus the complex residue
    /// `A_j = r_j·s_j^order` of the pole-residue form `H = Σ A/(iω − s) + Ā/(iω − s̄)` (the
    /// limit of `(iω − s_j)·H` at `s_j`; its magnitude is `|A|`), whose phase a mode-shape
    /// comparison (MAC) needs. NaN without partial fractions.
    pub fn mode_residues(
        &self,
        b_r: &DVector<f64>,
        c_r: &DVector<f64>,
        order: u8,
    ) -> Result<ModeResidues, LinearError> {
        let (peaks, res) = self.peaks_and_residues(b_r, c_r, order);
        let abs = self
            .modes
            .iter()
            .map(|m| {
                let s = self.s[m.index];
                res.as_ref().map_or(f64::NAN, |r| {
                    r[m.index].norm() * s.norm().powi(i32::from(order))
                })
            })
            .collect();
        let nan = Complex64::new(f64::NAN, f64::NAN);
        let complex = self
            .modes
            .iter()
            .map(|m| {
                let s = self.s[m.index];
                res.as_ref()
                    .map_or(nan, |r| r[m.index] * s.powi(i32::from(order)))
            })
            .collect();
        let fd: Vec<f64> = self
            .modes
            .iter()
            .map(|m| m.damped_freq_hz.max(1e-3))
            .collect();
        let h: Vec<f64> = match res {
            Some(r) => fd
                .iter()
                .map(|&f| {
                    let om = 2.0 * std::f64::consts::PI * f;
                    let iw = Complex64::new(0.0, om);
                    let h: Complex64 = r.iter().zip(&self.s).map(|(r, s)| r / (iw - s)).sum();
                    (h * iw.powi(i32::from(order))).norm()
                })
                .collect(),
            None => self
                .frf_rows(b_r, c_r, order, &fd)?
                .iter()
                .map(|h| h.norm())
                .collect(),
        };
        let visibility = peaks
            .iter()
            .zip(h)
            .map(|(p, h)| (p / h.max(1e-300)).min(1.0))
            .collect();
        Ok(ModeResidues {
            abs,
            complex,
            visibility,
        })
    }

    fn peaks_and_residues(
        &self,
        b_r: &DVector<f64>,
        c_r: &DVector<f64>,
        order: u8,
    ) -> (Vec<f64>, Option<Vec<Complex64>>) {
        let b_eta = self.phi.transpose() * b_r;
        let c_eta = self.phi.transpose() * c_r;
        let res = self.residues(&b_eta, &c_eta);
        let peaks = self
            .modes
            .iter()
            .map(|m| {
                let s = self.s[m.index];
                let w = s.norm();
                let gain = w.powi(i32::from(order));
                match &res {
                    Some(r) => r[m.index].norm() * gain / (-s.re).max(1e-12 * w),
                    None => {
                        let j = (0..self.undamped_hz.len())
                            .min_by(|&a, &b| {
                                (self.undamped_hz[a] - m.freq_hz)
                                    .abs()
                                    .total_cmp(&(self.undamped_hz[b] - m.freq_hz).abs())
                            })
                            .unwrap_or(0);
                        (c_eta[j] * b_eta[j]).abs() * gain
                            / (2.0 * m.damping_ratio.max(1e-6) * w * w)
                    }
                }
            })
            .collect();
        (peaks, res)
    }
}

impl LinearSystem {
    /// [`ModalAnalysis::mode_visibility`] for a channel pair.
    pub fn mode_visibility(
        &self,
        modal: &ModalAnalysis,
        input: &Channel,
        output: &Channel,
    ) -> Result<Vec<f64>, LinearError> {
        let b = self.reduce_row(&input.row(self)?);
        let c = self.reduce_row(&output.row(self)?);
        modal.mode_visibility(&b, &c, output.order())
    }

    /// [`ModalAnalysis::residues_and_visibility`] for a channel pair.
    pub fn mode_residues_and_visibility(
        &self,
        modal: &ModalAnalysis,
        input: &Channel,
        output: &Channel,
    ) -> Result<(Vec<f64>, Vec<f64>), LinearError> {
        self.channel_mode_residues(modal, input, output)
            .map(|r| (r.abs, r.visibility))
    }

    /// [`ModalAnalysis::mode_residues`] for a channel pair.
    pub fn channel_mode_residues(
        &self,
        modal: &ModalAnalysis,
        input: &Channel,
        output: &Channel,
    ) -> Result<ModeResidues, LinearError> {
        let b = self.reduce_row(&input.row(self)?);
        let c = self.reduce_row(&output.row(self)?);
        modal.mode_residues(&b, &c, output.order())
    }

    /// [`ModalAnalysis::mode_peaks`] for a channel pair.
    pub fn mode_peaks(
        &self,
        modal: &ModalAnalysis,
        input: &Channel,
        output: &Channel,
    ) -> Result<Vec<f64>, LinearError> {
        let b = self.reduce_row(&input.row(self)?);
        let c = self.reduce_row(&output.row(self)?);
        Ok(modal.mode_peaks(&b, &c, output.order()))
    }

    /// FRF `output / input` at `freqs_hz`, using a modal analysis of this system.
    pub fn frf(
        &self,
        modal: &ModalAnalysis,
        input: &Channel,
        output: &Channel,
        freqs_hz: &[f64],
    ) -> Result<Vec<Complex64>, LinearError> {
        if !input.is_input() {
            return Err(super::ChannelError {
                name: input.name.clone(),
                problem: "is not an input (force or torque) channel".into(),
            }
            .into());
        }
        if output.is_input() {
            return Err(super::ChannelError {
                name: output.name.clone(),
                problem: "is not an output (motion) channel".into(),
            }
            .into());
        }
        let b = self.reduce_row(&input.row(self)?);
        let c = self.reduce_row(&output.row(self)?);
        modal.frf_rows(&b, &c, output.order(), freqs_hz)
    }

    /// Direct FRF by solving `(K − ω²M + iωC) x = b` per line (the reference for tests; O(n³)
    /// per line). Errors where the dynamic stiffness is singular.
    pub fn frf_direct(
        &self,
        b_r: &DVector<f64>,
        c_r: &DVector<f64>,
        order: u8,
        freqs_hz: &[f64],
    ) -> Result<Vec<Complex64>, LinearError> {
        let n = self.n_coords();
        freqs_hz
            .iter()
            .map(|&f| {
                let om = 2.0 * std::f64::consts::PI * f;
                let a = DMatrix::from_fn(n, n, |i, j| {
                    Complex64::new(
                        self.k[(i, j)] - om * om * self.m[(i, j)],
                        om * self.c[(i, j)],
                    )
                });
                let x = a.lu().solve(&b_r.map(|x| Complex64::new(x, 0.0))).ok_or(
                    LinearError::Eigen {
                        x_t: self.x_t,
                        message: format!("the dynamic stiffness is singular at {f} Hz"),
                    },
                )?;
                let h: Complex64 = (0..n).map(|i| c_r[i] * x[i]).sum();
                Ok(h * Complex64::new(0.0, om).powi(i32::from(order)))
            })
            .collect()
    }
}
