//! The human-readable end-of-run summary: a fixed-width table with one row per case, the
//! failed checks and errors spelled out below it, and a final count line.
//!
//! ```text
//! VERDICT  CASE                CHECKS     SIM s    WALL ms      RT x
//! PASS     upshift-1-2-light      4/4    12.000      143.2      83.8
//! FAIL     upshift-1-2-heavy      2/3    12.000      150.9      79.5
//!
//!   FAIL upshift-1-2-heavy :: no_flare: measured 143 rpm, limit <= 80 rpm — flare
//!
//! 1 passed, 1 failed, 0 errored
//! ```

use std::fmt::Write as _;

use super::text::{describe_check, truncate_ellipsis, verdict_label};
use crate::result::{CaseResult, Verdict};

/// Longest case name shown in the table; longer names are cut with an ellipsis.
const MAX_NAME_WIDTH: usize = 60;

/// The summary of `results`, one line per row, ending in a newline. The last line is
/// `<n> passed, <n> failed, <n> errored` (counts of cases).
pub fn summary_table(results: &[CaseResult]) -> String {
    let names: Vec<String> = results
        .iter()
        .map(|r| truncate_ellipsis(&r.case_name, MAX_NAME_WIDTH))
        .collect();
    let checks: Vec<String> = results.iter().map(checks_cell).collect();
    let name_w = column_width("CASE", &names);
    let checks_w = column_width("CHECKS", &checks);

    let mut out = String::new();
    push_row(
        &mut out,
        ["VERDICT", "CASE", "CHECKS", "SIM s", "WALL ms", "RT x"],
        name_w,
        checks_w,
    );
    for ((r, name), checks) in results.iter().zip(&names).zip(&checks) {
        let sim = number(r.sim_duration_s, 3);
        let wall = number(r.wall_time_s * 1000.0, 1);
        let rtf = number(r.sim_duration_s / r.wall_time_s, 1);
        push_row(
            &mut out,
            [verdict_label(r.verdict()), name, checks, &sim, &wall, &rtf],
            name_w,
            checks_w,
        );
    }

    let details = details(results);
    if !details.is_empty() {
        out.push('\n');
        out.push_str(&details);
    }
    out.push('\n');
    out.push_str(&count_line(results));
    out.push('\n');
    out
}

fn push_row(out: &mut String, cells: [&str; 6], name_w: usize, checks_w: usize) {
    let [verdict, name, checks, sim, wall, rtf] = cells;
    let line = format!(
        "{verdict:<7}  {name:<name_w$}  {checks:>checks_w$}  {sim:>8}  {wall:>9}  {rtf:>8}"
    );
    out.push_str(line.trim_end());
    out.push('\n');
}

/// Widest of the header and the cells, in characters.
fn column_width(header: &str, cells: &[String]) -> usize {
    cells
        .iter()
        .map(|c| c.chars().count())
        .chain(std::iter::once(header.len()))
        .max()
        .unwrap_or(0)
}

/// `passed/total` checks.
fn checks_cell(r: &CaseResult) -> String {
    let passed = r.checks.iter().filter(|c| c.passed).count();
    format!("{passed}/{}", r.checks.len())
}

/// `v` with `decimals` places, or `-` when it is not a finite number (e.g. zero wall time).
fn number(v: f64, decimals: usize) -> String {
    if v.is_finite() {
        format!("{v:.decimals$}")
    } else {
        "-".to_string()
    }
}

/// Every failed check, real-time figures and every error, one per line, in case order.
fn details(results: &[CaseResult]) -> String {
    let mut out = String::new();
    for r in results {
        for c in r.checks.iter().filter(|c| !c.passed) {
            let _ = writeln!(out, "  FAIL {} :: {}", r.case_name, describe_check(c));
        }
        if let Some(rt) = &r.real_time {
            let _ = writeln!(out, "  REAL TIME {}: {}", r.case_name, rt.describe());
        }
        if let Some(d) = &r.dtcs {
            let _ = writeln!(out, "  DTC {}: {d}", r.case_name);
        }
        if let Some(error) = &r.error {
            let indented = error.trim_end().replace('\n', "\n    ");
            let _ = writeln!(out, "  ERROR {}: {indented}", r.case_name);
        }
        if !r.earlier_attempts.is_empty() {
            let n = r.earlier_attempts.len() + 1;
            let how = if r.flaky() {
                format!("FLAKY {}: passed on attempt {n} of {n}", r.case_name)
            } else {
                format!("RETRIED {}: did not pass in {n} attempts", r.case_name)
            };
            let earlier: Vec<String> = r
                .earlier_attempts
                .iter()
                .enumerate()
                .map(|(k, a)| format!("attempt {}: {a}", k + 1))
                .collect();
            let _ = writeln!(out, "  {how}; {}", earlier.join("; "));
        }
    }
    out
}

