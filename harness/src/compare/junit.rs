//! The comparison as JUnit for CI: one test case per case of either run, failed when it has a
//! regression (the message lists each one: what moved, from, to, band), its improvements and
//! notes as its output.

use std::io;
use std::path::Path;

use junit_report::{Duration, OffsetDateTime, ReportBuilder, TestCaseBuilder, TestSuiteBuilder};

use super::diff::{Comparison, Severity};
use crate::report::junit::{xml_cdata, xml_text};
use crate::report::write_atomic;

/// The JUnit XML of a comparison.
pub fn comparison_junit(c: &Comparison) -> String {
    let mut suite = TestSuiteBuilder::new("shiftbench compare");
    suite.set_timestamp(OffsetDateTime::now_utc());
    for (name, _) in &c.cases {
        let findings: Vec<_> = c.of_case(name).collect();
        let regressions: Vec<String> = findings
            .iter()
            .filter(|f| f.severity == Severity::Regression)
            .map(|f| format!("{}: {}", f.subject, f.message))
            .collect();
        let others: Vec<String> = findings
            .iter()
            .filter(|f| f.severity != Severity::Regression)
            .map(|f| format!("{:?} {}: {}", f.severity, f.subject, f.message))
            .collect();
        let mut case = if regressions.is_empty() {
            TestCaseBuilder::success(&xml_text(name), Duration::ZERO)
        } else {
            let mut b = TestCaseBuilder::failure(
                &xml_text(name),
                Duration::ZERO,
                "regression",
                &xml_text(&regressions.join("; ")),
            );
            b.set_trace(&xml_cdata(&regressions.join("\n")));
            b
        };
        case.set_classname(&xml_text(&format!("compare.{name}")));
        if !others.is_empty() {
            case.set_system_out(&xml_cdata(&others.join("\n")));
        }
        suite.add_testcase(case.build());
    }
    let mut builder = ReportBuilder::new();
    builder.add_testsuite(suite.build());
    let report = builder.build();
    let mut out = Vec::new();
    match report.write_xml(&mut out) {
        Ok(()) => String::from_utf8_lossy(&out).into_owned(),
        Err(e) => format!("<!-- cannot write the report: {e} -->"),
    }
}

/// Writes it atomically.
pub fn write_comparison_junit(c: &Comparison, path: &Path) -> io::Result<()> {
    write_atomic(path, comparison_junit(c).as_bytes())
}
