//! Synthetic FRFs as a modal test delivers them (`DESIGN.md`, "What measured data look
//! like"), shared by the identification tests, the benchmark and the sdypy-EMA cross-check;
//! independent of `diagnose::synth`. Not part of the stable API.
//!
//! One draw is one table position: three driving-point channels (`motor.torque→motor.angle`,
//! `table.force.x→table.disp.x`, `table.force.y→table.disp.y`) on `10–1500 Hz` at `0.5 Hz`,
//! a closed-form sum of real modes with **flat modal damping** (Ewins, *Modal Testing*, 2nd
//! ed., Eq. 2.70: `H_pp = Σ_r c_pr/(ω_r² − ω² + 2iζω_rω)`), a rigid-body mass line
//! `−1/(Jω²)` in the first two channels, one mode above the band, and complex Gaussian noise
//! of `1.5 %` of `|H|` plus an **absolute floor of 0.2 % of each FRF's maximum**.
//!
//! The modes are drawn at random per seed, not shaped: 9–12 "base" modes log-uniform in
//! 20–1450 Hz (at least 8 % apart), each with a peak height per channel log-uniform over
//! 2.7 decades of the channel's scale (and a 30 % chance per channel of being 100× weaker:
//! a node), plus two **close pairs**: a companion 3–5 % from a base mode, visible where the
//! base mode is 100× weaker and 100× weaker where the base mode dominates.

use super::{FrfChannel, PositionFrfs};
use crate::excite::SplitMix64;
use num_complex::Complex64;
use std::f64::consts::TAU;

/// One true mode of a draw.
#[derive(Debug, Clone, PartialEq)]
pub struct TrueMode {
    /// Natural frequency \[Hz\].
    pub freq_hz: f64,
    /// Damping ratio.
    pub damping_ratio: f64,
    /// Modal constant per channel (`c` of `c/(ω_r² − ω² + 2iζω_rω)`).
    pub modal_constant: Vec<f64>,
    /// Peak of the mode's own term `c/(2ζω_r ω_d)` over the channel's absolute floor.
    pub peak_over_floor: Vec<f64>,
    /// The same peak over the channel's whole noise at the line nearest the mode (complex
    /// standard deviation: the relative part of the exact `|H|` there and the floor). Below
    /// the floor's count where the FRF is large: a mode beside a mass line or on a strong
    /// neighbour's flank is hidden by the relative noise.
    pub peak_over_noise: Vec<f64>,
    /// One of a close pair (3–5 % apart).
    pub close: bool,
}

impl TrueMode {
    /// Largest peak-over-floor over the channels.
    #[must_use]
    pub fn best_over_floor(&self) -> f64 {
        self.peak_over_floor.iter().copied().fold(0.0, f64::max)
    }
    /// Largest peak-over-noise over the channels.
    #[must_use]
    pub fn best_over_noise(&self) -> f64 {
        self.peak_over_noise.iter().copied().fold(0.0, f64::max)
    }
}

/// A draw: the data and the truth.
#[derive(Debug, Clone)]
pub struct Draw {
    /// The noisy FRFs.
    pub data: PositionFrfs,
    /// The noise-free FRFs.
    pub exact: PositionFrfs,
    /// The modes inside the band, ascending.
    pub modes: Vec<TrueMode>,
    /// Absolute floor per channel (complex standard deviation).
    pub floor: Vec<f64>,
}

/// The channel pairs of a draw.
pub const CHANNELS: [(&str, &str); 3] = [
    ("motor.torque", "motor.angle"),
    ("table.force.x", "table.disp.x"),
    ("table.force.y", "table.disp.y"),
];

/// Noise and band of the draws.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spec {
    /// First line \[Hz\] (default 10).
    pub f_lo: f64,
    /// Last line \[Hz\] (default 1500).
    pub f_hi: f64,
    /// Line spacing \[Hz\] (default 0.5).
    pub df: f64,
    /// Flat modal damping (default 0.015).
    pub zeta: f64,
    /// Relative noise (default 0.015).
    pub relative: f64,
    /// Floor as a fraction of each FRF's maximum (default 0.002).
    pub floor_fraction: f64,
}

