//! The amplitude features (stage *features*): which identified residues `|A|` enter the
//! diagnosis beside the frequencies, and with what independent σ.
//!
//! A residue is a property of one mode only where no neighbour shares its shape. Near a
//! veering (two modes within [`AMPLITUDE_ISOLATION`] of each other), a scatter of a few
//! per cent of one stiffness rotates the pair's shapes into each other, so their residues
//! change by factors, not by the linear sensitivity the nuisance covariance
//! ([`super::nuisance`]) assumes. Three checks, on both sides:
//!
//! * no other measured mode within [`AMPLITUDE_ISOLATION`] ([`isolated_in_data`]);
//! * no model neighbour within it that shows on the feature's channel
//!   ([`isolated_in_model`]) — e.g. the table's lateral and vertical modes of a symmetric
//!   carriage, which the data's scatter couples while the model keeps them apart;
//! * the baseline's partner makes the response on that channel at its resonance (visibility
//!   ≥ [`MIN_MODEL_VISIBILITY`], [`shows_in_model`]). A mode the model barely shows on a
//!   channel (an axial mode on the lateral driving point of a symmetric table) has a residue
//!   there that is second order in the asymmetry: the data's ±2 % scatter makes it any size,
//!   and its logarithm is no feature. Measured on 20 null draws of realistic FRFs (seeds
//!   1010–1029): every such feature had model visibility < 0.01 and `ln(|A_model|/|A_meas|)`
//!   of −3 (14 σ); every other had ≥ 0.9.
//!
//! Their σ is the noise's share of the peak alone ([`super::features::Residue::noise_sigma`])
//! and the model's amplitude tolerance: the widening for a possibly merged mode
//! ([`super::measured::identified_freq_sigma`]) does not apply to a mode the checks above
//! found isolated. Measured on the same null draws with that widening: the whitened residues'
//! rms was 0.21–0.28 per channel, a σ four times too large.

use super::features::{MeasuredMode, ModelMode};

/// Relative frequency distance to the nearest other mode below which a mode's amplitudes are
/// not used.
pub const AMPLITUDE_ISOLATION: f64 = 0.1;

/// A model neighbour counts on a channel where its residue is at least this share of the
/// larger of the paired mode's measured and model residue there.
pub const NEIGHBOUR_RESIDUE_SHARE: f64 = 0.1;

/// One amplitude feature: measured mode (index at its position), channel key, independent σ
/// of `ln |A|`.
pub(super) type AmplitudeFeature = (usize, String, f64);

/// The candidates for amplitude features at one position: every residue the identification
/// found clear on a mode with no measured neighbour, σ of `ln |A|` the noise's share and the
/// model's amplitude tolerance `tolerance` in quadrature.
pub(super) fn from_data(at_position: &[&MeasuredMode], tolerance: f64) -> Vec<AmplitudeFeature> {
    at_position
        .iter()
        .enumerate()
        .filter(|(_, m)| isolated_in_data(m, at_position))
        .flat_map(|(i, m)| {
            m.residues
                .iter()
                .map(move |(key, r)| (i, key.clone(), r.noise_sigma.hypot(tolerance)))
        })
        .collect()
}

/// Is no other measured mode of the position within [`AMPLITUDE_ISOLATION`] of `m`?
fn isolated_in_data(m: &MeasuredMode, at_position: &[&MeasuredMode]) -> bool {
    at_position
        .iter()
        .all(|o| std::ptr::eq(*o, m) || (o.freq_hz / m.freq_hz - 1.0).abs() >= AMPLITUDE_ISOLATION)
}

/// Smallest visibility of the baseline's partner on a feature's channel ([`shows_in_model`]).
pub const MIN_MODEL_VISIBILITY: f64 = 0.5;

/// Keep the features whose measured mode has a baseline partner (`pairs[i]`, index into
/// `model`) that shows on the feature's channel ([`shows_in_model`]) with no model neighbour
/// there ([`isolated_in_model`]).
pub(super) fn keep_clear_in_model(
    features: Vec<AmplitudeFeature>,
    measured: &[&MeasuredMode],
    model: &[ModelMode],
    pairs: &[Option<usize>],
) -> Vec<AmplitudeFeature> {
    features
        .into_iter()
        .filter(|(i, key, _)| {
            pairs[*i].is_some_and(|j| {
                let a_meas = measured[*i].residues.get(key).map_or(0.0, |r| r.abs);
                clear_in_model(j, model, key, a_meas)
            })
        })
        .collect()
}

/// Has model mode `j` an amplitude of its own on channel `key`: does it show there
/// ([`shows_in_model`]) with no neighbour on it ([`isolated_in_model`], `a_measured` the
/// measured residue)? The check of the baseline's partner ([`keep_clear_in_model`]) and of
/// every evaluated model's ([`super::problem`]).
pub(super) fn clear_in_model(j: usize, model: &[ModelMode], key: &str, a_measured: f64) -> bool {
    shows_in_model(&model[j], key) && isolated_in_model(j, model, key, a_measured)
}

