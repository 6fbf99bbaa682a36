//! The default drive's mode labels agree with what the README and docs/default_drive.md say of
//! its modes (issue 13: "no label contradicts the docs"), and its mode branches follow the
//! physical modes across the travel.

use feeddrive::linear::{track_branches, BranchMode, BranchOptions, LinearDrive, LinearOptions};
use feeddrive::report::{ModesReport, PositionModes};

fn report() -> ModesReport {
    let model = feeddrive::model::samples::default_drive();
    let d = LinearDrive::new(&model, &LinearOptions::default()).unwrap();
    d.modes_report(&[0.05, 0.2, 0.35], 1100.0).unwrap()
}

fn labelled(p: &PositionModes, label: &str) -> Vec<f64> {
    p.modes
        .iter()
        .filter(|m| m.dominant == label)
        .map(|m| m.freq_hz)
        .collect()
}

#[test]
fn the_documented_modes_carry_their_documented_labels() {
    let r = report();
    // (position, axial-torsional, axial, torsional) as docs/default_drive.md lists them
    let doc = [
        (0.05, 307.5, 556.0, 1008.5),
        (0.2, 289.3, 508.3, 1018.6),
        (0.35, 271.3, 485.5, 1027.5),
    ];
    for (p, (x, at, ax, tor)) in r.positions.iter().zip(doc) {
        assert!((p.position_m - x).abs() < 1e-12);
        let near = |v: &[f64], f: f64| v.iter().any(|g| (g / f - 1.0).abs() < 0.002);
        let (a, b, c) = (
            labelled(p, "axial-torsional"),
            labelled(p, "axial"),
            labelled(p, "torsional"),
        );
        assert_eq!(a.len(), 1, "{x}: one axial-torsional mode, got {a:?}");
        assert!(near(&a, at), "{x}: axial-torsional {a:?}, documented {at}");
        assert!(near(&b, ax), "{x}: axial {b:?}, documented {ax}");
        assert!(near(&c, tor), "{x}: torsional {c:?}, documented {tor}");
        // the table's yaw on its guideways is `yaw`, not `tilting`
        assert!(labelled(p, "yaw").iter().any(|f| (f - 325.0).abs() < 2.0));
    }
}

#[test]
fn branches_follow_the_axial_torsional_and_the_lateral_screw_modes() {
    let r = report();
    let tracked: Vec<Vec<BranchMode<'_>>> = r
        .positions
        .iter()
        .map(|p| {
            p.modes
                .iter()
                .map(|m| BranchMode {
                    freq_hz: m.freq_hz,
                    parts: &m.parts,
                })
                .collect()
        })
        .collect();
    let branches = track_branches(&tracked, &BranchOptions::default());
    let freqs = |b: &feeddrive::linear::Branch| -> Vec<f64> {
        b.points()
            .map(|(p, m)| r.positions[p].modes[m].freq_hz)
            .collect()
    };
    let find = |f0: f64| {
        branches
            .iter()
            .find(|b| {
                b.members[0].is_some_and(|m| (r.positions[0].modes[m].freq_hz - f0).abs() < 1.0)
            })
            .map(freqs)
            .unwrap()
    };
    // the axial-torsional mode falls 308 → 289 → 271 Hz while the screw's first lateral
    // modes rise through it (137/140 → 234/241 → 363/373 Hz)
    let at = find(307.5);
    assert_eq!(at.len(), 3);
    assert!(
        (at[1] - 289.3).abs() < 1.0 && (at[2] - 271.3).abs() < 1.0,
        "{at:?}"
    );
    for f0 in [136.9, 139.7] {
        let lat = find(f0);
        assert_eq!(lat.len(), 3, "{lat:?}");
        assert!(
            lat[1] > 230.0 && lat[1] < 245.0 && lat[2] > 360.0 && lat[2] < 375.0,
            "{lat:?}"
        );
    }
    // every mode lies on exactly one branch
    let n: usize = branches.iter().map(|b| b.points().count()).sum();
    assert_eq!(n, r.positions.iter().map(|p| p.modes.len()).sum::<usize>());
}
