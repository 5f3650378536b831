//! Interoperability with independent tools: python-can joins the userspace bus with its
//! socketcand interface, receives a frame the bench encoded from the DBC (with counter and
//! CRC), decodes it with cantools, and sends a cantools-encoded frame that the bench decodes;
//! and the candump log of a case run over the bus reads in python-can's LogReader and decodes
//! in cantools to the values the bench decodes from it; and the bus holds 200 clients and a
//! flood with its memory bounded while python-can is served throughout.
//! Without python-can and cantools (`pip install python-can cantools`; `.ci/run` installs
//! them) the test is reported as ignored with the reason, never passed.

use std::io::BufRead;
use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::time::Duration;

use can_protocol::database::Database;
use can_protocol::e2e::Protection;
use harness::transport::bus_server::{serve, serve_with, BusConfig, BusTable};
use libtest_mimic::{Failed, Trial};
use tokio::io::{AsyncReadExt, AsyncWriteExt};

fn python_tools_missing() -> Option<String> {
    shiftbench_tests::python_missing("can, cantools", "python-can cantools")
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn interop() -> Result<(), Failed> {
    let rt = tokio::runtime::Runtime::new().map_err(|e| e.to_string())?;
    rt.block_on(async {
        let listener = tokio::net::TcpListener::bind("127.0.0.1:0")
            .await
            .map_err(|e| e.to_string())?;
        let addr = listener.local_addr().map_err(|e| e.to_string())?;
        tokio::spawn(serve(listener, BusConfig::default()));
        let dbc = root().join("harness/data/can/bench.dbc");
        let db = Database::load(&dbc)?;

        // The bench side: a raw socketcand client.
        let mut bench = tokio::net::TcpStream::connect(addr)
            .await
            .map_err(|e| e.to_string())?;
        bench
            .write_all(b"< open vcan0 >< rawmode >")
            .await
            .map_err(|e| e.to_string())?;

        let mut peer = Command::new("python3")
            .arg(root().join("tests/fixtures/can/python_can_peer.py"))
            .arg("127.0.0.1")
            .arg(addr.port().to_string())
            .arg(&dbc)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .map_err(|e| e.to_string())?;
        let mut lines = std::io::BufReader::new(peer.stdout.take().expect("stdout")).lines();
        let first = lines.next().transpose().map_err(|e| e.to_string())?;
        if first.as_deref() != Some("ready") {
            let mut err = String::new();
            if let Some(mut e) = peer.stderr.take() {
                std::io::Read::read_to_string(&mut e, &mut err).ok();
            }
            return Err(format!("peer did not start: {first:?} {err}").into());
        }
        tokio::time::sleep(Duration::from_millis(300)).await;

        // Encode TCM_SolenoidsA from the DBC, protect it, send it a few times.
        let msg = db.message("TCM_SolenoidsA").ok_or("message")?;
        let values = [
            ("UD_Current", 97.0),
            ("OD_Current", 850.0),
            ("B26_Current", 120.25),
            ("TCM_SolenoidsA_Counter", 0.0),
            ("TCM_SolenoidsA_CRC", 0.0),
        ];
        let mut data = msg.encode(&values)?;
        Protection::of(msg)
            .ok_or("protected")?
            .protect(&mut data, 7);
        let bytes: Vec<String> = data.iter().map(|b| format!("{b:02X}")).collect();
        let send = format!("< send {:03X} {} {} >", msg.id, data.len(), bytes.join(" "));
        for _ in 0..5 {
            bench
                .write_all(send.as_bytes())
                .await
                .map_err(|e| e.to_string())?;
            tokio::time::sleep(Duration::from_millis(100)).await;
        }

        // Read what the peer sends back: a Bench_Sync frame.
        let mut got = String::new();
        let mut buf = [0u8; 4096];
        let sync = db.message("Bench_Sync").ok_or("message")?;
        let want_id = format!("< frame {:03X} ", sync.id);
        let deadline = tokio::time::Instant::now() + Duration::from_secs(10);
        while !got.contains(&want_id) {
            let n = tokio::time::timeout_at(deadline, bench.read(&mut buf))
                .await
                .map_err(|_| "no Bench_Sync frame from python-can")?
                .map_err(|e| e.to_string())?;
            if n == 0 {
                return Err("bus closed".into());
            }
            got.push_str(&String::from_utf8_lossy(&buf[..n]));
        }
        let start = got.find(&want_id).expect("found");
        let element = &got[start..start + got[start..].find('>').expect("complete") + 1];
        let frame = match can_protocol::socketcand::parse(element)? {
            can_protocol::socketcand::Element::Frame { frame, .. } => frame,
            other => return Err(format!("unexpected {other:?}").into()),
        };
        let decoded = sync.decode(frame.data())?;
        if decoded != vec![("SyncStep".to_string(), 4660.0)] {
            return Err(format!("bench decoded {decoded:?}").into());
        }

        // What the peer decoded with cantools.
        let out = lines
            .next()
            .transpose()
            .map_err(|e| e.to_string())?
            .unwrap_or_default();
        let _ = peer.wait();
        let json: serde_json::Value =
            serde_json::from_str(&out).map_err(|e| format!("{e}: {out:?}"))?;
        let d = &json["decoded"];
        for (name, value) in [
            ("UD_Current", 97.0),
            ("OD_Current", 850.0),
            ("B26_Current", 120.25),
            ("TCM_SolenoidsA_Counter", 7.0),
        ] {
            let got = d[name]
                .as_f64()
                .ok_or_else(|| format!("cantools did not decode {name}: {d}"))?;
            if (got - value).abs() > 1e-9 {
                return Err(format!("{name}: cantools decoded {got}, bench sent {value}").into());
            }
        }
        Ok(())
    })
}

fn candump_log_reads_in_python_can() -> Result<(), Failed> {
    use can_protocol::candump::parse_line;

    // A bus and the reference TCM on threads of their own, then one case in lockstep.
    let (_, run) = shiftbench_tests::case_over_a_bus("garage/n-to-d.toml")?;
    let dir = tempfile::tempdir().map_err(|e| e.to_string())?;
    let log = dir.path().join("n-to-d.candump.log");
    std::fs::write(&log, run.bus_log.join("\n") + "\n").map_err(|e| e.to_string())?;

    // The bench's own reading of its log.
    let dbc = root().join("harness/data/can/bench.dbc");
    let db = Database::load(&dbc)?;
    let mut last = std::collections::BTreeMap::new();
    // The tester's UDS frames (the identity read before the case) are ISO-TP, not DBC
    // messages.
    let uds = harness::can_bench::uds_map::UdsConfig::obd_tcm();
    let mut diagnostic = 0u64;
    for line in &run.bus_log {
        let (_, _, frame) = parse_line(line)?;
        if [uds.request_id, uds.response_id].contains(&frame.id()) {
            diagnostic += 1;
            continue;
        }
        let msg = db
            .message_by_id(frame.id(), frame.is_extended())
            .ok_or_else(|| format!("frame not in the DBC: {line}"))?;
        last.extend(msg.decode(frame.data())?);
    }

    let json = python_reads_log(&log, &dbc)?;
    let _ = std::fs::remove_dir_all(&dir);
    let n = run.bus_log.len() as u64;
    let ok = json["frames"].as_u64() == Some(n) && json["decoded"].as_u64() == Some(n - diagnostic);
    if !ok || diagnostic == 0 {
        return Err(format!(
            "python-can read {json}, the log has {n} lines, {diagnostic} of them UDS"
        )
        .into());
    }
    for (name, value) in &last {
        let theirs = json["last"][name]
            .as_f64()
            .ok_or_else(|| format!("cantools has no {name}"))?;
        if (theirs - value).abs() > 1e-9 {
            return Err(format!("{name}: cantools {theirs}, bench {value}").into());
        }
    }
    if last.get("GearCommanded") != Some(&1.0) {
        return Err(format!("N to D ends in first: {last:?}").into());
    }
    Ok(())
}

/// This process's resident memory, bytes (Linux), or `None`.
fn rss_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let kb: u64 = status
        .lines()
        .find(|l| l.starts_with("VmRSS:"))?
        .split_whitespace()
        .nth(1)?
        .parse()
        .ok()?;
    Some(kb * 1024)
}

