//! Stage *explain*, the prediction test: a candidate fitted on all positions but one predicts
//! the one left out (leave-one-position-out cross-validation). A stand-in that bends one
//! parameter to the pattern of some positions predicts the others badly; a real effect
//! predicts them within the noise.

use super::candidates::apply;
use super::problem::{fit_candidate, Fitted, Problem};
use super::DiagnoseOptions;
use crate::model::DriveModel;
use rayon::prelude::*;
use std::collections::BTreeMap;

/// χ² per feature of each of `fitted` (fitted on `current`) on the positions it was not fitted
/// to, one left out at a time (refits started at the full fit's values), by candidate id;
/// empty with fewer than 3 positions.
pub(super) fn held_out_chi2(
    prob: &Problem<'_>,
    current: &DriveModel,
    fitted: &[Fitted],
    opts: &DiagnoseOptions,
) -> BTreeMap<String, f64> {
    let np = prob.positions.len();
    let mut held = BTreeMap::new();
    if np < 3 {
        return held;
    }
    // (candidate, left-out position) → (χ², features) of the prediction there
    let runs: Vec<(usize, usize)> = (0..fitted.len())
        .flat_map(|c| (0..np).map(move |leave| (c, leave)))
        .collect();
    let predicted: Vec<Option<(usize, f64, usize)>> = runs
        .par_iter()
        .map(|&(c, leave)| {
            let f = &fitted[c];
            let keep: Vec<usize> = (0..np).filter(|&i| i != leave).collect();
            let start = Some(f.values.as_slice());
            let ff = fit_candidate(prob, current, &f.cand, opts.grid, Some(&keep), start)?;
            let m = apply(current, &f.cand, &ff.values);
            let e = prob.evaluate_with(&m, Some(&[leave])).ok()?;
            Some((c, e.residuals.norm_squared(), e.residuals.len()))
        })
        .collect();
    for (c, f) in fitted.iter().enumerate() {
        let (tot, cnt) = predicted
            .iter()
            .flatten()
            .filter(|p| p.0 == c)
            .fold((0.0, 0usize), |(t, n), p| (t + p.1, n + p.2));
        if cnt > 0 {
            held.insert(f.cand.id.clone(), tot / cnt as f64);
        }
    }
    held
}
