//! UDS over ISO-TP on the userspace bus against independent implementations, both ways:
//!
//! - udsoncan's client over can-isotp over python-can (`fixtures/can/udsoncan_tester.py`)
//!   joins the bus after a fault case has run against the reference TCM process and reads the
//!   DTCs (with their statuses and occurrence counter) and the identity the bench's tester
//!   reads;
//! - the bench's tester reads a scripted ECU on can-isotp (`fixtures/can/uds_responder.py`)
//!   that asks for block size 2 and STmin 5 ms, answers with multi-frame responses and a
//!   response pending, and stays silent for one identifier: the block size and STmin are
//!   kept, P2* is waited for, P2 runs out.
//!
//! Skipped, never passed, without python-can, can-isotp and udsoncan.

use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use can_protocol::frame::CanFrame;
use harness::can_bench::uds_client::{request_once, Addressing, UdsError};
use harness::can_bench::uds_map::UdsConfig;
use harness::transport::BusAddress;
use libtest_mimic::{Failed, Trial};

fn fixture(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures/can")
        .join(name)
}

fn host_port(bus: &BusAddress) -> (String, String) {
    let url = bus.to_string();
    let hp = url
        .trim_start_matches("socketcand://")
        .split('/')
        .next()
        .unwrap_or_default()
        .to_string();
    let (h, p) = hp.rsplit_once(':').unwrap_or((&hp, ""));
    (h.to_string(), p.to_string())
}

/// A tester's answer and the frames it saw, each with when.
type Exchange = (Result<Option<Vec<u8>>, UdsError>, Vec<(Duration, CanFrame)>);

/// One request of the bench's tester, with the frames it saw and when.
fn tester(bus: &BusAddress, request: &[u8]) -> Exchange {
    let start = Instant::now();
    let mut frames = Vec::new();
    let rt = harness::transport::runtime().expect("runtime");
    let answer = rt.block_on(request_once(
        bus,
        &UdsConfig::obd_tcm(),
        request,
        Addressing::Physical,
        &mut |f| frames.push((start.elapsed(), *f)),
    ));
    (answer, frames)
}

fn udsoncan_reads_what_the_bench_reads_after_a_fault_case() -> Result<(), Failed> {
    let (bus, _) = shiftbench_tests::case_over_a_bus("faults/ud-c35r-pin-to-pin-in-5th.toml")?;
    // The bench's reading: the confirmed DTCs.
    let (answer, _) = tester(&bus, &[0x19, 0x02, 0x08]);
    let bytes = answer?.ok_or("no response")?;
    let (_, bench_dtcs) = can_protocol::uds::read_dtc_list(&bytes)?;
    if bench_dtcs.len() != 2 {
        return Err(format!(
            "the pin-to-pin case should leave two DTCs, the bench read {bench_dtcs:?}"
        )
        .into());
    }
    let mut identity = Vec::new();
    for did in [0xF187u16, 0xF189, 0xF18C] {
        let [hi, lo] = did.to_be_bytes();
        let (answer, _) = tester(&bus, &[0x22, hi, lo]);
        let r = answer?.ok_or("no response")?;
        identity.push(String::from_utf8_lossy(&r[3..]).into_owned());
    }
    // udsoncan's reading.
    let (host, port) = host_port(&bus);
    let out = Command::new("python3")
        .arg(fixture("udsoncan_tester.py"))
        .args([&host, &port])
        .output()
        .map_err(|e| e.to_string())?;
    if !out.status.success() {
        return Err(String::from_utf8_lossy(&out.stderr).into_owned().into());
    }
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).map_err(|e| e.to_string())?;
    let theirs: Vec<(u32, u8)> = json["dtcs"]
        .as_array()
        .ok_or("no dtcs")?
        .iter()
        .map(|d| {
            let n = u32::from_str_radix(d[0].as_str().unwrap_or(""), 16).unwrap_or(0);
            (n, d[1].as_u64().unwrap_or(0) as u8)
        })
        .collect();
    if theirs != bench_dtcs {
        return Err(format!("udsoncan read {theirs:?}, the bench {bench_dtcs:?}").into());
    }
    if bench_dtcs.iter().any(|(_, s)| *s != 0x2F) {
        return Err(format!("a latched DTC's status is 0x2F: {bench_dtcs:?}").into());
    }
    if json["occurrences"] != serde_json::json!([[1]]) {
        return Err(format!("one occurrence expected: {}", json["occurrences"]).into());
    }
    for (did, ours) in ["F187", "F189", "F18C"].iter().zip(&identity) {
        if json[*did].as_str() != Some(ours.as_str()) {
            return Err(format!("{did}: udsoncan read {}, the bench {ours}", json[*did]).into());
        }
    }
    Ok(())
}

