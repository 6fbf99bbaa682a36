//! The identification of one table position: LSCF over the orders, stabilisation diagram,
//! clustering, pole refinement, LSFD residues, participation per channel, fit quality and the
//! damping cross-checks.

use super::augment;
use super::crosscheck::{self, DampingCheck};
use super::lscf::{pole_damping, pole_freq_hz, BandFrf};
use super::noise::{self, NoiseModel};
use super::stabilisation::{StabilisationDiagram, StabilityRules};
use super::subband;
use super::subband_modes;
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
    /// The mode's peak as the lines show it (`peak`) over the magnitude of the fitted FRF at
    /// that line (so defined for every mode, whatever the lines), at most 1: about 1 where
    /// the mode dominates the channel, about 0 where it does not show.
    pub visibility: f64,
    /// The mode's peak contribution: its own term at the nearer of the two lines around its
    /// natural frequency where it is larger (`|A|/σ` for a mode the lines resolve; the FRF's
    /// unit).
    pub peak: f64,
    /// `peak` over the channel's estimated noise at that line (`σ(|Ĥ|)`, relative part and
    /// floor).
    pub peak_over_noise: f64,
    /// `peak` over the channel's estimated absolute floor.
    pub peak_over_floor: f64,
    /// `visibility ≥` the options' `visibility_threshold` and `peak_over_noise ≥` their
    /// `min_peak_over_noise`.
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
    /// Number of orders at which the mode has a stable pole (0: the mode was added where the
    /// fit stayed above the noise, not taken from the diagram).
    pub stable_count: usize,
    /// Residue and visibility in every channel of the position.
    pub channels: Vec<ChannelParticipation>,
    /// Relative error `‖H_model − H‖/‖H‖` near the mode (its cross-check window) in the
    /// channel where it stands highest above the noise (`None` if no line falls in the window).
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
    /// The channel's noise, estimated from the data.
    pub noise: NoiseModel,
    /// `√(mean |H_model − H|²/σ²)` over the band: about 1 where the fit is at the noise.
    pub rms_over_noise: f64,
}

/// The identification result of one table position.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PositionModal {
    /// Table position \[m\].
    pub position_m: f64,
    /// What the data are, for titles and messages: `table at 200.0 mm` for a drive's
    /// channels, `measured structure` for any other channel names
    /// ([`PositionFrfs::label`]); a caller may replace it (the CLI puts the file name).
    pub label: String,
    /// Band used \[Hz\]: the lowest and highest line inside the requested band.
    pub band_hz: (f64, f64),
    /// Identified modes, ascending frequency.
    pub modes: Vec<IdentifiedMode>,
    /// Fit of the modal model (all modes, residual terms) per channel.
    pub fit: Vec<ChannelFit>,
    /// Accepted Levenberg–Marquardt steps of the pole refinement (not counted since the
    /// refinement runs per sub-band: always 0).
    pub refinement_steps: usize,
    /// The stabilisation diagram (each sub-band's poles within its core).
    pub diagram: StabilisationDiagram,
    /// The sub-bands identified one by one \[Hz\].
    pub subbands_hz: Vec<(f64, f64)>,
    /// What the identification could not do: windows where a channel's fit stays above its
    /// noise, no mode found. Empty when every channel fits to its noise.
    pub warnings: Vec<String>,
}

/// The band's lines of every channel, weighted by `1/σ` of its estimated noise; channels
/// without lines in the band are left out. Returns the FRFs, their noise models and the
/// channel indices kept.
fn band_frfs(data: &PositionFrfs, band: (f64, f64)) -> (Vec<BandFrf>, Vec<NoiseModel>, Vec<usize>) {
    let mut out = Vec::new();
    let mut models = Vec::new();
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
        let nm = noise::estimate(&h);
        // σ from |h| averaged over 5 lines: a weight from the line's own noisy value would
        // correlate with its noise (the bias of `Weighting::InverseMagnitude`)
        let n = h.len();
        let w = (0..n)
            .map(|k| {
                let (a, b) = (k.saturating_sub(2), (k + 3).min(n));
                let m2 = h[a..b].iter().map(|z| z.norm_sqr()).sum::<f64>() / (b - a) as f64;
                1.0 / nm.sigma(m2.sqrt())
            })
            .collect();
        out.push(BandFrf {
            omega,
            h,
            w,
            order: c.output_order(),
        });
        models.push(nm);
        kept.push(i);
    }
    (out, models, kept)
}

