//! After the identification, on the analyst's request: keep the modes nearest given
//! frequencies, remove an exponential window's damping.

use super::PositionModal;

/// Keep, for each frequency of `freqs_hz`, the identified mode nearest to it (each mode at
/// most once), in ascending frequency; a warning names a request whose nearest mode is more
/// than 5 % away, and one names the modes dropped.
///
/// This picks among the modes the automatic selection found (their poles, residues and fit
/// unchanged); it does not add a pole the selection rejected.
pub fn keep_nearest_modes(result: &mut PositionModal, freqs_hz: &[f64]) {
    let mut keep = vec![false; result.modes.len()];
    for &f in freqs_hz {
        let best = result
            .modes
            .iter()
            .enumerate()
            .filter(|(k, _)| !keep[*k])
            .min_by(|a, b| (a.1.freq_hz - f).abs().total_cmp(&(b.1.freq_hz - f).abs()));
        match best {
            Some((k, m)) => {
                if (m.freq_hz / f - 1.0).abs() > 0.05 {
                    result.warnings.push(format!(
                        "{}: --poles {f}: the nearest identified mode is at {:.3} Hz",
                        result.label, m.freq_hz
                    ));
                }
                keep[k] = true;
            }
            None => result.warnings.push(format!(
                "{}: --poles {f}: no identified mode left to match it",
                result.label
            )),
        }
    }
    let dropped: Vec<String> = result
        .modes
        .iter()
        .zip(&keep)
        .filter(|(_, k)| !**k)
        .map(|(m, _)| format!("{:.3}", m.freq_hz))
        .collect();
    if !dropped.is_empty() {
        result.warnings.push(format!(
            "{}: --poles: dropped the modes at {} Hz",
            result.label,
            dropped.join(", ")
        ));
    }
    let mut k = 0;
    result.modes.retain(|_| {
        k += 1;
        keep[k - 1]
    });
}

/// Remove the damping an exponential window `e^{−t/τ}` added to every mode (the window shifts
/// each pole left by `1/τ`: [`crate::excite::Window::corrected_damping`], the same correction
/// `excite` documents); the natural frequency becomes `√(ω_d² + σ²)/2π` of the shifted-back
/// pole. The cross-check damping values are left as measured.
pub fn correct_exponential_window(result: &mut PositionModal, tau_s: f64) {
    let w = crate::excite::Window::Exponential { tau: tau_s };
    for m in &mut result.modes {
        let zeta = w.corrected_damping(m.damping_ratio, m.freq_hz);
        let wn = std::f64::consts::TAU * m.freq_hz;
        let wd = wn * (1.0 - m.damping_ratio.powi(2)).sqrt();
        let sigma = m.damping_ratio * wn - 1.0 / tau_s;
        if zeta <= 0.0 {
            result.warnings.push(format!(
                "{}: mode at {:.3} Hz: the window's damping 1/τ exceeds the measured decay (ζ {:.4} → {:.4}); τ = {tau_s} s may be wrong",
                result.label, m.freq_hz, m.damping_ratio, zeta
            ));
        }
        m.damping_ratio = zeta;
        m.freq_hz = (wd * wd + sigma * sigma).sqrt() / std::f64::consts::TAU;
    }
}
