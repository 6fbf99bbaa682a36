//! The modes of a position's sub-bands (`subband.rs` splits the band), in three passes:
//! every sub-band's stabilisation diagram ([`diagrams`]); each sub-band's model augmented
//! where its fit stays above the noise, holding the modes its neighbours found outside it
//! ([`augmented`], `augment.rs`); the modes of the cores merged into one list ([`merged`]).
//! The residues, the warnings and the modes' report are `modal.rs`'s.

use super::augment::{self, restrict};
use super::lscf::{pole_damping, pole_freq_hz, pole_from, BandFrf, Lscf};
use super::lsfd;
use super::modal::NEAR;
use super::noise::{self, NoiseModel};
use super::stabilisation::{self, DiagramPole, StabilityRules};
use super::subband::SubBand;
use super::{IdentifyError, IdentifyOptions};
use num_complex::Complex64;
use std::f64::consts::TAU;

/// The top sub-band's model may hold poles up to this factor above the data's band: a mode
/// just beyond it, whose flank the top lines show, is more than the two residual terms can
/// stand for (measured: documented draw 2083 of `tests/identify_realistic.rs`, the tail of
/// a mode near 1.8 kHz above 1.5 kHz drew every proposal and a 1059.5 Hz mode 94× the floor
/// was never proposed). Such poles are held once added and never reported.
const HELPERS_TO: f64 = 1.5;

/// What the passes share: one position's FRFs and the settings.
pub(super) struct Setting<'a> {
    /// The FRFs as weighted for LSCF (the options' weighting).
    pub frfs: &'a [BandFrf],
    /// The FRFs weighted by `1/σ` of their estimated noise.
    pub noisew: &'a [BandFrf],
    /// Each channel's estimated noise.
    pub noise_models: &'a [NoiseModel],
    pub rules: &'a StabilityRules,
    pub opts: &'a IdentifyOptions,
    /// Table position \[m\].
    pub position_m: f64,
    /// Line spacing \[Hz\].
    pub df: f64,
    /// The data's highest line \[Hz\].
    pub f_top: f64,
}

impl Setting<'_> {
    /// Two modes of neighbouring sub-bands are one if closer than the clustering tolerance
    /// or two lines.
    pub fn min_sep(&self, f: f64) -> f64 {
        (self.opts.cluster_tol * f).max(2.0 * self.df)
    }

    /// A mode added in a sub-band is another than its poles whatever its channel pattern if
    /// more than this (the clustering tolerance or one line) and their half-power half-width
    /// away ([`augment::distinct_from`]; nearer, only with another pattern): at 1.5 % damping
    /// and 0.5 Hz lines, a pair 3 % apart at 30 Hz is 0.9 Hz apart (measured: the 31.1/32.0 Hz pair of the documented draw 1006,
    /// 139× and 474× the floor in different channels, lost the weaker to the two-line rule).
    pub fn min_sep_added(&self, f: f64) -> f64 {
        (self.opts.cluster_tol * f).max(self.df)
    }
}

/// One mode of a sub-band's core.
pub(super) struct Found {
    /// Index of the sub-band whose core holds it.
    pub subband: usize,
    pub pole: Complex64,
    /// Frequency \[Hz\] and damping ratio of its diagram cluster (its own, if added).
    pub lscf: (f64, f64),
    /// Orders at which it is stable (0: added).
    pub stable_count: usize,
    /// Residue per channel (the sub-band's LSFD; filled by the caller).
    pub residues: Vec<Complex64>,
    /// Its line peak over the noise per channel in its sub-band's model (its channel pattern,
    /// for [`augment::distinct_from`]).
    pub pattern: Vec<f64>,
}

/// One sub-band with its diagram.
pub(super) struct Diagrammed {
    sb: SubBand,
    /// Its lines of the FRFs weighted by `1/σ`.
    subn: Vec<BandFrf>,
    clusters: Vec<stabilisation::Cluster>,
    /// The clusters' poles.
    lscf_poles: Vec<Complex64>,
}

