//! Modal features: the measured modes per table position, and the same features computed
//! from a model (frequency, damping, kinetic-energy shares, visibility per channel pair).

use crate::linear::{Channel, LinearDrive, LinearError};
use crate::model::DriveModel;
use rayon::prelude::*;
use serde::Serialize;
use std::collections::BTreeMap;

/// A channel pair `input→output` (e.g. `motor.torque→motor.angle`).
pub type ChannelPair = (String, String);

/// The channel pairs a modal table without channel information is compared on: what a
/// hammer test of a feed drive measures (paper 000: torque → motor angle; paper 003: hammer
/// on the carriage in x, y, z).
#[must_use]
pub fn default_channels() -> Vec<ChannelPair> {
    [
        ("motor.torque", "motor.angle"),
        ("table.force.x", "table.disp.x"),
        ("table.force.y", "table.disp.y"),
        ("table.force.z", "table.disp.z"),
    ]
    .iter()
    .map(|(a, b)| ((*a).to_string(), (*b).to_string()))
    .collect()
}

/// One measured mode.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeasuredMode {
    /// Table position \[m\].
    pub position_m: f64,
    /// Mode number as given (1-based, per position).
    pub mode: usize,
    /// Natural frequency \[Hz\].
    pub freq_hz: f64,
    /// Damping ratio, if measured.
    pub damping_ratio: Option<f64>,
    /// Standard uncertainty of the frequency, relative (e.g. from the identification); `None`:
    /// not known (a published table), the diagnosis' stated default is used.
    pub freq_rel_sigma: Option<f64>,
    /// Relative visibility per channel pair: the mode's peak over the FRF at that line, 0
    /// where the mode does not stand above the channel's noise (identified modes,
    /// `measured::from_frf_rows`); the true model's (as [`ModelMode::visibility`], `synth`'s
    /// modal tables); empty when the data do not say (a published modal table).
    pub visibility: BTreeMap<String, f64>,
    /// Excitation level of the data the mode comes from (the `level` column: rms of the
    /// input channel, SI units), if stated.
    pub level: Option<f64>,
    /// The mode's residue per channel pair where it stands clearly out of the noise
    /// (identified from FRFs; empty for a modal table): the amplitude features.
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub residues: BTreeMap<String, Residue>,
    /// The mode's complex residue per channel pair on every channel where it shows (identified
    /// from FRFs; empty for a modal table): over the outputs of one input, the mode's shape
    /// there times the input's participation, for the MAC of [`super::pairing`].
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub shape_residues: BTreeMap<String, Residue>,
}

/// A measured residue (magnitude, phase) and the relative uncertainty of its magnitude.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Residue {
    /// `|A|` of the pole-residue form `H = Σ A/(iω − s) + Ā/(iω − s̄)` (the FRF's unit × rad/s).
    pub abs: f64,
    /// Relative standard uncertainty of `|A|` from the identification: the noise's share
    /// ([`Residue::noise_sigma`]), widened where the mode may be merged with a neighbour.
    pub rel_sigma: f64,
    /// The noise's share alone, `2/(peak/floor)` over the square root of the lines in the
    /// half-power band: the uncertainty of `|A|` of a mode with no neighbour in the data or
    /// the model ([`super::amplitudes`]).
    pub noise_sigma: f64,
    /// `arg A` \[rad\] (of the FRF as measured: a mobility's or accelerance's residue is `s`
    /// or `s²` times the receptance's).
    pub phase_rad: f64,
}

impl Residue {
    /// The complex residue `A`.
    #[must_use]
    pub fn complex(&self) -> num_complex::Complex64 {
        num_complex::Complex64::from_polar(self.abs, self.phase_rad)
    }
}

/// Measured modes, with the channel pairs and the band they come from.
#[derive(Debug, Clone, Default, Serialize)]
pub struct MeasuredModes {
    /// All modes, any order.
    pub modes: Vec<MeasuredMode>,
    /// Channel pairs measured (empty: unknown, e.g. a modal table).
    pub channels: Vec<ChannelPair>,
    /// Band of the data \[Hz\].
    pub band_hz: (f64, f64),
    /// The measured FRFs the modes were identified from (empty for a modal table), for the
    /// FRF-level comparison per frequency band.
    #[serde(skip)]
    pub frfs: Vec<crate::report::FrfRow>,
    /// Excitation level of each row of `frfs` (parallel to it; `None`: not stated).
    #[serde(skip)]
    pub frf_levels: Vec<Option<f64>>,
}

