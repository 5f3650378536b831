//! JUnit XML for CI, built with the `junit-report` crate.
//!
//! Layout: one `<testsuite>` per case file (named by the path as given, in order of first
//! appearance), one `<testcase>` per [`CaseResult`] (`name` = case name, `classname` = file
//! stem, `file` = case file, `time` = wall time).
//!
//! - A failed case carries `<failure type="<failed check kinds>" message="...">`: the message
//!   lists each failed check as `name: measured X, limit Y — detail` (joined with `; `), the
//!   text body lists every check, pass and fail, one per line.
//! - An errored case carries `<error type="error" message="<error text>">` with the error
//!   text and any checks that did complete in the body.
//! - A passing case lists its checks in `<system-out>`.
//!
//! Each testsuite carries `<properties>` `tcm`, `vehicle` and `step_s` (a key whose value
//! differs between the cases of one file lists the distinct values joined by `, `).
//! `junit-report` 0.9 cannot write `<properties>`, so they are inserted as the first child of
//! each `<testsuite>` after rendering; the same lines also go to the suite's `<system-out>`.

use std::io;
use std::path::Path;

use junit_report::{
    Duration, OffsetDateTime, Report, ReportBuilder, TestCase, TestCaseBuilder, TestSuite,
    TestSuiteBuilder,
};

use super::atomic::write_atomic;
use super::text::{describe_check, verdict_label};
use crate::result::real_time::INVALID_BENCH_RUN;
use crate::result::{CaseResult, CheckResult, Verdict};

/// The JUnit XML document for `results`.
pub fn junit_xml(results: &[CaseResult]) -> String {
    // Serializing into memory has no failing sink; quick-xml only reports sink errors.
    render(results).expect("JUnit XML rendering into memory cannot fail")
}

/// Writes [`junit_xml`] of `results` to `path` atomically.
pub fn write_junit(results: &[CaseResult], path: &Path) -> io::Result<()> {
    write_atomic(path, render(results)?.as_bytes())
}

fn render(results: &[CaseResult]) -> io::Result<String> {
    let mut out = Vec::new();
    build_report(results)
        .write_xml(&mut out)
        .map_err(|e| io::Error::other(e.to_string()))?;
    let xml = String::from_utf8(out).map_err(|e| io::Error::new(io::ErrorKind::InvalidData, e))?;
    let blocks: Vec<String> = group_by_source(results)
        .iter()
        .map(|(_, cases)| properties_element(cases))
        .collect();
    insert_properties(&xml, &blocks)
}

/// `<properties>` for the cases of one suite.
fn properties_element(cases: &[&CaseResult]) -> String {
    let prop = |name: &str, value: String| {
        format!("<property name=\"{name}\" value=\"{}\"/>", xml_attr(&value))
    };
    format!(
        "<properties>{}{}{}</properties>",
        prop("tcm", distinct(cases.iter().map(|c| c.tcm.clone()))),
        prop("vehicle", distinct(cases.iter().map(|c| c.vehicle.clone()))),
        prop(
            "step_s",
            distinct(cases.iter().map(|c| c.step_s.to_string()))
        ),
    )
}

/// Inserts `blocks[i]` right after the opening tag of the i-th `<testsuite`.
fn insert_properties(xml: &str, blocks: &[String]) -> io::Result<String> {
    let mut out = String::with_capacity(xml.len() + blocks.iter().map(String::len).sum::<usize>());
    let mut rest = xml;
    for block in blocks {
        let start = rest
            .find("<testsuite ")
            .ok_or_else(|| io::Error::other("rendered JUnit lacks a testsuite"))?;
        // Attribute values are escaped, so the first `>` closes the tag.
        let close = rest[start..]
            .find('>')
            .map(|i| start + i)
            .ok_or_else(|| io::Error::other("unterminated testsuite tag"))?;
        let self_closing = rest[..close].ends_with('/');
        if self_closing {
            // `<testsuite .../>`: open it to hold the properties.
            out.push_str(&rest[..close - 1]);
            out.push('>');
            out.push_str(block);
            out.push_str("</testsuite>");
        } else {
            out.push_str(&rest[..=close]);
            out.push_str(block);
        }
        rest = &rest[close + 1..];
    }
    out.push_str(rest);
    Ok(out)
}