/// Pass 1: the stabilisation diagram of every sub-band (of at least 8 lines), so that each
/// sub-band's model can then hold the modes its neighbours found outside it; with the
/// diagram's poles in the cores (for the position's diagram).
pub(super) fn diagrams(
    st: &Setting<'_>,
    subbands: &[SubBand],
) -> Result<(Vec<Diagrammed>, Vec<DiagramPole>), IdentifyError> {
    let (opts, x) = (st.opts, st.position_m);
    let mut diagrammed: Vec<Diagrammed> = Vec::new();
    let mut diagram_poles = Vec::new();
    for sb in subbands {
        let sub = restrict(st.frfs, sb.lo, sb.hi);
        let subn = restrict(st.noisew, sb.lo, sb.hi);
        let lines = sub.iter().map(|f| f.omega.len()).min().unwrap_or(0);
        if lines < 8 {
            continue;
        }
        let n_max = opts.max_order.min(lines - 1);
        let sb_top = sub
            .iter()
            .flat_map(|f| f.omega.last().copied())
            .fold(0.0, f64::max)
            / TAU;
        let lscf = Lscf::new(&sub, sb_top, n_max, x);
        let sb_orders: Vec<usize> = (2..=n_max).collect();
        let d = stabilisation::diagram(&lscf, &sb_orders, (sb.lo, sb.hi), st.rules)?;
        let clusters = stabilisation::cluster(&d, st.rules);
        diagram_poles.extend(
            d.poles
                .iter()
                .filter(|p| p.freq_hz >= sb.core.0 && p.freq_hz <= sb.core.1)
                .copied(),
        );
        let lscf_poles: Vec<Complex64> = clusters
            .iter()
            .map(|c| pole_from(c.freq_hz, c.damping_ratio))
            .collect();
        diagrammed.push(Diagrammed {
            sb: *sb,
            subn,
            clusters,
            lscf_poles,
        });
    }
    Ok((diagrammed, diagram_poles))
}

/// Pass 2: each sub-band's modes, its diagram's augmented where the fit stays above the
/// noise (`augment.rs`), with the modes known outside it within a factor [`NEAR`] held in
/// its model: the diagram's, replaced by the augmented ones as each sub-band is done.
pub(super) fn augmented(st: &Setting<'_>, diagrammed: &[Diagrammed]) -> Vec<Found> {
    let opts = st.opts;
    let mut found: Vec<Found> = Vec::new();
    // the modes known so far, per sub-band's core: the diagram's, then the augmented ones
    let mut known: Vec<Vec<Complex64>> = diagrammed
        .iter()
        .map(|d| {
            d.lscf_poles
                .iter()
                .copied()
                .filter(|s| (d.sb.core.0..=d.sb.core.1).contains(&pole_freq_hz(*s)))
                .collect()
        })
        .collect();
    // the typical damping of the position's modes the lines resolve (an addition's bound,
    // `augment.rs`)
    let zeta_typical = {
        let mut z: Vec<f64> = diagrammed
            .iter()
            .flat_map(|d| d.lscf_poles.iter())
            .filter(|p| augment::resolves(**p, st.df))
            .map(|p| pole_damping(*p))
            .collect();
        noise::median(&mut z)
    };
    for (i, dg) in diagrammed.iter().enumerate() {
        let (sb, subn, clusters, lscf_poles) = (&dg.sb, &dg.subn, &dg.clusters, &dg.lscf_poles);
        let outer = (sb.lo / NEAR, sb.hi * NEAR);
        let guests: Vec<Complex64> = known
            .iter()
            .flatten()
            .copied()
            .filter(|s| {
                let f = pole_freq_hz(*s);
                (f < sb.lo || f > sb.hi) && f >= outer.0 && f <= outer.1
            })
            .collect();
        // the noise at a pole: from the measured |H| at the nearest line
        let at = |o: usize, f: f64| {
            let fr = &subn[o];
            let k = fr
                .omega
                .partition_point(|&w| w < TAU * f)
                .min(fr.omega.len() - 1);
            st.noise_models[o].sigma(fr.h[k].norm())
        };
        let bounds = augment::Bounds {
            band: (sb.lo, sb.hi),
            core: sb.core,
            max_damping: opts.max_damping,
            min_sep: &|f| st.min_sep_added(f),
            min_peak_over_noise: opts.min_peak_over_noise,
            zeta_typical,
            helpers_to: (sb.hi >= st.f_top - 0.5 * st.df).then_some(HELPERS_TO * st.f_top),
            noise_at: &at,
        };
        let aug = augment::augment(subn, lscf_poles, &guests, &bounds);
        // without additions or a better refinement (`Augmented::refinement_is_result`), the
        // LSCF values unless refinement was asked for
        let use_refined = aug.added.iter().any(|&a| a) || aug.refinement_is_result || opts.refine;
        let poles: Vec<Complex64> = if use_refined && aug.refined {
            aug.poles.clone()
        } else if opts.refine {
            match lsfd::refine(subn, lscf_poles, TAU * sb.hi * 2.0, 60) {
                Some((p, _))
                    if p.iter()
                        .all(|s| augment::physical_in(*s, (sb.lo, sb.hi), opts.max_damping)) =>
                {
                    p
                }
                _ => lscf_poles.clone(),
            }
        } else {
            lscf_poles.clone()
        };
        let own = |r: usize| !(use_refined && aug.refined && aug.guest[r]);
        let patterns = augment::peaks_over_noise(subn, &poles, &at).unwrap_or_default();
        known[i] = poles
            .iter()
            .enumerate()
            .filter(|&(r, s)| own(r) && (sb.core.0..=sb.core.1).contains(&pole_freq_hz(*s)))
            .map(|(_, s)| *s)
            .collect();
        for (r, &s) in poles.iter().enumerate() {
            let f = pole_freq_hz(s);
            if !own(r) || f < sb.core.0 || f > sb.core.1 {
                continue;
            }
            let (lscf, count) = match clusters.get(r) {
                Some(c) if !aug.added.get(r).copied().unwrap_or(false) => {
                    ((c.freq_hz, c.damping_ratio), c.count)
                }
                _ => ((f, pole_damping(s)), 0),
            };
            found.push(Found {
                subband: i,
                pole: s,
                lscf,
                stable_count: count,
                residues: Vec::new(),
                pattern: patterns.get(r).cloned().unwrap_or_default(),
            });
        }
    }
    found
}

