//! The identification of one table position: LSCF over the orders, stabilisation diagram,
//! clustering, pole refinement, LSFD residues, participation per channel, fit quality and the
//! damping cross-checks.

use super::crosscheck::{self, DampingCheck};
use super::lscf::{pole_damping, pole_freq_hz, pole_from, BandFrf, Lscf};
use super::lsfd;
use super::stabilisation::{self, StabilisationDiagram, StabilityRules};
use super::{IdentifyError, IdentifyOptions, PositionFrfs, Weighting};
use num_complex::Complex64;
use serde::Serialize;
use std::f64::consts::TAU;

/// How one identified mode shows in one channel.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChannelParticipation {
    /// `input→output`.
    pub channel: String,
    /// Magnitude of the residue `|A|` (SI: FRF unit × rad/s).
    pub residue_abs: f64,
    /// Phase of the residue \[rad\].
    pub residue_phase: f64,
    /// The mode's peak contribution `|A|/σ` over the channel's largest `|H|` near the mode
    /// (within ±3 half-power bandwidths, not past the midpoint to a neighbouring mode):
    /// about 1 where the mode dominates the channel, about 0 where it does not show.
    pub visibility: f64,
    /// `visibility ≥` the threshold of the options.
    pub shows: bool,
}

/// One identified mode.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct IdentifiedMode {
    /// Natural frequency `|s|/2π` \[Hz\] (refined, if refinement is on).
    pub freq_hz: f64,
    /// Damping ratio `−Re s/|s|` (refined, if refinement is on).
    pub damping_ratio: f64,
    /// Natural frequency from the stabilisation diagram (median of its cluster) \[Hz\].
    pub lscf_freq_hz: f64,
    /// Damping ratio from the stabilisation diagram (median of its cluster).
    pub lscf_damping_ratio: f64,
    /// Number of orders at which the mode has a stable pole.
    pub stable_count: usize,
    /// Residue and visibility in every channel of the position.
    pub channels: Vec<ChannelParticipation>,
    /// Relative error `‖H_model − H‖/‖H‖` near the mode (its cross-check window) in the
    /// channel where it shows most (`None` if no line falls in the window).
    pub fit_error: Option<f64>,
    /// Half-power and paper-000 real-part damping, in the channel where it shows most.
    pub damping_check: DampingCheck,
}

/// Fit quality of one channel over the band.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChannelFit {
    /// `input→output`.
    pub channel: String,
    /// Lines in the band.
    pub lines: usize,
    /// `‖H_model − H‖/‖H‖` over the band.
    pub rel_error: f64,
}

/// The identification result of one table position.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PositionModal {
    /// Table position \[m\].
    pub position_m: f64,
    /// Band used \[Hz\]: the lowest and highest line inside the requested band.
    pub band_hz: (f64, f64),
    /// Identified modes, ascending frequency.
    pub modes: Vec<IdentifiedMode>,
    /// Fit of the modal model (all modes, residual terms) per channel.
    pub fit: Vec<ChannelFit>,
    /// Accepted Levenberg–Marquardt steps of the pole refinement (0 if off).
    pub refinement_steps: usize,
    /// The stabilisation diagram.
    pub diagram: StabilisationDiagram,
}

/// The band's lines of every channel with their weights; channels without lines in the band
/// are left out. Returns the channel indices kept.
fn band_frfs(
    data: &PositionFrfs,
    band: (f64, f64),
    weighting: Weighting,
) -> (Vec<BandFrf>, Vec<usize>) {
    let mut out = Vec::new();
    let mut kept = Vec::new();
    for (i, c) in data.channels.iter().enumerate() {
        let (mut omega, mut h) = (Vec::new(), Vec::new());
        for (&f, &z) in c.freq_hz.iter().zip(&c.h) {
            if f >= band.0 && f <= band.1 {
                omega.push(TAU * f);
                h.push(z);
            }
        }
        if omega.is_empty() {
            continue;
        }
        let rms = (h.iter().map(|z| z.norm_sqr()).sum::<f64>() / h.len() as f64).sqrt();
        let rms = if rms > 0.0 { rms } else { 1.0 };
        let w = match weighting {
            Weighting::Uniform => vec![1.0 / rms; h.len()],
            Weighting::InverseMagnitude => h
                .iter()
                .map(|z| {
                    1.0 / if z.norm() > 1e-12 * rms {
                        z.norm()
                    } else {
                        rms
                    }
                })
                .collect(),
        };
        out.push(BandFrf {
            omega,
            h,
            w,
            order: c.output_order(),
        });
        kept.push(i);
    }
    (out, kept)
}

