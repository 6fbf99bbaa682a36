//! Mode shapes from the identified residues: one complex value per measured DOF, scaled to unit
//! modal mass where a driving point exists; MAC and autoMAC; complexity (MPC, MPD).
//!
//! With the pole-residue model `H_ij(ω) = Σ_r A_ij,r/(iω − s_r) + conj` of a receptance, a
//! mode of unit modal mass has `A_ij,r = φ_i,r φ_j,r / (2iω_d,r)` (ω_d = Im s). A mobility's or
//! accelerance's residue is `s` or `s²` times the receptance's, so `A/sⁿ` (n the output's
//! derivative order) is used. The roving set is the DOFs that vary over the channels sharing
//! the other end: one reference and several responses (roving accelerometer, shapes over the
//! responses) or one response and several references (roving hammer, by reciprocity shapes
//! over the references); with several of each, the column of the reference with the most
//! channels. If the fixed DOF is among the roving ones (the driving point `p`),
//! `φ_p = √(2iω_d A_pp)` and `φ_i = 2iω_d A_ip / φ_p`; otherwise the shape is the residues,
//! normalised to the largest.
//!
//! # References
//! * D. J. Ewins, *Modal Testing: Theory, Practice and Application*, 2nd ed., 2000, §2.7, §4.
//! * R. J. Allemang, "The modal assurance criterion – twenty years of use and abuse", Sound and
//!   Vibration 37(8), 2003 (MAC).
//! * R. S. Pappa, K. B. Elliott, A. Schenk, "Consistent-mode indicator for the eigensystem
//!   realization algorithm", J. Guidance 16(5), 1993 (MPC); E. Reynders, J. Houbrechts,
//!   G. De Roeck, "Fully automated (operational) modal analysis", MSSP 29, 2012 (MPD).

use super::{PositionFrfs, PositionModal};
use num_complex::Complex64;
use serde::Serialize;
use std::f64::consts::TAU;

/// The shape of one mode.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModeShape {
    /// Mode number (1-based, ascending frequency).
    pub mode: usize,
    /// Natural frequency \[Hz\].
    pub freq_hz: f64,
    /// Damping ratio.
    pub damping_ratio: f64,
    /// Receptance residues `A/sⁿ` per roving DOF, as `[re, im]`.
    pub residues: Vec<[f64; 2]>,
    /// Shape per roving DOF as `[re, im]`: unit modal mass if `ModalShapes::driving_point`,
    /// else the residues over the largest one.
    pub shape: Vec<[f64; 2]>,
    /// Modal phase collinearity, 0..1 (1: a real mode).
    pub mpc: f64,
    /// Mean phase deviation from the shape's principal direction \[deg\] (0: a real mode).
    pub mpd_deg: f64,
}

/// Mode shapes of all modes of one identification.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModalShapes {
    /// The DOF at the fixed end (the common reference or response).
    pub fixed_dof: String,
    /// Whether the roving DOFs are responses (`true`) or references.
    pub roving_responses: bool,
    /// The roving DOFs, in order of the data's channels.
    pub dofs: Vec<String>,
    /// The channel (`input→output`) of each roving DOF.
    pub channels: Vec<String>,
    /// Index in `dofs` of the driving point (fixed DOF = roving DOF), if measured.
    pub driving_point: Option<usize>,
    /// The shapes, one per identified mode.
    pub modes: Vec<ModeShape>,
    /// `auto_mac[a][b]`: MAC of modes a and b.
    pub auto_mac: Vec<Vec<f64>>,
}

/// A channel name's DOF: the name without a `.disp`/`.vel`/`.accel`/`.force` suffix.
fn dof_of(name: &str) -> &str {
    match name.rsplit_once('.') {
        Some((d, "disp" | "vel" | "accel" | "force")) => d,
        _ => name,
    }
}

/// MAC of two shapes: `|aᴴb|² / (aᴴa · bᴴb)` (0 if either is zero).
#[must_use]
pub fn mac(a: &[Complex64], b: &[Complex64]) -> f64 {
    let ab: Complex64 = a.iter().zip(b).map(|(x, y)| x.conj() * y).sum();
    let aa: f64 = a.iter().map(Complex64::norm_sqr).sum();
    let bb: f64 = b.iter().map(Complex64::norm_sqr).sum();
    if aa > 0.0 && bb > 0.0 {
        ab.norm_sqr() / (aa * bb)
    } else {
        0.0
    }
}

/// The 2×2 moments `Sxx, Syy, Sxy` of a shape's real and imaginary parts and their
/// eigenvalues (larger first) and principal direction.
fn principal(phi: &[Complex64]) -> ((f64, f64), (f64, f64)) {
    let sxx: f64 = phi.iter().map(|z| z.re * z.re).sum();
    let syy: f64 = phi.iter().map(|z| z.im * z.im).sum();
    let sxy: f64 = phi.iter().map(|z| z.re * z.im).sum();
    let m = 0.5 * (sxx + syy);
    let d = (0.25 * (sxx - syy).powi(2) + sxy * sxy).sqrt();
    let theta = 0.5 * (2.0 * sxy).atan2(sxx - syy);
    ((m + d, m - d), (theta.cos(), theta.sin()))
}

