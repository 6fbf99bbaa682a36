//! MAC between measured and model mode shapes as a pairing feature of `diagnose` (issue 14,
//! item 3): where the FRFs share one input (a common reference, roving response), the
//! identified complex residues of a mode over those outputs are its shape times the
//! reference's participation, and the pairing compares shapes by the MAC instead of the
//! visibility magnitudes; where they do not (driving points of different inputs, the default
//! feed-drive data), the pairing is exactly what it was.
//!
//! References: the truth is known by construction (`diagnose::synth`); MAC as in
//! R. J. Allemang, Sound and Vibration 37(8), 2003.

use feeddrive::diagnose::features::{self, ChannelPair, MeasuredModes};
use feeddrive::diagnose::synth::{synthesize_frf, SynthSpec};
use feeddrive::diagnose::{diagnose, measured, pairing, DiagnoseOptions, Verdict};
use feeddrive::model::{samples, Effect};

fn pairs(list: &[(&str, &str)]) -> Vec<ChannelPair> {
    list.iter()
        .map(|(i, o)| ((*i).to_string(), (*o).to_string()))
        .collect()
}

/// A common reference: the table hammered in x, responses along the table, at the motor, and
/// the table's acceleration (another derivative order).
fn common_reference() -> Vec<ChannelPair> {
    pairs(&[
        ("table.force.x", "table.disp.x"),
        ("table.force.x", "motor.angle"),
        ("table.force.x", "table.accel.y"),
    ])
}

/// FRFs of `spec` identified as `diagnose` does.
fn identified(spec: &SynthSpec, noise: f64) -> MeasuredModes {
    let (_, rows) = synthesize_frf(&samples::default_drive(), spec, 0.5, noise).unwrap();
    let levels = vec![None; rows.len()];
    measured::from_frf_rows(rows, levels, &Default::default()).unwrap()
}

/// The identified complex residues equal the model's complex residues (`A = r·sⁿ`, the same
/// convention and phase as `ModalAnalysis::mode_residues`) on clean FRFs of a common
/// reference, and their MAC with the true partner is ≈ 1: the phases and derivative orders
/// are consistent between measurement and model.
#[test]
fn identified_shapes_match_the_model_shapes() {
    let channels = common_reference();
    let spec = SynthSpec {
        positions: vec![0.2],
        channels: channels.clone(),
        perturb: 0.0,
        floor: 0.0,
        seed: 5,
        ..Default::default()
    };
    let m = identified(&spec, 0.002);
    let truth = features::modes_of(&samples::default_drive(), &[0.2], &channels, spec.band_hz)
        .unwrap()
        .remove(0);
    let (mut compared, mut accel) = (0, 0);
    for id in &m.modes {
        let Some(t) = truth
            .iter()
            .find(|t| (t.freq_hz / id.freq_hz - 1.0).abs() < 0.002)
        else {
            continue;
        };
        for (key, r) in &id.shape_residues {
            let model = t.complex_residues[key];
            let err = (r.complex() - model).norm() / model.norm();
            if r.rel_sigma < 0.02 {
                assert!(
                    err < 0.05,
                    "{:.1} Hz on {key}: identified A = {:.3e}, model {:.3e}",
                    id.freq_hz,
                    r.complex(),
                    model
                );
                compared += 1;
                accel += usize::from(key.ends_with(".accel.y"));
            }
        }
        if let Some(v) = pairing::mac(id, t) {
            assert!(
                v > 0.98,
                "{:.1} Hz: MAC {v:.4} with its own mode",
                id.freq_hz
            );
        }
    }
    assert!(compared >= 4, "only {compared} residues compared");
    assert!(accel >= 2, "only {accel} accelerance residues compared");
}

