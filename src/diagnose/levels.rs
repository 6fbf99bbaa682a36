//! Level dependence: the same positions measured at two or more excitation levels.
//!
//! A linear model has the same modes at every level. A shift of the modes between levels
//! beyond the measurement noise is therefore the signature of a nonlinear effect, which no
//! linear candidate can explain:
//!
//! * `coulomb-friction` (papers 002, 004): at a low level the guideway and bearing contacts
//!   stick and their presliding stiffness adds to the drive's; at a high level they slide —
//!   the frequencies **fall** as the level rises;
//! * `backlash` (002): at a low level the nut moves inside its dead band and carries no load;
//!   at a high level it is engaged most of the time — the frequencies **rise** with the level;
//! * `nut-preload` (001): when the thrust exceeds the preload one nut unloads and the axial
//!   stiffness drops — the frequencies **fall** once the level is high enough.
//!
//! [`compare`] pairs each level's modes with those of the highest level (the same pairing by
//! frequency and channel visibility as model against measurement, [`super::pairing`]), tests
//! the shifts with a χ² test on the measurement uncertainties alone, and lists the nonlinear
//! candidates whose expected trend matches, for a check in the time domain
//! ([`super::time_domain`]). The linear diagnosis uses the highest level: there friction and
//! backlash matter least (a Coulomb force or a dead band of fixed size is small against a large
//! motion), so the data are closest to a linear model.

use super::features::{MeasuredMode, MeasuredModes, ModelMode};
use super::pairing::pair;
use super::{chi2_quantile, DiagnoseOptions};
use serde::Serialize;
use std::collections::BTreeMap;

/// One mode measured at a lower level and at the highest level.
#[derive(Debug, Clone, Serialize)]
pub struct LevelShift {
    /// Table position \[m\].
    pub position_m: f64,
    /// The lower level.
    pub level: f64,
    /// The highest level (the reference).
    pub reference_level: f64,
    /// Mode number at the lower level.
    pub mode: usize,
    /// Mode number at the highest level.
    pub reference_mode: usize,
    /// Frequency at the lower level \[Hz\].
    pub freq_hz: f64,
    /// Frequency at the highest level \[Hz\].
    pub reference_freq_hz: f64,
    /// `f_high / f_low − 1`: positive when the frequency rises with the level.
    pub rel_shift: f64,
    /// The shift in units of its standard uncertainty.
    pub sigma: f64,
    /// Damping ratio at the lower level, if measured.
    pub damping_ratio: Option<f64>,
    /// Damping ratio at the highest level, if measured.
    pub reference_damping_ratio: Option<f64>,
    /// Which channel pair shows the mode best (empty: no channel information).
    pub channel: String,
}

/// The level comparison of a data set with two or more levels.
#[derive(Debug, Clone, Serialize)]
pub struct LevelDependence {
    /// The levels stated, ascending.
    pub levels: Vec<f64>,
    /// The level the linear diagnosis uses (the highest).
    pub used_level: f64,
    /// Every paired mode of a lower level against the highest.
    pub shifts: Vec<LevelShift>,
    /// `Σ (shift/σ)²` over the pairs.
    pub chi2: f64,
    /// The χ²(pairs) quantile at the diagnosis' significance.
    pub chi2_threshold: f64,
    /// The modes move with the level beyond the noise.
    pub significant: bool,
    /// `falls`, `rises` or `mixed`: how the frequencies move as the level rises (the
    /// σ-weighted mean shift's sign; `mixed` when the significant shifts disagree in sign).
    pub trend: String,
    /// Nonlinear candidates whose expected trend matches, for the time-domain check.
    pub routed: Vec<String>,
    /// Sentences for the report.
    pub summary: Vec<String>,
}

