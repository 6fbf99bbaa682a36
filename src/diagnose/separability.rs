//! Whether these data can tell two candidates apart at all (stage *decide*, for an ambiguous
//! step).
//!
//! Two candidates `a` and `b` that fit the measured data about equally well may differ by
//! less than the data's uncertainty everywhere (a soft nut and a soft thrust bearing are
//! springs in series in the axial modes), or the noise of this one test may have made them
//! look alike. The measure that tells which: the χ² that `b`, refitted, leaves against `a`'s
//! noise-free prediction of every feature of the data (the same measured modes, channels and
//! positions, their σ and the parameter scatter's covariance):
//!
//! ```text
//! λ(b | a) = min_x ‖ r_b(x) − r_a ‖²,   r = W·(f_model − y)   ⇒   r_b(x) − r_a = W·(f_b(x) − f_a)
//! ```
//!
//! `W` the whitening of the features' covariance, `f` the model's features, `y` the data's.
//! `y` cancels: λ does not depend on this draw of the noise. It is the non-centrality of the
//! χ² difference between the two that data drawn around `a` would show (for features linear
//! in the parameters and Gaussian noise exactly, the non-centrality of the likelihood-ratio
//! test; otherwise to first order, Wald 1943). Where both λ(b | a) and
//! λ(a | b) stay below the ambiguity margin ([`super::DiagnoseOptions::ambiguity_bic`]) a test
//! of these features at this uncertainty cannot decide between the two, whatever its noise:
//! only another channel or position can (the separating measurement).

use super::candidates::apply;
use super::fit;
use super::problem::{Fitted, Problem};
use crate::model::DriveModel;
use nalgebra::DVector;
use serde::Serialize;

/// How far apart the two best candidates of an ambiguous step are on the data's own features.
#[derive(Debug, Clone, Serialize)]
pub struct Separability {
    /// The best candidate.
    pub first: String,
    /// Its rival.
    pub second: String,
    /// λ(second | first): the χ² the second, refitted, leaves against the first's noise-free
    /// prediction of every feature.
    pub second_on_first: f64,
    /// λ(first | second).
    pub first_on_second: f64,
    /// Both below the ambiguity margin: these data cannot tell the two apart at their
    /// uncertainty, whatever the noise's draw.
    pub data_limited: bool,
}

/// [`Separability`] of `a` and `b`, both fitted on `prob` from `current`; None where a refit
/// fails.
pub(super) fn separability(
    prob: &Problem<'_>,
    current: &DriveModel,
    a: &Fitted,
    b: &Fitted,
    grid: usize,
    margin: f64,
) -> Option<Separability> {
    let b_on_a = mimic(prob, current, b, &a.residuals, grid)?;
    let a_on_b = mimic(prob, current, a, &b.residuals, grid)?;
    Some(Separability {
        first: a.cand.id.clone(),
        second: b.cand.id.clone(),
        second_on_first: b_on_a,
        first_on_second: a_on_b,
        data_limited: b_on_a.max(a_on_b) < margin,
    })
}

/// λ(by | target): `by` refitted from its values to the whitened residuals `target` of
/// another candidate's fit (so to that candidate's noise-free features).
fn mimic(
    prob: &Problem<'_>,
    current: &DriveModel,
    by: &Fitted,
    target: &DVector<f64>,
    grid: usize,
) -> Option<f64> {
    fit::fit_from(&by.cand.params, grid, Some(&by.values), |x| {
        let e = prob.evaluate(&apply(current, &by.cand, x)).ok()?;
        (e.residuals.len() == target.len()).then(|| e.residuals - target)
    })
    .map(|r| r.chi2)
    .filter(|c| c.is_finite())
}

impl Separability {
    /// What λ says, in a few words (the console's and the report's line).
    #[must_use]
    pub fn finding(&self) -> &'static str {
        if self.data_limited {
            "these data cannot tell them apart, whatever their noise"
        } else {
            "these data can tell them apart; this test's noise did not"
        }
    }

    /// The evidence sentence.
    #[must_use]
    pub fn sentence(&self, margin: f64) -> String {
        let head = format!(
            "refitted, `{}` reproduces `{}`'s noise-free prediction of every feature of these data within χ² {:.1}, and `{}` `{}`'s within {:.1}",
            self.second, self.first, self.second_on_first, self.first, self.second, self.first_on_second
        );
        if self.data_limited {
            format!("{head}: below the ambiguity margin {margin}, so a test of these modes at this uncertainty cannot decide between the two, whatever its noise; another position or channel can (the separating measurement)")
        } else {
            format!("{head}: the features tell them apart, this test's noise made them look alike; the same test with less noise (more averages) would decide")
        }
    }
}
