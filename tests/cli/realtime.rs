//! `shiftbench run --realtime` against a free-running TCM process: per-case jitter, the
//! invalid-bench-run rule, a TCM that goes silent, and the in-process refusal.

use super::*;

fn start_free_running_tcm(port: u16) -> Proc {
    let map = root().join("harness/data/can/bench-signals.toml");
    start_tcm_with(
        port,
        &[
            "--free-running".as_ref(),
            "--signal-map".as_ref(),
            map.as_os_str(),
        ],
    )
}

/// The wall time of the first passing case in a summary, ms.
pub(crate) fn passed_wall_ms(stdout: &str) -> f64 {
    stdout
        .lines()
        .find(|l| l.starts_with("PASS"))
        .and_then(|l| l.split_whitespace().nth(4))
        .and_then(|w| w.parse().ok())
        .unwrap_or_else(|| panic!("no wall time: {stdout}"))
}

#[test]
fn a_real_time_run_reports_each_cases_jitter_and_overruns() {
    let (_bus, port) = start_bus();
    let _tcm = start_free_running_tcm(port);
    let dir = scratch("realtime");
    let junit = dir.join("report.xml");
    // Other tests share these two cores, so overruns are allowed here; what is checked is
    // that the run is paced and reported.
    let out = run_over_bus_with(
        port,
        &[case("garage/n-to-d.toml")],
        &[
            "--realtime".as_ref(),
            "--max-overruns".as_ref(),
            "4000".as_ref(),
            "--trace-dir".as_ref(),
            dir.as_os_str(),
            "--junit".as_ref(),
            junit.as_os_str(),
        ],
    );
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{stdout}{}", text(&out.stderr));
    let line = stdout
        .lines()
        .find(|l| l.starts_with("  REAL TIME garage-n-to-d: plant step 1.0 ms on the wall clock"))
        .unwrap_or_else(|| panic!("no real-time line: {stdout}"));
    assert!(line.contains("in 4000 steps"), "{line}");
    // Paced: a 4 s case takes at least 4 s of wall time.
    let wall_ms = passed_wall_ms(&stdout);
    assert!(wall_ms >= 4000.0, "not paced: {wall_ms} ms");
    let xml = std::fs::read_to_string(&junit).unwrap();
    assert!(xml.contains("plant step 1.0 ms on the wall clock"), "{xml}");
    assert!(dir.join("garage-n-to-d.candump.log").exists());
}

#[test]
fn a_free_running_tcm_killed_mid_case_gives_not_responding_in_bounded_time() {
    let (_bus, port) = start_bus();
    let mut tcm = start_free_running_tcm(port);
    let started = std::time::Instant::now();
    let killer = std::thread::spawn(move || {
        std::thread::sleep(std::time::Duration::from_millis(1500));
        let _ = tcm.0.kill();
        let _ = tcm.0.wait();
    });
    let out = run_over_bus_with(
        port,
        &[case("garage/n-to-d.toml")],
        &["--realtime".as_ref()],
    );
    killer.join().unwrap();
    assert_not_responding(&out, port);
    // Killed at 1.5 s of a 4 s case; the timeout is a fraction of a second.
    assert!(
        started.elapsed() < std::time::Duration::from_millis(3900),
        "the case did not stop when the TCM went silent"
    );
}

