//! Shared helpers for the workspace tests: where the bundled cases live, whether the Python
//! references a test needs are there.

use std::path::PathBuf;

/// The repository's `cases/` directory.
pub fn cases_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../cases")
}

/// Why the Python modules `imports` (comma-separated, as `import` takes them) cannot be
/// used, if they cannot: the skip reason of a test that needs them, with the `pip` line that
/// installs them.
pub fn python_missing(imports: &str, pip: &str) -> Option<String> {
    let ok = std::process::Command::new("python3")
        .args(["-c", &format!("import {imports}")])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    (!ok).then(|| format!("{imports} not installed (pip install {pip})"))
}

/// The bytes of a hex string such as `"07a8c9"` (two digits a byte), as the reference tools'
/// vectors write them; panics on anything else (a broken fixture).
pub fn hex_bytes(hex: &str) -> Vec<u8> {
    assert!(hex.len() % 2 == 0, "odd-length hex `{hex}`");
    (0..hex.len())
        .step_by(2)
        .map(|i| u8::from_str_radix(&hex[i..i + 2], 16).expect("hex digits"))
        .collect()
}

pub mod fuzz;
pub mod other_car;
pub mod recording_gen;

/// Runs libtest-mimic trials, or, when `skip` gives a reason (a tool or a kernel feature
/// the tests need is missing), prints "skipped: <reason>" and reports every trial as
/// ignored: never as passed.
pub fn run_or_skip(trials: Vec<libtest_mimic::Trial>, skip: Option<String>) -> ! {
    let args = libtest_mimic::Arguments::from_args();
    let trials = match skip {
        Some(reason) => {
            println!("skipped: {reason}");
            trials
                .into_iter()
                .map(|t| t.with_ignored_flag(true))
                .collect()
        }
        None => trials,
    };
    libtest_mimic::run(&args, trials).exit()
}