/// Modal phase collinearity `((λ₁ − λ₂)/(λ₁ + λ₂))²` of the moments of Re φ and Im φ: 1 for a
/// real (monophase) shape, 0 for a circular one.
#[must_use]
pub fn mpc(phi: &[Complex64]) -> f64 {
    let ((l1, l2), _) = principal(phi);
    if l1 + l2 > 0.0 {
        ((l1 - l2) / (l1 + l2)).powi(2)
    } else {
        1.0
    }
}

/// Mean phase deviation \[deg\]: the `|φ_i|`-weighted mean angle between each component and
/// the shape's principal direction (folded into 0..90°).
#[must_use]
pub fn mpd_deg(phi: &[Complex64]) -> f64 {
    let (_, (c, s)) = principal(phi);
    let (mut num, mut den) = (0.0, 0.0);
    for z in phi {
        let r = z.norm();
        if r == 0.0 {
            continue;
        }
        let cosang = ((z.re * c + z.im * s) / r).abs().min(1.0);
        num += r * cosang.acos().to_degrees();
        den += r;
    }
    if den > 0.0 {
        num / den
    } else {
        0.0
    }
}

/// The shapes of `result` (identified from `data`), or `None` if no two channels share a DOF
/// (nothing to draw a shape over).
#[must_use]
pub fn mode_shapes(result: &PositionModal, data: &PositionFrfs) -> Option<ModalShapes> {
    let ch = &data.channels;
    // group by reference: the reference with the most channels
    let count = |f: &dyn Fn(&super::FrfChannel) -> String| {
        let mut best: Option<(String, usize)> = None;
        for c in ch {
            let k = f(c);
            let n = ch.iter().filter(|d| f(d) == k).count();
            if best.as_ref().is_none_or(|b| n > b.1) {
                best = Some((k, n));
            }
        }
        best.expect("channels")
    };
    if ch.is_empty() {
        return None;
    }
    let by_ref = count(&|c| dof_of(&c.input).to_string());
    let by_rsp = count(&|c| dof_of(&c.output).to_string());
    let roving_responses = by_ref.1 >= by_rsp.1;
    let (fixed, n) = if roving_responses { by_ref } else { by_rsp };
    if n < 2 {
        return None;
    }
    let idx: Vec<usize> = (0..ch.len())
        .filter(|&i| {
            let d = if roving_responses {
                dof_of(&ch[i].input)
            } else {
                dof_of(&ch[i].output)
            };
            d == fixed
        })
        .collect();
    let dofs: Vec<String> = idx
        .iter()
        .map(|&i| {
            if roving_responses {
                dof_of(&ch[i].output).to_string()
            } else {
                dof_of(&ch[i].input).to_string()
            }
        })
        .collect();
    let channels: Vec<String> = idx.iter().map(|&i| ch[i].name()).collect();
    let driving_point = dofs.iter().position(|d| *d == fixed);
    let mut modes = Vec::new();
    let mut raw = Vec::new();
    for (k, m) in result.modes.iter().enumerate() {
        let wn = TAU * m.freq_hz;
        let s = Complex64::new(
            -m.damping_ratio * wn,
            wn * (1.0 - m.damping_ratio.powi(2)).sqrt(),
        );
        let res: Vec<Complex64> = idx
            .iter()
            .map(|&i| {
                let name = ch[i].name();
                m.channels.iter().find(|p| p.channel == name).map_or(
                    Complex64::new(0.0, 0.0),
                    |p| {
                        Complex64::from_polar(p.residue_abs, p.residue_phase)
                            / s.powi(i32::from(ch[i].output_order()))
                    },
                )
            })
            .collect();
        let two_iwd = Complex64::new(0.0, 2.0 * s.im);
        let shape: Vec<Complex64> = match driving_point {
            Some(p) if res[p].norm() > 0.0 => {
                let phi_p = (two_iwd * res[p]).sqrt();
                res.iter().map(|a| two_iwd * a / phi_p).collect()
            }
            _ => {
                let big = res
                    .iter()
                    .copied()
                    .max_by(|a, b| a.norm().total_cmp(&b.norm()))
                    .unwrap_or(Complex64::new(1.0, 0.0));
                let big = if big.norm() > 0.0 {
                    big
                } else {
                    Complex64::new(1.0, 0.0)
                };
                res.iter().map(|a| a / big).collect()
            }
        };
        let pair = |v: &[Complex64]| v.iter().map(|z| [z.re, z.im]).collect();
        modes.push(ModeShape {
            mode: k + 1,
            freq_hz: m.freq_hz,
            damping_ratio: m.damping_ratio,
            residues: pair(&res),
            shape: pair(&shape),
            mpc: mpc(&shape),
            mpd_deg: mpd_deg(&shape),
        });
        raw.push(shape);
    }
    let auto_mac = raw
        .iter()
        .map(|a| raw.iter().map(|b| mac(a, b)).collect())
        .collect();
    Some(ModalShapes {
        fixed_dof: fixed,
        roving_responses,
        dofs,
        channels,
        driving_point,
        modes,
        auto_mac,
    })
}

