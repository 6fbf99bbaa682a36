//! Modal parameter identification from measured FRFs: natural frequencies, damping ratios and
//! per-channel participation of the modes at each table position (step 1 of the discrepancy
//! workflow, issue 4). A modal table (`position_m,mode,freq_hz[,damping_ratio]`) needs no
//! identification and is read as given by [`read_modal_table`].
//!
//! Per position, all channels together (they share the poles):
//!
//! 0. **Noise** (`noise.rs`): each channel's relative noise and absolute floor, estimated from
//!    the data (fourth differences of adjacent lines, Gamma maximum likelihood); every line is
//!    weighted by `1/σ` ([`Weighting::Noise`]), every fit error held against that noise.
//! 1. **Sub-bands** (`subband.rs`): a wide band is split into overlapping sub-bands (ratio
//!    ≤ 2), each identified on its own; each keeps the modes of its core.
//! 2. **LSCF** (`lscf.rs`) per sub-band: the multi-FRF, common-denominator, z-domain,
//!    real-coefficient least-squares complex-frequency-domain estimator (PolyMAX's first stage)
//!    with reduced normal equations, at orders `2..=max_order`; poles from the companion matrix.
//! 3. **Stabilisation** (`stabilisation.rs`): poles stable in frequency, damping and shape
//!    (MAC of their LSCF shape vectors) between consecutive orders, physical
//!    (`0 < ζ < ζ_max`, in the band), clustered into modes; where a channel's fit stays far
//!    above its noise, the order rises ([`identify_position`]).
//! 4. **Residual modes** (`augment.rs`): where the fit stays above the noise, poles are added
//!    and the sub-band's poles refined by variable projection, until it is at the noise or
//!    nothing more can be added; what is left becomes a [`PositionModal::warnings`] entry.
//! 5. **LSFD** (`lsfd.rs`): residues and lower/upper residual terms per channel and sub-band
//!    by least squares for the poles (optionally after refining the LSCF poles, see
//!    [`IdentifyOptions::refine`]).
//! 6. **Cross-check** (`crosscheck.rs`): damping by the half-power bandwidth and by the
//!    real-part extrema of paper 000 Eqs. 4–5, flagged where they disagree.
//!
//! Measured on random realistic draws (`realistic`, issue 10: floor, flat damping, close pairs
//! with 100× visibility differences), 50 seeds: 96.1 % of the modes ≥ 4× the floor found,
//! 0.10 spurious per draw (`docs/identify_vs_sdypy.md`, next to sdypy-EMA).
//!
//! After the identification (issue 14): [`mode_shapes`] gives complex shapes per measured DOF
//! (unit modal mass from a driving point), [`mac`], autoMAC, [`mpc`] and [`mpd_deg`];
//! [`keep_nearest_modes`] keeps the modes nearest given frequencies;
//! [`correct_exponential_window`] removes an impact window's damping. Data of any structure
//! come from UFF 58 files ([`crate::uff`]) through [`frfs_from_uff`], the FRF type from the
//! file or [`FrfType`].
//!
//! [`group_frf_rows`] turns the rows of the FRF CSV (`report::read_frf_csv`) into
//! [`PositionFrfs`]; [`identify_position`] identifies one of them; [`stabilisation_svg`]
//! draws its diagram; [`modal_table_csv`] writes the modes as a modal table.
//!
//! ```
//! use feeddrive::identify::{identify_position, FrfChannel, IdentifyOptions, PositionFrfs};
//! use num_complex::Complex64;
//! // a 2 %-damped mode at 100 Hz, receptance of a 1 kg oscillator, lines every 0.25 Hz
//! let (wn, zeta) = (std::f64::consts::TAU * 100.0, 0.02);
//! let f: Vec<f64> = (200..600).map(|k| k as f64 * 0.25).collect();
//! let h = f.iter().map(|&f| {
//!     let w = std::f64::consts::TAU * f;
//!     Complex64::new(wn * wn - w * w, 2.0 * zeta * wn * w).inv()
//! }).collect();
//! let data = PositionFrfs { position_m: 0.2, channels: vec![FrfChannel {
//!     input: "table.force.x".into(), output: "table.disp.x".into(), freq_hz: f, h }] };
//! let opts = IdentifyOptions { max_order: 16, ..Default::default() };
//! let r = identify_position(&data, &opts).unwrap();
//! assert_eq!(r.modes.len(), 1);
//! assert!((r.modes[0].freq_hz / 100.0 - 1.0).abs() < 1e-8);
//! assert!((r.modes[0].damping_ratio / zeta - 1.0).abs() < 1e-6);
//! ```
//!
//! # References
//! * B. Peeters, H. Van der Auweraer, P. Guillaume, J. Leuridan, "The PolyMAX
//!   frequency-domain method: a new standard for modal parameter estimation?", Shock and
//!   Vibration 11 (2004) 395–409.
//! * P. Guillaume et al., "A poly-reference implementation of the least-squares complex
//!   frequency-domain estimator", IMAC XXI, 2003.
//! * Paper 000 (`000_7d9a046e8a6ed4fa.txt`), Eqs. 4–5: stiffness and damping from the FRF.

