//! Flat modal damping: the same damping ratio ζ in every elastic mode, as modal tests of
//! machine structures with bolted joints and guideways show (DESIGN.md, "What measured data
//! look like"), instead of the element dampers' law (`c = k·τ`, damping that grows with
//! frequency).
//!
//! With real modes Φ of the conservative part, mass-normalised (`ΦᵀMΦ = I`), the damping
//! matrix `C = M Φ D Φᵀ M` with `D = diag(2 ζ ω_k)` gives `ΦᵀCΦ = D` exactly: classical
//! (proportional) damping with ratio ζ per mode (Caughey & O'Kelly 1965; Clough & Penzien,
//! *Dynamics of Structures*, §12-5, "superposition of modal damping matrices"). Rigid-body
//! (mechanism) modes keep the damping the model's own `C` gives them (the viscous friction of
//! the drive's free motion), so the mechanism mode stays overdamped, not defective.

use super::{LinearError, LinearSystem};
use crate::linalg::generalized_symmetric_eigen;
use nalgebra::DMatrix;

impl LinearSystem {
    /// This system with its damping replaced by flat modal damping of ratio `zeta` in every
    /// elastic mode (module docs). `zeta` must be in (0, 1).
    pub fn with_flat_modal_damping(&self, zeta: f64) -> Result<LinearSystem, LinearError> {
        let err = |message: String| LinearError::Eigen {
            x_t: self.x_t,
            message,
        };
        if !(zeta > 0.0 && zeta < 1.0) {
            return Err(err(format!(
                "flat modal damping ratio {zeta}: expected a value in (0, 1)"
            )));
        }
        let shift = (2.0 * std::f64::consts::PI).powi(2);
        let re = generalized_symmetric_eigen(&self.k_conservative, &self.m, shift)
            .map_err(|e| err(e.to_string()))?;
        let phi = &re.eigenvectors;
        let lmax = re.eigenvalues.amax();
        let n = self.n_coords();
        let c_eta_own = phi.transpose() * &self.c * phi;
        let mut d = DMatrix::zeros(n, n);
        for i in 0..n {
            let l = re.eigenvalues[i];
            if l.abs() < 1e-9 * lmax {
                // rigid-body mode: its own damping, uncoupled from the elastic modes
                d[(i, i)] = c_eta_own[(i, i)];
            } else {
                d[(i, i)] = 2.0 * zeta * l.abs().sqrt();
            }
        }
        let mphi = &self.m * phi;
        let mut out = self.clone();
        out.c = &mphi * d * mphi.transpose();
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use crate::linear::{LinearDrive, LinearOptions};

    /// Every listed mode of the damped analysis has ratio ζ (the classical-damping identity
    /// `ΦᵀCΦ = diag(2ζω)`), and the frequencies are those of the conservative system: a
    /// limit the element dampers never give (their ζ grows with frequency).
    #[test]
    fn every_elastic_mode_gets_the_flat_ratio() {
        let model = crate::model::samples::default_drive();
        let lin = LinearDrive::new(&model, &LinearOptions::default()).unwrap();
        let sys = lin.at(0.2).unwrap();
        let flat = sys.with_flat_modal_damping(0.015).unwrap();
        let a = flat.modes_below(2000.0).unwrap();
        assert!(a.modes.len() >= 8);
        for m in &a.modes {
            // non-symmetric thrust torque is off by default: classical damping is exact
            assert!(
                (m.damping_ratio - 0.015).abs() < 1e-6,
                "{} Hz: ζ = {}",
                m.freq_hz,
                m.damping_ratio
            );
        }
        // classical damping keeps the undamped natural frequencies: |s| = ω_n exactly
        for m in &a.modes {
            let near = a
                .undamped_hz
                .iter()
                .map(|f| (f / m.freq_hz - 1.0).abs())
                .fold(f64::INFINITY, f64::min);
            assert!(near < 1e-6, "{} Hz: nearest undamped {near}", m.freq_hz);
        }
        assert!(sys.with_flat_modal_damping(0.0).is_err());
        assert!(sys.with_flat_modal_damping(f64::NAN).is_err());
    }
}
