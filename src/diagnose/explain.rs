//! Stage *explain*: every candidate fitted, greedy, one effect at a time (BIC, plausible
//! ranges, rivals), with a backfit of earlier choices once later effects are in.

use super::candidates::{self, apply, Candidate};
use super::features::ModelMode;
use super::problem::{cosine, fit_candidate, Evaluation, Fitted, Problem};
use super::{backfit, held_out};
use super::{CandidateScore, DiagnoseOptions};
use crate::model::DriveModel;
use rayon::prelude::*;
use std::collections::BTreeMap;

/// What the explain stage found: the effects added (in order), every candidate's score, the
/// ambiguous set, the best implausible fit, and the evidence sentences.
pub(super) struct Explained {
    /// `ln n` of the BIC.
    pub(super) ln_n: f64,
    /// Every candidate fitted, per step.
    pub(super) scores: Vec<CandidateScore>,
    /// The effects added, in order.
    pub(super) added: Vec<Fitted>,
    /// The baseline with them.
    pub(super) current: DriveModel,
    /// Candidates as good as the best where the first step stopped ambiguous.
    pub(super) ambiguous_with: Vec<String>,
    /// The best two of an ambiguous step.
    pub(super) ambiguous_best: Option<(Fitted, Fitted)>,
    /// Why (sentences).
    pub(super) evidence: Vec<String>,
    /// The best implausible fit, described, and its BIC.
    pub(super) partial: Option<(String, f64)>,
}

