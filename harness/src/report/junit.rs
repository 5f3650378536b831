//! JUnit XML for CI, built with the `junit-report` crate.
//!
//! Layout: one `<testsuite>` per case file (named by the path as given, in order of first
//! appearance), one `<testcase>` per [`CaseResult`] (`name` = case name, `classname` = the case
//! file as a dotted path, `cases.seed.upshift-1-6-light`; `time` = wall time). No `file`
//! attribute: the Jenkins xunit schema refuses it and drops the whole report.
//!
//! - A failed case carries one `<failure type="<check kind>" message="name: measured X,
//!   limit Y — detail">` per failed check; the last one's body lists every check, pass and
//!   fail, one per line.
//! - An errored case carries `<error type="error" message="<error text>">` with the error
//!   text and any checks that did complete in the body; a case an interruption kept from
//!   running is `<skipped type="interrupted" message="interrupted: not run ...">`.
//! - A passing case lists its checks in `<system-out>`.
//!
//! Each testsuite carries `<properties>` `tcm`, `vehicle` and `step_s` (a key whose value
//! differs between the cases of one file lists the distinct values joined by `, `) and a
//! `skipped` count; the root carries the totals (`tests`, `failures`, `errors`, `skipped`,
//! `time`). What `junit-report` 0.9 cannot write is added to its output by
//! [`super::junit_post`]; the property lines also go to the suite's `<system-out>`.

use std::io;
use std::path::Path;

use junit_report::{
    Duration, OffsetDateTime, Report, ReportBuilder, TestCase, TestCaseBuilder, TestSuite,
    TestSuiteBuilder,
};

use super::atomic::write_atomic;
use super::junit_post::{self, Additions};
use super::text::{describe_check, verdict_label};
use crate::result::real_time::INVALID_BENCH_RUN;
use crate::result::{CaseResult, CheckResult, Verdict};
use crate::run::interrupt::NOT_RUN;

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
    let groups = group_by_source(results);
    let additions = Additions {
        suites: groups
            .iter()
            .map(|(_, cases)| {
                let skipped = cases.iter().filter(|c| is_not_run(c)).count();
                (properties_element(cases), skipped)
            })
            .collect(),
        cases: groups
            .iter()
            .flat_map(|(_, cases)| cases.iter().map(|c| extra_failures(c)))
            .collect(),
        totals: totals(results),
    };
    junit_post::apply(&xml, &additions)
}

/// Whether an interruption kept the case from running (a `<skipped>` case).
fn is_not_run(case: &CaseResult) -> bool {
    case.error.as_deref() == Some(NOT_RUN)
}

/// The root's totals as attributes.
fn totals(results: &[CaseResult]) -> String {
    let count = |v: Verdict| results.iter().filter(|r| r.verdict() == v).count();
    let skipped = results.iter().filter(|r| is_not_run(r)).count();
    let time: f64 = results
        .iter()
        .map(|r| r.wall_time_s)
        .filter(|t| t.is_finite() && *t > 0.0)
        .fold(0.0, |a, t| a + t);
    format!(
        " tests=\"{}\" failures=\"{}\" errors=\"{}\" skipped=\"{skipped}\" time=\"{time}\"",
        results.len(),
        count(Verdict::Fail),
        count(Verdict::Error) - skipped,
    )
}

/// The `<failure>` elements of a failed case's checks but the last (which `junit-report`
/// writes, with the case's check lines as its body).
fn extra_failures(case: &CaseResult) -> String {
    if case.verdict() != Verdict::Fail {
        return String::new();
    }
    let failed: Vec<&CheckResult> = case.checks.iter().filter(|c| !c.passed).collect();
    failed[..failed.len().saturating_sub(1)]
        .iter()
        .map(|c| {
            format!(
                "<failure type=\"{}\" message=\"{}\"/>",
                xml_attr(c.kind),
                xml_attr(&describe_check(c))
            )
        })
        .collect()
}

/// `<properties>` for the cases of one suite.
fn properties_element(cases: &[&CaseResult]) -> String {
    let prop = |name: &str, value: String| {
        format!("<property name=\"{name}\" value=\"{}\"/>", xml_attr(&value))
    };
    let identity = distinct(cases.iter().filter_map(|c| c.tcm_identity.clone()));
    let identity = if identity.is_empty() {
        String::new()
    } else {
        prop("tcm_identity", identity)
    };
    format!(
        "<properties>{}{identity}{}{}</properties>",
        prop("tcm", distinct(cases.iter().map(|c| c.tcm.clone()))),
        prop("vehicle", distinct(cases.iter().map(|c| c.vehicle.clone()))),
        prop(
            "step_s",
            distinct(cases.iter().map(|c| c.step_s.to_string()))
        ),
    )
}

