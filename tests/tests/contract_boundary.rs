//! The bench contract's boundary: the harness judges every TCM by `contract`, and names the
//! reference TCM (`tcm::`) only where it builds or runs it. A module of the case language,
//! the checks, the CAN layer, the recorder or the reporters that reached into the reference
//! TCM would judge a real module by the reference's tables: this test fails on it.

use std::path::{Path, PathBuf};

/// The harness files that may name the reference TCM: they build it, run it, or serve it.
const MAY_NAME_THE_REFERENCE: &[&str] = &[
    "run/tcm_spec.rs",
    "link/in_process.rs",
    "can_bench/tcm_process.rs",
    "can_bench/identity_message.rs",
    "replay/playback.rs",
    "perf/mod.rs",
    "perf/bus.rs",
    "perf/store.rs",
    "perf/realtime.rs",
    "perf/tractor.rs",
    "tractor/in_process.rs",
    "tractor/tcu_process.rs",
    "bin/shiftbench/run.rs",
    "bin/shiftbench/tcm.rs",
    // Its `tcm::` is the `shiftbench tcm` subcommand's module.
    "bin/shiftbench/main.rs",
];

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("readable") {
        let path = entry.expect("an entry").path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

#[test]
fn only_the_modules_that_build_or_run_the_reference_tcm_name_it() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("../harness/src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    assert!(files.len() > 100, "the harness's sources");
    let mut offenders = Vec::new();
    for f in &files {
        let rel = f
            .strip_prefix(&src)
            .unwrap()
            .to_string_lossy()
            .replace('\\', "/");
        if MAY_NAME_THE_REFERENCE.contains(&rel.as_str()) {
            continue;
        }
        let text = std::fs::read_to_string(f).unwrap();
        for (n, line) in text.lines().enumerate() {
            let code = line.split("//").next().unwrap_or("");
            let names_it = code.match_indices("tcm::").any(|(i, _)| {
                i == 0 || !code[..i].ends_with(|c: char| c.is_alphanumeric() || c == '_')
            });
            if names_it {
                offenders.push(format!("{rel}:{}: {}", n + 1, line.trim()));
            }
        }
    }
    assert!(
        offenders.is_empty(),
        "these judge or carry a TCM through the reference TCM's crate instead of the \
         contract:\n{}",
        offenders.join("\n")
    );
}
