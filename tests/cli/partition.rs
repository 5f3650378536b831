//! A suite spread over a CI job matrix: `run --partition` in two jobs, `merge` of their JUnit
//! reports and results stores, and the merged store compared with a run of the whole suite.

use super::*;

fn run_part(dir: &Path, spec: Option<&str>, tag: &str) -> Output {
    let mut cmd = bin();
    cmd.current_dir(root()).arg("run").arg("cases");
    if let Some(s) = spec {
        cmd.args(["--partition", s]);
    }
    cmd.arg("--junit")
        .arg(dir.join(format!("{tag}.xml")))
        .arg("--results")
        .arg(dir.join(tag))
        .args(["--trace-format", "none"])
        .output()
        .unwrap()
}

fn root_attr(xml: &str, name: &str) -> String {
    let root = xml[xml.find("<testsuites").unwrap()..]
        .split('>')
        .next()
        .unwrap();
    let key = format!(" {name}=\"");
    let start = root.find(&key).unwrap() + key.len();
    root[start..].split('"').next().unwrap().to_string()
}

#[test]
fn two_partitions_merged_are_the_whole_suite() {
    let dir = scratch("partition");
    for (spec, tag) in [("hash:1/2", "p1"), ("hash:2/2", "p2")] {
        let out = run_part(&dir, Some(spec), tag);
        assert!(out.status.success(), "{}", text(&out.stderr));
        assert!(
            text(&out.stderr).contains(" of 49 cases"),
            "{}",
            text(&out.stderr)
        );
    }
    assert!(run_part(&dir, None, "all").status.success());
    let merged = dir.join("merged.xml");
    let out = bin()
        .args(["merge", "junit", "-o"])
        .arg(&merged)
        .arg(dir.join("p1.xml"))
        .arg(dir.join("p2.xml"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", text(&out.stderr));
    let (m, all) = (
        std::fs::read_to_string(&merged).unwrap(),
        std::fs::read_to_string(dir.join("all.xml")).unwrap(),
    );
    for name in ["tests", "failures", "errors", "skipped"] {
        assert_eq!(root_attr(&m, name), root_attr(&all, name), "{name}");
    }
    assert_eq!(m.matches("<testcase ").count(), 49);
    let out = bin()
        .args(["merge", "results", "-o"])
        .arg(dir.join("merged"))
        .arg(dir.join("p1"))
        .arg(dir.join("p2"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        text(&out.stdout).contains("49 cases, 49 passed"),
        "{}",
        text(&out.stdout)
    );
    // The merged store against the whole run: the same cases, the same figures.
    let cmp = bin()
        .arg("compare")
        .arg(dir.join("all"))
        .arg(dir.join("merged"))
        .output()
        .unwrap();
    let said = text(&cmp.stdout);
    assert_eq!(cmp.status.code(), Some(0), "{said}");
    assert!(
        said.contains("49 cases compared, 0 new, 0 missing; 0 regressions"),
        "{said}"
    );
    // A part merged twice has each of its cases twice: refused, naming one.
    let twice = bin()
        .args(["merge", "results", "-o"])
        .arg(dir.join("twice"))
        .arg(dir.join("p1"))
        .arg(dir.join("p1"))
        .output()
        .unwrap();
    assert_eq!(twice.status.code(), Some(2));
    assert!(text(&twice.stderr).contains("the parts of a partition hold each case once"));
    assert!(!dir.join("twice").exists());
}

#[test]
fn a_bad_partition_is_refused_with_what_is_expected() {
    let out = run(&[
        "run".as_ref(),
        case("garage/n-to-d.toml").as_os_str(),
        "--partition".as_ref(),
        "hash:3/2".as_ref(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("expected hash:K/N or slice:K/N"),
        "{}",
        text(&out.stderr)
    );
}