/// Compare the levels of `measured` (None: fewer than two levels stated).
#[must_use]
pub fn compare(measured: &MeasuredModes, opts: &DiagnoseOptions) -> Option<LevelDependence> {
    let levels = measured.levels();
    let &top = levels.last()?;
    if levels.len() < 2 {
        return None;
    }
    let high = measured.at_level(top);
    let sig = |m: &MeasuredMode| m.freq_rel_sigma.unwrap_or(opts.default_freq_sigma);
    let mut shifts = Vec::new();
    for &level in &levels[..levels.len() - 1] {
        let low = measured.at_level(level);
        for x in low.positions() {
            let lo = low.at(x);
            let hi = high.at(x);
            if hi.is_empty() {
                continue;
            }
            // the highest level's modes as the partners to pair with
            let partners: Vec<ModelMode> = hi.iter().map(|m| as_partner(m)).collect();
            let pairs = pair(&lo, &partners, &vec![None; lo.len()]);
            for (m, j) in lo.iter().zip(pairs) {
                let Some(j) = j else { continue };
                let r = hi[j];
                let s = (sig(m).powi(2) + sig(r).powi(2)).sqrt();
                let rel = r.freq_hz / m.freq_hz - 1.0;
                let channel = r
                    .visibility
                    .iter()
                    .max_by(|a, b| a.1.total_cmp(b.1))
                    .map(|(k, _)| k.clone())
                    .unwrap_or_default();
                shifts.push(LevelShift {
                    position_m: x,
                    level,
                    reference_level: top,
                    mode: m.mode,
                    reference_mode: r.mode,
                    freq_hz: m.freq_hz,
                    reference_freq_hz: r.freq_hz,
                    rel_shift: rel,
                    sigma: (r.freq_hz / m.freq_hz).ln() / s,
                    damping_ratio: m.damping_ratio,
                    reference_damping_ratio: r.damping_ratio,
                    channel,
                });
            }
        }
    }
    let chi2: f64 = shifts.iter().map(|s| s.sigma * s.sigma).sum();
    let chi2_threshold = chi2_quantile(opts.significance, shifts.len().max(1));
    let significant = !shifts.is_empty() && chi2 > chi2_threshold;
    // trend: the sign of the σ-weighted mean shift; mixed when shifts beyond 3σ disagree
    let strong: Vec<f64> = shifts
        .iter()
        .filter(|s| s.sigma.abs() > 3.0)
        .map(|s| s.sigma)
        .collect();
    let mean: f64 = shifts.iter().map(|s| s.sigma).sum::<f64>();
    let trend = if strong.iter().any(|s| *s > 0.0) && strong.iter().any(|s| *s < 0.0) {
        "mixed"
    } else if mean < 0.0 {
        "falls"
    } else {
        "rises"
    };
    let routed: Vec<String> = if !significant {
        vec![]
    } else {
        match trend {
            "falls" => vec!["coulomb-friction".into(), "nut-preload".into()],
            "rises" => vec!["backlash".into()],
            _ => vec![
                "coulomb-friction".into(),
                "backlash".into(),
                "nut-preload".into(),
            ],
        }
    };
    let mut summary = vec![format!(
        "data at {} excitation levels ({}); the linear diagnosis uses the highest, {:e}, where friction and backlash matter least",
        levels.len(),
        levels.iter().map(|l| format!("{l:e}")).collect::<Vec<_>>().join(", "),
        top
    )];
    if significant {
        let worst = shifts
            .iter()
            .max_by(|a, b| a.sigma.abs().total_cmp(&b.sigma.abs()))
            .expect("significant: at least one shift");
        summary.push(format!(
            "the modes move with the excitation level (χ² = {chi2:.1} > {chi2_threshold:.1} over {} paired modes): the frequencies {} as the level rises, by up to {:+.2} % (mode {} at {:.0} mm, {:.1} → {:.1} Hz, {:.1} σ). A linear model cannot show this; routed to the time-domain check: {}",
            shifts.len(),
            match trend {
                "falls" => "fall",
                "rises" => "rise",
                _ => "move both ways",
            },
            worst.rel_shift * 100.0,
            worst.mode,
            worst.position_m * 1e3,
            worst.freq_hz,
            worst.reference_freq_hz,
            worst.sigma,
            routed.join(", ")
        ));
    } else {
        summary.push(format!(
            "the levels agree within the noise (χ² = {chi2:.1} ≤ {chi2_threshold:.1} over {} paired modes): no sign of friction, backlash or a nut unloading",
            shifts.len()
        ));
    }
    Some(LevelDependence {
        levels,
        used_level: top,
        shifts,
        chi2,
        chi2_threshold,
        significant,
        trend: trend.to_string(),
        routed,
        summary,
    })
}

