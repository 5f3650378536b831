//! One fault on the break-out box: which pin, what is done to it, from when to when, and how
//! the contact switches (steady, periodically, or chattering at random like a loose
//! connector, from an explicit seed).

use serde::Serialize;

use crate::pin::Pin;

/// What the fault does to its pin.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum FaultKind {
    /// The wire is cut.
    Open,
    ShortToGround,
    ShortToBattery,
    /// Shorted to another pin (of the same kind of circuit).
    PinToPin(Pin),
}

impl FaultKind {
    /// The name in case files.
    pub fn name(self) -> &'static str {
        match self {
            FaultKind::Open => "open",
            FaultKind::ShortToGround => "short_to_ground",
            FaultKind::ShortToBattery => "short_to_battery",
            FaultKind::PinToPin(_) => "pin_to_pin",
        }
    }

    /// Names accepted in case files.
    pub const NAMES: [&'static str; 4] =
        ["open", "short_to_ground", "short_to_battery", "pin_to_pin"];
}

/// How the faulty contact switches while the fault is in its time span.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum Pattern {
    /// Made for the whole span.
    Steady,
    /// Made for `on_s` at the start of every `period_s`.
    Periodic { period_s: f64, on_s: f64 },
    /// A loose contact: in every `slot_s` slot the fault is made with probability `duty`,
    /// drawn from `seed` and the slot number (the same seed gives the same chatter).
    Chatter { slot_s: f64, duty: f64, seed: u64 },
}

/// One fault.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Fault {
    pub pin: Pin,
    pub kind: FaultKind,
    /// From when, s of case time.
    pub from_s: f64,
    /// Until when (exclusive), s; infinite for the rest of the case.
    pub until_s: f64,
    pub pattern: Pattern,
}

/// SplitMix64: a well-mixed 64-bit hash of the seed and the slot.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl Pattern {
    /// Whether a contact of this pattern, in its span `[from_s, until_s)`, is made at
    /// `time_s`.
    pub fn made_at(self, from_s: f64, until_s: f64, time_s: f64) -> bool {
        if !(time_s >= from_s && time_s < until_s) {
            return false;
        }
        let t = time_s - from_s;
        match self {
            Pattern::Steady => true,
            // The nanosecond keeps a sample at a period's start from reading as the previous
            // period's end when the times do not divide exactly in binary.
            Pattern::Periodic { period_s, on_s } => (t + 1e-9).rem_euclid(period_s) < on_s,
            Pattern::Chatter { slot_s, duty, seed } => {
                let slot = ((t + 1e-9) / slot_s).floor() as u64;
                let u = (mix(seed ^ mix(slot)) >> 11) as f64 / (1u64 << 53) as f64;
                u < duty
            }
        }
    }

    /// What is wrong with a fault's span `[from_s, until_s)` and this pattern as stated,
    /// if anything.
    pub fn problem(self, from_s: f64, until_s: f64) -> Option<String> {
        span_problem(from_s, until_s).or_else(|| self.own_problem())
    }

    fn own_problem(self) -> Option<String> {
        match self {
            Pattern::Steady => None,
            Pattern::Periodic { period_s, on_s } => {
                (!(period_s > 0.0 && on_s > 0.0 && on_s < period_s))
                    .then(|| format!("periodic: need 0 < on_s ({on_s}) < period_s ({period_s})"))
            }
            Pattern::Chatter { slot_s, duty, .. } => (!(slot_s > 0.0 && duty > 0.0 && duty <= 1.0))
                .then(|| format!("chatter: need slot_s > 0 ({slot_s}) and 0 < duty <= 1 ({duty})")),
        }
    }
}

/// What is wrong with a fault's time span, if anything.
fn span_problem(from_s: f64, until_s: f64) -> Option<String> {
    if !(from_s.is_finite() && from_s >= 0.0) {
        return Some(format!("from_s must be a time >= 0, got {from_s}"));
    }
    if until_s <= from_s || until_s.is_nan() {
        return Some(format!(
            "until_s ({until_s}) must come after from_s ({from_s})"
        ));
    }
    None
}

impl Fault {
    /// Whether the fault's contact is made at `time_s`.
    pub fn acts_at(&self, time_s: f64) -> bool {
        self.pattern.made_at(self.from_s, self.until_s, time_s)
    }

    /// What is wrong with this fault as stated, if anything.
    pub fn problem(&self) -> Option<String> {
        if let Some(p) = span_problem(self.from_s, self.until_s) {
            return Some(p);
        }
        if let FaultKind::PinToPin(other) = self.kind {
            if other == self.pin {
                return Some(format!("pin_to_pin: `{}` to itself", other.name()));
            }
            if other.class() != self.pin.class() {
                return Some(format!(
                    "pin_to_pin: `{}` and `{}` are different kinds of circuit ({:?}, {:?}); the box shorts speed sensor to speed sensor or solenoid to solenoid",
                    self.pin.name(),
                    other.name(),
                    self.pin.class(),
                    other.class()
                ));
            }
        }
        self.pattern.own_problem()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fault(pattern: Pattern) -> Fault {
        Fault {
            pin: Pin::Tiss,
            kind: FaultKind::Open,
            from_s: 2.0,
            until_s: 4.0,
            pattern,
        }
    }

    #[test]
    fn steady_and_periodic_contacts_act_in_their_span() {
        let f = fault(Pattern::Steady);
        assert!(!f.acts_at(1.999) && f.acts_at(2.0) && f.acts_at(3.999) && !f.acts_at(4.0));
        let p = fault(Pattern::Periodic {
            period_s: 0.1,
            on_s: 0.02,
        });
        assert!(p.acts_at(2.01) && !p.acts_at(2.05) && p.acts_at(2.115) && !p.acts_at(2.13));
    }

    #[test]
    fn chatter_follows_its_seed_and_duty() {
        let c = |seed| {
            fault(Pattern::Chatter {
                slot_s: 0.005,
                duty: 0.3,
                seed,
            })
        };
        let made = |f: &Fault| {
            (0..400)
                .filter(|k| f.acts_at(2.0 + *k as f64 * 0.005))
                .count()
        };
        let (a, b) = (c(1), c(2));
        assert_eq!(made(&a), made(&c(1)), "same seed, same chatter");
        let differ = (0..400).any(|k| {
            let t = 2.0 + k as f64 * 0.005;
            a.acts_at(t) != b.acts_at(t)
        });
        assert!(differ, "another seed, other chatter");
        let share = made(&a) as f64 / 400.0;
        assert!((0.2..0.4).contains(&share), "{share}");
    }

    #[test]
    fn impossible_faults_are_named() {
        let mut f = fault(Pattern::Steady);
        f.kind = FaultKind::PinToPin(Pin::SolUd);
        assert!(f.problem().unwrap().contains("different kinds of circuit"));
        f.kind = FaultKind::PinToPin(Pin::Tiss);
        assert!(f.problem().unwrap().contains("to itself"));
        f.kind = FaultKind::PinToPin(Pin::Toss);
        assert!(f.problem().is_none());
        f.until_s = 1.0;
        assert!(f.problem().unwrap().contains("must come after"));
        let p = fault(Pattern::Periodic {
            period_s: 0.1,
            on_s: 0.2,
        });
        assert!(p.problem().unwrap().contains("periodic"));
    }
}
