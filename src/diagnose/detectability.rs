//! What these data would have shown (stage *decide*, for a `none` verdict): for each
//! candidate, the nearest strengths on either side of "as the baseline" that a test of these
//! modes, at their uncertainty, detects.
//!
//! The expected χ² gain of a candidate at strength `s` over the baseline is its non-centrality
//! on the data's own features (the same measured modes, channels and positions, their σ and the
//! parameter scatter's covariance; see [`super::separability`]):
//!
//! ```text
//! λ(s) = ‖ r(s) − r₀ ‖²,   r = W·(f_model − y)   ⇒   r(s) − r₀ = W·(f(s) − f₀)
//! ```
//!
//! independent of this draw's noise `y`. The candidate is added where its BIC gain reaches
//! [`super::DiagnoseOptions::min_bic_gain`], so where `λ(s) ≥ min_bic_gain + ln n` the effect
//! at `s` is named in about half of such tests, and more often beyond. A `none` verdict with
//! an effect of a size inside these limits says what the data hold, not that the drive lacks
//! it. Each limit is searched from the neutral value outwards in steps that double, then
//! bisected.

use super::candidates::{apply, neutral, Candidate, Knob, Neutral};
use super::fit::{from_unit, to_unit};
use super::problem::Problem;
use crate::model::DriveModel;
use nalgebra::DVector;
use rayon::prelude::*;
use serde::Serialize;

/// The strengths of one candidate that these data detect.
#[derive(Debug, Clone, Serialize)]
pub struct DetectionLimit {
    /// The candidate (`<effect>`, `parameter:<name>`).
    pub candidate: String,
    /// Its parameter (name with unit).
    pub parameter: String,
    /// The value at which it leaves the baseline as it is; None where that is a limit of its
    /// range (0 or ∞).
    pub neutral: Option<f64>,
    /// The nearest value below the neutral one (or below ∞) that these data detect; None: no
    /// value down to the range's bound.
    pub below: Option<f64>,
    /// The nearest value above the neutral one (or above 0) that these data detect; None: no
    /// value up to the range's bound.
    pub above: Option<f64>,
}

impl DetectionLimit {
    /// Strength `v` lies between the limits: these data would not show it. (Equal limits:
    /// the candidate shows at its neutral value already, so at every value.)
    #[must_use]
    pub fn hides(&self, v: f64) -> bool {
        if self.below.is_some() && self.below == self.above {
            return false;
        }
        self.below.is_none_or(|b| v > b) && self.above.is_none_or(|a| v < a)
    }

    /// `a thrust-torque coefficient [m] below −0.0012 or above 0.0011`.
    #[must_use]
    pub fn describe(&self) -> String {
        let f = super::problem::fmt_sig;
        let range = match (self.below, self.above) {
            (Some(b), Some(a)) if b == a => {
                format!("at any value (switched on at {} it already shows)", f(b))
            }
            (Some(b), Some(a)) => format!("below {} or above {}", f(b), f(a)),
            (Some(b), None) => format!("below {}", f(b)),
            (None, Some(a)) => format!("above {}", f(a)),
            (None, None) => "nowhere in its search range".into(),
        };
        format!("`{}`: {} {range}", self.candidate, self.parameter)
    }
}

/// The first search step in the unit coordinate (0.7 % of a factor's range 0.25–4).
const FIRST_STEP: f64 = 0.0025;
/// A limit is bracketed to this fraction of its distance from where the search started.
const WIDTH: f64 = 0.03;
/// Evaluations per limit at most (steps out, then false position within the bracket).
const MAX_EVALUATIONS: usize = 16;

/// The detection limit of each of `cands` on `prob`, from `baseline` whose whitened residuals
/// are `r0`; `threshold` the λ at which a candidate counts as detected.
pub(super) fn detection_limits(
    prob: &Problem<'_>,
    baseline: &DriveModel,
    r0: &DVector<f64>,
    cands: &[Candidate],
    threshold: f64,
) -> Vec<DetectionLimit> {
    cands
        .par_iter()
        .filter_map(|c| {
            let p = c.params.first()?;
            let lambda = |u: f64| -> Option<f64> {
                let e = prob
                    .evaluate(&apply(baseline, c, &[from_unit(p, u)]))
                    .ok()?;
                (e.residuals.len() == r0.len()).then(|| (&e.residuals - r0).norm_squared())
            };
            let n = neutral(baseline, c);
            let (below, above) = match n {
                Neutral::At(v) => {
                    let u0 = to_unit(p, v).clamp(0.0, 1.0);
                    // a recalibration by 1 is the baseline itself; an effect switched on at
                    // its neutral value may not be (a preloaded double nut at the reference
                    // preload is mirrored, the single-flank interface is not)
                    let l0 = match c.knob {
                        Knob::Recalibrate(_) => 0.0,
                        Knob::AddEffect(_) => lambda(u0)?,
                    };
                    if l0 >= threshold {
                        (Some(u0), Some(u0))
                    } else {
                        (
                            search(&lambda, u0, l0, -1.0, threshold),
                            search(&lambda, u0, l0, 1.0, threshold),
                        )
                    }
                }
                Neutral::BelowRange => (None, search_from_end(&lambda, 0.0, 1.0, threshold)),
                Neutral::AboveRange => (search_from_end(&lambda, 1.0, -1.0, threshold), None),
            };
            Some(DetectionLimit {
                candidate: c.id.clone(),
                parameter: p.name.clone(),
                neutral: match n {
                    Neutral::At(v) => Some(v),
                    _ => None,
                },
                below: below.map(|u| from_unit(p, u)),
                above: above.map(|u| from_unit(p, u)),
            })
        })
        .collect()
}