/// Fit every candidate on `prob` from `baseline` (whose evaluation is `e0`, χ² `chi2_0`,
/// significance threshold `threshold`) and add the best, one at a time (module docs of
/// [`super`], step 4–5).
pub(super) fn explain(
    prob: &mut Problem<'_>,
    baseline: &DriveModel,
    e0: &Evaluation,
    chi2_0: f64,
    threshold: f64,
    opts: &DiagnoseOptions,
) -> Explained {
    let n = prob.n();
    let ln_n = (n.max(2) as f64).ln();
    let mut scores = Vec::new();
    let mut added: Vec<Fitted> = Vec::new();
    let mut current = baseline.clone();
    let mut chi2_current = chi2_0;
    let mut r_current = e0.residuals.clone();
    let mut ambiguous_with = Vec::new();
    let mut ambiguous_best: Option<(Fitted, Fitted)> = None;
    let mut evidence = Vec::new();
    let mut partial: Option<String> = None;
    let mut partial_bic = f64::INFINITY;
    // the candidates are fitted even when the baseline's χ² is within its quantile: a
    // one-parameter discrepancy (a 15 % soft nut) can hide in a χ²(n) test over many
    // features, but not in the likelihood-ratio test of the BIC gain (Δχ² ≥ 6 + ln n for
    // one parameter: p ≈ 2e-3 per candidate under the null at n = 40; candidates are
    // correlated, and on 100 null FRF draws the best one's gain never reached 6)
    {
        for step in 0..opts.max_effects {
            let used: Vec<String> = added.iter().map(|f| f.cand.id.clone()).collect();
            let cands: Vec<Candidate> = candidates::candidates(&current)
                .into_iter()
                .filter(|c| !used.contains(&c.id))
                .collect();
            let mut fitted: Vec<Fitted> = cands
                .par_iter()
                .filter_map(|c| fit_candidate(prob, &current, c, opts.grid, None, None))
                .collect();
            if fitted.is_empty() {
                break;
            }
            let bic = |f: &Fitted| f.chi2 + f.cand.params.len() as f64 * ln_n;
            fitted.sort_by(|a, b| bic(a).total_cmp(&bic(b)).then(a.cand.id.cmp(&b.cand.id)));
            // a fit outside its plausible range (or on a bound) is not an explanation: the
            // plausible ones decide, in BIC order; the best implausible one is reported
            let (mut ok, implausible): (Vec<Fitted>, Vec<Fitted>) =
                fitted.into_iter().partition(Fitted::plausible);
            if let Some(f) = implausible.first() {
                if ok
                    .first()
                    .is_none_or(|b| bic(f) < bic(b) - opts.decisive_bic)
                {
                    if partial.is_none() {
                        partial = Some(f.describe());
                        partial_bic = bic(f);
                    }
                    evidence.push(format!(
                        "step {step}: the best fit `{}` needs {}: outside the plausible range, so not an explanation{}",
                        f.cand.id,
                        f.describe_values(),
                        ok.first().map_or(String::new(), |b| format!(
                            "; the best plausible candidate `{}` is worse by {:.1} in BIC",
                            b.cand.id,
                            bic(b) - bic(f)
                        ))
                    ));
                }
            }
            let n_ok = ok.len();
            ok.extend(implausible);
            let fitted = ok;
            let best_dr = &fitted[0].residuals - &r_current;
            let excess = (chi2_current - n as f64).max(1e-12);
            // prediction on held-out positions for the two best of the first step
            let held = if step == 0 {
                held_out::held_out_chi2(prob, &current, &fitted[..fitted.len().min(2)], opts)
            } else {
                BTreeMap::new()
            };
            for f in &fitted {
                let dr = &f.residuals - &r_current;
                scores.push(CandidateScore {
                    effect: f.cand.id.clone(),
                    score: bic(f),
                    chi2: f.chi2,
                    removed_fraction: (chi2_current - f.chi2) / excess,
                    params: by_name(&f.cand, &f.values),
                    sigma: by_name(&f.cand, &f.sigma),
                    at_bound: f.at_bound,
                    plausible: f.plausible(),
                    step,
                    held_out_chi2_per_feature: held.get(&f.cand.id).copied(),
                    parallel_to_best: cosine(&dr, &best_dr),
                });
            }
            let b0 = bic(&fitted[0]);
            let gain = chi2_current - b0;
            if n_ok == 0 {
                break;
            }
            if gain < opts.min_bic_gain {
                evidence.push(format!(
                    "step {step}: the best candidate `{}` lowers the BIC by only {gain:.1} (< {}): not added",
                    fitted[0].cand.id, opts.min_bic_gain
                ));
                break;
            }
            let k_ln_n = fitted[0].cand.params.len() as f64 * ln_n;
            if let Some((alt, alt_best)) =
                chi2_in_pairing_of(prob, &current, &fitted[0], opts.parameter_scatter)
                    .filter(|(alt, alt_best)| alt - alt_best - k_ln_n < opts.min_bic_gain)
            {
                evidence.push(format!(
                    "step {step}: the best candidate `{}` lowers χ² from {chi2_current:.1} to {:.1} by pairing a measured mode with another model mode: with that pairing (and the scatter's covariance at it) the model without it has χ² {alt:.1}, with it {alt_best:.1} (BIC gain {:.1} < {}): not added",
                    fitted[0].cand.id,
                    fitted[0].chi2,
                    alt - alt_best - k_ln_n,
                    opts.min_bic_gain
                ));
                break;
            }
            let rivals: Vec<&Fitted> = fitted[1..n_ok]
                .iter()
                .filter(|f| bic(f) - b0 < opts.ambiguity_bic)
                .collect();
            let removed_total = (chi2_0 - fitted[0].chi2) / (chi2_0 - n as f64).max(1e-12);
            if !rivals.is_empty() && removed_total < opts.explained_fraction {
                evidence.push(format!(
                    "step {step}: `{}` and {} rival(s) within {} of the BIC each remove only part of the excess ({:.0} % of it for the best): none explains the gap",
                    fitted[0].cand.id,
                    rivals.len(),
                    opts.ambiguity_bic,
                    removed_total * 100.0
                ));
                break;
            }
            if !rivals.is_empty() {
                ambiguous_with = std::iter::once(fitted[0].cand.id.clone())
                    .chain(rivals.iter().map(|f| f.cand.id.clone()))
                    .collect();
                evidence.push(format!(
                    "step {step}: `{}` (BIC {:.1}) and {} explain the data about equally (within {} of the BIC)",
                    fitted[0].cand.id,
                    b0,
                    rivals.iter().map(|f| format!("`{}` ({:.1})", f.cand.id, bic(f))).collect::<Vec<_>>().join(", "),
                    opts.ambiguity_bic
                ));
                let mut it = fitted.into_iter();
                let first = it.next().expect("non-empty");
                let second = it.next().expect("a rival exists");
                ambiguous_best = Some((first, second));
                break;
            }
            let mut best = fitted.into_iter().next().expect("non-empty");
            // the parameter scatter's covariance linearised again, at the model with the
            // effect in, and the effect's strength refitted under it: the modes the effect adds
            // (unpaired in the baseline) carry no sensitivity to the scatter there, so the
            // first fit trusts them to their independent σ alone. Only where the effect
            // leaves noise (χ² within its quantile): with a second effect still missing, the
            // refit lets the scatter take part of the first effect's (a 5 kg payload beside a
            // thrust torque went from 3.9 to 2.2 kg), and the steps after it and the backfit
            // are what set the values
            let before = current.clone();
            let refit = if best.chi2 <= threshold {
                refit_relinearised(prob, &before, &best, opts)
            } else {
                None
            };
            if let Some(r) = &refit {
                best.values.clone_from(&r.values);
                best.sigma.clone_from(&r.sigma);
                if let Some(s) = scores
                    .iter_mut()
                    .find(|s| s.step == step && s.effect == best.cand.id)
                {
                    s.params = by_name(&best.cand, &best.values);
                    s.sigma = by_name(&best.cand, &best.sigma);
                }
            }
            let runner = scores
                .iter()
                .filter(|s| s.step == step && s.effect != best.cand.id && s.plausible)
                .min_by(|a, b| a.score.total_cmp(&b.score));
            evidence.push(format!(
                "step {step}: `{}` fitted {} lowers χ² from {:.1} to {:.1} (BIC gain {gain:.1}){}",
                best.cand.id,
                best.cand
                    .params
                    .iter()
                    .zip(best.values.iter().zip(&best.sigma))
                    .map(|(p, (v, s))| format!("{} = {v:.4} ± {s:.2}", p.name))
                    .collect::<Vec<_>>()
                    .join(", "),
                chi2_current,
                best.chi2,
                runner.map_or(String::new(), |r| format!(
                    "; runner-up `{}` reaches χ² {:.1} (BIC {:.1} higher)",
                    r.effect,
                    r.chi2,
                    r.score - b0
                ))
            ));
            current = apply(&before, &best.cand, &best.values);
            chi2_current = best.chi2;
            r_current = best.residuals.clone();
            // the parameter scatter's covariance linearised again, at the model with the
            // effect in (a 5 kg payload changes the sensitivities of the modes it moves):
            // the next step asks whether what is left is that scatter
            if let Some((r, chi2)) = relinearise(prob, &current, opts.parameter_scatter) {
                evidence.push(format!(
                    "step {step}: with `{}` in, the parameter scatter's covariance is linearised again at the updated model: χ² {chi2_current:.1} → {chi2:.1}",
                    best.cand.id
                ));
                r_current = r;
                chi2_current = chi2;
            }
            added.push(best);
            if chi2_current <= threshold {
                break;
            }
        }
    }
    if let Some(b) = backfit::backfit(prob, baseline, &scores, &added, chi2_current, opts) {
        evidence.push(b.evidence);
        current = b.model;
        added = b.added;
    }
    // a fitted factor far outside the tolerance the model claims is itself a finding
    for f in &added {
        for (p, v) in f.cand.params.iter().zip(&f.values) {
            if p.name.ends_with("factor") && !(0.5..=2.0).contains(v) {
                evidence.push(format!(
                    "`{}` needs {} = {v:.3}, far outside the few percent the model tolerance assumes: the fit is a stand-in, the model's form (or the data's pairing) may be what is wrong",
                    f.cand.id, p.name
                ));
            }
        }
    }
    Explained {
        ln_n,
        scores,
        added,
        current,
        ambiguous_with,
        ambiguous_best,
        evidence,
        partial: partial.map(|p| (p, partial_bic)),
    }
}