impl Default for Spec {
    fn default() -> Self {
        Self {
            f_lo: 10.0,
            f_hi: 1500.0,
            df: 0.5,
            zeta: 0.015,
            relative: 0.015,
            floor_fraction: 0.002,
        }
    }
}

fn uniform(rng: &mut SplitMix64, a: f64, b: f64) -> f64 {
    a + (b - a) * rng.next_f64()
}

/// Draw one position's data with the default [`Spec`].
#[must_use]
pub fn draw(seed: u64, position_m: f64) -> Draw {
    draw_with(seed, position_m, &Spec::default())
}

/// Draw one position's data.
#[must_use]
pub fn draw_with(seed: u64, position_m: f64, spec: &Spec) -> Draw {
    let mut rng = SplitMix64::new(seed.wrapping_mul(0x9E37_79B9).wrapping_add(17));
    let scale = [1e-5, 1e-7, 1e-7];
    // base modes
    let n_base = 9 + (rng.next_f64() * 4.0) as usize;
    let mut freqs: Vec<f64> = Vec::new();
    let mut guard = 0;
    while freqs.len() < n_base && guard < 10_000 {
        guard += 1;
        let f = (uniform(&mut rng, 20f64.ln(), 1450f64.ln())).exp();
        if freqs.iter().all(|g| (f / g - 1.0).abs() > 0.08) {
            freqs.push(f);
        }
    }
    freqs.sort_by(f64::total_cmp);
    // peak heights per channel, in units of the channel scale
    let mut peaks: Vec<Vec<f64>> = freqs
        .iter()
        .map(|_| {
            (0..3)
                .map(|_| {
                    let p = 10f64.powf(uniform(&mut rng, -2.7, 0.0));
                    if rng.next_f64() < 0.3 {
                        p * 1e-2
                    } else {
                        p
                    }
                })
                .collect()
        })
        .collect();
    let mut close = vec![false; freqs.len()];
    // two close pairs on distinct base modes (not the lowest: 3–5 % of 20 Hz is 1–2 lines)
    let mut used = Vec::new();
    for _ in 0..2 {
        let mut i = 1 + (rng.next_f64() * (freqs.len() - 1) as f64) as usize;
        i = i.min(freqs.len() - 1);
        if used.contains(&i) {
            i = (i + 1..freqs.len())
                .chain(1..i)
                .find(|j| !used.contains(j))
                .unwrap_or(i);
        }
        used.push(i);
        let sign = if rng.next_f64() < 0.5 { -1.0 } else { 1.0 };
        let f_c = freqs[i] * (1.0 + sign * uniform(&mut rng, 0.03, 0.05));
        let dom = (rng.next_f64() * 3.0) as usize % 3;
        // the base mode dominates channel `dom`, 100× weaker elsewhere
        for (p, v) in peaks[i].iter_mut().enumerate() {
            *v = if p == dom {
                1.0
            } else {
                10f64.powf(uniform(&mut rng, -2.4, -1.3)) * 1e-2
            };
        }
        let comp: Vec<f64> = (0..3)
            .map(|p| {
                let v = 10f64.powf(uniform(&mut rng, -2.4, -1.3));
                if p == dom {
                    v * 1e-2
                } else {
                    v
                }
            })
            .collect();
        close[i] = true;
        freqs.push(f_c);
        peaks.push(comp);
        close.push(true);
    }
    // one mode above the band
    let f_above = spec.f_hi * uniform(&mut rng, 1.15, 1.6);
    freqs.push(f_above);
    peaks.push((0..3).map(|_| uniform(&mut rng, 0.05, 0.5)).collect());
    close.push(false);
    // mass line of the rigid-body mode at the first line: 0.3–3× the channel scale
    let mass: Vec<f64> = (0..3)
        .map(|p| {
            if p < 2 {
                10f64.powf(uniform(&mut rng, -0.5, 0.5)) * scale[p]
            } else {
                0.0
            }
        })
        .collect();
    let zeta = spec.zeta;
    let n = ((spec.f_hi - spec.f_lo) / spec.df).round() as usize + 1;
    let f: Vec<f64> = (0..n).map(|k| spec.f_lo + k as f64 * spec.df).collect();
    let wd = |fr: f64| TAU * fr * (1.0 - zeta * zeta).sqrt();
    let consts: Vec<Vec<f64>> = freqs
        .iter()
        .zip(&peaks)
        .map(|(&fr, pk)| {
            (0..3)
                .map(|p| pk[p] * scale[p] * 2.0 * zeta * TAU * fr * wd(fr))
                .collect()
        })
        .collect();
    let w_lo = TAU * spec.f_lo;
    let exact: Vec<Vec<Complex64>> = (0..3)
        .map(|p| {
            f.iter()
                .map(|&fk| {
                    let w = TAU * fk;
                    let modal: Complex64 = freqs
                        .iter()
                        .zip(&consts)
                        .map(|(&fr, c)| {
                            let wr = TAU * fr;
                            c[p] / Complex64::new(wr * wr - w * w, 2.0 * zeta * wr * w)
                        })
                        .sum();
                    modal - mass[p] * (w_lo * w_lo) / (w * w)
                })
                .collect()
        })
        .collect();
    let floor: Vec<f64> = exact
        .iter()
        .map(|h| spec.floor_fraction * h.iter().map(|z| z.norm()).fold(0.0, f64::max))
        .collect();
    // complex standard deviation of the noise on a line of exact value `z`, floor `fl`
    let noise_sd =
        |z: Complex64, fl: f64| (spec.relative * spec.relative * z.norm_sqr() + fl * fl).sqrt();
    let noisy: Vec<Vec<Complex64>> = exact
        .iter()
        .zip(&floor)
        .map(|(h, &fl)| {
            h.iter()
                .map(|z| {
                    let s = noise_sd(*z, fl) / 2f64.sqrt();
                    z + Complex64::new(s * rng.next_gaussian(), s * rng.next_gaussian())
                })
                .collect()
        })
        .collect();
    let mk = |hs: &[Vec<Complex64>]| PositionFrfs {
        position_m,
        channels: CHANNELS
            .iter()
            .zip(hs)
            .map(|((i, o), h)| FrfChannel {
                input: (*i).into(),
                output: (*o).into(),
                freq_hz: f.clone(),
                h: h.clone(),
            })
            .collect(),
    };
    let mut modes: Vec<TrueMode> = freqs
        .iter()
        .zip(&consts)
        .zip(&close)
        .filter(|((&fr, _), _)| fr > spec.f_lo && fr < spec.f_hi)
        .map(|((&fr, c), &cl)| {
            // the mode's own peak per channel, and the line nearest it
            let peak: Vec<f64> = (0..3)
                .map(|p| c[p] / (2.0 * zeta * TAU * fr * wd(fr)))
                .collect();
            let k = (((fr - spec.f_lo) / spec.df).round() as usize).min(n - 1);
            TrueMode {
                freq_hz: fr,
                damping_ratio: zeta,
                modal_constant: c.clone(),
                peak_over_floor: (0..3).map(|p| peak[p] / floor[p]).collect(),
                peak_over_noise: (0..3)
                    .map(|p| peak[p] / noise_sd(exact[p][k], floor[p]))
                    .collect(),
                close: cl,
            }
        })
        .collect();
    modes.sort_by(|a, b| a.freq_hz.total_cmp(&b.freq_hz));
    Draw {
        data: mk(&noisy),
        exact: mk(&exact),
        modes,
        floor,
    }
}

