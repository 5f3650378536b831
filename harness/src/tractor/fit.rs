//! What a tractor's recording says the model has wrong: each candidate parameter of the
//! tractor plant (the vehicle's mass, its rolling resistance, the shift clutches' kinetic
//! friction, the clutch and the synchronizer valves' response, the tires' compliance, the
//! engine's speed control) fitted alone to the recording through the play-back
//! ([`super::replay`]), by a golden-section search of its scale over a bounded range; each
//! candidate's gain is how much of the play-back's error it removes. Each candidate is also
//! cross-validated: the recording is cut into [`FOLDS`] blocks of equal length, and for each
//! block the factor that fits the other blocks best (among those the search tried, and the
//! nominal) is scored on the block it did not see; the held-out gain pools those scores. The
//! search ran on the whole recording, so the factors it tried cluster near the whole
//! recording's best: the held-out gain is an optimistic one (it spares a search per block),
//! which still exposes a factor that fits a part of the drive at the others' cost. The
//! candidates are ranked by the smaller of their two gains; the best is named the cause when
//! that removes at least [`NAMED_GAIN`] of the error and clearly more than any other's; otherwise the
//! report says no single parameter explains the miss (a wiring fault, a control the model
//! lacks, two effects at once).
//!
//! The error is the mean over the compared signals of their RMSE over their range (the
//! play-back's NRMSE), squared: every signal counts by how much of its own span it misses.
//! A block's error is the same over its samples alone, so the whole recording's is the
//! blocks' weighted by their samples.

use plant::dct::TractorParams;
use plant::powertrain::Powertrain;
use serde::Serialize;

use super::recording::TractorRecording;
use super::replay::{replay_with, TractorReplay};

/// The share of the error the best candidate must remove to be named the cause.
pub const NAMED_GAIN: f64 = 0.5;
/// ... and the next candidate must remove at most this share of what the best one removes.
pub const RUNNER_UP_SHARE: f64 = 0.8;
/// A candidate that removes less than this share has no scale worth printing.
const NO_GAIN: f64 = 1e-3;
/// Golden-section steps per candidate (the bracket shrinks to 0.618^n of its width).
const STEPS: usize = 18;
/// Blocks of the recording for the cross-validation.
pub const FOLDS: usize = 4;

/// A parameter the fit may change, by the factor it scales it by.
#[derive(Debug, Clone, Copy)]
pub struct Candidate {
    pub name: &'static str,
    /// What it stands for in the machine.
    pub meaning: &'static str,
    /// The factor's range.
    pub lo: f64,
    pub hi: f64,
    apply: fn(&mut TractorParams, f64),
}

/// Every candidate, in the report's order.
pub const CANDIDATES: [Candidate; 7] = [
    Candidate {
        name: "mass",
        meaning: "the tractor's mass (ballast, an implement carried)",
        lo: 0.5,
        hi: 2.0,
        apply: |p, f| p.body.mass_kg *= f,
    },
    Candidate {
        name: "rolling_resistance",
        meaning: "the rolling resistance F0 (soil, tires)",
        lo: 0.2,
        hi: 5.0,
        apply: |p, f| p.body.f0_n *= f,
    },
    Candidate {
        name: "shift_clutch_friction",
        meaning: "the odd and even clutches' kinetic friction (oil, wear)",
        lo: 0.5,
        hi: 2.0,
        apply: |p, f| p.shift_clutch.mu_kinetic *= f,
    },
    Candidate {
        name: "clutch_valve_response",
        meaning: "the clutch valves' rise time (valve, oil temperature)",
        lo: 0.3,
        hi: 3.0,
        apply: |p, f| p.clutch_pcv.rise_90_s *= f,
    },
    Candidate {
        name: "sync_valve_response",
        meaning: "the synchronizer valves' rise time",
        lo: 0.3,
        hi: 3.0,
        apply: |p, f| p.sync_pcv.rise_90_s *= f,
    },
    Candidate {
        name: "tire_compliance",
        meaning: "the tires' and half shafts' torsional stiffness",
        lo: 0.25,
        hi: 4.0,
        apply: |p, f| {
            p.body.compliance_nm_per_rad *= f;
            p.body.compliance_nms_per_rad *= f.sqrt();
        },
    },
    Candidate {
        name: "engine_speed_control",
        meaning: "the engine's speed-control gain (its governor)",
        lo: 0.3,
        hi: 3.0,
        apply: |p, f| p.engine.speed_gain_per_rad_s *= f,
    },
];

