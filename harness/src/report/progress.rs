//! Live progress for `shiftbench run`: on a terminal, one status line on stderr redrawn as
//! each case finishes (`[ 7/24] 2 failed  last: upshift-1-6-light PASS`); when stderr is
//! not a terminal (CI logs, pipes), nothing at all.

use std::io::{self, IsTerminal, Write};
use std::sync::Mutex;

use super::text::{truncate_ellipsis, verdict_label};
use crate::result::{CaseResult, Verdict};

/// Longest case name shown in the status line.
const MAX_NAME_WIDTH: usize = 60;

/// Progress reporter shared by the worker threads of a run (all methods take `&self`).
pub struct Progress {
    total: usize,
    state: Mutex<State>,
}

struct State {
    /// Where the status line goes; `None` when progress is not shown.
    sink: Option<Box<dyn Write + Send>>,
    finished: usize,
    failed: usize,
    errored: usize,
    /// A status line is on screen and has not been ended with a newline.
    line_open: bool,
}

impl Progress {
    /// Progress for a run of `total` cases; shown only if stderr is a terminal.
    pub fn new(total: usize) -> Self {
        let sink: Option<Box<dyn Write + Send>> = if io::stderr().is_terminal() {
            Some(Box::new(io::stderr()))
        } else {
            None
        };
        Self::with_sink(total, sink)
    }

    fn with_sink(total: usize, sink: Option<Box<dyn Write + Send>>) -> Self {
        Progress {
            total,
            state: Mutex::new(State {
                sink,
                finished: 0,
                failed: 0,
                errored: 0,
                line_open: false,
            }),
        }
    }

    /// Records a finished case and, on a terminal, redraws the status line.
    pub fn finished(&self, result: &CaseResult) {
        let mut state = self.state.lock().unwrap_or_else(|p| p.into_inner());
        state.finished += 1;
        match result.verdict() {
            Verdict::Pass => {}
            Verdict::Fail => state.failed += 1,
            Verdict::Error => state.errored += 1,
        }
        let line = status_line(
            state.finished,
            self.total,
            state.failed,
            state.errored,
            result,
        );
        if let Some(sink) = state.sink.as_mut() {
            // Progress is cosmetic: a failing stderr must not fail the run.
            let _ = write!(sink, "\r{line}\x1b[K").and_then(|()| sink.flush());
            state.line_open = true;
        }
    }

    /// Ends the status line (a newline on a terminal, if a line was drawn). Idempotent.
    pub fn done(&self) {
        let mut state = self.state.lock().unwrap_or_else(|p| p.into_inner());
        if state.line_open {
            if let Some(sink) = state.sink.as_mut() {
                let _ = sink.write_all(b"\n").and_then(|()| sink.flush());
            }
            state.line_open = false;
        }
    }
}

/// `[ 7/24] 2 failed  last: upshift-1-6-light PASS` (with `, 1 errored` when there are
/// errors); the counter is padded to the width of `total`.
fn status_line(
    finished: usize,
    total: usize,
    failed: usize,
    errored: usize,
    last: &CaseResult,
) -> String {
    let width = total.to_string().len();
    let mut line = format!("[{finished:>width$}/{total}] {failed} failed");
    if errored > 0 {
        line.push_str(&format!(", {errored} errored"));
    }
    line.push_str(&format!(
        "  last: {} {}",
        truncate_ellipsis(&last.case_name, MAX_NAME_WIDTH),
        verdict_label(last.verdict())
    ));
    line
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::test_support::mixed_results;
    use std::sync::Arc;

    /// A sink the test can read back after the progress wrote to it.
    #[derive(Clone, Default)]
    struct Shared(Arc<Mutex<Vec<u8>>>);

    impl Write for Shared {
        fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
            self.0.lock().expect("lock").extend_from_slice(buf);
            Ok(buf.len())
        }
        fn flush(&mut self) -> io::Result<()> {
            Ok(())
        }
    }

    impl Shared {
        fn text(&self) -> String {
            String::from_utf8(self.0.lock().expect("lock").clone()).expect("utf8")
        }
    }

    #[test]
    fn status_line_format() {
        let results = mixed_results();
        assert_eq!(
            status_line(7, 24, 2, 0, &results[0]),
            "[ 7/24] 2 failed  last: upshift[tft_c=-20,throttle_pct=15] PASS"
        );
        assert_eq!(
            status_line(12, 24, 2, 1, &results[3]),
            "[12/24] 2 failed, 1 errored  last: coastdown ERROR"
        );
    }

    #[test]
    fn terminal_redraws_one_line_and_done_ends_it() {
        let sink = Shared::default();
        let progress = Progress::with_sink(4, Some(Box::new(sink.clone())));
        let results = mixed_results();
        std::thread::scope(|s| {
            for r in &results {
                let p = &progress;
                s.spawn(move || p.finished(r));
            }
        });
        progress.done();
        progress.done();
        let text = sink.text();
        assert_eq!(text.matches('\r').count(), 4);
        assert_eq!(text.matches("\x1b[K").count(), 4);
        assert!(text.ends_with("\x1b[K\n"));
        assert_eq!(text.matches('\n').count(), 1);
        let last = text.rsplit('\r').next().expect("last redraw");
        assert!(
            last.starts_with("[4/4] 1 failed, 1 errored  last: "),
            "{last}"
        );
    }

    #[test]
    fn not_a_terminal_prints_nothing() {
        let progress = Progress::with_sink(2, None);
        let results = mixed_results();
        progress.finished(&results[0]);
        progress.done();
        let state = progress.state.lock().expect("lock");
        assert_eq!(state.finished, 1);
        assert!(!state.line_open);
    }
}
