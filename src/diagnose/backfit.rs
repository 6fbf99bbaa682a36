//! Stage *update*, the backfit: once later effects are in, is an earlier choice still the best?
//! Greedy steps can pick a mimic first when two effects act at once; each slot is tried with
//! the best first-step alternatives, the other effects refitted once on top of it.

use super::candidates::{self, apply, Candidate};
use super::problem::{fit_candidate, Fitted, Problem};
use super::{CandidateScore, DiagnoseOptions};
use crate::model::DriveModel;
use rayon::prelude::*;

/// A better set of effects than the greedy one.
pub(super) struct Backfit {
    /// The baseline with them.
    pub(super) model: DriveModel,
    /// The effects, the replacement first.
    pub(super) added: Vec<Fitted>,
    /// Why (a sentence).
    pub(super) evidence: String,
}

/// With two or more `added` effects (χ² `chi2_current` together), the first slot whose
/// replacement by one of the five best first-step candidates (`scores`), the others refitted,
/// lowers χ² by more than 1; None if no slot does.
pub(super) fn backfit(
    prob: &Problem<'_>,
    baseline: &DriveModel,
    scores: &[CandidateScore],
    added: &[Fitted],
    chi2_current: f64,
    opts: &DiagnoseOptions,
) -> Option<Backfit> {
    if added.len() < 2 {
        return None;
    }
    let first_step: Vec<String> = {
        let mut v: Vec<&CandidateScore> = scores.iter().filter(|c| c.step == 0).collect();
        v.sort_by(|a, b| a.score.total_cmp(&b.score));
        v.iter().take(5).map(|c| c.effect.clone()).collect()
    };
    for i in 0..added.len() {
        let others: Vec<&Fitted> = added
            .iter()
            .enumerate()
            .filter(|(k, _)| *k != i)
            .map(|(_, f)| f)
            .collect();
        let mut rest = baseline.clone();
        for f in &others {
            rest = apply(&rest, &f.cand, &f.values);
        }
        let ids: Vec<String> = others.iter().map(|f| f.cand.id.clone()).collect();
        let pool: Vec<Candidate> = candidates::candidates(&rest)
            .into_iter()
            .filter(|c| first_step.contains(&c.id) && !ids.contains(&c.id))
            .collect();
        // each alternative for slot i, then the other effects refitted once on top of it
        let trial = |c: &Candidate| -> Option<(Fitted, Vec<Fitted>, DriveModel, f64)> {
            let fi =
                fit_candidate(prob, &rest, c, opts.grid, None, None).filter(Fitted::plausible)?;
            let mut m = apply(baseline, &fi.cand, &fi.values);
            let mut refit = Vec::new();
            let mut chi2 = fi.chi2;
            for f in &others {
                let g = fit_candidate(prob, &m, &f.cand, opts.grid, None, Some(&f.values))
                    .filter(Fitted::plausible)?;
                m = apply(&m, &g.cand, &g.values);
                chi2 = g.chi2;
                refit.push(g);
            }
            Some((fi, refit, m, chi2))
        };
        let best = pool
            .par_iter()
            .filter_map(trial)
            .min_by(|a, b| a.3.total_cmp(&b.3).then(a.0.cand.id.cmp(&b.0.cand.id)));
        if let Some((b, refit, m, chi2)) = best {
            if chi2 < chi2_current - 1.0 && b.cand.id != added[i].cand.id {
                let evidence = format!(
                    "backfit: with the other effect(s) refitted, `{}` replaces `{}` (χ² {:.1} → {:.1})",
                    b.cand.id, added[i].cand.id, chi2_current, chi2
                );
                let mut next = vec![b];
                next.extend(refit);
                return Some(Backfit {
                    model: m,
                    added: next,
                    evidence,
                });
            }
        }
    }
    None
}