/// `frfs` with the weights of `weighting` (noise weights are kept as they are).
fn reweighted(frfs: &[BandFrf], weighting: Weighting) -> Vec<BandFrf> {
    frfs.iter()
        .map(|f| {
            let rms = (f.h.iter().map(|z| z.norm_sqr()).sum::<f64>() / f.h.len() as f64).sqrt();
            let rms = if rms > 0.0 { rms } else { 1.0 };
            let w = match weighting {
                Weighting::Noise => f.w.clone(),
                Weighting::Uniform => vec![1.0 / rms; f.h.len()],
                Weighting::InverseMagnitude => {
                    f.h.iter()
                        .map(|z| {
                            1.0 / if z.norm() > 1e-12 * rms {
                                z.norm()
                            } else {
                                rms
                            }
                        })
                        .collect()
                }
            };
            BandFrf { w, ..f.clone() }
        })
        .collect()
}

fn rel_error(a: &[Complex64], b: &[Complex64]) -> f64 {
    let num: f64 = a.iter().zip(b).map(|(x, y)| (x - y).norm_sqr()).sum();
    let den: f64 = b.iter().map(|y| y.norm_sqr()).sum();
    (num / den.max(1e-300)).sqrt()
}

/// A sub-band's residue fit includes the poles within this factor below its lowest and
/// above its highest line (measured on the draws of `tests/identify_realistic.rs`: all the
/// band's poles lose 9 % of the modes to ill-conditioned residues, a factor of 1.3 or 2 none).
pub(super) const NEAR: f64 = 2.0;

/// A window of the final fit is reported if its worst channel's rms residual is at least
/// this multiple of the channel's noise (and it stands out, see `augment::misfits`).
const WARN_RATIO: f64 = 1.5;
/// At most this many windows are reported per position, worst first.
const MAX_WARNINGS: usize = 5;

/// Identify the modes of one table position from its FRFs (all channels share the poles).
///
/// Per channel, the noise is estimated from the data (`noise.rs`) and every line weighted by
/// `1/σ`. The band is split into overlapping sub-bands (`subband.rs`); in each: LSCF at
/// orders `2..=max_order` → stabilisation diagram → clusters of stable poles → poles added
/// where the fit is still above the noise (`augment.rs`; the sub-band's poles are then
/// refined by variable projection). The cores' modes are merged; one LSFD over the band gives
/// residues and residual terms; per mode: visibility and peak over noise in each channel,
/// local fit error, half-power and paper-000 real-part damping. Modes that show in no channel
/// are dropped. Where a channel's fit stays above its noise, [`PositionModal::warnings`] says
/// where.
///
/// Errors: bad options, non-finite or unordered lines, no line in the band, fewer than
/// `max_order + 1` lines in the band in a channel, or FRFs without information (all zero).
///
/// **The order rises** where the fit is not at the noise: while some channel's fit stays
/// above [`RAISE_ORDER_ABOVE`] × its noise, the identification is repeated with the highest
/// order raised by half each time (up to [`IdentifyOptions::order_limit`] and the lines of
/// the band); a result replaces the best so far when it lowers the worst channel's misfit by
/// [`RAISE_ORDER_GAIN`] at least, and the rise stops after [`RAISE_ORDER_IDLE`] steps
/// without gain (measured on the beam: order 60 gains nothing over 40, 90 a factor 100).
/// Lightly damped modes a line or two wide (a free–free beam at 1 Hz lines) need it; a result
/// that stays above the noise at the limit says so in its warnings.
pub fn identify_position(
    data: &PositionFrfs,
    opts: &IdentifyOptions,
) -> Result<PositionModal, IdentifyError> {
    opts.validate()?;
    data.validate()?;
    let mut best = identify_at_order(data, opts)?;
    let mut order = opts.max_order;
    let lines = data.channels.iter().map(|c| c.h.len()).max().unwrap_or(0);
    let limit = opts
        .order_limit
        .max(opts.max_order)
        .min(lines.saturating_sub(1));
    let mut idle = 0;
    while worst_fit(&best) > RAISE_ORDER_ABOVE && order < limit && idle < RAISE_ORDER_IDLE {
        order = (order + order / 2).min(limit);
        // a higher order that the lines or the numerics do not allow is no better result
        // a mode needs as many stable orders as at the first attempt, not a fraction of the
        // raised count (a mode near the band's edge is stable over a fixed range of orders)
        let base = (opts.max_order - 1) as f64 / (order - 1) as f64;
        let Ok(next) = identify_at_order(
            data,
            &IdentifyOptions {
                max_order: order,
                min_stable_fraction: opts.min_stable_fraction * base,
                ..opts.clone()
            },
        ) else {
            break;
        };
        if worst_fit(&next) < (1.0 - RAISE_ORDER_GAIN) * worst_fit(&best) {
            best = next;
            idle = 0;
        } else {
            idle += 1;
        }
    }
    let worst = worst_fit(&best);
    if worst > RAISE_ORDER_ABOVE && opts.order_limit > opts.max_order {
        let top = best.diagram.orders.last().copied().unwrap_or(order);
        best.warnings.push(format!(
            "{}: a channel's fit stays {worst:.1}× its noise at model order {top} (orders up \
             to {order} tried): a mode may be missing, or the data are not those of a linear \
             structure",
            best.label
        ));
    }
    Ok(best)
}

