//! Stopping a run from outside (SIGINT, SIGTERM). The signal only records itself; the suite
//! then starts no further case, the cases already running finish (their traces are written
//! whole, through a temporary file and a rename), and the reports cover what ran, with the
//! rest marked interrupted. Nothing is left half-written.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

/// Whether, and by which signal, a run was asked to stop.
#[derive(Debug, Clone, Default)]
pub struct Interrupt(Arc<AtomicUsize>);

/// The message of a case the interruption kept from running.
pub const NOT_RUN: &str = "interrupted: not run (the run was stopped)";

impl Interrupt {
    /// An interrupt that SIGINT and SIGTERM set (where the platform has them).
    pub fn on_signals() -> std::io::Result<Interrupt> {
        let i = Interrupt::default();
        for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
            signal_hook::flag::register_usize(sig, i.0.clone(), sig as usize)?;
        }
        Ok(i)
    }

    /// Records `signal` (what a handler does; for tests).
    pub fn raise(&self, signal: i32) {
        self.0.store(signal as usize, Ordering::SeqCst);
    }

    /// The signal that asked the run to stop, if one did.
    pub fn signal(&self) -> Option<i32> {
        match self.0.load(Ordering::SeqCst) {
            0 => None,
            s => Some(s as i32),
        }
    }

    /// The exit status of a run this stopped: 128 plus the signal, as a shell reports it.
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
    }
}