/// On FRFs of a common reference with a hidden payload (5 kg, clear), measured modes carry
/// complex residues, the pairing compares their shapes (the findings' `mac`, high for the
/// partners), and the diagnosis names the payload.
#[test]
fn a_payload_is_named_from_common_reference_frfs_with_mac_pairing() {
    let mut base = samples::default_drive();
    base.effects.disable(Effect::PayloadMass);
    let spec = SynthSpec {
        hidden: vec![("payload-mass".into(), 5.0)],
        channels: common_reference(),
        seed: 3,
        ..Default::default()
    };
    let (_, rows) = synthesize_frf(&base, &spec, 0.5, 0.01).unwrap();
    let levels = vec![None; rows.len()];
    let data = measured::from_frf_rows(rows, levels, &Default::default()).unwrap();
    let with_shapes = data
        .modes
        .iter()
        .filter(|m| !pairing::shape_groups(m).is_empty())
        .count();
    assert!(
        with_shapes >= 3,
        "{with_shapes} of {} measured modes with a shape",
        data.modes.len()
    );
    let d = diagnose(&base, &data, &DiagnoseOptions::default()).unwrap();
    let macs: Vec<f64> = d.findings.iter().filter_map(|f| f.mac).collect();
    println!(
        "{:?} `{}`; MAC of the pairs: {macs:.3?}; gap {:.2} % -> {:.2} %",
        d.verdict,
        d.effect,
        d.gap_before * 100.0,
        d.gap_after * 100.0
    );
    assert!(macs.len() >= 3, "MAC used for {} pairs only", macs.len());
    let good = macs.iter().filter(|v| **v > 0.9).count();
    assert!(good * 4 >= macs.len() * 3, "MAC of the pairs: {macs:.3?}");
    assert_eq!(d.verdict, Verdict::Named, "{}", d.evidence.join("\n"));
    assert_eq!(d.effect, "payload-mass");
    let kg = d.candidates[0].params["payload mass [kg]"];
    assert!((kg / 5.0 - 1.0).abs() < 0.2, "fitted {kg} kg for 5 kg");
    // and the JSON carries it
    let j = serde_json::to_value(&d).unwrap();
    let with_mac = j["findings"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|f| f["mac"].is_number())
        .count();
    assert_eq!(with_mac, macs.len());
    // and the report's table has a MAC column
    let md = feeddrive::diagnose::report::markdown(&d);
    assert!(md.contains("| motion | MAC |"), "{md}");
}

/// Driving points of different inputs (the default channels): no mode has a shape group, and
/// every pairing cost, hence every pair, is bit for bit what it is without the MAC.
#[test]
fn driving_points_of_different_inputs_pair_exactly_as_before() {
    let mut base = samples::default_drive();
    base.effects.disable(Effect::PayloadMass);
    let spec = SynthSpec {
        hidden: vec![("payload-mass".into(), 5.0)],
        seed: 3,
        ..Default::default()
    };
    assert_eq!(spec.channels, features::default_channels());
    let (_, rows) = synthesize_frf(&base, &spec, 0.5, 0.01).unwrap();
    let levels = vec![None; rows.len()];
    let data = measured::from_frf_rows(rows, levels, &Default::default()).unwrap();
    let positions = data.positions();
    let model = features::modes_of(&base, &positions, &data.channels, data.band_hz).unwrap();
    let mut n = 0;
    for (x, modes) in positions.iter().zip(&model) {
        let ms = data.at(*x);
        assert!(ms.iter().all(|m| !m.shape_residues.is_empty()));
        assert!(ms.iter().all(|m| pairing::shape_groups(m).is_empty()));
        let refs = vec![None; ms.len()];
        let with = pairing::costs(&ms, modes, &refs, true);
        let without = pairing::costs(&ms, modes, &refs, false);
        for (a, b) in with.iter().flatten().zip(without.iter().flatten()) {
            assert_eq!(a.to_bits(), b.to_bits());
        }
        assert_eq!(
            pairing::pair(&ms, modes, &refs),
            pairing::pair_with(&ms, modes, &refs, false, 0.0)
        );
        assert!(ms
            .iter()
            .all(|m| modes.iter().all(|j| pairing::mac(m, j).is_none())));
        n += ms.len();
    }
    assert!(n >= 9, "{n} measured modes");
    let d = diagnose(&base, &data, &DiagnoseOptions::default()).unwrap();
    assert!(d.findings.iter().all(|f| f.mac.is_none()));
    let j = serde_json::to_value(&d).unwrap();
    assert!(j["findings"][0].get("mac").is_none());
    let md = feeddrive::diagnose::report::markdown(&d);
    assert!(md.contains("| motion |\n") && !md.contains("MAC"), "{md}");
}
