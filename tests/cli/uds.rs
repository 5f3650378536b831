//! The bench's UDS tester over ISO-TP on the userspace bus: `shiftbench uds` against a
//! `shiftbench tcm` process (identity, DTCs, clearing, refusals, a silent bus), and the
//! bundled fault cases with the DTCs read over UDS instead of the bench's diagnostics
//! message.

use super::*;

fn bus_url(port: u16) -> String {
    format!("socketcand://127.0.0.1:{port}/vcan0")
}

fn uds(port: u16, args: &[&str]) -> Output {
    bin()
        .current_dir(std::env::temp_dir())
        .args(["uds", "--bus", &bus_url(port)])
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn shiftbench_uds_reads_a_tcm_processes_identity_and_dtcs_and_reports_refusals() {
    let (_bus, port) = start_bus();
    let _tcm = start_tcm(port, "");
    let out = uds(port, &["--frames", "read-did", "F187", "F189", "F18C"]);
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{stdout}{}", text(&out.stderr));
    assert!(stdout.contains("F187 = \"SB-REF-6AT\""), "{stdout}");
    assert!(stdout.contains("F189 = \"shiftbench-tcm "), "{stdout}");
    assert!(stdout.contains("F18C = \"0000000001\""), "{stdout}");
    // 47 bytes: a first frame, the bench's flow control, six consecutive frames.
    let frames = text(&out.stderr);
    assert!(frames.contains("7E9#102F62F187"), "{frames}");
    assert!(frames.contains("7E1#300000"), "{frames}");
    assert!(frames.contains("7E9#26"), "{frames}");

    let out = uds(port, &["read-dtcs"]);
    assert!(out.status.success());
    assert_eq!(text(&out.stdout).trim(), "no DTC matches the mask");
    let out = uds(port, &["read-dtcs", "--mask", "0x40"]);
    assert!(
        text(&out.stdout).contains("P0715 (071500) status 0x50"),
        "{}",
        text(&out.stdout)
    );
    let out = uds(port, &["clear-dtcs"]);
    assert_eq!(text(&out.stdout).trim(), "DTCs cleared");
    let out = uds(port, &["raw", "1903"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("NRC 0x12 (SubFunctionNotSupported)"),
        "{}",
        text(&out.stderr)
    );
    let out = uds(port, &["--functional", "raw", "3E00"]);
    assert_eq!(text(&out.stdout).trim(), "7E00");
}

#[test]
fn a_tester_on_a_bus_without_a_tcm_times_out_after_p2() {
    let (_bus, port) = start_bus();
    let out = uds(port, &["read-dtcs"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("no response within P2 = 150 ms"),
        "{}",
        text(&out.stderr)
    );
    let out = uds(port, &["raw", "zz"]);
    assert_eq!(out.status.code(), Some(2), "bad hex is a usage error");
}

/// The bench's map with its DTCs read over UDS rather than from TCM_Diag, in `dir`.
/// The bench's map with its DTCs read over UDS (`dtcs = "uds"`), and its DBC, in `dir`.
pub(super) fn uds_dtc_map(dir: &Path) -> PathBuf {
    let map = std::fs::read_to_string(root().join("harness/data/can/bench-signals.toml")).unwrap();
    let edited = map.replace("\ndtcs = \"message\"", "\ndtcs = \"uds\"");
    assert_ne!(edited, map);
    std::fs::write(dir.join("map.toml"), edited).unwrap();
    std::fs::copy(
        root().join("harness/data/can/bench.dbc"),
        dir.join("bench.dbc"),
    )
    .unwrap();
    dir.join("map.toml")
}

#[test]
fn fault_cases_with_their_dtcs_read_over_uds_give_the_in_process_verdicts() {
    let (_bus, port) = start_bus();
    let _tcm = start_tcm(port, "");
    let dir = scratch("udsdtc");
    let map = uds_dtc_map(&dir);
    let cases = [case("faults")];
    let logs = dir.join("traces");
    let over_uds = run_over_bus_with(
        port,
        &cases,
        &[
            "--signal-map".as_ref(),
            map.as_os_str(),
            "--trace-dir".as_ref(),
            logs.as_os_str(),
        ],
    );
    assert_in_process_verdicts(&over_uds, &cases);
    let stdout = text(&over_uds.stdout);
    // The tester reads every 100 ms: the DTC is seen at the first poll after it latched,
    // and limp home by its identifier.
    assert!(
        stdout.contains("DTC tiss-open-cruising: P0715 at 3.50 s; limp home from 3.50 s"),
        "{stdout}"
    );
    assert!(
        stdout.contains("DTC tiss-open-cleared-returns: P0715 at 3.50 s, P0715 at 5.50 s"),
        "{stdout}"
    );
    let log = std::fs::read_to_string(logs.join("tiss-open-cleared-returns.candump.log")).unwrap();
    for request in ["7E1#03190208", "7E1#03221E04", "7E1#0414FFFFFF"] {
        assert!(log.contains(request), "no {request} in the bus log");
    }
    assert!(log.contains("7E9#0154"), "the clear's positive response");
}

#[test]
fn a_clear_that_keeps_the_dtcs_fails_over_uds_too() {
    let (_bus, port) = start_bus();
    let _tcm = start_tcm(port, "clear-keeps-dtcs");
    let dir = scratch("udskeep");
    let map = uds_dtc_map(&dir);
    let out = run_over_bus_with(
        port,
        &[case("faults/tiss-open-cleared-returns.toml")],
        &["--signal-map".as_ref(), map.as_os_str()],
    );
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{stdout}");
    assert!(
        stdout.contains("cleared by the tester: measured any DTC set at 5.10 s"),
        "{stdout}"
    );
}

#[test]
fn the_identity_the_tcm_reports_over_uds_is_in_the_junit_properties_and_run_json() {
    let (_bus, port) = start_bus();
    let _tcm = start_tcm(port, "");
    let dir = scratch("udsid");
    let (junit, store) = (dir.join("j.xml"), dir.join("store"));
    let out = run_over_bus_with(
        port,
        &[case("garage/n-to-d.toml")],
        &[
            "--junit".as_ref(),
            junit.as_os_str(),
            "--results".as_ref(),
            store.as_os_str(),
        ],
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    let identity = format!(
        "part SB-REF-6AT, software shiftbench-tcm {}, serial 0000000001",
        env!("CARGO_PKG_VERSION")
    );
    let xml = std::fs::read_to_string(&junit).unwrap();
    assert!(
        xml.contains(&format!(
            "<property name=\"tcm_identity\" value=\"{identity}\"/>"
        )),
        "{xml}"
    );
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(store.join("run.json")).unwrap()).unwrap();
    assert_eq!(run["tcm_identity"], serde_json::json!(identity));
}

#[test]
fn the_whole_suite_through_a_differently_shaped_map_with_dtcs_over_uds_gives_the_in_process_verdicts(
) {
    // cases/can/other-tcm-signals.toml: other identifiers (one extended), Motorola and IEEE
    // float signals, another lever coding and TFT sensor, padded ISO-TP on 0x7E2/0x7EA with
    // a block size of 4, no bench diagnostics message.
    let (_bus, port) = start_bus();
    let map = root().join("cases/can/other-tcm-signals.toml");
    let _tcm = start_tcm_with(port, &["--signal-map".as_ref(), map.as_os_str()]);
    let cases = car_case_dirs();
    let over_bus = run_over_bus_with(port, &cases, &["--signal-map".as_ref(), map.as_os_str()]);
    assert_eq!(assert_in_process_verdicts(&over_bus, &cases).len(), 40);
    let stdout = text(&over_bus.stdout);
    // Polled every 50 ms over padded ISO-TP on the map's identifiers.
    assert!(
        stdout.contains("DTC tiss-open-cruising: P0715 at 3.50 s; limp home from 3.50 s"),
        "{stdout}"
    );
    let dir = scratch("othermap");
    let logs = dir.join("traces");
    let one = run_over_bus_with(
        port,
        &[case("faults/tiss-open-cruising.toml")],
        &[
            "--signal-map".as_ref(),
            map.as_os_str(),
            "--trace-dir".as_ref(),
            logs.as_os_str(),
        ],
    );
    assert!(one.status.success());
    let log = std::fs::read_to_string(logs.join("tiss-open-cruising.candump.log")).unwrap();
    assert!(
        log.contains("7E2#03190208AAAAAAAA"),
        "padded requests on 0x7E2"
    );
    assert!(log.contains("18FF1020#"), "the extended engine message");
    assert!(
        log.contains(" 310##1"),
        "TCU_ValveCmdA, 12 bytes, as CAN FD with bit rate switch"
    );
    assert!(
        !log.contains(" 7E1#"),
        "nothing on the bench map's identifiers"
    );
}

#[test]
fn iso_tp_on_can_fd_frames_carries_the_tester_and_a_fault_case_with_its_dtcs_over_uds() {
    // The map's `[uds] tx_dl = 64`: every ISO-TP frame of both ends goes as CAN FD, a
    // response of up to 62 bytes in one escaped single frame.
    let (_bus, port) = start_bus();
    let dir = scratch("udsfd");
    let map = uds_dtc_map(&dir);
    let text_of = std::fs::read_to_string(&map).unwrap();
    let fd = text_of.replacen("[uds]\n", "[uds]\ntx_dl = 64\n", 1);
    assert_ne!(fd, text_of);
    std::fs::write(&map, fd).unwrap();
    let _tcm = start_tcm_with(port, &["--signal-map".as_ref(), map.as_os_str()]);
    let map_arg = map.to_str().unwrap();
    let out = uds(
        port,
        &[
            "--signal-map",
            map_arg,
            "--frames",
            "read-did",
            "F187",
            "F189",
            "F18C",
        ],
    );
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{stdout}{}", text(&out.stderr));
    assert!(stdout.contains("F189 = \"shiftbench-tcm "), "{stdout}");
    // 47 bytes in one escaped single frame, rounded up to 48 bytes with 0xCC.
    let frames = text(&out.stderr);
    assert!(frames.contains("7E9##1002F62F187"), "{frames}");
    assert!(
        frames.contains("7E1##10722F187F189F18C"),
        "the request as CAN FD: {frames}"
    );
    let logs = dir.join("traces");
    let run = run_over_bus_with(
        port,
        &[case("faults/tiss-open-cleared-returns.toml")],
        &[
            "--signal-map".as_ref(),
            map.as_os_str(),
            "--trace-dir".as_ref(),
            logs.as_os_str(),
        ],
    );
    let stdout = text(&run.stdout);
    assert!(run.status.success(), "{stdout}{}", text(&run.stderr));
    assert!(
        stdout.contains("DTC tiss-open-cleared-returns: P0715 at 3.50 s, P0715 at 5.50 s"),
        "{stdout}"
    );
    let log = std::fs::read_to_string(logs.join("tiss-open-cleared-returns.candump.log")).unwrap();
    assert!(log.contains("7E1##103190208"), "the poll as CAN FD");
    let responses: Vec<&str> = log.lines().filter(|l| l.contains(" 7E9##")).collect();
    assert!(
        responses
            .iter()
            .any(|l| l.ends_with("7E9##10759027F0715002F")),
        "its response as CAN FD, P0715 confirmed: {responses:?}"
    );
}