impl MeasuredModes {
    /// The distinct positions, ascending.
    #[must_use]
    pub fn positions(&self) -> Vec<f64> {
        let mut p: Vec<f64> = self.modes.iter().map(|m| m.position_m).collect();
        p.sort_by(f64::total_cmp);
        p.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
        p
    }
    /// The distinct excitation levels stated, ascending (empty: none stated).
    #[must_use]
    pub fn levels(&self) -> Vec<f64> {
        let mut l: Vec<f64> = self.modes.iter().filter_map(|m| m.level).collect();
        l.sort_by(f64::total_cmp);
        l.dedup_by(|a, b| same_level(*a, *b));
        l
    }
    /// The data measured at excitation level `level` only (modes and FRF rows).
    #[must_use]
    pub fn at_level(&self, level: f64) -> MeasuredModes {
        let keep = |l: Option<f64>| l.is_some_and(|l| same_level(l, level));
        let (frfs, frf_levels) = self
            .frfs
            .iter()
            .zip(&self.frf_levels)
            .filter(|(_, l)| keep(**l))
            .map(|(r, l)| (r.clone(), *l))
            .unzip();
        MeasuredModes {
            modes: self
                .modes
                .iter()
                .filter(|m| keep(m.level))
                .cloned()
                .collect(),
            channels: self.channels.clone(),
            band_hz: self.band_hz,
            frfs,
            frf_levels,
        }
    }
    /// The modes at position `x`, ascending frequency.
    #[must_use]
    pub fn at(&self, x: f64) -> Vec<&MeasuredMode> {
        let mut v: Vec<&MeasuredMode> = self
            .modes
            .iter()
            .filter(|m| (m.position_m - x).abs() < 1e-9)
            .collect();
        v.sort_by(|a, b| a.freq_hz.total_cmp(&b.freq_hz));
        v
    }
}

/// Two stated excitation levels are the same (relative 1e-9).
#[must_use]
pub fn same_level(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs())
}

/// One mode of a model at one position, as the diagnosis sees it.
#[derive(Debug, Clone, Serialize)]
pub struct ModelMode {
    /// Natural frequency \[Hz\].
    pub freq_hz: f64,
    /// Damping ratio.
    pub damping_ratio: f64,
    /// Dominant motion label.
    pub dominant: String,
    /// Kinetic-energy share per body part.
    pub parts: BTreeMap<String, f64>,
    /// Visibility per channel pair `in→out`: the mode's own term at its resonance over the
    /// whole FRF there (1: the mode makes the response; ≪ 1: hidden by other modes).
    pub visibility: BTreeMap<String, f64>,
    /// Residue magnitude `|A|` per channel pair (as [`Residue::abs`]); NaN where the model's
    /// modes have no partial fractions.
    pub residues: BTreeMap<String, f64>,
    /// Complex residue `A` per channel pair (as [`Residue::complex`], the FRF's own derivative
    /// order; [`crate::linear::ModalAnalysis::mode_residues`]); NaN where the model's modes
    /// have no partial fractions; empty for a partner that is not a model's mode.
    #[serde(skip)]
    pub complex_residues: BTreeMap<String, num_complex::Complex64>,
}

impl ModelMode {
    /// Is the mode visible (≥ `threshold` relative peak) in any of the pairs?
    #[must_use]
    pub fn visible(&self, threshold: f64) -> bool {
        self.visibility.values().any(|v| *v >= threshold)
    }
}

/// Key of a channel pair in the visibility maps.
#[must_use]
pub fn pair_key(p: &ChannelPair) -> String {
    format!("{}→{}", p.0, p.1)
}

/// The modes of `lin`'s model at each position in `band`, with their visibility on
/// `channels`.
pub fn model_modes(
    lin: &LinearDrive,
    positions: &[f64],
    channels: &[ChannelPair],
    band: (f64, f64),
) -> Result<Vec<Vec<ModelMode>>, LinearError> {
    let parsed: Vec<(String, Channel, Channel)> = channels
        .iter()
        .map(|p| Ok((pair_key(p), Channel::parse(&p.0)?, Channel::parse(&p.1)?)))
        .collect::<Result<_, crate::linear::ChannelError>>()?;
    // the positions in parallel (inside a parallel loop over candidates, rayon shares the
    // cores between both levels)
    positions
        .par_iter()
        .map(|&x| {
            let sys = lin.at(x)?;
            let a = sys.modes_below(band.1 * 1.3)?;
            let n = a.modes.len();
            let mut vis: Vec<BTreeMap<String, f64>> = vec![BTreeMap::new(); n];
            let mut res: Vec<BTreeMap<String, f64>> = vec![BTreeMap::new(); n];
            let mut cres: Vec<BTreeMap<String, num_complex::Complex64>> = vec![BTreeMap::new(); n];
            // visibility: the mode's own term at its resonance over the whole FRF there (a
            // mode that makes up most of the response at its frequency shows as a peak,
            // whatever the level of the FRF elsewhere in the band); residues from the same
            // partial fractions
            for (key, i, o) in &parsed {
                let r = sys.channel_mode_residues(&a, i, o)?;
                for k in 0..n {
                    vis[k].insert(key.clone(), r.visibility[k]);
                    res[k].insert(key.clone(), r.abs[k]);
                    cres[k].insert(key.clone(), r.complex[k]);
                }
            }
            Ok(a.modes
                .iter()
                .zip(vis.into_iter().zip(res).zip(cres))
                .map(
                    |(m, ((visibility, residues), complex_residues))| ModelMode {
                        freq_hz: m.freq_hz,
                        damping_ratio: m.damping_ratio,
                        dominant: m.dominant.clone(),
                        parts: m.parts.clone(),
                        visibility,
                        residues,
                        complex_residues,
                    },
                )
                .collect())
        })
        .collect()
}

/// The modes of `model` (built from scratch), see [`model_modes`].
pub fn modes_of(
    model: &DriveModel,
    positions: &[f64],
    channels: &[ChannelPair],
    band: (f64, f64),
) -> Result<Vec<Vec<ModelMode>>, LinearError> {
    let lin = LinearDrive::new(model, &crate::linear::LinearOptions::default())?;
    model_modes(&lin, positions, channels, band)
}