/// Text escaped for an XML attribute value.
pub(crate) fn xml_attr(s: &str) -> String {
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
    let identity = distinct(cases.iter().filter_map(|c| c.tcm_identity.clone()));
    let identity = if identity.is_empty() {
        String::new()
    } else {
        format!("tcm_identity={identity}\n")
    };
    format!(
        "tcm={}\n{identity}vehicle={}\nstep_s={}\n",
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
    for (k, a) in case.earlier_attempts.iter().enumerate() {
        let flaky = if case.flaky() { "flaky: " } else { "" };
        out.push_str(&format!(
            "{flaky}attempt {} of {}: {a}\n",
            k + 1,
            case.earlier_attempts.len() + 1
        ));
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
            if !case.checks.is_empty()
                || case.real_time.is_some()
                || case.dtcs.is_some()
                || !case.earlier_attempts.is_empty()
            {
                b.set_system_out(&xml_cdata(&case_lines(case)));
            }
            b
        }
        Verdict::Fail => {
            // One <failure> per failed check: the last here, the others inserted before it.
            let failed: Vec<&CheckResult> = case.checks.iter().filter(|c| !c.passed).collect();
            let last = failed.last().expect("a failed case has a failed check");
            let mut b = TestCaseBuilder::failure(
                &name,
                time,
                &xml_text(last.kind),
                &xml_text(&describe_check(last)),
            );
            b.set_trace(&xml_cdata(&case_lines(case)));
            b
        }
        Verdict::Error if is_not_run(case) => {
            TestCaseBuilder::skipped_with_cause(&name, "interrupted", NOT_RUN)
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
    builder.set_classname(&xml_text(&dotted_class(source)));
    builder.build()
}

/// The case file as a dotted class path, as CI tools group tests: `cases/seed/up.toml` is
/// `cases.seed.up` (no extension; `..` resolved; an absolute path under the working
/// directory taken relative to it; a dot inside a name becomes `_`).
fn dotted_class(source: &Path) -> String {
    use std::path::Component;
    let absolute = source.is_absolute();
    let mut parts: Vec<String> = Vec::new();
    for c in source.with_extension("").components() {
        match c {
            Component::Normal(p) => parts.push(p.to_string_lossy().into_owned()),
            Component::ParentDir => {
                parts.pop();
            }
            _ => {}
        }
    }
    if absolute {
        if let Ok(cwd) = std::env::current_dir() {
            let base: Vec<String> = cwd
                .components()
                .filter_map(|c| match c {
                    Component::Normal(p) => Some(p.to_string_lossy().into_owned()),
                    _ => None,
                })
                .collect();
            if parts.len() > base.len() && parts.starts_with(&base) {
                parts.drain(..base.len());
            }
        }
    }
    parts
        .iter()
        .map(|p| p.replace('.', "_"))
        .collect::<Vec<_>>()
        .join(".")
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
             classname=\"cases.upshift\">"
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
        assert!(down.contains("classname=\"cases.downshift\""));
        assert!(
            !xml.contains(" file=\""),
            "the Jenkins xunit schema has no file attribute"
        );
        let kick = down.find("kickdown-6-3").expect("kickdown");
        let coast = down.find("coastdown").expect("coastdown");
        assert!(kick < coast);
    }

    #[test]
    fn failure_lists_failed_checks_and_all_checks() {
        let xml = junit_xml(&mixed_results());
        let failed = section(&xml, "<testcase name=\"upshift-1-2-heavy\"", "</testcase>");
        // One <failure> per failed check, in the order of the checks.
        let flare = failed.find(
            "<failure type=\"flare\" message=\"no_flare: measured 1.10 s, \
             limit &lt;= 0.80 s — flare: turbine overshoot\"/>",
        );
        let tie_up = failed.find(
            "<failure type=\"tie_up\" message=\"tieup: measured 1.10 s, \
             limit &lt;= 0.80 s — tie-up during torque phase\">",
        );
        assert!(
            flare.is_some() && tie_up.is_some() && flare < tie_up,
            "{failed}"
        );
        assert_eq!(failed.matches("<failure").count(), 2);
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
    fn the_root_carries_totals_and_a_case_not_run_is_skipped() {
        let mut results = mixed_results();
        results.push(case(
            "late",
            "cases/downshift.toml",
            Vec::new(),
            Some(NOT_RUN),
        ));
        let xml = junit_xml(&results);
        assert_balanced(&xml);
        let root = section(&xml, "<testsuites", ">");
        assert!(
            root.contains("tests=\"5\" failures=\"1\" errors=\"1\" skipped=\"1\""),
            "{root}"
        );
        let late = section(&xml, "<testcase name=\"late\"", "</testcase>");
        assert!(
            late.contains("<skipped type=\"interrupted\" message=\"interrupted: not run"),
            "{late}"
        );
        let down = section(&xml, "<testsuite id=\"1\"", ">");
        assert!(down.contains("skipped=\"1\""), "{down}");
    }

    #[test]
    fn a_check_name_that_looks_like_a_tag_is_not_taken_for_one() {
        let c = case(
            "sly",
            "cases/sly.toml",
            vec![
                check("<testcase name=\"x\"> ]]> <testsuite ", "k", false, "d"),
                check("b", "k", false, "d"),
            ],
            None,
        );
        let xml = junit_xml(&[c]);
        assert_balanced(&xml);
        assert_eq!(xml.matches("<failure").count(), 2, "{xml}");
        assert_eq!(xml.matches("<properties>").count(), 1, "{xml}");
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
        let empty = junit_xml(&[]);
        assert!(
            empty.ends_with(
                "<testsuites tests=\"0\" failures=\"0\" errors=\"0\" skipped=\"0\" time=\"0\"/>"
            ),
            "{empty}"
        );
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
