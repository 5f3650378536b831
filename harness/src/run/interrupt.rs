//! Stopping a run from outside (SIGINT, SIGTERM). A first signal only records itself; the
//! suite then starts no further case, the cases already running finish (their traces are
//! written whole, through a temporary file and a rename), and the reports cover what ran,
//! with the rest marked interrupted. A second signal stops the cases in flight at their next
//! TCM task; they are marked interrupted too, and the reports are still written whole.
//! Nothing is left half-written.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

/// Whether, by which signal and how many times a run was asked to stop.
#[derive(Debug, Clone, Default)]
pub struct Interrupt(Arc<Signals>);

#[derive(Debug, Default)]
struct Signals {
    first: AtomicUsize,
    count: AtomicUsize,
}

/// The message of a case the interruption kept from running.
pub const NOT_RUN: &str = "interrupted: not run (the run was stopped)";

/// The start of the message of a case a second signal stopped while it ran.
pub const STOPPED: &str = "interrupted: stopped by a second signal";

/// The start of the message of a case stopped at its wall-clock limit (`--case-timeout`).
pub const TIMED_OUT: &str = "timed out: the case ran longer than --case-timeout";

/// What may stop a case before its end: the run's interrupt, and its own wall-clock limit.
#[derive(Debug, Clone, Default)]
pub struct Limits {
    pub interrupt: Interrupt,
    /// Wall-clock time a case may take (plant, TCM, bus), from its start.
    pub case_timeout: Option<std::time::Duration>,
}

impl Limits {
    /// A case's stop rule from now on: the reason to stop, when there is one.
    pub fn for_case(&self) -> CaseStop {
        CaseStop {
            interrupt: self.interrupt.clone(),
            deadline: self.case_timeout.map(|t| std::time::Instant::now() + t),
        }
    }
}

/// One case's stop rule, asked at every TCM task.
#[derive(Debug, Clone)]
pub struct CaseStop {
    interrupt: Interrupt,
    deadline: Option<std::time::Instant>,
}

impl CaseStop {
    /// Why the case is to stop now, if it is.
    pub fn reason(&self) -> Option<&'static str> {
        if self.interrupt.stop_now() {
            Some(STOPPED)
        } else if self
            .deadline
            .is_some_and(|d| std::time::Instant::now() >= d)
        {
            Some(TIMED_OUT)
        } else {
            None
        }
    }
}

impl Interrupt {
    /// An interrupt that SIGINT and SIGTERM set (where the platform has them). The handler
    /// does nothing but two atomic operations on memory it owns (async-signal-safe).
    pub fn on_signals() -> std::io::Result<Interrupt> {
        use signal_hook::consts::{SIGINT, SIGTERM};
        let i = Interrupt::default();
        for sig in [SIGINT, SIGTERM] {
            let seen = i.clone();
            // SAFETY: the action only performs atomic operations on the `Signals` the Arc
            // keeps alive for the process's life; it neither allocates nor locks.
            unsafe { signal_hook::low_level::register(sig, move || seen.raise(sig)) }?;
        }
        Ok(i)
    }

    /// Records `signal` (what the handler does; for tests).
    pub fn raise(&self, signal: i32) {
        let _ =
            self.0
                .first
                .compare_exchange(0, signal as usize, Ordering::SeqCst, Ordering::SeqCst);
        self.0.count.fetch_add(1, Ordering::SeqCst);
    }

    /// The first signal that asked the run to stop, if one did.
    pub fn signal(&self) -> Option<i32> {
        match self.0.first.load(Ordering::SeqCst) {
            0 => None,
            s => Some(s as i32),
        }
    }

    /// Whether the cases in flight are to stop too (a second signal came).
    pub fn stop_now(&self) -> bool {
        self.0.count.load(Ordering::Relaxed) >= 2
    }

    /// The exit status of a run this stopped: 128 plus the first signal, as a shell reports it.
    pub fn exit_status(&self) -> Option<u8> {
        self.signal().map(|s| (128 + s).clamp(0, 255) as u8)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_raised_signal_is_seen_by_every_clone() {
        let i = Interrupt::default();
        let seen = i.clone();
        assert_eq!(seen.signal(), None);
        i.raise(15);
        assert_eq!(seen.signal(), Some(15));
        assert_eq!(seen.exit_status(), Some(143));
        assert!(!seen.stop_now(), "one signal lets the running cases finish");
    }

    #[test]
    fn a_case_stops_at_its_deadline_and_first_for_a_second_signal() {
        let none = Limits::default().for_case();
        assert_eq!(none.reason(), None);
        let limits = Limits {
            interrupt: Interrupt::default(),
            case_timeout: Some(std::time::Duration::ZERO),
        };
        assert_eq!(limits.for_case().reason(), Some(TIMED_OUT));
        limits.interrupt.raise(2);
        limits.interrupt.raise(2);
        assert_eq!(limits.for_case().reason(), Some(STOPPED));
    }

    #[test]
    fn a_second_signal_stops_the_cases_in_flight_and_keeps_the_first_status() {
        let i = Interrupt::default();
        i.raise(2);
        i.raise(15);
        assert!(i.stop_now());
        assert_eq!(i.exit_status(), Some(130));
    }
}