/// Does model mode `m` make the response on channel `key` at its resonance (its own term's
/// share of the FRF there, [`ModelMode::visibility`], ≥ [`MIN_MODEL_VISIBILITY`])?
fn shows_in_model(m: &ModelMode, key: &str) -> bool {
    m.visibility
        .get(key)
        .is_some_and(|v| *v >= MIN_MODEL_VISIBILITY)
}

/// Has model mode `j` no neighbour within [`AMPLITUDE_ISOLATION`] whose residue on channel
/// `key` is at least [`NEIGHBOUR_RESIDUE_SHARE`] of the larger of `j`'s own and the measured
/// one `a_measured`? A model residue that is not a finite number counts as a neighbour.
fn isolated_in_model(j: usize, model: &[ModelMode], key: &str, a_measured: f64) -> bool {
    let own = model[j].residues.get(key).copied().unwrap_or(f64::NAN);
    let scale = own.max(a_measured);
    model.iter().enumerate().all(|(k, o)| {
        if k == j || (o.freq_hz / model[j].freq_hz - 1.0).abs() >= AMPLITUDE_ISOLATION {
            return true;
        }
        let a = o.residues.get(key).copied().unwrap_or(f64::NAN);
        a.is_finite() && a < NEIGHBOUR_RESIDUE_SHARE * scale
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeMap;

    fn model_mode(freq_hz: f64, residue_y: f64) -> ModelMode {
        ModelMode {
            freq_hz,
            damping_ratio: 0.015,
            dominant: String::new(),
            parts: BTreeMap::new(),
            visibility: [("y".to_string(), 0.9)].into_iter().collect(),
            residues: [("y".to_string(), residue_y)].into_iter().collect(),
            complex_residues: BTreeMap::new(),
        }
    }

    #[test]
    fn a_model_neighbour_that_shows_on_the_channel_excludes_the_feature() {
        // the paired mode (412 Hz) hardly shows in y, its neighbour 2 % away does: a shape
        // rotation between the two makes the y residue of either a matter of the scatter
        let model = [model_mode(412.0, 1e-9), model_mode(420.0, 1e-5)];
        assert!(!isolated_in_model(0, &model, "y", 1e-5));
        // the neighbour is 10 % away or more: the mode is isolated
        let model = [model_mode(412.0, 1e-9), model_mode(460.0, 1e-5)];
        assert!(isolated_in_model(0, &model, "y", 1e-5));
    }

    #[test]
    fn a_neighbour_hidden_on_the_channel_does_not_exclude_it() {
        // the neighbour's residue is under 10 % of the pair's: it cannot take the shape
        let model = [model_mode(412.0, 1e-5), model_mode(420.0, 0.9e-6)];
        assert!(isolated_in_model(0, &model, "y", 1e-5));
        let model = [model_mode(412.0, 1e-5), model_mode(420.0, 1.1e-6)];
        assert!(!isolated_in_model(0, &model, "y", 1e-5));
        // a neighbour without partial fractions counts
        let model = [model_mode(412.0, 1e-5), model_mode(420.0, f64::NAN)];
        assert!(!isolated_in_model(0, &model, "y", 1e-5));
    }

    #[test]
    fn a_mode_the_model_barely_shows_on_the_channel_gives_no_feature() {
        let mut m = model_mode(475.0, 1e-9);
        assert!(shows_in_model(&m, "y"));
        m.visibility.insert("y".into(), 0.009);
        assert!(!shows_in_model(&m, "y"));
        // a channel the model does not know
        assert!(!shows_in_model(&m, "z"));
        let meas = MeasuredMode {
            position_m: 0.35,
            mode: 1,
            freq_hz: 475.0,
            damping_ratio: Some(0.015),
            freq_rel_sigma: None,
            visibility: BTreeMap::new(),
            level: None,
            residues: BTreeMap::new(),
            shape_residues: BTreeMap::new(),
        };
        let kept = keep_clear_in_model(
            vec![(0, "y".into(), 0.1)],
            &[&meas],
            std::slice::from_ref(&m),
            &[Some(0)],
        );
        assert!(kept.is_empty());
        m.visibility.insert("y".into(), 0.9);
        let kept = keep_clear_in_model(vec![(0, "y".into(), 0.1)], &[&meas], &[m], &[Some(0)]);
        assert_eq!(kept.len(), 1);
        // no partner: no feature
        let m = model_mode(475.0, 1e-9);
        assert!(
            keep_clear_in_model(vec![(0, "y".into(), 0.1)], &[&meas], &[m], &[None]).is_empty()
        );
    }
}