/// From the range's end `u_end` (the nearest the candidate comes to the baseline) inwards:
/// the end itself where it is already detected.
fn search_from_end(
    lambda: &impl Fn(f64) -> Option<f64>,
    u_end: f64,
    dir: f64,
    threshold: f64,
) -> Option<f64> {
    let l = lambda(u_end)?;
    if l >= threshold {
        return Some(u_end);
    }
    search(lambda, u_end, l, dir, threshold)
}

/// The nearest unit coordinate from `u0` (where `λ = lambda0`) in direction `dir` (±1)
/// where `λ ≥ threshold`; None: not within the range. On `g = √λ − √threshold`, nearly
/// linear in the distance from the neutral value (λ grows as its square): steps out from
/// [`FIRST_STEP`] to the secant's prediction (at most four times the distance so far), then
/// false position (the Illinois variant) within the bracket to [`WIDTH`] of the distance; the detected end
/// of the bracket is returned.
fn search(
    lambda: &impl Fn(f64) -> Option<f64>,
    u0: f64,
    lambda0: f64,
    dir: f64,
    threshold: f64,
) -> Option<f64> {
    let bound = if dir > 0.0 { 1.0 } else { 0.0 };
    let root = threshold.sqrt();
    let g = |u: f64| lambda(u).map(|l| l.sqrt() - root);
    let (mut a, mut ga) = (u0, lambda0.sqrt() - root);
    let mut u = (u0 + dir * FIRST_STEP).clamp(0.0, 1.0);
    let mut evaluations = 0;
    // out: until g ≥ 0
    let (mut b, mut gb) = loop {
        evaluations += 1;
        let gu = g(u)?;
        if gu >= 0.0 {
            break (u, gu);
        }
        if u == bound || evaluations >= MAX_EVALUATIONS {
            return None;
        }
        let slope = (gu - ga) / (u - a);
        let far = (u - u0).abs();
        let next = if slope * dir > 0.0 {
            u - gu / slope
        } else {
            u + dir * far
        };
        let step = (next - u).abs().clamp(0.25 * far, 4.0 * far);
        (a, ga) = (u, gu);
        u = (u + dir * step).clamp(0.0, 1.0);
    };
    // in: false position between a (g < 0) and b (g ≥ 0)
    let mut side = 0i8;
    while (b - a).abs() > WIDTH * (b - u0).abs() && evaluations < MAX_EVALUATIONS {
        evaluations += 1;
        let m = (a * gb - b * ga) / (gb - ga);
        let m = if m.is_finite() && (m - a) * (m - b) < 0.0 {
            m
        } else {
            0.5 * (a + b)
        };
        let gm = g(m)?;
        if gm >= 0.0 {
            (b, gb) = (m, gm);
            if side == 1 {
                ga *= 0.5;
            }
            side = 1;
        } else {
            (a, ga) = (m, gm);
            if side == -1 {
                gb *= 0.5;
            }
            side = -1;
        }
    }
    Some(b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn search_finds_the_crossing_of_a_quadratic() {
        // λ(u) = (u − 0.5)²·1e4: crosses 9 at |u − 0.5| = 0.03
        let lambda = |u: f64| Some((u - 0.5).powi(2) * 1e4);
        let up = search(&lambda, 0.5, 0.0, 1.0, 9.0).unwrap();
        let down = search(&lambda, 0.5, 0.0, -1.0, 9.0).unwrap();
        assert!((up - 0.53).abs() < 0.002 && up >= 0.53, "{up}");
        assert!((down - 0.47).abs() < 0.002 && down <= 0.47, "{down}");
        // a crossing far out, at |u − 0.5| = 0.4 (λ = 1600 there)
        let far = search(&lambda, 0.5, 0.0, 1.0, 1600.0).unwrap();
        assert!((far - 0.9).abs() < 0.002, "{far}");
    }

    #[test]
    fn search_needs_few_evaluations_where_lambda_grows_as_the_square() {
        let count = std::cell::Cell::new(0);
        let lambda = |u: f64| {
            count.set(count.get() + 1);
            Some((u - 0.3).powi(2) * 4e4)
        };
        let up = search(&lambda, 0.3, 0.0, 1.0, 14.0).unwrap();
        assert!((up - (0.3 + (14.0f64 / 4e4).sqrt())).abs() < 0.002, "{up}");
        assert!(count.get() <= 8, "{} evaluations", count.get());
    }

    #[test]
    fn search_reports_none_when_the_range_holds_no_crossing() {
        let lambda = |u: f64| Some(u);
        assert_eq!(search(&lambda, 0.0, 0.0, 1.0, 2.0), None);
        // already detected at the range's end
        assert_eq!(search_from_end(&lambda, 1.0, -1.0, 0.5), Some(1.0));
    }

    #[test]
    fn hides_what_lies_between_the_limits() {
        let l = DetectionLimit {
            candidate: "x".into(),
            parameter: "p".into(),
            neutral: Some(1.0),
            below: Some(0.9),
            above: None,
        };
        assert!(l.hides(0.95) && l.hides(3.0) && !l.hides(0.85));
        // shows at its neutral value already: hides nothing
        let on = DetectionLimit {
            below: Some(1000.0),
            above: Some(1000.0),
            ..l
        };
        assert!(!on.hides(1000.0) && !on.hides(600.0));
        assert!(on.describe().contains("at any value"), "{}", on.describe());
    }
}
