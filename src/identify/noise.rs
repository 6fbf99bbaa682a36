//! The noise of each FRF, estimated from the data themselves: the weight of every line in
//! LSCF and LSFD, and the yardstick the fit error of each channel is held against.
//!
//! **Model.** A measured FRF carries a relative error and an absolute floor (sensor noise,
//! quantisation, leakage; `DESIGN.md`, "What measured data look like"): the complex noise of
//! line `k` has the variance
//!
//! `σ_k² = r²·|H_k|² + f²`  (`r` relative, `f` the floor in the FRF's unit).
//!
//! **Estimate.** The fourth difference `d_k = h_k − 4h_{k+1} + 6h_{k+2} − 4h_{k+3} + h_{k+4}`
//! removes a locally smooth FRF (a cubic exactly; a resonance of `B` lines wide leaves
//! ~`24/B⁴` of its height) and keeps the noise, `E|d_k|² = Σ c_j² σ²_{k+j}` with
//! `Σ c_j² = 70`. `v_k = |d_k|²/70` is then, for complex Gaussian noise, exponentially
//! distributed with mean `μ_k = r²a_k + f²` (`a_k` the same combination of `|h|²`). `r²` and
//! `f²` are the maximum-likelihood estimate of this Gamma model (iteratively reweighted
//! least squares, weights `1/μ_k²`), started from the medians of quantile bins of `a_k` and
//! trimmed at `v_k > 6μ_k` (a resonance too sharp for the difference, a step), with the
//! trimmed mean corrected. Median- and trimming-based, so the few lines a sharp resonance
//! spoils do not move it.

use num_complex::Complex64;
use serde::Serialize;

/// Noise of one FRF: `σ(|H|) = √(r²|H|² + f²)` (complex standard deviation, `E|n|² = σ²`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct NoiseModel {
    /// Relative noise `r` [-].
    pub relative: f64,
    /// Absolute floor `f` (the FRF's unit).
    pub floor: f64,
}

impl NoiseModel {
    /// The noise standard deviation at a line of magnitude `h_abs`.
    #[must_use]
    pub fn sigma(&self, h_abs: f64) -> f64 {
        (self.relative * self.relative * h_abs * h_abs + self.floor * self.floor).sqrt()
    }
}

const C4: [f64; 5] = [1.0, -4.0, 6.0, -4.0, 1.0];
const GAIN: f64 = 70.0;
const TRIM: f64 = 6.0;

/// Estimate the noise model of the FRF `h` (lines in ascending frequency, about evenly
/// spaced). Lower bounds keep the weights finite on noise-free data: `r ≥ 1e-6`,
/// `f ≥ 1e-6·max|h|` (a floor far below any measurement's). Fewer than 12 lines: `r = 1 %` and `f = 0.1 %` of the largest `|h|`.
#[must_use]
pub fn estimate(h: &[Complex64]) -> NoiseModel {
    let hmax = h.iter().map(|z| z.norm()).fold(0.0, f64::max);
    let min_floor = 1e-6 * hmax.max(1e-300);
    if h.len() < 12 {
        return NoiseModel {
            relative: 0.01,
            floor: 1e-3 * hmax,
        };
    }
    let n = h.len() - 4;
    let mut v = Vec::with_capacity(n);
    let mut a = Vec::with_capacity(n);
    for k in 0..n {
        let mut d = Complex64::new(0.0, 0.0);
        let mut s = 0.0;
        for (j, c) in C4.iter().enumerate() {
            d += h[k + j] * *c;
            s += c * c * h[k + j].norm_sqr();
        }
        v.push(d.norm_sqr() / GAIN);
        a.push(s / GAIN);
    }
    // start: medians of quantile bins of a (median of an exponential = mean·ln 2)
    let mut idx: Vec<usize> = (0..n).collect();
    idx.sort_by(|&i, &j| a[i].total_cmp(&a[j]));
    let bins = 8.min(n / 8).max(1);
    let mut pts = Vec::new();
    for b in 0..bins {
        let chunk = &idx[b * n / bins..(b + 1) * n / bins];
        let mut vb: Vec<f64> = chunk.iter().map(|&i| v[i]).collect();
        let mut ab: Vec<f64> = chunk.iter().map(|&i| a[i]).collect();
        pts.push((median(&mut ab), median(&mut vb) / std::f64::consts::LN_2));
    }
    let w0: Vec<f64> = pts.iter().map(|p| 1.0 / p.1.max(1e-300).powi(2)).collect();
    let (mut p, mut q) = wls(
        &pts.iter().map(|x| x.0).collect::<Vec<_>>(),
        &pts.iter().map(|x| x.1).collect::<Vec<_>>(),
        &w0,
    );
    // Gamma ML by IRLS with trimming; the trimmed exponential's mean is
    // (1 − (1+T)e^{−T})/(1 − e^{−T}) of the untrimmed one
    let tf = (1.0 - (1.0 + TRIM) * (-TRIM).exp()) / (1.0 - (-TRIM).exp());
    for _ in 0..30 {
        let (mut xs, mut ys, mut ws) = (Vec::new(), Vec::new(), Vec::new());
        for k in 0..n {
            let mu = (p * a[k] + q).max(1e-300);
            if v[k] <= TRIM * mu {
                xs.push(a[k]);
                ys.push(v[k] / tf);
                ws.push(1.0 / (mu * mu));
            }
        }
        if xs.len() < 4 {
            break;
        }
        let (p1, q1) = wls(&xs, &ys, &ws);
        let done = (p1 - p).abs() <= 1e-6 * p.abs().max(1e-300)
            && (q1 - q).abs() <= 1e-6 * q.abs().max(1e-300);
        p = p1;
        q = q1;
        if done {
            break;
        }
    }
    NoiseModel {
        relative: p.max(0.0).sqrt().max(1e-6),
        floor: q.max(0.0).sqrt().max(min_floor),
    }
}