/// The order is raised when the worst channel's `rms_over_noise` over the whole band is above
/// this: a model order short everywhere, not a local misfit that the residual modes of
/// `augment.rs` mend or warn of. Measured: the beam of `tests/data/uff` at order 40 is at
/// 380–720×; the realistic draws of `realistic.rs` at 1–7× (no raised order helped there in 20
/// draws, it tripled the time); time-domain data of a backlash (`tests/diagnose_levels.rs`,
/// a nonlinear drive) at 11×, where a raised order fits the distortion with modes that are not
/// there.
pub const RAISE_ORDER_ABOVE: f64 = 20.0;
/// A raised order is kept only if it lowers the worst channel's `rms_over_noise` by this
/// fraction at least.
pub const RAISE_ORDER_GAIN: f64 = 0.1;

/// The rise of the order stops after this many raised orders in a row without gain.
pub const RAISE_ORDER_IDLE: usize = 2;

/// The largest `rms_over_noise` of a result's channels.
fn worst_fit(r: &PositionModal) -> f64 {
    r.fit.iter().map(|f| f.rms_over_noise).fold(0.0, f64::max)
}

/// [`identify_position`] at the highest order `opts.max_order`, without raising it.
fn identify_at_order(
    data: &PositionFrfs,
    opts: &IdentifyOptions,
) -> Result<PositionModal, IdentifyError> {
    let x = data.position_m;
    let (lo_all, hi_all) = data
        .channels
        .iter()
        .flat_map(|c| c.freq_hz.iter().copied())
        .fold((f64::INFINITY, 0.0f64), |(a, b), f| (a.min(f), b.max(f)));
    let band = opts.band.unwrap_or((lo_all, hi_all));
    let (noisew, noise_models, kept) = band_frfs(data, band);
    usable(&noisew, opts, x, band)?;
    let frfs = reweighted(&noisew, opts.weighting);
    let f_top = noisew
        .iter()
        .flat_map(|f| f.omega.last().copied())
        .fold(0.0, f64::max)
        / TAU;
    let f_bottom = noisew
        .iter()
        .flat_map(|f| f.omega.first().copied())
        .fold(f64::INFINITY, f64::min)
        / TAU;
    let df = {
        let f = &noisew[0].omega;
        if f.len() > 1 {
            (f[f.len() - 1] - f[0]) / TAU / (f.len() - 1) as f64
        } else {
            1.0
        }
    };
    let names: Vec<String> = kept.iter().map(|&i| data.channels[i].name()).collect();
    let orders: Vec<usize> = (2..=opts.max_order).collect();
    let rules = StabilityRules {
        freq_tol: opts.freq_tol,
        damping_tol: opts.damping_tol,
        min_mac: opts.min_mac,
        line_spacing_hz: df,
        max_damping: opts.max_damping,
        cluster_tol: opts.cluster_tol,
        min_stable: ((opts.min_stable_fraction * orders.len() as f64).ceil() as usize).max(3),
    };
    let subbands = subband::split((f_bottom, f_top), df);
    let setting = subband_modes::Setting {
        frfs: &frfs,
        noisew: &noisew,
        noise_models: &noise_models,
        rules: &rules,
        opts,
        position_m: x,
        df,
        f_top,
    };
    let (diagrammed, diagram_poles) = subband_modes::diagrams(&setting, &subbands)?;
    let found = subband_modes::augmented(&setting, &diagrammed);
    let mut merged = subband_modes::merged(&setting, found);
    let synth = subband_modes::residues(&frfs, &subbands, &mut merged, x)?;
    // normalised residuals of the stitched model (noise from the model's |H|)
    let e2: Vec<Vec<f64>> = noisew
        .iter()
        .enumerate()
        .map(|(o, f)| {
            f.h.iter()
                .zip(&synth[o])
                .map(|(h, m)| (h - m).norm_sqr() / noise_models[o].sigma(m.norm()).powi(2))
                .collect()
        })
        .collect();
    let channel_fit: Vec<ChannelFit> = frfs
        .iter()
        .enumerate()
        .map(|(o, f)| {
            let chi = (e2[o].iter().sum::<f64>() / e2[o].len().max(1) as f64).sqrt();
            ChannelFit {
                channel: names[o].clone(),
                lines: f.omega.len(),
                rel_error: rel_error(&synth[o], &f.h),
                noise: noise_models[o],
                rms_over_noise: chi,
            }
        })
        .collect();
    let label = data.label();
    let mut warnings = misfit_warnings(&noisew, &e2, (f_bottom, f_top), &names, &label);
    let modes = report_modes(&frfs, &names, &noise_models, &synth, &merged, band, opts);
    if modes.is_empty() {
        warnings.push(format!(
            "{label}: no mode found in {:.1}-{:.1} Hz",
            f_bottom, f_top
        ));
    }
    let mut all = diagram_poles;
    all.sort_by(|a, b| a.order.cmp(&b.order).then(a.freq_hz.total_cmp(&b.freq_hz)));
    Ok(PositionModal {
        position_m: x,
        label,
        band_hz: (f_bottom, f_top),
        modes,
        fit: channel_fit,
        refinement_steps: 0,
        diagram: StabilisationDiagram {
            from_hz: f_bottom,
            to_hz: f_top,
            orders,
            poles: all,
            tolerances: rules.tolerances(),
        },
        subbands_hz: subbands.iter().map(|s| (s.lo, s.hi)).collect(),
        warnings,
    })
}