/// χ² of `current` held at the pairing of `best`'s fitted model, and χ² of that fitted
/// model, both under the parameter scatter's covariance linearised at that pairing; None
/// where the pairing is `current`'s own or does not carry over (another number of modes at a
/// position, [`Problem::evaluate_paired`]).
///
/// The pairing is a discrete choice (frequency distance and channel visibility, not χ²), so a
/// model's χ² can jump where a small change of a parameter makes a measured mode change
/// partner. A candidate's gain that the model without it reaches at the candidate's own
/// pairing is that jump, not the candidate's. Measured on null FRFs of 3 channel pairs (FRF
/// trial 1004, coupling decoy): at 200 mm the identification found one mode at 239.2 Hz where
/// the truth has two (232.4 and 238.9 Hz); the baseline paired it with its 234.4 Hz mode, a
/// table mass 0.2 % lower with its 240.9 Hz mode (χ² fell by 6 in that step), and
/// `parameter:table.mass` and `parameter:nut.ball_stiffness` came out `ambiguous`. Held at
/// that pairing, the baseline has χ² 16.1 against the candidate's 10.6: a BIC gain of 2.
fn chi2_in_pairing_of(
    prob: &Problem<'_>,
    current: &DriveModel,
    best: &Fitted,
    scatter: f64,
) -> Option<(f64, f64)> {
    let own = prob.evaluate(current).ok()?;
    let with = prob
        .evaluate(&apply(current, &best.cand, &best.values))
        .ok()?;
    let ascending = |modes: &[ModelMode]| modes.windows(2).all(|w| w[0].freq_hz <= w[1].freq_hz);
    let carries_over = own.modes.len() == with.modes.len()
        && own
            .modes
            .iter()
            .zip(&with.modes)
            .all(|(a, b)| a.len() == b.len() && ascending(a) && ascending(b));
    if with.pairs == own.pairs || !carries_over {
        return None;
    }
    debug_assert!(
        prob.evaluate_paired(&own.modes, &own.pairs)
            .is_some_and(|x| x.raw == own.raw),
        "a model held at its own pairing is its own evaluation"
    );
    let e = prob.evaluate_paired(&own.modes, &with.pairs)?;
    // the covariance too at that pairing (its sensitivities those of the new partners),
    // and the candidate's χ² under it
    let chi2 = |cov: &Option<super::nuisance::Covariance>, e: &Evaluation| match cov {
        Some(c) => c.whiten(&e.raw).norm_squared(),
        None => e.residuals.norm_squared(),
    };
    let cov = prob.correlated_paired(current, &e, scatter, true);
    Some((chi2(&cov, &e), chi2(&cov, &with)))
}

