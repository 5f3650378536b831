//! Running many tractor cases (their powertrains loaded once each by
//! [`crate::run::suite::load_full_suite`]): the cases spread
//! over worker threads, results in case order, each trace written as its case finishes (a
//! trace that cannot be written turns its case into an error verdict).

use std::collections::BTreeMap;
use std::path::PathBuf;

use plant::powertrain::Powertrain;

use super::case::TractorCase;
use super::run::{run_tractor_case_stoppable, TractorRun};
use crate::result::CaseResult;
use crate::run::suite::{
    add_error, on_workers, panic_text, with_retries, SuiteOptions, TraceFormat,
};

fn error_result(case: &TractorCase, opts: &SuiteOptions, error: String) -> CaseResult {
    CaseResult {
        error: Some(error),
        ..CaseResult::unrun(
            &case.name,
            &case.source,
            &opts.tcm_name,
            &case.powertrain,
            case.step_s,
        )
    }
}

/// Runs every tractor case against the TCU `opts.tcm` names (the reference tractor TCU or
/// one of its variants); results in case order.
pub fn run_tractor_suite(
    cases: &[TractorCase],
    powertrains: &BTreeMap<PathBuf, Powertrain>,
    opts: &SuiteOptions,
) -> Vec<CaseResult> {
    // A TCU the spec cannot give (a variant the tractor TCU lacks) fails every
    // case at once; a TCU on a bus is reached, and may fail, case by case (no connection is
    // opened here only to be dropped).
    let on_bus = opts.tcm.is_shared();
    if let Some(e) = (!on_bus).then(|| opts.tcm.tractor_link().err()).flatten() {
        return cases
            .iter()
            .map(|c| error_result(c, opts, e.clone()))
            .collect();
    }
    on_workers(cases, opts, |case| {
        let pt = &powertrains[&case.powertrain];
        let limits = crate::run::interrupt::Limits {
            interrupt: opts.interrupt.clone(),
            case_timeout: opts.case_timeout,
        };
        // A panic inside a case (a bench bug) is that case's error verdict, not the end of
        // the suite and its reports.
        let attempt = || {
            let run = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                match opts.tcm.tractor_link() {
                    Ok(mut link) => run_tractor_case_stoppable(
                        case,
                        pt,
                        link.as_mut(),
                        &opts.tcm_name,
                        &limits,
                        opts.tcm.max_overruns(),
                    ),
                    Err(e) => TractorRun {
                        result: error_result(case, opts, e),
                        trace: Default::default(),
                    },
                }
            }));
            let run = run.unwrap_or_else(|payload| TractorRun {
                result: error_result(
                    case,
                    opts,
                    format!(
                        "internal error (bench bug, please report): {}",
                        panic_text(payload.as_ref())
                    ),
                ),
                trace: Default::default(),
            });
            (run.result, run.trace)
        };
        let (mut result, mut trace) = with_retries(opts, attempt);
        let stopped = |e: &String| e.starts_with(crate::run::interrupt::STOPPED);
        if result.error.as_ref().is_some_and(stopped) {
            trace = Default::default(); // a trace cut short is not written as the case's
        }
        if !trace.is_empty() {
            for dir in &opts.trace_dirs {
                let csv = dir.join(crate::report::trace_file_name(&case.name));
                let mf4 = csv.with_extension("mf4");
                let (want_csv, want_mf4) = match opts.trace_format {
                    TraceFormat::Csv => (true, false),
                    TraceFormat::Mf4 => (false, true),
                    TraceFormat::Both => (true, true),
                    TraceFormat::None => (false, false),
                };
                let written = [(want_csv, &csv), (want_mf4, &mf4)]
                    .into_iter()
                    .filter(|(want, _)| *want)
                    .try_for_each(|(_, path)| {
                        if path == &csv {
                            trace.write_csv(path)
                        } else {
                            trace.write_mf4(path)
                        }
                        .map_err(|e| format!("cannot write trace {}: {e}", path.display()))
                    });
                if let Err(msg) = written {
                    add_error(&mut result, msg);
                }
            }
        }
        result
    })
    .into_iter()
    .zip(cases)
    .map(|(r, c)| r.unwrap_or_else(|| error_result(c, opts, crate::run::interrupt::NOT_RUN.into())))
    .collect()
}