/// One candidate fitted.
#[derive(Debug, Clone, Serialize)]
pub struct Fitted {
    pub name: &'static str,
    pub meaning: &'static str,
    /// The scale that fits best, and the error with it.
    pub factor: f64,
    pub error: f64,
    /// The share of the nominal error it removes.
    pub gain: f64,
    /// The share of the nominal error it removes on blocks its factor was not fitted to.
    pub held_out_gain: f64,
}

impl Fitted {
    /// The smaller of its gains on the whole recording and held out: what it surely removes.
    pub fn sure_gain(&self) -> f64 {
        self.gain.min(self.held_out_gain)
    }
}

/// A fit's outcome.
#[derive(Debug, Clone, Serialize)]
pub struct TractorFit {
    pub source: String,
    /// The play-back's error with the nominal parameters.
    pub nominal_error: f64,
    /// Best first.
    pub fitted: Vec<Fitted>,
    /// The cause named, when one candidate explains the miss.
    pub named: Option<&'static str>,
    /// Whether the nominal model already retraces the recording (nothing to explain).
    pub retraced: bool,
}

/// The play-back's error: the mean squared NRMSE of its signals.
fn error_of(r: &TractorReplay) -> f64 {
    let n = r.signals.len().max(1) as f64;
    r.signals.iter().map(|s| s.all.nrmse.powi(2)).sum::<f64>() / n
}

/// The block each sample is in (equal shares of the samples, in time order).
fn block_of(k: usize, samples: usize) -> usize {
    (k * FOLDS / samples.max(1)).min(FOLDS - 1)
}

/// The error over each block's samples alone (the signals' normalised squared errors, by
/// the spans their NRMSE divides by), and the blocks' sample counts.
fn block_errors(r: &TractorReplay) -> ([f64; FOLDS], [usize; FOLDS]) {
    let samples = r.signals.first().map_or(0, |s| s.model.len());
    let mut counts = [0usize; FOLDS];
    for k in 0..samples {
        counts[block_of(k, samples)] += 1;
    }
    let mut sums = [0.0; FOLDS];
    for s in &r.signals {
        if s.all.rmse == 0.0 {
            continue;
        }
        let span = s.all.rmse / s.all.nrmse;
        for (k, (m, y)) in s.model.iter().zip(&s.measured).enumerate() {
            sums[block_of(k, samples)] += ((m - y) / span).powi(2);
        }
    }
    let n = r.signals.len().max(1) as f64;
    let mut errors = [0.0; FOLDS];
    for b in 0..FOLDS {
        errors[b] = sums[b] / (counts[b].max(1) as f64 * n);
    }
    (errors, counts)
}

/// One evaluation of the search: the error and the blocks' errors.
#[derive(Debug, Clone, Copy)]
struct Tried {
    error: f64,
    blocks: [f64; FOLDS],
}

/// The held-out gain over `tried` (the nominal first): for each block, the factor the
/// other blocks favour, scored on the block; pooled by the blocks' samples.
fn held_out_gain(tried: &[Tried], counts: &[usize; FOLDS]) -> f64 {
    let nominal = &tried[0];
    let (mut held, mut base) = (0.0, 0.0);
    // A try the plant diverged on is no choice; an empty block (a recording shorter than
    // the folds) neither trains nor tests.
    let usable: Vec<&Tried> = tried.iter().filter(|t| t.error.is_finite()).collect();
    for k in (0..FOLDS).filter(|&k| counts[k] > 0) {
        let training = |t: &Tried| -> f64 {
            (0..FOLDS)
                .filter(|&b| b != k && counts[b] > 0)
                .map(|b| t.blocks[b] * counts[b] as f64)
                .sum()
        };
        let chosen = usable
            .iter()
            .min_by(|a, b| training(a).total_cmp(&training(b)))
            .copied()
            .unwrap_or(nominal);
        held += chosen.blocks[k] * counts[k] as f64;
        base += nominal.blocks[k] * counts[k] as f64;
    }
    if base > 0.0 && held.is_finite() {
        1.0 - held / base
    } else {
        0.0
    }
}