/// How a result compares with the truth of a draw.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Score {
    /// True modes ≥ `required_over_floor` over the floor in some channel.
    pub required: usize,
    /// … of them identified.
    pub found: usize,
    /// Identified modes that match no true mode.
    pub spurious: usize,
    /// The required modes missed: (frequency, best peak over floor).
    pub missed: Vec<(f64, f64)>,
    /// Relative frequency and damping errors of the found required modes, with their best
    /// peak over the floor.
    pub errors: Vec<(f64, f64, f64)>,
    /// Required modes that the data can show: no other true mode within [`MATCH_RADIUS`]
    /// (1 %, a third of the half-power band at ζ = 1.5 %: one pole can only match one of two
    /// such modes) and as far over the whole noise as required over the floor
    /// ([`TrueMode::peak_over_noise`]).
    pub detectable: usize,
    /// … of them identified.
    pub detectable_found: usize,
}

/// Largest relative distance of an identified mode from the true mode it is found as.
pub const MATCH_RADIUS: f64 = 0.01;

/// Match identified modes `(freq, damping)` with the truth: a true mode is found if an
/// identified mode lies within 1 % and nearer to it than to any other true mode.
#[must_use]
pub fn score(truth: &[TrueMode], identified: &[(f64, f64)], required_over_floor: f64) -> Score {
    let mut s = Score::default();
    let nearest_true = |f: f64| {
        (0..truth.len())
            .min_by(|&a, &b| {
                (truth[a].freq_hz / f - 1.0)
                    .abs()
                    .total_cmp(&(truth[b].freq_hz / f - 1.0).abs())
            })
            .filter(|&i| (truth[i].freq_hz / f - 1.0).abs() < MATCH_RADIUS)
    };
    let mut matched = vec![None::<usize>; truth.len()];
    for (j, &(f, _)) in identified.iter().enumerate() {
        match nearest_true(f) {
            Some(i) => {
                let better = matched[i].is_none_or(|k: usize| {
                    (identified[k].0 - truth[i].freq_hz).abs() > (f - truth[i].freq_hz).abs()
                });
                if better {
                    if matched[i].is_some() {
                        s.spurious += 1;
                    }
                    matched[i] = Some(j);
                } else {
                    s.spurious += 1;
                }
            }
            None => s.spurious += 1,
        }
    }
    for (i, t) in truth.iter().enumerate() {
        if t.best_over_floor() >= required_over_floor {
            s.required += 1;
            match matched[i] {
                Some(j) => {
                    s.found += 1;
                    s.errors.push((
                        identified[j].0 / t.freq_hz - 1.0,
                        identified[j].1 / t.damping_ratio - 1.0,
                        t.best_over_floor(),
                    ));
                }
                None => s.missed.push((t.freq_hz, t.best_over_floor())),
            }
            let alone = truth
                .iter()
                .enumerate()
                .all(|(k, o)| k == i || (o.freq_hz / t.freq_hz - 1.0).abs() >= MATCH_RADIUS);
            if alone && t.best_over_noise() >= required_over_floor {
                s.detectable += 1;
                s.detectable_found += usize::from(matched[i].is_some());
            }
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mode(freq_hz: f64, over_floor: f64, over_noise: f64) -> TrueMode {
        TrueMode {
            freq_hz,
            damping_ratio: 0.015,
            modal_constant: vec![1.0],
            peak_over_floor: vec![over_floor],
            peak_over_noise: vec![over_noise],
            close: false,
        }
    }

    #[test]
    fn a_mode_the_data_cannot_show_is_required_but_not_detectable() {
        let truth = [
            mode(100.0, 50.0, 20.0),
            // 0.3 % from the next: one pole can match only one of them
            mode(300.0, 30.0, 10.0),
            mode(300.9, 8.0, 6.0),
            // over the floor, hidden by the relative noise
            mode(600.0, 6.0, 2.0),
        ];
        let s = score(&truth, &[(100.1, 0.015), (300.2, 0.015)], 4.0);
        assert_eq!((s.required, s.found), (4, 2));
        assert_eq!((s.detectable, s.detectable_found), (1, 1));
    }

    #[test]
    fn the_whole_noise_is_at_least_the_floor() {
        for seed in 1..=5 {
            for m in &draw(seed, 0.2).modes {
                for (n, f) in m.peak_over_noise.iter().zip(&m.peak_over_floor) {
                    assert!(n <= f && *n > 0.0, "seed {seed}: {m:?}");
                }
            }
        }
    }
}