#[test]
fn real_time_needs_a_tcm_on_a_bus() {
    let out = run(&[
        "run".as_ref(),
        "--realtime".as_ref(),
        case("garage/n-to-d.toml").as_os_str(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("--realtime needs --tcm bus:URL"),
        "{}",
        text(&out.stderr)
    );
}

#[cfg(unix)]
#[test]
fn a_second_signal_stops_the_case_in_flight_and_the_junit_is_still_whole() {
    // A real-time case takes its duration in wall time, so one is surely running when the
    // signals come. The first lets it finish; the second stops it at its next TCM task.
    let (_bus, port) = start_bus();
    let _tcm = start_free_running_tcm(port);
    let dir = scratch("second-signal");
    let seed = std::fs::read_to_string(case("garage/n-to-d.toml")).unwrap();
    let vehicle = case("vehicles/seed-6at.toml");
    let files: Vec<PathBuf> = (0..3)
        .map(|i| {
            let body = seed
                .replace("name = \"", &format!("name = \"copy{i}-"))
                .replace(
                    "vehicle = \"../vehicles/seed-6at.toml\"",
                    &format!("vehicle = \"{}\"", vehicle.display()),
                );
            write(&dir, &format!("copy{i}.toml"), &body)
        })
        .collect();
    let junit = dir.join("junit.xml");
    let started = std::time::Instant::now();
    let child = bin()
        .arg("run")
        .args(["--realtime", "--max-overruns", "4000", "--junit"])
        .arg(&junit)
        .arg("--trace-dir")
        .arg(&dir)
        .args(&files)
        .args(["--tcm", &format!("bus:socketcand://127.0.0.1:{port}/vcan0")])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(1500));
    for _ in 0..2 {
        let sent = Command::new("kill")
            .args(["-INT", &child.id().to_string()])
            .status()
            .unwrap();
        assert!(sent.success());
        std::thread::sleep(std::time::Duration::from_millis(200));
    }
    let out = child.wait_with_output().unwrap();
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{stderr}");
    assert!(
        started.elapsed() < std::time::Duration::from_millis(3800),
        "the case in flight (4 s of wall time) ran on after the second signal: {stderr}"
    );
    assert!(
        stderr.contains("0 of 3 cases ran to their end, 2 not run, 1 stopped by a second signal"),
        "{stderr}"
    );
    let xml = std::fs::read_to_string(&junit).unwrap();
    assert_eq!(xml.matches("<testcase").count(), 3, "{xml}");
    assert_eq!(
        xml.matches("message=\"interrupted: stopped by a second signal at t = ")
            .count(),
        1,
        "{xml}"
    );
    // No trace of the case cut short, and nothing half-written.
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| !n.ends_with(".toml") && n != "junit.xml")
        .collect();
    assert!(names.is_empty(), "{names:?}");
}

#[test]
fn a_case_past_its_wall_clock_limit_is_stopped_and_the_suite_goes_on() {
    // A real-time case takes its duration in wall time (4 s); the limit stops it at 1 s.
    let (_bus, port) = start_bus();
    let _tcm = start_free_running_tcm(port);
    let dir = scratch("case-timeout");
    let junit = dir.join("junit.xml");
    let started = std::time::Instant::now();
    let out = run_over_bus_with(
        port,
        &[case("garage/n-to-d.toml")],
        &[
            "--realtime".as_ref(),
            "--max-overruns".as_ref(),
            "4000".as_ref(),
            "--case-timeout".as_ref(),
            "1".as_ref(),
            "--junit".as_ref(),
            junit.as_os_str(),
        ],
    );
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
    assert!(started.elapsed() < std::time::Duration::from_millis(3500));
    let xml = std::fs::read_to_string(&junit).unwrap();
    let at = xml
        .split("message=\"timed out: the case ran longer than --case-timeout at t = ")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .and_then(|t| t.parse::<f64>().ok())
        .unwrap_or_else(|| panic!("no timeout error: {xml}"));
    assert!((0.9..1.5).contains(&at), "stopped at t = {at} s");
}