/// The scripted ECU, ready on `bus`.
struct Responder(Child);

impl Drop for Responder {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn responder(bus: &BusAddress) -> Result<Responder, Failed> {
    let (host, port) = host_port(bus);
    let mut child = Command::new("python3")
        .arg(fixture("uds_responder.py"))
        .args([&host, &port])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .map_err(|e| e.to_string())?;
    let mut line = String::new();
    BufReader::new(child.stdout.take().ok_or("no stdout")?)
        .read_line(&mut line)
        .map_err(|e| e.to_string())?;
    if line.trim() != "ready" {
        let _ = child.kill();
        return Err(format!("the responder said {line:?}").into());
    }
    Ok(Responder(child))
}

fn the_bench_keeps_block_size_and_stmin_waits_p2_star_and_times_out_at_p2() -> Result<(), Failed> {
    let bus = shiftbench_tests::userspace_bus();
    let _ecu = responder(&bus)?;
    // 21 bytes: a first frame and three consecutive frames, in blocks of two.
    let dids: Vec<u16> = (0xF190..=0xF199).collect();
    let request: Vec<u8> = std::iter::once(0x22)
        .chain(dids.iter().flat_map(|d| d.to_be_bytes()))
        .collect();
    let (answer, frames) = tester(&bus, &request);
    let response = answer?.ok_or("no response")?;
    let mut expected = vec![0x62];
    for d in &dids {
        expected.extend(d.to_be_bytes());
        expected.extend(format!("V{:03}", d & 0xFF).bytes());
    }
    if response != expected {
        return Err(format!("response {response:02X?}").into());
    }
    let kinds: String = frames
        .iter()
        .map(|(_, f)| match (f.id(), f.data()[0] >> 4) {
            (0x7E1, 1) => 'F',
            (0x7E1, 2) => 'c',
            (0x7E9, 3) => 'W',
            (0x7E9, 1) => 'R',
            (0x7E1, 3) => 'w',
            (0x7E9, 2) => 'r',
            _ => '?',
        })
        .collect();
    // FF, its FC, two CFs, the FC of the next block, the last CF; then the response.
    if !kinds.starts_with("FWccWcRw") {
        return Err(format!("frame sequence {kinds}").into());
    }
    let cf: Vec<Duration> = frames
        .iter()
        .filter(|(_, f)| f.id() == 0x7E1 && f.data()[0] >> 4 == 2)
        .map(|(t, _)| *t)
        .collect();
    if cf[1] - cf[0] < Duration::from_millis(5) {
        return Err(format!(
            "consecutive frames {:?} apart, STmin is 5 ms",
            cf[1] - cf[0]
        )
        .into());
    }
    // Response pending, then the answer 0.4 s later: within P2* (5 s), past P2 (150 ms).
    let started = Instant::now();
    let (answer, frames) = tester(&bus, &[0x22, 0xF1, 0x89]);
    let response = answer?.ok_or("no response")?;
    if &response[3..] != b"responder 1.0" || started.elapsed() < Duration::from_millis(400) {
        return Err(format!(
            "after response pending: {response:02X?} in {:?}",
            started.elapsed()
        )
        .into());
    }
    if !frames
        .iter()
        .any(|(_, f)| f.data()[..4] == [0x03, 0x7F, 0x22, 0x78])
    {
        return Err("no response pending seen".into());
    }
    // Silence: P2 runs out.
    let (answer, _) = tester(&bus, &[0x22, 0xF1, 0x8C]);
    match answer {
        Err(UdsError::P2(d)) if d == Duration::from_millis(150) => {}
        other => return Err(format!("a silent ECU gave {other:?}").into()),
    }
    // Its DTCs, one outside the bench's vocabulary, come through as numbers.
    let (answer, _) = tester(&bus, &[0x19, 0x02, 0x08]);
    let (_, dtcs) = can_protocol::uds::read_dtc_list(&answer?.ok_or("no response")?)?;
    if dtcs != [(0x07_1500, 0x2F), (0xC1_0000, 0x09)] {
        return Err(format!("DTCs {dtcs:06X?}").into());
    }
    Ok(())
}

fn main() {
    let trials = vec![
        Trial::test(
            "udsoncan_reads_what_the_bench_reads_after_a_fault_case",
            udsoncan_reads_what_the_bench_reads_after_a_fault_case,
        ),
        Trial::test(
            "the_bench_keeps_block_size_and_stmin_waits_p2_star_and_times_out_at_p2",
            the_bench_keeps_block_size_and_stmin_waits_p2_star_and_times_out_at_p2,
        ),
    ];
    shiftbench_tests::run_or_skip(
        trials,
        shiftbench_tests::python_missing("can, isotp, udsoncan", "python-can can-isotp udsoncan"),
    );
}
