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

/// The userspace bus (`shiftbench bus`'s server, default settings) on a loopback port, on a
/// thread of its own for the rest of the test process; its bus `vcan0`.
pub fn userspace_bus() -> harness::transport::BusAddress {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let rt = tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()
            .expect("runtime");
        rt.block_on(async {
            let listener = tokio::net::TcpListener::bind("127.0.0.1:0")
                .await
                .expect("bind");
            tx.send(listener.local_addr().expect("addr")).expect("send");
            let config = harness::transport::bus_server::BusConfig::default();
            let _ = harness::transport::bus_server::serve(listener, config).await;
        });
    });
    let addr = rx.recv().expect("the bus thread starts");
    harness::transport::BusAddress::parse(&format!("socketcand://{addr}/vcan0"))
        .expect("a socketcand URL")
}

/// A userspace bus with the reference TCM process on it (the built-in signal map, lockstep)
/// and the bundled case `rel` (under `cases/`) run against it: the bus, and the case's run.
pub fn case_over_a_bus(
    rel: &str,
) -> Result<
    (
        harness::transport::BusAddress,
        harness::run::case_run::CaseRun,
    ),
    String,
> {
    let bus = userspace_bus();
    let map = std::sync::Arc::new(harness::can_bench::defaults::signal_map());
    harness::can_bench::tcm_process::spawn(
        bus.clone(),
        map.clone(),
        tcm::Variant::Reference,
        harness::can_bench::tcm_process::Clocking::Lockstep,
    );
    std::thread::sleep(std::time::Duration::from_millis(300));
    let cases =
        harness::case::load_paths(&[cases_dir().join(rel)]).map_err(|e| format!("{e:?}"))?;
    let vehicles = harness::run::suite::load_vehicles(&cases).map_err(|e| e.to_string())?;
    let spec = harness::run::tcm_spec::TcmSpec::bus(bus.clone(), map);
    let run =
        harness::run::case_run::run_case(&cases[0], &vehicles[&cases[0].vehicle], &spec, "bus");
    match run.result.error.clone() {
        Some(e) => Err(e),
        None => Ok((bus, run)),
    }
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