mod augment;
mod crosscheck;
mod error;
mod frf_set;
mod from_uff;
mod lscf;
mod lsfd;
mod modal;
mod modal_table;
mod noise;
mod options;
mod plot;
#[doc(hidden)]
pub mod realistic;
mod select;
mod shapes;
mod stabilisation;
mod subband;
mod subband_modes;

pub use crosscheck::{DampingCheck, RealPartExtrema};
pub use error::IdentifyError;
pub use frf_set::{group_frf_rows, FrfChannel, PositionFrfs};
pub use from_uff::{frfs_from_uff, ChannelMap, FrfType, UffFrfs};
pub use modal::{
    identify_position, ChannelFit, ChannelParticipation, IdentifiedMode, PositionModal,
};
pub(crate) use modal_table::modal_table_from_text;
pub use modal_table::{modal_table_csv, modal_table_rows, read_modal_table, ModalTableRow};
pub(crate) use noise::median;
pub use noise::{estimate as estimate_noise, NoiseModel};
pub use options::{IdentifyOptions, Weighting};
pub use plot::{mac_svg, stabilisation_svg, DISPLAY_TOLERANCES};
pub use select::{correct_exponential_window, keep_nearest_modes};
pub use shapes::{mac, mode_shapes, mpc, mpd_deg, shapes_table, ModalShapes, ModeShape};
pub use stabilisation::{DiagramPole, PoleStatus, StabilisationDiagram, Tolerances};

/// Group `rows` by position and identify every position.
pub fn identify_rows(
    rows: &[crate::report::FrfRow],
    opts: &IdentifyOptions,
) -> Result<Vec<PositionModal>, IdentifyError> {
    group_frf_rows(rows)?
        .iter()
        .map(|p| identify_position(p, opts))
        .collect()
}

/// A plain-text table of identification results: per position, each mode's frequency,
/// damping (identified, half-power, paper 000 Eq. 5), stabilisation count, fit error and the
/// channels it shows in (with its peak over the channel's noise); each channel's fit against
/// its estimated noise; and the position's warnings.
#[must_use]
pub fn modal_results_table(results: &[PositionModal]) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let pct = |z: Option<f64>| z.map_or("     -".to_string(), |z| format!("{:>6.3}", z * 100.0));
    for p in results {
        let _ = writeln!(
            s,
            "\n{}, band {:.1}-{:.1} Hz, {} modes",
            p.label,
            p.band_hz.0,
            p.band_hz.1,
            p.modes.len()
        );
        let _ = writeln!(
            s,
            "  mode   freq [Hz]  zeta [%]  half-power  Eq.5 [%]  stable  fit err  flag  shows in"
        );
        for (i, m) in p.modes.iter().enumerate() {
            let c = &m.damping_check;
            let shows: Vec<String> = m
                .channels
                .iter()
                .filter(|c| c.shows)
                .map(|c| {
                    format!(
                        "{} ({:.2}, {:.0}× noise)",
                        c.channel, c.visibility, c.peak_over_noise
                    )
                })
                .collect();
            let _ = writeln!(
                s,
                "  {:>4}  {:>10.3}  {:>8.3}  {:>10}  {:>8}  {:>6}  {:>7}  {:>4}  {}",
                i + 1,
                m.freq_hz,
                m.damping_ratio * 100.0,
                pct(c.half_power.map(|h| h.0)),
                pct(c.real_part.map(|r| r.damping_ratio)),
                m.stable_count,
                m.fit_error.map_or("-".into(), |e| format!("{:.1e}", e)),
                if c.disagrees { "!" } else { "" },
                shows.join(", ")
            );
        }
        for f in &p.fit {
            let _ = writeln!(
                s,
                "  fit {}: {} lines, relative error {:.2e}, {:.2}× its noise (estimated: {:.2} % relative, floor {:.3e})",
                f.channel,
                f.lines,
                f.rel_error,
                f.rms_over_noise,
                f.noise.relative * 100.0,
                f.noise.floor
            );
        }
        for w in &p.warnings {
            let _ = writeln!(s, "  warning: {w}");
        }
    }
    s
}
