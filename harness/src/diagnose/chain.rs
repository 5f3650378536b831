//! Several causes at once: forward selection with the same blocked cross-validation. The
//! best single candidate is the first step; every other promising candidate is then fitted
//! on top of the extension so far (the vehicle file with the steps' values) and scored on the
//! windows its fits did not see; the one that removes the most is kept when it removes at
//! least [`MIN_STEP_GAIN`] of the nominal held-out error (what a noise-only term cannot),
//! until nothing more helps, [`MAX_STEPS`] are taken, or the residual is at noise level. A
//! further step whose fit ends on a bound of its parameters is not taken (it is making up
//! for something else, not measuring itself).
//!
//! A later least-squares step is fitted together with the least-squares steps before it
//! (refitted from their values, so that a term that made up for a missing one is set right
//! when that one joins); a grid step (and anything on top of one) keeps the steps before at
//! their values. The held-out figures of a step are those of its own fold fits.

use toml::Table;

use super::candidates::Candidate;
use super::score::{on_two_workers, score_on_top, Scored};
use crate::estimation::EstimationError;
use crate::measured::Recording;
use crate::replay::playback::Sources;

/// Share of the nominal held-out error a further step must remove to be kept.
pub const MIN_STEP_GAIN: f64 = 0.05;
/// Steps at most.
pub const MAX_STEPS: usize = 3;
/// Candidates tried on top of the chain at each step: the best of the single ranking that
/// removed anything on their own.
const TRIED_PER_STEP: usize = 5;

/// One step of the chain: a candidate fitted on top of the steps before it.
pub(super) struct Step {
    pub scored: Scored,
    /// The vehicle file the step was fitted on (the file with the earlier steps' values).
    pub base: Table,
}

/// The chain from the single-candidate ranking `ranked` (best first); `nominal_sse` is the
/// held-out weighted SSE there is to explain (the nominal model's, less a baseline's floor);
/// `at_noise` says whether an extension's residual is at noise level (the chain then stops).
pub(super) fn build(
    recorded: &Recording,
    base: &Table,
    sources: Sources,
    candidates: &[Candidate],
    ranked: Vec<Scored>,
    nominal_sse: f64,
    at_noise: &dyn Fn(&Step) -> Result<bool, EstimationError>,
) -> Result<Vec<Step>, EstimationError> {
    let mut ranked = ranked.into_iter();
    let Some(first) = ranked.next() else {
        return Ok(Vec::new());
    };
    let promising: Vec<String> = ranked
        .filter(|s| s.cv_sse < first.cv_sse + nominal_sse)
        .map(|s| s.name)
        .take(TRIED_PER_STEP)
        .collect();
    let mut steps = vec![Step {
        scored: first,
        base: base.clone(),
    }];
    while steps.len() < MAX_STEPS && !at_noise(steps.last().expect("a step"))? {
        let current = steps.last().expect("a step").scored.cv_sse;
        let taken: Vec<&str> = steps.iter().map(|s| s.scored.name.as_str()).collect();
        let tried: Vec<_> = candidates
            .iter()
            .filter(|c| promising.contains(&c.name) && !taken.contains(&c.name.as_str()))
            .collect();
        // The steps so far, each at its latest values (a joint step carries the ones before).
        let earlier = latest(&steps);
        let results = on_two_workers(tried.len(), |i| {
            score_on_top(recorded, base, &earlier, tried[i], sources)
        });
        let mut best: Option<(Scored, Table)> = None;
        for r in results {
            let r = r?;
            // A fit that runs into a bound is making up for something else.
            if r.0.at_bound {
                continue;
            }
            if best.as_ref().is_none_or(|b| r.0.cv_sse < b.0.cv_sse) {
                best = Some(r);
            }
        }
        match best {
            Some((b, on_top)) if current - b.cv_sse >= MIN_STEP_GAIN * nominal_sse => {
                steps.push(Step {
                    scored: b,
                    base: on_top,
                })
            }
            _ => break,
        }
    }
    Ok(steps)
}