/// Pass 3: modes that are one merged, the one stable at more orders kept: of neighbouring
/// sub-bands within [`Setting::min_sep`], of one sub-band where [`augment::distinct_from`]
/// (distance and channel pattern, beyond [`Setting::min_sep_added`]) says they are one (later
/// refinements may bring two poles together: a 319.49/319.90 Hz pair of one mode made a null
/// FRF draw of the diagnosis trials `unexplained`). Ascending frequency.
pub(super) fn merged(st: &Setting<'_>, found: Vec<Found>) -> Vec<Found> {
    let mut found = found;
    found.sort_by(|a, b| pole_freq_hz(a.pole).total_cmp(&pole_freq_hz(b.pole)));
    let mut merged: Vec<Found> = Vec::new();
    for m in found {
        let f = pole_freq_hz(m.pole);
        let one = |l: &Found| {
            if l.subband != m.subband {
                (f - pole_freq_hz(l.pole)).abs() < st.min_sep(f)
            } else {
                !augment::distinct_from(
                    (l.pole, &l.pattern),
                    (m.pole, &m.pattern),
                    st.min_sep_added(f),
                    st.df,
                )
            }
        };
        match merged.last_mut() {
            Some(l) if one(l) => {
                if m.stable_count > l.stable_count {
                    *l = m;
                }
            }
            _ => merged.push(m),
        }
    }
    merged
}

/// Pass 4: the residues of the merged modes, per sub-band, with the poles within a factor
/// [`NEAR`] of it (the modes just outside a sub-band are poles of its model, not left to its
/// two residual terms; the far ones are, as their terms are there nearly those of the
/// residuals); each mode gets those of the sub-band whose core holds it. Returns the stitched
/// model on the cores' lines, per channel of `frfs`.
pub(super) fn residues(
    frfs: &[BandFrf],
    subbands: &[SubBand],
    merged: &mut [Found],
    x: f64,
) -> Result<Vec<Vec<Complex64>>, IdentifyError> {
    let mut synth: Vec<Vec<Complex64>> = frfs
        .iter()
        .map(|f| vec![Complex64::new(0.0, 0.0); f.h.len()])
        .collect();
    let poles: Vec<Complex64> = merged.iter().map(|m| m.pole).collect();
    for sb in subbands {
        let sub = restrict(frfs, sb.lo, sb.hi);
        let near: Vec<usize> = (0..poles.len())
            .filter(|&r| {
                let f = pole_freq_hz(poles[r]);
                f >= sb.lo / NEAR && f <= sb.hi * NEAR
            })
            .collect();
        let sp: Vec<Complex64> = near.iter().map(|&r| poles[r]).collect();
        let Some(sfit) = lsfd::lsfd(&sub, &sp) else {
            return Err(IdentifyError::Singular {
                position_m: x,
                what: format!("the LSFD residue fit of {:.1}-{:.1} Hz", sb.lo, sb.hi),
            });
        };
        for (o, f) in frfs.iter().enumerate() {
            let (a, b) = (
                f.omega.partition_point(|&w| w < TAU * sb.core.0),
                f.omega.partition_point(|&w| w <= TAU * sb.core.1),
            );
            let m = lsfd::synthesise(&sp, &sfit, o, f.order, &f.omega[a..b]);
            synth[o][a..b].copy_from_slice(&m);
        }
        for (j, &r) in near.iter().enumerate() {
            let f = pole_freq_hz(poles[r]);
            if f < sb.core.0 || f > sb.core.1 {
                continue;
            }
            merged[r].residues = (0..sub.len()).map(|o| sfit.residues[o][j]).collect();
        }
    }
    Ok(synth)
}
