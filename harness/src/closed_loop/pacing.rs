//! Wall-clock pacing of the plant in real-time runs (statistics in
//! [`crate::result::real_time`]): step k of period dt is due at start + k dt. The pacer waits until each step is due and records how late it started (the
//! jitter); it busy-waits, so a real-time run takes one core. A step that starts a whole
//! period or more late is an overrun; a run with more overruns than its limit is not a valid
//! real-time bench run, whatever its checks say.

use std::time::{Duration, Instant};

use crate::result::real_time::RealTimeStats;

/// Waits shorter than this are spun, not slept.
const SPIN_ONLY_BELOW: Duration = Duration::from_millis(2);

/// Paces steps against the wall clock.
pub struct Pacer {
    start: Instant,
    period: Duration,
    lateness_s: Vec<f64>,
}

impl Pacer {
    pub fn start(period_s: f64, steps: usize) -> Pacer {
        Pacer {
            start: Instant::now(),
            period: Duration::from_secs_f64(period_s),
            lateness_s: Vec::with_capacity(steps),
        }
    }

    /// Waits until step `k` (0-based) is due and records how late it starts.
    pub fn wait_for(&mut self, k: usize) {
        let due = self.start + self.period * k as u32;
        let now = Instant::now();
        if due > now {
            // The plant thread busy-waits, as a HIL bench's plant core does: a sleeping
            // thread wakes up hundreds of microseconds late now and then, far more often in
            // a virtual machine. Only a wait much longer than a period sleeps part of the way.
            let left = due - now;
            if left > SPIN_ONLY_BELOW {
                std::thread::sleep(left - SPIN_ONLY_BELOW / 2);
            }
            while Instant::now() < due {
                std::hint::spin_loop();
            }
        }
        self.lateness_s
            .push(Instant::now().saturating_duration_since(due).as_secs_f64());
    }

    pub fn stats(&self) -> RealTimeStats {
        RealTimeStats::from_lateness(self.period.as_secs_f64(), &self.lateness_s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pacer_keeps_the_schedule_on_average() {
        // Not a timing assertion on jitter: only that steps are not early.
        let t0 = Instant::now();
        let mut p = Pacer::start(1e-3, 20);
        for k in 0..20 {
            p.wait_for(k);
        }
        assert!(t0.elapsed() >= Duration::from_millis(19));
        assert_eq!(p.stats().steps, 20);
    }
}
