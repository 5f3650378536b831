//! How well a real-time run kept the wall clock: the lateness of its plant steps (p50, p99,
//! max), overruns and stalls, and the rule that makes a run with too many overruns an
//! invalid bench run rather than a TCM verdict. Produced by the pacer
//! (`crate::closed_loop::pacing`), reported in the summary and JUnit.

/// How the error of a real-time run with too many overruns begins.
pub const INVALID_BENCH_RUN: &str = "invalid bench run";

/// Jitter and overruns of a real-time run.
#[derive(Debug, Clone, PartialEq)]
pub struct RealTimeStats {
    pub period_s: f64,
    pub steps: usize,
    /// Lateness of the wake-ups (how long after a step was due it started), s.
    pub p50_late_s: f64,
    pub p99_late_s: f64,
    pub max_late_s: f64,
    /// Steps that started a whole period or more after they were due.
    pub overruns: usize,
    /// Stretches of consecutive overrun steps: one stall of the loop (the machine took the
    /// core away) makes several steps late while the plant catches up.
    pub stalls: usize,
    /// When the first overrun was due, s from the start of the run.
    pub first_overrun_s: Option<f64>,
}

impl RealTimeStats {
    /// From each step's lateness, s.
    pub fn from_lateness(period_s: f64, lateness_s: &[f64]) -> RealTimeStats {
        let mut sorted = lateness_s.to_vec();
        sorted.sort_by(f64::total_cmp);
        let pick = |q: f64| {
            if sorted.is_empty() {
                0.0
            } else {
                sorted[((sorted.len() - 1) as f64 * q).round() as usize]
            }
        };
        RealTimeStats {
            period_s,
            steps: sorted.len(),
            p50_late_s: pick(0.50),
            p99_late_s: pick(0.99),
            max_late_s: sorted.last().copied().unwrap_or(0.0),
            overruns: lateness_s.iter().filter(|&&l| l >= period_s).count(),
            stalls: lateness_s
                .windows(2)
                .filter(|w| w[0] < period_s && w[1] >= period_s)
                .count()
                + usize::from(lateness_s.first().is_some_and(|&l| l >= period_s)),
            first_overrun_s: lateness_s
                .iter()
                .position(|&l| l >= period_s)
                .map(|k| k as f64 * period_s),
        }
    }

    /// Why the run is not a valid real-time run, if it has more than `max_overruns`.
    pub fn invalid_reason(&self, max_overruns: usize) -> Option<String> {
        (self.overruns > max_overruns).then(|| {
            format!(
                "{INVALID_BENCH_RUN}: {} of {} plant steps overran their {:.1} ms period \
                 (limit {max_overruns}, worst {:.2} ms late); the machine could not keep real time",
                self.overruns,
                self.steps,
                self.period_s * 1e3,
                self.max_late_s * 1e3
            )
        })
    }

    /// One line for the summary.
    pub fn describe(&self) -> String {
        let first = self
            .first_overrun_s
            .map(|t| format!(" (first at {t:.3} s)"))
            .unwrap_or_default();
        format!(
            "plant step {:.1} ms on the wall clock: late p50 {:.1} us, p99 {:.1} us, max {:.0} us, {} overruns in {} steps, {} stalls{first}",
            self.period_s * 1e3,
            self.p50_late_s * 1e6,
            self.p99_late_s * 1e6,
            self.max_late_s * 1e6,
            self.overruns,
            self.steps,
            self.stalls
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_and_overruns() {
        let mut late: Vec<f64> = (0..100).map(|i| i as f64 * 1e-6).collect();
        let s = RealTimeStats::from_lateness(1e-3, &late);
        assert_eq!(s.steps, 100);
        assert!((s.p50_late_s - 50e-6).abs() < 1.5e-6);
        assert!((s.p99_late_s - 98e-6).abs() < 1.5e-6);
        assert_eq!(s.overruns, 0);
        assert_eq!(s.invalid_reason(0), None);
        late.push(2.5e-3);
        let s = RealTimeStats::from_lateness(1e-3, &late);
        assert_eq!(s.overruns, 1);
        assert_eq!(s.first_overrun_s, Some(0.1));
        assert_eq!(s.stalls, 1);
        assert!(s
            .describe()
            .ends_with("1 overruns in 101 steps, 1 stalls (first at 0.100 s)"));
        assert_eq!(s.max_late_s, 2.5e-3);
        assert_eq!(s.invalid_reason(1), None, "within the limit");
        let why = s.invalid_reason(0).expect("an overrun invalidates the run");
        assert!(why.contains("1 of 101 plant steps overran"), "{why}");
        assert!(why.contains("2.50 ms late"), "{why}");
        // A stall at the start, and one of three steps later: two stalls, four overruns.
        let s = RealTimeStats::from_lateness(1e-3, &[1e-3, 0.0, 3e-3, 2e-3, 1e-3, 0.0]);
        assert_eq!((s.overruns, s.stalls), (4, 2));
    }
}