/// Text escaped for an XML attribute value.
fn xml_attr(s: &str) -> String {
    xml_text(s)
        .replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn build_report(results: &[CaseResult]) -> Report {
    // One timestamp for the whole report rather than one per suite construction.
    let now = OffsetDateTime::now_utc();
    let mut builder = ReportBuilder::new();
    for (source, cases) in group_by_source(results) {
        builder.add_testsuite(build_suite(source, &cases, now));
    }
    builder.build()
}

/// Results grouped by case file, files and cases in order of first appearance.
fn group_by_source(results: &[CaseResult]) -> Vec<(&Path, Vec<&CaseResult>)> {
    let mut groups: Vec<(&Path, Vec<&CaseResult>)> = Vec::new();
    for r in results {
        match groups.iter_mut().find(|(p, _)| *p == r.source.as_path()) {
            Some((_, cases)) => cases.push(r),
            None => groups.push((r.source.as_path(), vec![r])),
        }
    }
    groups
}

fn build_suite(source: &Path, cases: &[&CaseResult], timestamp: OffsetDateTime) -> TestSuite {
    let mut suite = TestSuiteBuilder::new(&xml_text(&source.display().to_string()));
    suite.set_timestamp(timestamp);
    for case in cases {
        suite.add_testcase(build_case(source, case));
    }
    suite.set_system_out(&xml_cdata(&properties(cases)));
    suite.build()
}

/// `tcm=...`, `vehicle=...`, `step_s=...` lines for the cases of one suite.
fn properties(cases: &[&CaseResult]) -> String {
    format!(
        "tcm={}\nvehicle={}\nstep_s={}\n",
        distinct(cases.iter().map(|c| c.tcm.clone())),
        distinct(cases.iter().map(|c| c.vehicle.clone())),
        distinct(cases.iter().map(|c| c.step_s.to_string())),
    )
}

/// The distinct values in order of first appearance, joined by `, `.
fn distinct(values: impl Iterator<Item = String>) -> String {
    let mut seen: Vec<String> = Vec::new();
    for v in values {
        if !seen.contains(&v) {
            seen.push(v);
        }
    }
    seen.join(", ")
}

/// The real-time line (for a real-time run), then one line per check.
fn case_lines(case: &CaseResult) -> String {
    let mut out = String::new();
    if let Some(rt) = &case.real_time {
        out.push_str(&rt.describe());
        out.push('\n');
    }
    if let Some(d) = &case.dtcs {
        out.push_str(&format!("DTCs: {d}\n"));
    }
    out.push_str(&check_lines(&case.checks));
    out
}

fn build_case(source: &Path, case: &CaseResult) -> TestCase {
    let name = xml_text(&case.case_name);
    let time = Duration::checked_seconds_f64(case.wall_time_s.max(0.0)).unwrap_or(Duration::ZERO);
    let mut builder = match case.verdict() {
        Verdict::Pass => {
            let mut b = TestCaseBuilder::success(&name, time);
            if !case.checks.is_empty() || case.real_time.is_some() || case.dtcs.is_some() {
                b.set_system_out(&xml_cdata(&case_lines(case)));
            }
            b
        }
        Verdict::Fail => {
            let failed: Vec<&CheckResult> = case.checks.iter().filter(|c| !c.passed).collect();
            let message: Vec<String> = failed.iter().map(|c| describe_check(c)).collect();
            let mut b = TestCaseBuilder::failure(
                &name,
                time,
                &xml_text(&failed_kinds(&failed)),
                &xml_text(&message.join("; ")),
            );
            b.set_trace(&xml_cdata(&case_lines(case)));
            b
        }
        Verdict::Error => {
            let error = case.error.as_deref().unwrap_or_default();
            let mut body = format!("{error}\n");
            body.push_str(&case_lines(case));
            // An overrun real-time run says nothing about the TCM: its own error type.
            let kind = if error.starts_with(INVALID_BENCH_RUN) {
                "invalid_bench_run"
            } else {
                "error"
            };
            let mut b = TestCaseBuilder::error(&name, time, kind, &xml_text(error));
            b.set_trace(&xml_cdata(&body));
            b
        }
    };
    let stem = source
        .file_stem()
        .unwrap_or(source.as_os_str())
        .to_string_lossy();
    builder
        .set_classname(&xml_text(&stem))
        .set_filepath(&xml_text(&source.display().to_string()));
    builder.build()
}

/// Distinct kinds of the failed checks, e.g. `flare, tie_up`.
fn failed_kinds(failed: &[&CheckResult]) -> String {
    let mut kinds: Vec<&str> = Vec::new();
    for c in failed {
        if !kinds.contains(&c.kind) {
            kinds.push(c.kind);
        }
    }
    kinds.join(", ")
}

/// Every check, one per line: `PASS [shift_time] time: measured ..., limit ...`.
fn check_lines(checks: &[CheckResult]) -> String {
    let mut out = String::new();
    for c in checks {
        let verdict = if c.passed {
            Verdict::Pass
        } else {
            Verdict::Fail
        };
        out.push_str(&format!(
            "{} [{}] {}\n",
            verdict_label(verdict),
            c.kind,
            describe_check(c)
        ));
    }
    out
}

/// `s` with characters XML 1.0 cannot carry (control characters other than tab, newline and
/// carriage return; U+FFFE, U+FFFF) replaced by U+FFFD.
pub(crate) fn xml_text(s: &str) -> String {
    s.chars()
        .map(|c| match c {
            '\t' | '\n' | '\r' => c,
            c if c < ' ' || c == '\u{FFFE}' || c == '\u{FFFF}' => '\u{FFFD}',
            c => c,
        })
        .collect()
}

/// [`xml_text`] that is also safe inside the CDATA section `junit-report` writes verbatim:
/// a `]]>` is split across two CDATA sections.
pub(crate) fn xml_cdata(s: &str) -> String {
    xml_text(s).replace("]]>", "]]]]><![CDATA[>")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::test_support::{case, check, mixed_results, TestDir};

    /// Minimal well-formedness check: start and end tags balance, ignoring the declaration
    /// and CDATA sections.
    fn assert_balanced(xml: &str) {
        let mut stack: Vec<String> = Vec::new();
        let mut rest = xml;
        while let Some(start) = rest.find('<') {
            rest = &rest[start..];
            if let Some(after) = rest.strip_prefix("<![CDATA[") {
                let end = after.find("]]>").expect("unterminated CDATA");
                rest = &after[end + 3..];
                continue;
            }
            let end = rest.find('>').expect("unterminated tag");
            let tag = &rest[1..end];
            rest = &rest[end + 1..];
            if tag.starts_with('?') || tag.ends_with('/') {
                continue;
            }
            if let Some(name) = tag.strip_prefix('/') {
                assert_eq!(stack.pop().as_deref(), Some(name), "mismatched </{name}>");
            } else {
                let name = tag.split_whitespace().next().expect("tag name");
                stack.push(name.to_string());
            }
        }
        assert!(stack.is_empty(), "unclosed: {stack:?}");
    }

    /// The text of the element starting at the first occurrence of `open` up to `close`.
    fn section<'a>(xml: &'a str, open: &str, close: &str) -> &'a str {
        let start = xml.find(open).unwrap_or_else(|| panic!("no {open}"));
        let end = xml[start..].find(close).expect("no close") + start;
        &xml[start..end + close.len()]
    }

    #[test]
    fn every_suite_carries_its_properties_first() {
        let results = mixed_results();
        let xml = junit_xml(&results);
        let suites = xml.matches("<testsuite ").count();
        assert!(suites >= 2);
        assert_eq!(xml.matches("<properties>").count(), suites);
        for (i, part) in xml.split("<testsuite ").skip(1).enumerate() {
            let after_tag = &part[part.find('>').unwrap() + 1..];
            assert!(
                after_tag.starts_with("<properties><property name=\"tcm\""),
                "suite {i}: {after_tag:.80}"
            );
            assert!(after_tag.contains("<property name=\"step_s\""));
        }
        assert_balanced(&xml);
    }

    #[test]
    fn one_suite_per_file_with_cases_in_order() {
        let xml = junit_xml(&mixed_results());
        assert_balanced(&xml);
        assert_eq!(xml.matches("<testsuite ").count(), 2);
        assert_eq!(xml.matches("<testcase ").count(), 4);

        let up = section(&xml, "<testsuite id=\"0\"", "</testsuite>");
        assert!(up.contains("name=\"cases/upshift.toml\""));
        assert!(up.contains("tests=\"2\" errors=\"0\" failures=\"1\""));
        assert!(up.contains(
            "<testcase name=\"upshift[tft_c=-20,throttle_pct=15]\" time=\"0.25\" \
             classname=\"upshift\" file=\"cases/upshift.toml\""
        ));

        let down = section(&xml, "<testsuite id=\"1\"", "</testsuite>");
        assert!(down.contains("name=\"cases/downshift.toml\""));
        let stamps: Vec<&str> = xml
            .split("timestamp=\"")
            .skip(1)
            .filter_map(|p| p.split('"').next())
            .collect();
        assert_eq!(stamps.len(), 2);
        assert_eq!(stamps[0], stamps[1], "one timestamp per report");
        assert!(down.contains("tests=\"2\" errors=\"1\" failures=\"0\""));
        assert!(down.contains("classname=\"downshift\""));
        let kick = down.find("kickdown-6-3").expect("kickdown");
        let coast = down.find("coastdown").expect("coastdown");
        assert!(kick < coast);
    }

    #[test]
    fn failure_lists_failed_checks_and_all_checks() {
        let xml = junit_xml(&mixed_results());
        let failed = section(&xml, "<testcase name=\"upshift-1-2-heavy\"", "</testcase>");
        assert!(failed.contains("<failure type=\"flare, tie_up\""));
        assert!(failed.contains(
            "message=\"no_flare: measured 1.10 s, limit &lt;= 0.80 s — flare: turbine \
             overshoot; tieup: measured 1.10 s, limit &lt;= 0.80 s — tie-up during torque \
             phase\""
        ));
        let body = section(failed, "<![CDATA[", "]]>");
        let lines: Vec<&str> = body
            .trim_start_matches("<![CDATA[")
            .trim_end_matches("]]>")
            .lines()
            .collect();
        assert_eq!(
            lines,
            [
                "PASS [shift_time] time: measured 0.62 s, limit <= 0.80 s",
                "FAIL [flare] no_flare: measured 1.10 s, limit <= 0.80 s — flare: turbine overshoot",
                "FAIL [tie_up] tieup: measured 1.10 s, limit <= 0.80 s — tie-up during torque phase",
            ]
        );
    }

    #[test]
    fn error_case_has_error_element() {
        let xml = junit_xml(&mixed_results());
        let errored = section(&xml, "<testcase name=\"coastdown\"", "</testcase>");
        assert!(errored.contains("<error type=\"error\" message=\"plant diverged at t=3.2 s\">"));
        assert!(errored.contains("<![CDATA[plant diverged at t=3.2 s\n]]>"));
        assert!(!errored.contains("<failure"));
        let passed = section(&xml, "<testcase name=\"kickdown-6-3\"", "</testcase>");
        assert!(!passed.contains("<failure") && !passed.contains("<error"));
    }

    #[test]
    fn an_overrun_real_time_run_is_an_invalid_bench_run_not_a_tcm_error() {
        let stats = crate::result::RealTimeStats::from_lateness(1e-3, &[0.0, 2e-3, 0.0]);
        let mut overrun = case("rt", "cases/rt.toml", vec![check("c", "k", true, "")], None);
        overrun.error = stats.invalid_reason(0);
        overrun.real_time = Some(stats.clone());
        let mut kept = case(
            "rt-ok",
            "cases/rt.toml",
            vec![check("c", "k", true, "")],
            None,
        );
        kept.real_time = Some(crate::result::RealTimeStats::from_lateness(1e-3, &[0.0; 3]));
        let xml = junit_xml(&[overrun, kept]);
        let bad = section(&xml, "<testcase name=\"rt\"", "</testcase>");
        assert!(
            bad.contains("<error type=\"invalid_bench_run\" message=\"invalid bench run: 1 of 3"),
            "{bad}"
        );
        assert!(bad.contains(&stats.describe()), "{bad}");
        let good = section(&xml, "<testcase name=\"rt-ok\"", "</testcase>");
        assert!(good.contains("<system-out><![CDATA[plant step 1.0 ms on the wall clock"));
        assert!(!good.contains("<error"));
    }

    #[test]
    fn suites_carry_run_properties() {
        let mut results = mixed_results();
        results[1].vehicle = "vehicles/truck.toml".to_string();
        let xml = junit_xml(&results);
        let up = section(&xml, "<testsuite id=\"0\"", "</testsuite>");
        assert!(up.contains(
            "<system-out><![CDATA[tcm=reference\nvehicle=vehicles/midsize.toml, \
             vehicles/truck.toml\nstep_s=0.001\n]]></system-out></testsuite>"
        ));
        let down = section(&xml, "<testsuite id=\"1\"", "</testsuite>");
        assert!(down.contains("tcm=reference\nvehicle=vehicles/midsize.toml\nstep_s=0.001\n"));
    }

    #[test]
    fn hostile_text_stays_well_formed() {
        let mut c = case(
            "odd <\"name\"> & \u{1}",
            "cases/odd.toml",
            vec![check("c", "k", false, "detail with ]]> and \u{7}")],
            None,
        );
        c.wall_time_s = f64::NAN;
        let xml = junit_xml(&[c]);
        assert_balanced(&xml);
        assert!(xml.contains("name=\"odd &lt;&quot;name&quot;&gt; &amp; \u{FFFD}\""));
        assert!(xml.contains("]]]]><![CDATA[>"));
        assert!(!xml.contains('\u{1}') && !xml.contains('\u{7}'));
        assert!(xml.contains("time=\"0\""));
    }

    #[test]
    fn empty_results_and_file_output() {
        assert!(junit_xml(&[]).ends_with("<testsuites/>"));
        let dir = TestDir::new("junit-file");
        let path = dir.path().join("reports").join("junit.xml");
        let results = mixed_results();
        write_junit(&results, &path).expect("write");
        let written = std::fs::read_to_string(&path).expect("read");
        // Timestamps differ between renderings; compare the structure without them.
        let strip = |s: &str| -> String {
            s.split("timestamp=\"")
                .enumerate()
                .map(|(i, p)| {
                    if i == 0 {
                        p
                    } else {
                        p.split_once('"').map_or(p, |(_, r)| r)
                    }
                })
                .collect()
        };
        assert_eq!(strip(&written), strip(&junit_xml(&results)));
    }
}