/// The windows where the stitched model is still above the noise, as warnings: a window
/// counts if its worst channel's rms residual is ≥ [`WARN_RATIO`]× its noise; worst first, at
/// most [`MAX_WARNINGS`] of them. `e2`: the normalised squared residuals per channel and line.
fn misfit_warnings(
    noisew: &[BandFrf],
    e2: &[Vec<f64>],
    (f_bottom, f_top): (f64, f64),
    names: &[String],
    label: &str,
) -> Vec<String> {
    let mut warnings = Vec::new();
    let mut global_mis = augment::misfits(noisew, e2, (f_bottom, f_top), &[]);
    global_mis.retain(|g| g.worst.1 >= WARN_RATIO);
    for g in global_mis.iter().take(MAX_WARNINGS) {
        warnings.push(format!(
            "{label}: the fit stays above the noise in {:.1}-{:.1} Hz ({} at {:.1}× its noise, largest residual at {:.1} Hz): a mode may be missing or misfit there",
            g.from_hz.max(f_bottom),
            g.to_hz.min(f_top),
            names[g.worst.0],
            g.worst.1,
            g.peak_hz
        ));
    }
    if global_mis.len() > MAX_WARNINGS {
        warnings.push(format!(
            "{label}: and {} more windows above the noise",
            global_mis.len() - MAX_WARNINGS
        ));
    }
    warnings
}