/// A socketcand client in rawmode on bus `soak` that reads everything and counts the
/// frames whose ID is `watch`, until `stop` is set; returns that count.
async fn soak_listener(
    addr: std::net::SocketAddr,
    watch: &'static str,
    stop: std::sync::Arc<std::sync::atomic::AtomicBool>,
) -> Result<usize, String> {
    let mut s = tokio::net::TcpStream::connect(addr)
        .await
        .map_err(|e| e.to_string())?;
    s.write_all(b"< open soak >< rawmode >")
        .await
        .map_err(|e| e.to_string())?;
    let mut buf = vec![0u8; 64 * 1024];
    let mut text = String::new();
    let mut seen = 0;
    let needle = format!("< frame {watch} ");
    while !stop.load(std::sync::atomic::Ordering::SeqCst) {
        match tokio::time::timeout(Duration::from_millis(50), s.read(&mut buf)).await {
            Ok(Ok(0)) => return Err("the bus closed a listener".into()),
            Ok(Ok(n)) => {
                text.push_str(&String::from_utf8_lossy(&buf[..n]));
                seen += text.matches(&needle).count();
                // Keep only an unfinished element.
                let keep = text.rfind('<').map_or(0, |i| i);
                text.drain(..keep);
                seen -= text.matches(&needle).count();
            }
            Ok(Err(e)) => return Err(e.to_string()),
            Err(_) => {}
        }
    }
    Ok(seen)
}

