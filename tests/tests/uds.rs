//! UDS against udsoncan, an independent client (`tests/fixtures/can/udsoncan_check.py`): the
//! bench's parser reads the requests udsoncan makes as the services they are, and udsoncan
//! reads the responses the bench builds as what they say (sessions with their timing,
//! DTC counts and lists with their statuses and OBD codes, extended data, clearing, data by
//! identifier, negative responses), and reads the reference TCM's server: a sensor fault's
//! DTC with its status and occurrence counter, gone after a clear and back while the fault
//! lasts. Skipped, never passed, without udsoncan.

use std::io::Write;
use std::process::{Command, Stdio};

use can_protocol::uds::{self, ReadDtc, Request};
use libtest_mimic::{Failed, Trial};

fn script() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/can/udsoncan_check.py")
}

fn hex(b: &[u8]) -> String {
    b.iter().map(|x| format!("{x:02x}")).collect()
}

fn udsoncan_missing() -> Option<String> {
    shiftbench_tests::python_missing("udsoncan", "udsoncan")
}

fn udsoncan_requests_parse_as_their_services() -> Result<(), Failed> {
    let out = Command::new("python3")
        .arg(script())
        .arg("requests")
        .output()
        .map_err(|e| e.to_string())?;
    if !out.status.success() {
        return Err(String::from_utf8_lossy(&out.stderr).into_owned().into());
    }
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    let expected = [
        (
            "session_extended",
            Request::SessionControl {
                session: 3,
                suppress_response: false,
            },
        ),
        (
            "tester_present",
            Request::TesterPresent {
                suppress_response: false,
            },
        ),
        (
            "dtc_count",
            Request::ReadDtc(ReadDtc::NumberByStatusMask(0x09)),
        ),
        ("dtc_list", Request::ReadDtc(ReadDtc::ByStatusMask(0xFF))),
        (
            "dtc_extended",
            Request::ReadDtc(ReadDtc::ExtendedData {
                dtc: 0x07_1500,
                record: 0xFF,
            }),
        ),
        ("clear_all", Request::ClearDtc(uds::ALL_DTCS)),
        ("read_dids", Request::ReadDataById(vec![0xF189, 0xF187])),
    ];
    let lines: Vec<(&str, &str)> = text.lines().filter_map(|l| l.split_once(' ')).collect();
    if lines.len() != expected.len() {
        return Err(format!("udsoncan made {} requests: {text}", lines.len()).into());
    }
    for ((name, h), (want_name, want)) in lines.iter().zip(&expected) {
        if name != want_name {
            return Err(format!("{name} where {want_name} was expected").into());
        }
        let got = Request::parse(&shiftbench_tests::hex_bytes(h))
            .map_err(|r| format!("{name}: refused {r:?}"))?;
        if &got != want {
            return Err(format!("{name} ({h}): parsed {got:?}, expected {want:?}").into());
        }
    }
    Ok(())
}

fn udsoncan_reads_the_responses_as_built() -> Result<(), Failed> {
    let p0715 = uds::dtc_number("P0715").unwrap();
    let p0973 = uds::dtc_number("P0973").unwrap();
    let responses = [
        ("session", uds::session_response(3, 50, 5000)),
        ("tester_present", uds::tester_present_response()),
        ("dtc_count", uds::dtc_count_response(0xFF, 2)),
        (
            "dtc_list",
            uds::dtc_list_response(0xFF, &[(p0715, 0x09), (p0973, 0x2F)]),
        ),
        (
            "dtc_extended",
            uds::dtc_extended_data_response(p0715, 0x09, &[(0x01, vec![0x00, 0x0A])]),
        ),
        ("clear", uds::clear_response()),
        ("did", uds::data_response(&[(0xF189, b"1.2".to_vec())])),
        ("negative", uds::negative(0x22, uds::Nrc::RequestOutOfRange)),
    ];
    let read = interpreted(&responses)?;
    let want = [
        serde_json::json!({"kind": "session", "valid": true, "positive": true, "session": 3, "p2_ms": 50, "p2_star_ms": 5000}),
        serde_json::json!({"kind": "tester_present", "valid": true, "positive": true, "echo": 0}),
        serde_json::json!({"kind": "dtc_count", "valid": true, "positive": true, "count": 2, "format": 1, "mask": 255}),
        serde_json::json!({"kind": "dtc_list", "valid": true, "positive": true,
            "dtcs": [[0x07_1500, 9, "P0715-00"], [0x09_7300, 0x2F, "P0973-00"]]}),
        serde_json::json!({"kind": "dtc_extended", "valid": true, "positive": true, "dtc": 0x07_1500,
            "status": 9, "records": [[1, "000a"]]}),
        serde_json::json!({"kind": "clear", "valid": true, "positive": true}),
        serde_json::json!({"kind": "did", "valid": true, "positive": true, "values": {"F189": "1.2"}}),
        serde_json::json!({"kind": "negative", "valid": true, "positive": false, "nrc": 0x31}),
    ];
    if read.len() != want.len() {
        return Err(format!("udsoncan read {} responses: {read:?}", read.len()).into());
    }
    for (got, want) in read.iter().zip(&want) {
        if got != want {
            return Err(format!("udsoncan read {got}, expected {want}").into());
        }
    }
    Ok(())
}

