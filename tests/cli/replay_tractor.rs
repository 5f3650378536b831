//! `shiftbench replay-tractor`: a tractor case's trace played back retraces it, its JSON and
//! comparison CSV are written whole; a recording it cannot play is a located error (exit 2).

use super::*;

#[test]
fn a_tractor_trace_plays_back_and_a_bad_recording_exits_2() {
    let dir = scratch("replay-tractor");
    let run_out = bin()
        .arg("run")
        .arg(case("tractor/draft-on-grade.toml"))
        .arg("--trace-dir")
        .arg(&*dir)
        .output()
        .unwrap();
    assert!(run_out.status.success(), "{}", text(&run_out.stderr));
    let trace = dir.join("tractor-draft-on-grade.csv");
    let (json, compared) = (dir.join("r.json"), dir.join("r.csv"));
    let out = bin()
        .current_dir(root())
        .arg("replay-tractor")
        .arg("--data")
        .arg(&trace)
        .arg("--json")
        .arg(&json)
        .arg("--trace")
        .arg(&compared)
        .output()
        .unwrap();
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{stdout}{}", text(&out.stderr));
    assert!(
        stdout.contains("the model retraces the recording"),
        "{stdout}"
    );
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(report["replay"]["signals"].as_array().unwrap().len(), 15);
    assert!(report["fit"].is_null(), "no --fit");
    let csv = std::fs::read_to_string(&compared).unwrap();
    assert!(csv.starts_with("time_s,engine_rpm_measured,engine_rpm_model,"));
    assert_eq!(
        csv.lines().count(),
        20_001,
        "a row per sample and the header"
    );
    // With --fit: every candidate fitted, none needed.
    let out = bin()
        .current_dir(root())
        .args(["replay-tractor", "--fit", "--data"])
        .arg(&trace)
        .arg("--json")
        .arg(&json)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        text(&out.stdout).contains("the model retraces the recording: there is no miss to explain"),
        "{}",
        text(&out.stdout)
    );
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(report["fit"]["fitted"].as_array().unwrap().len(), 7);
    // A recording without the range command cannot drive the plant.
    let text_of = std::fs::read_to_string(&trace).unwrap();
    let bad = write(
        &dir,
        "bad.csv",
        &text_of.replacen("range_cmd", "range_command", 1),
    );
    let out = bin()
        .current_dir(root())
        .args(["replay-tractor", "--data"])
        .arg(&bad)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains("bad.csv:1:1: the header lacks range_cmd"),
        "{stderr}"
    );
}