/// The report's section on the levels: the summary, the shifts per mode and the
/// time-domain check of each routed candidate with every value it simulated.
#[must_use]
pub fn markdown(ld: &LevelDependence, checks: &[super::time_domain::TimeDomainCheck]) -> String {
    use std::fmt::Write as _;
    let mut s = String::from("\n## Excitation levels\n\n");
    for l in &ld.summary {
        let _ = writeln!(s, "* {l}");
    }
    let _ = writeln!(
        s,
        "\n| position [mm] | level → highest | mode | f [Hz] | f at highest [Hz] | shift [%] | σ |\n|---|---|---|---|---|---|---|"
    );
    for x in &ld.shifts {
        let _ = writeln!(
            s,
            "| {:.0} | {:e} → {:e} | {} | {:.2} | {:.2} | {:+.2} | {:+.1} |",
            x.position_m * 1e3,
            x.level,
            x.reference_level,
            x.mode,
            x.freq_hz,
            x.reference_freq_hz,
            x.rel_shift * 100.0,
            x.sigma
        );
    }
    for c in checks {
        let _ = writeln!(
            s,
            "\n### Time-domain check: `{}` ({})\n\n{}\n\n| {} | f at {:e} [Hz] | f at {:e} [Hz] | shift [%] |\n|---|---|---|---|",
            c.effect,
            if c.consistent { "consistent" } else { "not consistent" },
            c.note,
            c.parameter,
            c.levels.0,
            c.levels.1
        );
        let f = |v: Option<f64>| v.map_or("—".to_string(), |v| format!("{v:.2}"));
        for t in &c.trials {
            let _ = writeln!(
                s,
                "| {:.3e} | {} | {} | {} |",
                t.value,
                t.error
                    .as_ref()
                    .map_or_else(|| f(t.freq_low_hz), |e| format!("failed: {e}")),
                f(t.freq_high_hz),
                t.rel_shift
                    .map_or("—".to_string(), |r| format!("{:+.2}", r * 100.0))
            );
        }
    }
    s
}

/// A measured mode as a pairing partner (its frequency and channel visibility).
pub(crate) fn as_partner(m: &MeasuredMode) -> ModelMode {
    let visibility = if m.visibility.is_empty() {
        BTreeMap::from([("measured".to_string(), 1.0)])
    } else {
        m.visibility.clone()
    };
    ModelMode {
        freq_hz: m.freq_hz,
        damping_ratio: m.damping_ratio.unwrap_or(0.0),
        dominant: String::new(),
        parts: BTreeMap::new(),
        visibility,
        residues: m.residues.iter().map(|(k, r)| (k.clone(), r.abs)).collect(),
        // no shapes: the levels are paired by frequency and visibility as before
        complex_residues: BTreeMap::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mode(x: f64, k: usize, f: f64, level: f64) -> MeasuredMode {
        MeasuredMode {
            position_m: x,
            mode: k,
            freq_hz: f,
            damping_ratio: None,
            freq_rel_sigma: Some(0.002),
            visibility: BTreeMap::new(),
            level: Some(level),
            residues: BTreeMap::new(),
            shape_residues: BTreeMap::new(),
        }
    }

    fn data(shift: f64) -> MeasuredModes {
        let mut modes = Vec::new();
        for (x, f) in [(0.05, [300.0, 560.0]), (0.35, [270.0, 490.0])] {
            for (k, f) in f.iter().enumerate() {
                modes.push(mode(x, k + 1, *f, 10.0));
                // the low level: the same mode, shifted
                modes.push(mode(x, k + 1, f / (1.0 + shift), 1.0));
            }
        }
        MeasuredModes {
            modes,
            ..Default::default()
        }
    }

    #[test]
    fn one_level_is_no_comparison() {
        let mut d = data(0.0);
        d.modes.retain(|m| m.level == Some(10.0));
        assert!(compare(&d, &DiagnoseOptions::default()).is_none());
    }

    #[test]
    fn equal_levels_agree_and_shifted_levels_are_routed_by_their_trend() {
        let opts = DiagnoseOptions::default();
        let same = compare(&data(0.0), &opts).unwrap();
        assert_eq!(same.shifts.len(), 4);
        assert!(!same.significant && same.routed.is_empty());
        assert_eq!(same.used_level, 10.0);
        // σ of a shift: √2 · 0.2 % = 0.28 %; a 2 % fall over 4 modes is χ² ≈ 4·(7.1)² ≫ 13.3
        let falls = compare(&data(-0.02), &opts).unwrap();
        assert!(falls.significant, "{:?}", falls.summary);
        assert_eq!(falls.trend, "falls");
        assert_eq!(falls.routed, vec!["coulomb-friction", "nut-preload"]);
        for s in &falls.shifts {
            assert!((s.rel_shift + 0.02).abs() < 1e-12, "{}", s.rel_shift);
        }
        let rises = compare(&data(0.02), &opts).unwrap();
        assert_eq!(rises.trend, "rises");
        assert_eq!(rises.routed, vec!["backlash"]);
        // within the noise: 0.1 % (0.35 σ per mode) is not significant
        assert!(!compare(&data(0.001), &opts).unwrap().significant);
    }
}