#[test]
fn a_case_timeout_must_be_a_positive_number_of_seconds() {
    let out = run(&[
        "run".as_ref(),
        case("garage/n-to-d.toml").as_os_str(),
        "--case-timeout".as_ref(),
        "0".as_ref(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("not a number of seconds above 0"));
}

#[test]
fn a_case_that_passes_on_a_retry_is_flaky_and_fails_the_run_with_fail_on_flaky() {
    // The TCM dies 1.5 s into the first attempt (not responding) and a new one takes its
    // place; the retry passes against it.
    let (_bus, port) = start_bus();
    let mut first = start_free_running_tcm(port);
    let killer = std::thread::spawn(move || {
        std::thread::sleep(std::time::Duration::from_millis(1500));
        let _ = first.0.kill();
        let _ = first.0.wait();
        start_free_running_tcm(port)
    });
    let out = run_over_bus_with(
        port,
        &[case("garage/n-to-d.toml")],
        &[
            "--realtime".as_ref(),
            "--max-overruns".as_ref(),
            "4000".as_ref(),
            "--retries".as_ref(),
            "2".as_ref(),
            "--fail-on-flaky".as_ref(),
        ],
    );
    let _second = killer.join().unwrap();
    let stdout = text(&out.stdout);
    assert!(
        stdout.contains("FLAKY garage-n-to-d: passed on attempt 2 of 2; attempt 1: error: TCM"),
        "{stdout}"
    );
    assert!(
        stdout.contains("1 passed, 0 failed, 0 errored (1 flaky"),
        "{stdout}"
    );
    assert_eq!(
        out.status.code(),
        Some(1),
        "--fail-on-flaky: {}",
        text(&out.stderr)
    );
}

#[test]
fn a_tcm_with_neither_sync_nor_reset_runs_in_real_time_on_its_own_messages() {
    // A map as a production TCM's would be: no bench SYNC, no bench reset. The free-running
    // TCM runs from power-up; the bench takes it as it is and runs the case in real time.
    let (_bus, port) = start_bus();
    let dir = scratch("nosync");
    let built_in =
        std::fs::read_to_string(root().join("harness/data/can/bench-signals.toml")).unwrap();
    let (head, rest) = built_in.split_once("[sync]").unwrap();
    let (_, rest) = rest.split_once("[inputs]").unwrap();
    std::fs::write(dir.join("map.toml"), format!("{head}[inputs]{rest}")).unwrap();
    std::fs::copy(
        root().join("harness/data/can/bench.dbc"),
        dir.join("bench.dbc"),
    )
    .unwrap();
    let map = dir.join("map.toml");
    let _tcm = start_tcm_with(
        port,
        &[
            "--free-running".as_ref(),
            "--signal-map".as_ref(),
            map.as_os_str(),
        ],
    );
    let out = run_over_bus_with(
        port,
        &[case("garage/n-to-d.toml")],
        &[
            "--signal-map".as_ref(),
            map.as_os_str(),
            "--realtime".as_ref(),
            "--max-overruns".as_ref(),
            "4000".as_ref(),
        ],
    );
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{stdout}{}", text(&out.stderr));
    assert!(stdout.contains("PASS     garage-n-to-d"), "{stdout}");
    // Lockstep needs the SYNC: the same map there is a clear error, and so is a lockstep
    // TCM process.
    let lockstep = run_over_bus_with(
        port,
        &[case("garage/n-to-d.toml")],
        &["--signal-map".as_ref(), map.as_os_str()],
    );
    assert!(
        text(&lockstep.stdout).contains("the signal map has no [sync] message: lockstep needs"),
        "{}",
        text(&lockstep.stdout)
    );
    let serve = bin()
        .args([
            "tcm",
            "--bus",
            &format!("socketcand://127.0.0.1:{port}/vcan0"),
            "--signal-map",
        ])
        .arg(&map)
        .output()
        .unwrap();
    assert_eq!(serve.status.code(), Some(1));
    assert!(
        text(&serve.stderr).contains("no [sync] message"),
        "{}",
        text(&serve.stderr)
    );
}

#[test]
fn in_real_time_the_tester_reads_the_identity_and_clears_the_dtcs() {
    let (_bus, port) = start_bus();
    let _tcm = start_free_running_tcm(port);
    let dir = scratch("rtuds");
    let junit = dir.join("j.xml");
    let out = run_over_bus_with(
        port,
        &[case("faults/tiss-open-cleared-returns.toml")],
        &[
            "--realtime".as_ref(),
            "--max-overruns".as_ref(),
            "8000".as_ref(),
            "--junit".as_ref(),
            junit.as_os_str(),
        ],
    );
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{stdout}{}", text(&out.stderr));
    assert!(
        stdout.contains("DTC tiss-open-cleared-returns: P0715 at 3.")
            && stdout.contains(", P0715 at 5."),
        "cleared at 5 s and set again: {stdout}"
    );
    let xml = std::fs::read_to_string(&junit).unwrap();
    assert!(
        xml.contains("<property name=\"tcm_identity\" value=\"part SB-REF-6AT"),
        "{xml}"
    );
}

/// A free-running TCM whose DTCs come only over UDS (the bench's map with `dtcs = "uds"`,
/// written into `dir`), and that map.
fn start_free_running_uds_tcm(port: u16, dir: &std::path::Path) -> (Proc, std::path::PathBuf) {
    let map = super::uds::uds_dtc_map(dir);
    let tcm = start_tcm_with(
        port,
        &[
            "--free-running".as_ref(),
            "--signal-map".as_ref(),
            map.as_os_str(),
        ],
    );
    (tcm, map)
}

/// `case` in real time through `map`, with `extra` arguments.
fn in_real_time(
    port: u16,
    case_file: &str,
    map: &std::path::Path,
    extra: &[&std::ffi::OsStr],
) -> Output {
    let mut args: Vec<&std::ffi::OsStr> = vec![
        "--signal-map".as_ref(),
        map.as_os_str(),
        "--realtime".as_ref(),
        "--max-overruns".as_ref(),
        "8000".as_ref(),
    ];
    args.extend_from_slice(extra);
    run_over_bus_with(port, &[case(case_file)], &args)
}

#[test]
fn in_real_time_the_tester_polls_dtcs_that_come_only_over_uds() {
    // A TCM with no bench diagnostics message: the tester thread reads its DTCs and limp
    // home every 100 ms on its own clock, and reads back at once after the timeline's clear.
    let (_bus, port) = start_bus();
    let dir = scratch("rtpoll");
    let (_tcm, map) = start_free_running_uds_tcm(port, &dir);
    let logs = dir.join("traces");
    let out = in_real_time(
        port,
        "faults/tiss-open-cleared-returns.toml",
        &map,
        &["--trace-dir".as_ref(), logs.as_os_str()],
    );
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{stdout}{}", text(&out.stderr));
    assert!(
        stdout.contains("PASS     tiss-open-cleared-returns"),
        "{stdout}"
    );
    assert!(
        stdout.contains("DTC tiss-open-cleared-returns: P0715 at 3.")
            && stdout.contains(", P0715 at 5.")
            && stdout.contains("; limp home from 3."),
        "read over UDS, cleared at 5 s and set again: {stdout}"
    );
    let log = std::fs::read_to_string(logs.join("tiss-open-cleared-returns.candump.log")).unwrap();
    let polls = log.matches("7E1#03190208").count();
    assert!(polls >= 70, "{polls} polls in 8 s");
}

#[test]
fn in_real_time_a_dtc_poll_the_tcm_does_not_answer_stops_the_case_with_the_reason() {
    // The bench's map asks on 0x7E3 for answers on 0x7EB; the TCM serves 0x7E1/0x7E9. The
    // tester thread's first poll runs out of P2: the case is an error that says so, never a
    // pass on DTCs nobody read.
    let (_bus, port) = start_bus();
    let dir = scratch("rtpollfail");
    let (_tcm, map) = start_free_running_uds_tcm(port, &dir);
    let text_of = std::fs::read_to_string(&map).unwrap();
    let elsewhere = text_of
        .replace("request_id = 0x7E1", "request_id = 0x7E3")
        .replace("response_id = 0x7E9", "response_id = 0x7EB");
    assert_ne!(elsewhere, text_of);
    let other = dir.join("elsewhere.toml");
    std::fs::write(&other, elsewhere).unwrap();
    let out = in_real_time(port, "faults/tiss-open-cruising.toml", &other, &[]);
    let stdout = text(&out.stdout);
    assert!(!out.status.success(), "{stdout}");
    assert!(
        stdout.contains("ERROR tiss-open-cruising")
            && stdout.contains("no response within P2 = 150 ms"),
        "{stdout}{}",
        text(&out.stderr)
    );
}