impl ModalShapes {
    /// The shape of mode `k` (0-based) as complex numbers.
    #[must_use]
    pub fn shape(&self, k: usize) -> Vec<Complex64> {
        self.modes[k]
            .shape
            .iter()
            .map(|z| Complex64::new(z[0], z[1]))
            .collect()
    }

    /// `mode,freq_hz,damping_ratio,dof,channel,re,im,abs,phase_deg,residue_re,residue_im`, one
    /// line per mode and DOF.
    #[must_use]
    pub fn csv(&self) -> String {
        use std::fmt::Write;
        let mut s = String::from(
            "mode,freq_hz,damping_ratio,dof,channel,re,im,abs,phase_deg,residue_re,residue_im\n",
        );
        for m in &self.modes {
            for (d, ((z, a), c)) in self
                .dofs
                .iter()
                .zip(m.shape.iter().zip(&m.residues).zip(&self.channels))
            {
                let v = Complex64::new(z[0], z[1]);
                let _ = writeln!(
                    s,
                    "{},{},{},{d},{c},{:e},{:e},{:e},{},{:e},{:e}",
                    m.mode,
                    m.freq_hz,
                    m.damping_ratio,
                    z[0],
                    z[1],
                    v.norm(),
                    v.arg().to_degrees(),
                    a[0],
                    a[1]
                );
            }
        }
        s
    }

    /// The autoMAC as CSV: a header of mode frequencies, one row per mode.
    #[must_use]
    pub fn auto_mac_csv(&self) -> String {
        use std::fmt::Write;
        let mut s = String::from("mode,freq_hz");
        for m in &self.modes {
            let _ = write!(s, ",{:.2}Hz", m.freq_hz);
        }
        s.push('\n');
        for (m, row) in self.modes.iter().zip(&self.auto_mac) {
            let _ = write!(s, "{},{}", m.mode, m.freq_hz);
            for v in row {
                let _ = write!(s, ",{v:.4}");
            }
            s.push('\n');
        }
        s
    }
}

/// A plain-text table of the shapes: per mode its MPC, MPD and the shape per DOF
/// (magnitude and phase), then the autoMAC.
#[must_use]
pub fn shapes_table(sh: &ModalShapes) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let scale = if sh.driving_point.is_some() {
        format!("unit modal mass, driving point {}", sh.fixed_dof)
    } else {
        "largest component 1 (no driving point)".into()
    };
    let _ = writeln!(
        s,
        "\nmode shapes over the {} ({}; {scale})",
        if sh.roving_responses {
            "responses"
        } else {
            "references"
        },
        sh.dofs.join(", ")
    );
    let _ = write!(s, "  mode   freq [Hz]    MPC  MPD [°]");
    for d in &sh.dofs {
        let _ = write!(s, "  {d:>20}");
    }
    s.push('\n');
    for m in &sh.modes {
        let _ = write!(
            s,
            "  {:>4}  {:>10.3}  {:>5.3}  {:>7.2}",
            m.mode, m.freq_hz, m.mpc, m.mpd_deg
        );
        for z in &m.shape {
            let v = Complex64::new(z[0], z[1]);
            let _ = write!(s, "  {:>10.3e} {:>+8.1}°", v.norm(), v.arg().to_degrees());
        }
        s.push('\n');
    }
    let _ = writeln!(s, "\nautoMAC");
    let _ = write!(s, "  mode");
    for m in &sh.modes {
        let _ = write!(s, " {:>6}", m.mode);
    }
    s.push('\n');
    for (m, row) in sh.modes.iter().zip(&sh.auto_mac) {
        let _ = write!(s, "  {:>4}", m.mode);
        for v in row {
            let _ = write!(s, " {v:>6.3}");
        }
        s.push('\n');
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mac_mpc_mpd_of_known_vectors() {
        let a = [Complex64::new(1.0, 0.0), Complex64::new(-2.0, 0.0)];
        let b = [Complex64::new(0.0, 3.0), Complex64::new(0.0, -6.0)];
        assert!((mac(&a, &b) - 1.0).abs() < 1e-15);
        let c = [Complex64::new(2.0, 0.0), Complex64::new(1.0, 0.0)];
        assert!(mac(&a, &c).abs() < 1e-15);
        // a real shape rotated by any phase is collinear
        let r: Vec<Complex64> = a
            .iter()
            .map(|z| z * Complex64::from_polar(1.0, 0.7))
            .collect();
        assert!((mpc(&r) - 1.0).abs() < 1e-12 && mpd_deg(&r) < 1e-6);
        // components 90° apart, equal size: MPC 0, MPD 45°
        let q = [Complex64::new(1.0, 0.0), Complex64::new(0.0, 1.0)];
        assert!(mpc(&q).abs() < 1e-12);
        assert!((mpd_deg(&q) - 45.0).abs() < 1e-9);
    }
}
