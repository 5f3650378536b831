//! `run --results` and `compare`: the store on disk, the exit codes, the JUnit of a
//! comparison, and bad input (a directory that is not a store, a bad tolerance file).

use super::*;

fn run_into(dir: &Path, tcm: &str) -> Output {
    bin()
        .arg("run")
        .arg(case("seed/upshift-1-6-light.toml"))
        .arg(case("garage/n-to-d.toml"))
        .args(["--tcm", tcm, "--results"])
        .arg(dir)
        .output()
        .unwrap()
}

#[test]
fn a_results_store_holds_the_run_and_compare_exits_1_on_a_regression() {
    let dir = scratch("compare");
    let (base, cand) = (dir.join("base"), dir.join("cand"));
    assert!(run_into(&base, "reference").status.success());
    // The store is self-describing.
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(base.join("run.json")).unwrap()).unwrap();
    assert_eq!(run["format"], "shiftbench-results/1");
    assert_eq!(run["tcm"], "reference");
    assert_eq!(run["cases"].as_array().unwrap().len(), 2);
    assert_eq!(run["cases"][0]["file_sha256"].as_str().unwrap().len(), 64);
    let record = run["cases"][0]["record"].as_str().unwrap();
    let case: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(base.join(record)).unwrap()).unwrap();
    assert_eq!(case["shifts"].as_array().unwrap().len(), 5, "1->2 .. 5->6");
    assert!(case["checks"][0]["value"].is_number());
    let traces = run["cases"][0]["traces"].as_array().unwrap();
    assert_eq!(traces.len(), 1, "{traces:?}");
    assert!(base.join(traces[0].as_str().unwrap()).is_file());
    // Nothing left beside it.
    let hidden: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(hidden.is_empty(), "{hidden:?}");

    // The same release again: clean, exit 0.
    assert!(run_into(&cand, "reference").status.success());
    let same = bin().arg("compare").arg(&base).arg(&cand).output().unwrap();
    assert_eq!(same.status.code(), Some(0), "{}", text(&same.stdout));
    assert!(text(&same.stdout).contains("no regression"));

    // A calibration regression (the light 1->6 fails its ratio-progress check; the store is
    // kept all the same): compare exits 1, names the metric, writes JUnit.
    let out = run_into(&cand, "reference:short-torque-phase");
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stdout));
    let junit = dir.join("compare.xml");
    let diff = bin()
        .arg("compare")
        .arg(&base)
        .arg(&cand)
        .arg("--junit")
        .arg(&junit)
        .output()
        .unwrap();
    let stdout = text(&diff.stdout);
    assert_eq!(diff.status.code(), Some(1), "{stdout}");
    assert!(
        stdout.contains("REGRESSION upshift-1-6-light  shift 1->2 #1: torque_phase_s"),
        "{stdout}"
    );
    let xml = std::fs::read_to_string(&junit).unwrap();
    assert!(
        xml.contains("<failure") && xml.contains("torque_phase_s"),
        "{xml}"
    );
    assert!(
        xml.contains("classname=\"compare.upshift-1-6-light\""),
        "{xml}"
    );
}

#[test]
fn a_directory_that_is_not_a_store_is_refused_before_anything_runs() {
    let dir = scratch("not-a-store");
    write(&dir, "precious.txt", "mine");
    let out = run_into(&dir, "reference");
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("no run.json"),
        "{}",
        text(&out.stderr)
    );
    assert!(dir.join("precious.txt").is_file());
    let cmp = bin().arg("compare").arg(&dir).arg(&dir).output().unwrap();
    assert_eq!(cmp.status.code(), Some(2));
    assert!(text(&cmp.stderr).contains("not a results store"));
}

#[test]
fn a_bad_tolerance_file_is_located() {
    let dir = scratch("tolerances");
    let tol = write(
        &dir,
        "tol.toml",
        "[metrics.flare_rpm]\nabs = 5.0\n\n[metrics.flair]\nabs = 1.0\n",
    );
    let out = bin()
        .arg("compare")
        .arg(&dir)
        .arg(&dir)
        .arg("--tolerances")
        .arg(&tol)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains("tol.toml:4:") && stderr.contains("unknown metric `flair`"),
        "{stderr}"
    );
}