/// `requests` (kind, bytes) answered by `tcm`, read by udsoncan (one JSON object each).
fn udsoncan_reads(
    tcm: &mut tcm::Tcm,
    requests: &[(&str, Vec<u8>)],
) -> Result<Vec<serde_json::Value>, Failed> {
    let responses: Vec<(&str, Vec<u8>)> = requests
        .iter()
        .map(|(k, r)| (*k, tcm.uds(r).expect("a response")))
        .collect();
    interpreted(&responses)
}

/// What udsoncan reads in each response (kind, bytes): one JSON object each.
fn interpreted(responses: &[(&str, Vec<u8>)]) -> Result<Vec<serde_json::Value>, Failed> {
    let input: String = responses
        .iter()
        .map(|(k, b)| format!("{k} {}\n", hex(b)))
        .collect();
    let mut child = Command::new("python3")
        .arg(script())
        .arg("interpret")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| e.to_string())?;
    child
        .stdin
        .take()
        .expect("piped")
        .write_all(input.as_bytes())
        .map_err(|e| e.to_string())?;
    let out = child.wait_with_output().map_err(|e| e.to_string())?;
    if !out.status.success() {
        return Err(String::from_utf8_lossy(&out.stderr).into_owned().into());
    }
    Ok(String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect())
}

fn the_reference_tcm_reports_a_sensor_fault_to_udsoncan_and_it_returns_after_a_clear(
) -> Result<(), Failed> {
    use tcm::{Calibration, Lever, Tcm, TcmInputs, Variant};
    let cal = Calibration::default();
    let mut t = Tcm::new(cal.clone(), Variant::Reference, Lever::Drive, 3);
    // 3rd at about 50 km/h, TISS reading nothing (an open sensor circuit): P0715 after 0.5 s.
    let toss_rad_s = 50.0 / tcm::schedule::vehicle_kph(&cal, 1.0);
    let inp = TcmInputs {
        tiss_rad_s: 0.0,
        toss_rad_s,
        throttle_frac: 0.2,
        lever: Lever::Drive,
        tft_c: 80.0,
        engine_rad_s: toss_rad_s * cal.ratio(3),
        engine_torque_nm: 60.0,
        ..TcmInputs::default()
    };
    let run = |t: &mut Tcm, tasks: usize| {
        for _ in 0..tasks {
            let wired = TcmInputs {
                solenoid_sense_a: t.outputs_now().solenoid_current_a,
                ..inp
            };
            t.step(&wired);
        }
    };
    run(&mut t, 100);
    let p0715 = u64::from(uds::dtc_number("P0715").unwrap());
    let read = [
        ("dtc_list", vec![0x19, 0x02, 0x08]),
        ("dtc_occurrences", vec![0x19, 0x06, 0x07, 0x15, 0x00, 0x01]),
    ];
    let got = udsoncan_reads(&mut t, &read)?;
    let confirmed: Vec<u64> = got[0]["dtcs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| d[0].as_u64().unwrap())
        .collect();
    if !confirmed.contains(&p0715) || got[0]["dtcs"][0][2] != "P0715-00" {
        return Err(format!("confirmed DTCs as udsoncan reads them: {}", got[0]).into());
    }
    if got[0]["dtcs"][0][1] != 0x2F || got[1]["records"] != serde_json::json!([[1, "01"]]) {
        return Err(format!("status and occurrences: {} {}", got[0], got[1]).into());
    }
    // Cleared, it is gone at once and back once the fault has lasted its debounce time.
    let cleared = udsoncan_reads(&mut t, &[("clear", vec![0x14, 0xFF, 0xFF, 0xFF])])?;
    if cleared[0]["positive"] != true {
        return Err(format!("clear: {}", cleared[0]).into());
    }
    let list = |t: &mut Tcm| -> Result<usize, Failed> {
        let r = udsoncan_reads(t, &[("dtc_list", vec![0x19, 0x02, 0x08])])?;
        Ok(r[0]["dtcs"].as_array().map_or(0, Vec::len))
    };
    if list(&mut t)? != 0 {
        return Err("a DTC is still confirmed right after the clear".into());
    }
    // The monitor starts its debounce again: 0.2 s of the fault is not yet a DTC.
    run(&mut t, 20);
    if list(&mut t)? != 0 {
        return Err("the DTC was back 0.2 s after the clear (the monitor kept its latch)".into());
    }
    run(&mut t, 100);
    if list(&mut t)? == 0 {
        return Err("the fault did not return after the clear".into());
    }
    Ok(())
}

fn main() {
    let trials = vec![
        Trial::test(
            "the_reference_tcm_reports_a_sensor_fault_to_udsoncan_and_it_returns_after_a_clear",
            the_reference_tcm_reports_a_sensor_fault_to_udsoncan_and_it_returns_after_a_clear,
        ),
        Trial::test(
            "udsoncan_requests_parse_as_their_services",
            udsoncan_requests_parse_as_their_services,
        ),
        Trial::test(
            "udsoncan_reads_the_responses_as_built",
            udsoncan_reads_the_responses_as_built,
        ),
    ];
    shiftbench_tests::run_or_skip(trials, udsoncan_missing());
}