/// 200 clients on one bus, four of them flooding it, python-can sending and receiving
/// throughout: the python peer's frames reach the bench's clients, it receives the flood,
/// the server's memory stays bounded, and the bus is gone when the clients are.
fn soak() -> Result<(), Failed> {
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::sync::Arc;
    let rt = tokio::runtime::Runtime::new().map_err(|e| e.to_string())?;
    rt.block_on(async {
        let listener = tokio::net::TcpListener::bind("127.0.0.1:0")
            .await
            .map_err(|e| e.to_string())?;
        let addr = listener.local_addr().map_err(|e| e.to_string())?;
        let table = BusTable::default();
        tokio::spawn(serve_with(listener, BusConfig::default(), table.clone()));
        let rss0 = rss_bytes();
        let stop = Arc::new(AtomicBool::new(false));
        let listeners: Vec<_> = (0..195)
            .map(|_| tokio::spawn(soak_listener(addr, "7AA", stop.clone())))
            .collect();
        tokio::time::sleep(Duration::from_millis(300)).await;
        let mut peer = Command::new("python3")
            .arg(root().join("tests/fixtures/can/python_can_soak_peer.py"))
            .arg("127.0.0.1")
            .arg(addr.port().to_string())
            .arg("4")
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .map_err(|e| e.to_string())?;
        let mut lines = std::io::BufReader::new(peer.stdout.take().expect("stdout")).lines();
        if lines
            .next()
            .transpose()
            .map_err(|e| e.to_string())?
            .as_deref()
            != Some("ready")
        {
            return Err("the python-can peer did not start".into());
        }
        // Four flooding clients, 5,000 frames each, as fast as the bus takes them.
        let floods: Vec<_> = (0..4)
            .map(|k| {
                tokio::spawn(async move {
                    let mut s = tokio::net::TcpStream::connect(addr).await?;
                    s.write_all(b"< open soak >").await?;
                    let mut burst = String::new();
                    for i in 0..5_000u32 {
                        burst.push_str(&format!(
                            "< send {:X} 2 {:X} {:X} >",
                            0x100 + k,
                            i & 0xFF,
                            i >> 8 & 0xFF
                        ));
                        if burst.len() > 8 * 1024 {
                            s.write_all(burst.as_bytes()).await?;
                            burst.clear();
                        }
                    }
                    s.write_all(burst.as_bytes()).await?;
                    tokio::time::sleep(Duration::from_millis(500)).await;
                    std::io::Result::Ok(())
                })
            })
            .collect();
        let mut peak = 0u64;
        let started = std::time::Instant::now();
        while started.elapsed() < Duration::from_secs(4) {
            peak = peak.max(rss_bytes().unwrap_or(0));
            tokio::time::sleep(Duration::from_millis(100)).await;
        }
        for f in floods {
            f.await
                .map_err(|e| e.to_string())?
                .map_err(|e| e.to_string())?;
        }
        let result = lines
            .next()
            .transpose()
            .map_err(|e| e.to_string())?
            .ok_or("the python-can peer printed nothing")?;
        let _ = peer.wait();
        stop.store(true, Ordering::SeqCst);
        let mut least = usize::MAX;
        for l in listeners {
            least = least.min(l.await.map_err(|e| e.to_string())??);
        }
        let v: serde_json::Value = serde_json::from_str(&result).map_err(|e| e.to_string())?;
        let (sent, received) = (
            v["sent"].as_u64().unwrap_or(0),
            v["received"].as_u64().unwrap_or(0),
        );
        if sent < 40 || received < 1000 {
            return Err(format!("python-can sent {sent} and received {received} frames").into());
        }
        // Every listener saw most of the peer's frames through the flood (a slow client may
        // lose some; none is starved).
        if (least as u64) < sent / 2 {
            return Err(format!("a listener saw {least} of python-can's {sent} frames").into());
        }
        eprintln!(
            "soak: python-can sent {sent}, received {received}; the slowest listener saw {least}; \
             memory {} -> {} MiB at the peak",
            rss0.unwrap_or(0) >> 20,
            peak >> 20
        );
        if let (Some(r0), true) = (rss0, peak > 0) {
            let grown = peak.saturating_sub(r0);
            if grown > 300 << 20 {
                return Err(format!("memory grew by {} MiB under the flood", grown >> 20).into());
            }
        }
        for _ in 0..100 {
            if table.client_count() == 0 && table.bus_count() == 0 {
                return Ok(());
            }
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
        Err(format!(
            "after every client left: {} clients, {} buses",
            table.client_count(),
            table.bus_count()
        )
        .into())
    })
}

/// What python-can's LogReader and cantools read in the candump log `log` with `dbc`
/// (`fixtures/can/read_candump_log.py`: frames, decoded frames, the last value of each signal).
fn python_reads_log(
    log: &std::path::Path,
    dbc: &std::path::Path,
) -> Result<serde_json::Value, Failed> {
    let out = Command::new("python3")
        .arg(root().join("tests/fixtures/can/read_candump_log.py"))
        .arg(log)
        .arg(dbc)
        .output()
        .map_err(|e| e.to_string())?;
    if !out.status.success() {
        return Err(String::from_utf8_lossy(&out.stderr).into_owned().into());
    }
    Ok(serde_json::from_slice(&out.stdout).map_err(|e| e.to_string())?)
}

/// A CAN FD frame the bench encodes (the second map's 12-byte TCU_ValveCmdA, IEEE floats)
/// goes into a candump log line that python-can's LogReader reads as CAN FD and cantools
/// decodes to the values the bench put in.
fn a_can_fd_frame_in_the_log_reads_in_python_can_and_cantools() -> Result<(), Failed> {
    let dbc = root().join("cases/can/other-tcm.dbc");
    let db = Database::load(&dbc)?;
    let msg = db.message("TCU_ValveCmdA").ok_or("message")?;
    let values = [("UdCmd", 412.5), ("OdCmd", 0.25), ("ValveSupplyV", 13.8)];
    let frame =
        can_protocol::frame::CanFrame::for_message(msg.id, msg.extended, &msg.encode(&values)?)
            .ok_or("frame")?;
    if !frame.is_fd() || frame.data().len() != 12 {
        return Err(format!("a 12-byte message goes as CAN FD: {frame:?}").into());
    }
    let dir = tempfile::tempdir().map_err(|e| e.to_string())?;
    let log = dir.path().join("fd.candump.log");
    let line = can_protocol::candump::format_line(1.5, "vcan0", &frame);
    std::fs::write(&log, format!("{line}\n")).map_err(|e| e.to_string())?;
    let json = python_reads_log(&log, &dbc)?;
    if json["decoded"].as_u64() != Some(1) {
        return Err(format!("python-can and cantools read {json} from {line}").into());
    }
    for (name, value) in values {
        let theirs = json["last"][name]
            .as_f64()
            .ok_or_else(|| format!("no {name}"))?;
        if (theirs - value).abs() > 1e-6 {
            return Err(format!("{name}: cantools {theirs}, bench {value}").into());
        }
    }
    Ok(())
}

fn main() {
    let trials = vec![
        Trial::test(
            "a_can_fd_frame_in_the_log_reads_in_python_can_and_cantools",
            a_can_fd_frame_in_the_log_reads_in_python_can_and_cantools,
        ),
        Trial::test(
            "the_bus_holds_200_clients_and_a_flood_while_python_can_is_served",
            soak,
        ),
        Trial::test(
            "python_can_and_cantools_interoperate_over_the_userspace_bus",
            interop,
        ),
        Trial::test(
            "the_candump_log_of_a_bus_case_reads_in_python_can_and_cantools",
            candump_log_reads_in_python_can,
        ),
    ];
    shiftbench_tests::run_or_skip(trials, python_tools_missing());
}