/// Weighted least squares of `y ≈ p·x + q` with `p, q ≥ 0`.
fn wls(x: &[f64], y: &[f64], w: &[f64]) -> (f64, f64) {
    let (mut sw, mut sx, mut sy, mut sxx, mut sxy) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for ((&x, &y), &w) in x.iter().zip(y).zip(w) {
        sw += w;
        sx += w * x;
        sy += w * y;
        sxx += w * x * x;
        sxy += w * x * y;
    }
    let det = sw * sxx - sx * sx;
    let (p, q) = if det.abs() > 1e-14 * sw * sxx {
        ((sw * sxy - sx * sy) / det, (sxx * sy - sx * sxy) / det)
    } else {
        (0.0, sy / sw.max(1e-300))
    };
    if p >= 0.0 && q >= 0.0 {
        (p, q)
    } else if p < 0.0 {
        (0.0, (sy / sw.max(1e-300)).max(0.0))
    } else {
        ((sxy / sxx.max(1e-300)).max(0.0), 0.0)
    }
}

pub(crate) fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::excite::SplitMix64;

    /// A single 2 %-damped resonance on 2000 lines with 1.5 % relative noise and a floor of
    /// 0.2 % of its peak: the floor is recovered within 10 %, the relative part (which only
    /// the few lines near the peak show) within 20 % (measured: up to 10.5 %).
    #[test]
    fn recovers_relative_noise_and_floor() {
        for seed in 1..=5 {
            let mut rng = SplitMix64::new(seed);
            let (wn, zeta) = (std::f64::consts::TAU * 300.0, 0.02);
            let h0: Vec<Complex64> = (0..2000)
                .map(|k| {
                    let w = std::f64::consts::TAU * (50.0 + 0.5 * k as f64);
                    Complex64::new(wn * wn - w * w, 2.0 * zeta * wn * w).inv()
                })
                .collect();
            let hmax = h0.iter().map(|z| z.norm()).fold(0.0, f64::max);
            let floor = 2e-3 * hmax;
            let h: Vec<Complex64> = h0
                .iter()
                .map(|z| {
                    let s = (0.015 * 0.015 * z.norm_sqr() + floor * floor).sqrt() / 2f64.sqrt();
                    z + Complex64::new(s * rng.next_gaussian(), s * rng.next_gaussian())
                })
                .collect();
            let m = estimate(&h);
            assert!((m.relative / 0.015 - 1.0).abs() < 0.2, "{m:?}");
            assert!((m.floor / floor - 1.0).abs() < 0.1, "{m:?} vs {floor}");
        }
    }
}
