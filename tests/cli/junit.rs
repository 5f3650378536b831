//! The JUnit report as an independent reader sees it: python's junitparser (PyPI) reads the
//! report of a suite with failing checks and finds the totals, one failure per failed check
//! and dotted class names. Without junitparser (`pip install junitparser`; `.ci/run` installs
//! it) the test says it skipped and why.

use super::*;

fn junitparser_missing() -> Option<&'static str> {
    let ok = Command::new("python3")
        .args(["-c", "import junitparser"])
        .status()
        .is_ok_and(|s| s.success());
    (!ok).then_some("junitparser is not installed (pip install junitparser)")
}

#[test]
fn junitparser_reads_totals_one_failure_per_check_and_dotted_classes() {
    if let Some(why) = junitparser_missing() {
        eprintln!("skipped: {why}");
        return;
    }
    let dir = scratch("junitparser");
    let junit = dir.join("j.xml");
    // From the repository root, as the README runs it.
    let out = bin()
        .current_dir(root())
        .arg("run")
        .arg("cases")
        .args(["--tcm", "reference:late-release", "--junit"])
        .arg(&junit)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1), "late release fails checks");
    // The failed checks as the summary lists them (one indented `FAIL` line each) and the
    // failed cases (a row that starts with `FAIL`).
    let stdout = text(&out.stdout);
    let failed_checks = stdout.lines().filter(|l| l.starts_with("  FAIL ")).count();
    let script = r#"
import sys
from junitparser import JUnitXml, Failure
xml = JUnitXml.fromfile(sys.argv[1])
cases = failures = 0
classes = set()
for suite in xml:
    for case in suite:
        cases += 1
        classes.add(case.classname)
        failures += sum(1 for r in case.result if isinstance(r, Failure))
root = xml._elem.attrib
print(cases, failures, root.get("tests"), root.get("failures"), min(classes, key=len))
"#;
    let parsed = Command::new("python3")
        .args(["-c", script])
        .arg(&junit)
        .output()
        .unwrap();
    let said = text(&parsed.stdout);
    assert!(parsed.status.success(), "{said}{}", text(&parsed.stderr));
    let f: Vec<&str> = said.split_whitespace().collect();
    assert_eq!(f[0], "49", "40 of the car and 9 of the tractor: {said}");
    assert_eq!(f[0], f[2], "root tests total: {said}");
    let failures: usize = f[1].parse().unwrap();
    assert!(failed_checks >= 2, "{stdout}");
    assert_eq!(
        failures, failed_checks,
        "one <failure> per failed check: {said}"
    );
    let failed_cases = stdout.lines().filter(|l| l.starts_with("FAIL ")).count();
    assert_eq!(
        f[3],
        failed_cases.to_string(),
        "root failures total: {said}"
    );
    assert!(
        f[4].starts_with("cases."),
        "dotted class from the case path: {said}"
    );
}