/// `values` (one per parameter of `cand`) keyed by the parameters' names.
fn by_name(cand: &Candidate, values: &[f64]) -> BTreeMap<String, f64> {
    cand.params
        .iter()
        .zip(values)
        .map(|(p, v)| (p.name.clone(), *v))
        .collect()
}

/// `best` (fitted on `before`) refitted from its values under the parameter scatter's
/// covariance linearised at `before` with `best` in; `prob`'s covariance is left as it was.
/// None where there is no correlated covariance or the refit is not plausible.
fn refit_relinearised(
    prob: &mut Problem<'_>,
    before: &DriveModel,
    best: &Fitted,
    opts: &DiagnoseOptions,
) -> Option<Fitted> {
    let kept = prob.cov.clone()?;
    let with = apply(before, &best.cand, &best.values);
    let refit = relinearise(prob, &with, opts.parameter_scatter).and_then(|_| {
        fit_candidate(
            prob,
            before,
            &best.cand,
            opts.grid,
            None,
            Some(&best.values),
        )
    });
    prob.cov = Some(kept);
    refit.filter(Fitted::plausible)
}

/// Rebuild `prob`'s correlated covariance at `current` and return `current`'s whitened
/// residuals and χ² under it; None (and `prob` unchanged) where there is no correlated
/// covariance or `current` cannot be evaluated.
fn relinearise(
    prob: &mut Problem<'_>,
    current: &DriveModel,
    scatter: f64,
) -> Option<(nalgebra::DVector<f64>, f64)> {
    prob.cov.as_ref()?;
    let e = prob.evaluate(current).ok()?;
    let cov = prob.correlated(current, &e, scatter)?;
    let r = cov.whiten(&e.raw);
    prob.cov = Some(cov);
    let chi2 = r.norm_squared();
    Some((r, chi2))
}