/// Against a baseline: a pair of changes that explains what the chain `steps` explains with
/// fewer values. Forward selection starts from the single change that explains most, and a
/// single term can make up for two (a heavier car brakes and accelerates less, as weaker
/// brakes and a looser converter do together); the chain then adds whatever fits what its
/// first step distorted. Every pair of the `changed` candidates (fits on the later drive)
/// without the chain's first step is fitted jointly; the best replaces the chain when both
/// its terms are needed (the second removes at least [`MIN_STEP_GAIN`] of `nominal_sse` on
/// top of the first), it has fewer values than the chain, and the chain's further values
/// do not remove a step's worth more ([`MIN_STEP_GAIN`]: the same bar a step must pass).
/// `None` when no pair does.
pub(super) fn sparser_pair(
    recorded: &Recording,
    base: &Table,
    sources: Sources,
    candidates: &[Candidate],
    changed: &[Scored],
    steps: &[Step],
    nominal_sse: f64,
) -> Result<Option<Vec<Step>>, EstimationError> {
    let (Some(first), Some(last)) = (steps.first(), steps.last()) else {
        return Ok(None);
    };
    let chain_values = extension_values(steps).0.len();
    let others: Vec<&Scored> = changed
        .iter()
        .filter(|s| s.name != first.scored.name && !s.at_bound)
        .collect();
    let pairs: Vec<(&Scored, &Candidate)> = others
        .iter()
        .enumerate()
        .flat_map(|(i, a)| {
            others[i + 1..].iter().filter_map(move |b| {
                candidates
                    .iter()
                    .find(|c| c.name == b.name)
                    .map(|c| (*a, c))
            })
        })
        .filter(|(a, c)| a.keys.len() + c.params.len() < chain_values)
        .collect();
    let results = on_two_workers(pairs.len(), |i| {
        score_on_top(recorded, base, &[pairs[i].0], pairs[i].1, sources)
    });
    let mut best: Option<(usize, Scored, Table)> = None;
    for (i, r) in results.into_iter().enumerate() {
        let (on_top, table) = r?;
        let needed = pairs[i].0.cv_sse - on_top.cv_sse >= MIN_STEP_GAIN * nominal_sse;
        if on_top.at_bound || !needed {
            continue;
        }
        if best.as_ref().is_none_or(|b| on_top.cv_sse < b.1.cv_sse) {
            best = Some((i, on_top, table));
        }
    }
    Ok(best
        .filter(|(_, pair, _)| pair.cv_sse <= last.scored.cv_sse + MIN_STEP_GAIN * nominal_sse)
        .map(|(i, pair, table)| {
            vec![
                Step {
                    scored: pairs[i].0.clone(),
                    base: base.clone(),
                },
                Step {
                    scored: pair,
                    base: table,
                },
            ]
        }))
}

/// The steps' fits at their latest values: a step fitted jointly with the ones before holds
/// their refitted values, so each key is taken from the last step that has it.
fn latest(steps: &[Step]) -> Vec<&Scored> {
    let mut seen: Vec<&str> = Vec::new();
    let mut out = Vec::new();
    for s in steps.iter().rev() {
        if s.scored.keys.iter().all(|k| seen.contains(&k.as_str())) {
            continue;
        }
        seen.extend(s.scored.keys.iter().map(String::as_str));
        out.push(&s.scored);
    }
    out.reverse();
    out
}

/// The extension the chain stands for: each key at the value of the last step that fitted
/// it.
pub(super) fn extension_values(steps: &[Step]) -> (Vec<String>, Vec<f64>) {
    let mut keys: Vec<String> = Vec::new();
    let mut values = Vec::new();
    for s in steps.iter().rev() {
        for (k, &v) in s.scored.keys.iter().zip(&s.scored.values) {
            if !keys.contains(k) {
                keys.push(k.clone());
                values.push(v);
            }
        }
    }
    (keys, values)
}