/// The report of every merged mode that shows in some channel, ascending in frequency: per
/// channel its residue, line peak, visibility and peak over noise; its local fit error and
/// damping cross-check in the channel where it stands highest. `synth`: the stitched model
/// per channel and line.
fn report_modes(
    frfs: &[BandFrf],
    names: &[String],
    noise_models: &[NoiseModel],
    synth: &[Vec<Complex64>],
    merged: &[subband_modes::Found],
    band: (f64, f64),
    opts: &IdentifyOptions,
) -> Vec<IdentifiedMode> {
    let poles: Vec<Complex64> = merged.iter().map(|m| m.pole).collect();
    // ascending frequency
    let mut perm: Vec<usize> = (0..poles.len()).collect();
    perm.sort_by(|&a, &b| pole_freq_hz(poles[a]).total_cmp(&pole_freq_hz(poles[b])));
    let mut modes = Vec::new();
    for (rank, &r) in perm.iter().enumerate() {
        let s = poles[r];
        if merged[r].residues.len() != frfs.len() {
            continue;
        }
        let (f_n, zeta) = (pole_freq_hz(s), pole_damping(s));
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
                let a = merged[r].residues[o];
                let (peak, k) = augment::line_peak_at(a, s, &frfs[o].omega);
                // the model FRF at the line of that peak: the mode's share of what the lines
                // show (at the natural frequency itself, a mode narrower than the lines'
                // spacing would be compared with its own peak, which no line shows: the
                // 51.5 Hz mode of the beam in `tests/data/uff`, ζ 0.05 % at 1 Hz lines, had a
                // visibility of 0.05 though it is the whole of the FRF there)
                let h_line = synth[o].get(k).map_or(0.0, |z| z.norm());
                let vis = peak / h_line.max(peak).max(1e-300);
                let sig = noise_models[o].sigma(h_line);
                let over_noise = peak / sig;
                ChannelParticipation {
                    channel: names[o].clone(),
                    residue_abs: a.norm(),
                    residue_phase: a.arg(),
                    visibility: vis,
                    peak,
                    peak_over_noise: over_noise,
                    peak_over_floor: peak / noise_models[o].floor,
                    shows: vis >= opts.visibility_threshold
                        && over_noise >= opts.min_peak_over_noise,
                }
            })
            .collect();
        if !channels.iter().any(|c| c.shows) {
            continue;
        }
        let best = (0..channels.len())
            .filter(|&o| channels[o].shows)
            .max_by(|&a, &b| {
                channels[a]
                    .peak_over_noise
                    .total_cmp(&channels[b].peak_over_noise)
            })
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
            merged[r].residues[best],
            window,
            opts.crosscheck_tol,
        );
        let m = &merged[r];
        modes.push(IdentifiedMode {
            freq_hz: f_n,
            damping_ratio: zeta,
            lscf_freq_hz: m.lscf.0,
            lscf_damping_ratio: m.lscf.1,
            stable_count: m.stable_count,
            channels,
            fit_error: (!idx.is_empty()).then(|| rel_error(&local_m, &local_h)),
            damping_check,
        });
    }
    modes
}

/// The band's FRFs `noisew` can be identified at `opts.max_order`: some lines in the band,
/// at least `max_order + 1` of them in every channel, not all zero.
fn usable(
    noisew: &[BandFrf],
    opts: &IdentifyOptions,
    x: f64,
    band: (f64, f64),
) -> Result<(), IdentifyError> {
    if noisew.is_empty() {
        return Err(IdentifyError::EmptyBand {
            position_m: x,
            from_hz: band.0,
            to_hz: band.1,
        });
    }
    let needed = opts.max_order + 1;
    if let Some(short) = noisew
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
    if noisew
        .iter()
        .all(|f| f.h.iter().all(|z| z.norm_sqr() == 0.0))
    {
        return Err(IdentifyError::Singular {
            position_m: x,
            what: "the FRFs (all zero)".into(),
        });
    }
    Ok(())
}