/// Fits every candidate to `rec` on `pt` around `nominal`, the plant stepping at `step_s`.
pub fn fit(
    rec: &TractorRecording,
    pt: &Powertrain,
    nominal: &TractorParams,
    step_s: f64,
) -> Result<TractorFit, String> {
    let nominal_replay = replay_with(rec, pt, nominal, step_s)?;
    let nominal_error = error_of(&nominal_replay);
    let retraced = nominal_replay.retraces();
    let (nominal_blocks, counts) = block_errors(&nominal_replay);
    let mut fitted = Vec::new();
    for c in CANDIDATES {
        let mut tried = vec![Tried {
            error: nominal_error,
            blocks: nominal_blocks,
        }];
        // A scale the plant cannot run with (it diverges) is as bad as can be.
        let mut at = |x: f64| -> f64 {
            let mut p = nominal.clone();
            (c.apply)(&mut p, x.exp());
            let played = replay_with(rec, pt, &p, step_s).map(|r| (error_of(&r), r));
            let t = match played {
                Ok((error, r)) if error.is_finite() => Tried {
                    error,
                    blocks: block_errors(&r).0,
                },
                _ => Tried {
                    error: f64::INFINITY,
                    blocks: [f64::INFINITY; FOLDS],
                },
            };
            tried.push(t);
            t.error
        };
        // Golden section on the log of the factor (a factor of 2 and of 1/2 are as far).
        let (mut a, mut b) = (c.lo.ln(), c.hi.ln());
        let g = (5f64.sqrt() - 1.0) / 2.0;
        let (mut x1, mut x2) = (b - g * (b - a), a + g * (b - a));
        let (mut e1, mut e2) = (at(x1), at(x2));
        for _ in 0..STEPS {
            if e1 <= e2 {
                b = x2;
                (x2, e2) = (x1, e1);
                x1 = b - g * (b - a);
                e1 = at(x1);
            } else {
                a = x1;
                (x1, e1) = (x2, e2);
                x2 = a + g * (b - a);
                e2 = at(x2);
            }
        }
        let (x, e) = if e1 <= e2 { (x1, e1) } else { (x2, e2) };
        // The nominal itself may be best (the search does not sample it).
        let (factor, error) = if nominal_error <= e {
            (1.0, nominal_error)
        } else {
            (x.exp(), e)
        };
        fitted.push(Fitted {
            name: c.name,
            meaning: c.meaning,
            factor,
            error,
            gain: if nominal_error > 0.0 {
                1.0 - error / nominal_error
            } else {
                0.0
            },
            held_out_gain: held_out_gain(&tried, &counts),
        });
    }
    // A candidate counts by what it removes both on the whole recording and held out: one
    // that fits a part of the drive at the others' cost neither hides the cause nor rivals it.
    fitted.sort_by(|a, b| b.sure_gain().total_cmp(&a.sure_gain()));
    let named = match fitted.as_slice() {
        [best, rivals @ ..]
            if !retraced
                && best.sure_gain() >= NAMED_GAIN
                && rivals
                    .iter()
                    .all(|r| r.sure_gain() <= RUNNER_UP_SHARE * best.sure_gain()) =>
        {
            Some(best.name)
        }
        _ => None,
    };
    Ok(TractorFit {
        source: rec.source.clone(),
        nominal_error,
        fitted,
        named,
        retraced,
    })
}

impl TractorFit {
    /// The report as text.
    pub fn render(&self) -> String {
        let mut out = format!(
            "\nwhat the recording says the model has wrong (each parameter fitted alone; error \
             {:.3e} with the nominal ones):\n",
            self.nominal_error
        );
        out.push_str(&format!(
            "{:<24} {:>8} {:>12} {:>8} {:>10}  {}\n",
            "CANDIDATE", "SCALE", "ERROR", "GAIN %", "HELD-OUT %", "MEANING"
        ));
        for f in &self.fitted {
            let scale = if f.gain >= NO_GAIN {
                format!("{:.3}", f.factor)
            } else {
                "-".to_string()
            };
            out.push_str(&format!(
                "{:<24} {:>8} {:>12.3e} {:>8.1} {:>10.1}  {}\n",
                f.name,
                scale,
                f.error,
                f.gain * 100.0,
                // (+ 0: a gain of -0.0 prints as 0.0)
                f.held_out_gain * 100.0 + 0.0,
                f.meaning
            ));
        }
        if self.retraced {
            out.push_str("\nthe model retraces the recording: there is no miss to explain\n");
            return out;
        }
        match self
            .named
            .and_then(|n| self.fitted.iter().find(|f| f.name == n))
        {
            Some(f) => out.push_str(&format!(
                "\ncause: {} x {:.3}, {}; it removes {:.0} % of the error ({:.0} % on blocks \
                 its factor was not fitted to)\n",
                f.name,
                f.factor,
                f.meaning,
                f.gain * 100.0,
                f.held_out_gain * 100.0
            )),
            None => out.push_str(&format!(
                "\nno single parameter explains the miss (none removes {:.0} % of the error, held \
                 out too, clearly more than the others): a wiring fault, a control the model \
                 lacks, or more than one effect\n",
                NAMED_GAIN * 100.0
            )),
        }
        out
    }
}