fn rel_error(a: &[Complex64], b: &[Complex64]) -> f64 {
    let num: f64 = a.iter().zip(b).map(|(x, y)| (x - y).norm_sqr()).sum();
    let den: f64 = b.iter().map(|y| y.norm_sqr()).sum();
    (num / den.max(1e-300)).sqrt()
}

/// Identify the modes of one table position from its FRFs (all channels share the poles).
///
/// LSCF at orders `2..=max_order` → stabilisation diagram → clusters of stable poles (the
/// modes) → optional refinement of the poles → LSFD residues and residual terms → per mode:
/// visibility in each channel, local fit error, half-power and paper-000 real-part damping.
/// Modes that show in no channel are dropped.
///
/// Errors: bad options, non-finite or unordered lines, no line in the band, fewer than
/// `max_order + 1` lines in the band in a channel, or FRFs without information (all zero).
pub fn identify_position(
    data: &PositionFrfs,
    opts: &IdentifyOptions,
) -> Result<PositionModal, IdentifyError> {
    opts.validate()?;
    data.validate()?;
    let x = data.position_m;
    let (lo_all, hi_all) = data
        .channels
        .iter()
        .flat_map(|c| c.freq_hz.iter().copied())
        .fold((f64::INFINITY, 0.0f64), |(a, b), f| (a.min(f), b.max(f)));
    let band = opts.band.unwrap_or((lo_all, hi_all));
    let (frfs, kept) = band_frfs(data, band, opts.weighting);
    if frfs.is_empty() {
        return Err(IdentifyError::EmptyBand {
            position_m: x,
            from_hz: band.0,
            to_hz: band.1,
        });
    }
    let needed = opts.max_order + 1;
    if let Some(short) = frfs
        .iter()
        .map(|f| f.omega.len())
        .min()
        .filter(|&n| n < needed)
    {
        return Err(IdentifyError::TooFewLines {
            position_m: x,
            lines: short,
            order: opts.max_order,
            needed,
        });
    }
    // the model's top frequency: the highest line actually in the band
    let f_top = frfs
        .iter()
        .flat_map(|f| f.omega.last().copied())
        .fold(0.0, f64::max)
        / TAU;
    let f_bottom = frfs
        .iter()
        .flat_map(|f| f.omega.first().copied())
        .fold(f64::INFINITY, f64::min)
        / TAU;
    let lscf = Lscf::new(&frfs, f_top, opts.max_order, x);
    let orders: Vec<usize> = (2..=opts.max_order).collect();
    let rules = StabilityRules {
        freq_tol: opts.freq_tol,
        damping_tol: opts.damping_tol,
        max_damping: opts.max_damping,
        cluster_tol: opts.cluster_tol,
        min_stable: ((opts.min_stable_fraction * orders.len() as f64).ceil() as usize).max(3),
    };
    let diagram = stabilisation::diagram(&lscf, &orders, (f_bottom, f_top), &rules)?;
    let clusters = stabilisation::cluster(&diagram, &rules);
    let lscf_poles: Vec<Complex64> = clusters
        .iter()
        .map(|c| pole_from(c.freq_hz, c.damping_ratio))
        .collect();
    let (poles, refinement_steps) = if opts.refine {
        match lsfd::refine(&frfs, &lscf_poles, TAU * f_top * 2.0, 60) {
            Some((p, n))
                if p.iter().all(|s| {
                    let (f, z) = (pole_freq_hz(*s), pole_damping(*s));
                    f >= f_bottom && f <= f_top && z > 0.0 && z < opts.max_damping
                }) =>
            {
                (p, n)
            }
            _ => (lscf_poles.clone(), 0),
        }
    } else {
        (lscf_poles.clone(), 0)
    };
    let fit = lsfd::lsfd(&frfs, &poles).ok_or_else(|| IdentifyError::Singular {
        position_m: x,
        what: "the LSFD residue fit".into(),
    })?;
    let synth: Vec<Vec<Complex64>> = frfs
        .iter()
        .enumerate()
        .map(|(o, f)| lsfd::synthesise(&poles, &fit, o, f.order, &f.omega))
        .collect();
    let names: Vec<String> = kept.iter().map(|&i| data.channels[i].name()).collect();
    let channel_fit: Vec<ChannelFit> = frfs
        .iter()
        .enumerate()
        .map(|(o, f)| ChannelFit {
            channel: names[o].clone(),
            lines: f.omega.len(),
            rel_error: rel_error(&synth[o], &f.h),
        })
        .collect();
    // ascending frequency (refinement may, rarely, swap two neighbours)
    let mut perm: Vec<usize> = (0..poles.len()).collect();
    perm.sort_by(|&a, &b| pole_freq_hz(poles[a]).total_cmp(&pole_freq_hz(poles[b])));
    let mut modes = Vec::new();
    for (rank, &r) in perm.iter().enumerate() {
        let s = poles[r];
        let (f_n, zeta) = (pole_freq_hz(s), pole_damping(s));
        let sigma = -s.re;
        // window: ±3 half-power bandwidths, not past the midpoint to a neighbouring mode
        let bw = 2.0 * zeta * f_n;
        let mut window = ((f_n - 3.0 * bw).max(band.0), (f_n + 3.0 * bw).min(band.1));
        if rank > 0 {
            window.0 = window
                .0
                .max(0.5 * (pole_freq_hz(poles[perm[rank - 1]]) + f_n));
        }
        if rank + 1 < perm.len() {
            window.1 = window
                .1
                .min(0.5 * (pole_freq_hz(poles[perm[rank + 1]]) + f_n));
        }
        let channels: Vec<ChannelParticipation> = (0..frfs.len())
            .map(|o| {
                let a = fit.residues[o][r];
                // the largest |H| of this channel near the mode (its window)
                let f = &frfs[o];
                let local = f
                    .omega
                    .iter()
                    .zip(&f.h)
                    .filter(|(om, _)| (window.0..=window.1).contains(&(**om / TAU)))
                    .map(|(_, z)| z.norm())
                    .fold(0.0, f64::max);
                let vis = a.norm() / sigma / local.max(1e-300);
                ChannelParticipation {
                    channel: names[o].clone(),
                    residue_abs: a.norm(),
                    residue_phase: a.arg(),
                    visibility: vis,
                    shows: vis >= opts.visibility_threshold,
                }
            })
            .collect();
        if !channels.iter().any(|c| c.shows) {
            continue;
        }
        let best = (0..channels.len())
            .max_by(|&a, &b| channels[a].visibility.total_cmp(&channels[b].visibility))
            .expect("at least one channel");
        let f = &frfs[best];
        let idx: Vec<usize> = (0..f.omega.len())
            .filter(|&k| {
                let fh = f.omega[k] / TAU;
                fh >= window.0 && fh <= window.1
            })
            .collect();
        let local_m: Vec<Complex64> = idx.iter().map(|&k| synth[best][k]).collect();
        let local_h: Vec<Complex64> = idx.iter().map(|&k| f.h[k]).collect();
        let damping_check = crosscheck::check(
            f,
            names[best].clone(),
            f_n,
            zeta,
            fit.residues[best][r],
            window,
            opts.crosscheck_tol,
        );
        let cl = &clusters[r];
        modes.push(IdentifiedMode {
            freq_hz: f_n,
            damping_ratio: zeta,
            lscf_freq_hz: cl.freq_hz,
            lscf_damping_ratio: cl.damping_ratio,
            stable_count: cl.count,
            channels,
            fit_error: (!idx.is_empty()).then(|| rel_error(&local_m, &local_h)),
            damping_check,
        });
    }
    Ok(PositionModal {
        position_m: x,
        band_hz: (f_bottom, f_top),
        modes,
        fit: channel_fit,
        refinement_steps,
        diagram,
    })
}