/// `24 passed, 2 failed, 1 errored`.
fn count_line(results: &[CaseResult]) -> String {
    let count = |v: Verdict| results.iter().filter(|r| r.verdict() == v).count();
    let flaky = results.iter().filter(|r| r.flaky()).count();
    format!(
        "{} passed, {} failed, {} errored{}",
        count(Verdict::Pass),
        count(Verdict::Fail),
        count(Verdict::Error),
        if flaky > 0 {
            format!(" ({flaky} flaky: passed on a retry)")
        } else {
            String::new()
        }
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::test_support::{case, check, mixed_results};

    #[test]
    fn table_rows_details_and_count_line() {
        let table = summary_table(&mixed_results());
        let lines: Vec<&str> = table.lines().collect();
        assert_eq!(
            lines,
            [
                "VERDICT  CASE                                CHECKS     SIM s    WALL ms      RT x",
                "PASS     upshift[tft_c=-20,throttle_pct=15]     1/1    12.000      250.0      48.0",
                "FAIL     upshift-1-2-heavy                      1/3    12.000      250.0      48.0",
                "PASS     kickdown-6-3                           1/1    12.000      250.0      48.0",
                "ERROR    coastdown                              0/0    12.000      250.0      48.0",
                "",
                "  FAIL upshift-1-2-heavy :: no_flare: measured 1.10 s, limit <= 0.80 s — flare: turbine overshoot",
                "  FAIL upshift-1-2-heavy :: tieup: measured 1.10 s, limit <= 0.80 s — tie-up during torque phase",
                "  ERROR coastdown: plant diverged at t=3.2 s",
                "",
                "2 passed, 1 failed, 1 errored",
            ]
        );
        assert!(table.ends_with("errored\n"));
    }

    #[test]
    fn long_names_are_truncated_and_columns_align() {
        let long = "x".repeat(80);
        let mut results = vec![
            case(&long, "a.toml", vec![check("c", "k", false, "")], None),
            case("short", "a.toml", vec![], None),
        ];
        results[1].wall_time_s = 0.0;
        let table = summary_table(&results);
        let lines: Vec<&str> = table.lines().collect();
        let cut = format!("{}…", "x".repeat(59));
        assert_eq!(
            lines[..3],
            [
                format!(
                    "VERDICT  CASE{}  CHECKS     SIM s    WALL ms      RT x",
                    " ".repeat(56)
                ),
                format!("FAIL     {cut}     0/1    12.000      250.0      48.0"),
                format!(
                    "PASS     short{}     0/0    12.000        0.0         -",
                    " ".repeat(55)
                ),
            ]
        );
        // The details section keeps the full name.
        assert!(table.contains(&format!("  FAIL {long} :: c: measured")));
    }

    #[test]
    fn empty_run_and_multiline_error() {
        assert!(summary_table(&[]).ends_with("\n0 passed, 0 failed, 0 errored\n"));
        let r = case("c", "a.toml", vec![], Some("line one\nline two\n"));
        let table = summary_table(&[r]);
        assert!(table.contains("  ERROR c: line one\n    line two\n"));
        assert!(table.ends_with("0 passed, 0 failed, 1 errored\n"));
    }
}

/// Every check of every case, one line each (`shiftbench run --verbose`).
pub fn check_listing(results: &[CaseResult]) -> String {
    let mut out = String::new();
    for r in results {
        out.push_str(&format!(
            "{} [{}]\n",
            r.case_name,
            verdict_label(r.verdict())
        ));
        for c in &r.checks {
            let label = if c.passed { "pass" } else { "FAIL" };
            out.push_str(&format!("  {label} {}\n", describe_check(c)));
        }
        if let Some(e) = &r.error {
            out.push_str(&format!("  ERROR {e}\n"));
        }
    }
    out
}

#[cfg(test)]
mod listing_tests {
    use super::*;
    use crate::report::test_support::mixed_results;

    #[test]
    fn lists_every_check_with_its_verdict() {
        let text = check_listing(&mixed_results());
        for r in mixed_results() {
            assert!(text.contains(&r.case_name));
            for c in &r.checks {
                assert!(text.contains(&describe_check(c)));
            }
        }
        assert!(text.contains("  pass ") && text.contains("  FAIL "));
    }
}
