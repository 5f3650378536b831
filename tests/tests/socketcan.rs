//! Kernel CAN over `vcan0`: a round trip (two sockets, a frame sent on one arrives on the
//! other), and a case in lockstep against the reference TCM serving on `vcan0`, which must
//! give the in-process verdict. On a machine whose kernel has no CAN (these CI machines: no vcan module, AF_CAN
//! unsupported) the test is reported as skipped with the reason the open failed, never
//! passed.

#[cfg(target_os = "linux")]
mod linux {
    use std::path::PathBuf;
    use std::sync::Arc;

    use can_protocol::frame::CanFrame;
    use harness::can_bench::signal_map::SignalMap;
    use harness::run::case_run::run_case;
    use harness::run::tcm_spec::TcmSpec;
    use harness::transport::socketcan::SocketCanLink;
    use harness::transport::BusAddress;
    use libtest_mimic::{Failed, Trial};

    fn round_trip() -> Result<(), Failed> {
        let rt = tokio::runtime::Runtime::new().map_err(|e| e.to_string())?;
        rt.block_on(async {
            let a = SocketCanLink::open("vcan0")?;
            let b = SocketCanLink::open("vcan0")?;
            let frame = CanFrame::new(0x123, false, &[1, 2, 3]).ok_or("frame")?;
            a.send(&frame).await?;
            let got = tokio::time::timeout(std::time::Duration::from_secs(2), b.recv())
                .await
                .map_err(|_| "no frame on vcan0 within 2 s")??;
            if got != frame {
                return Err(format!("sent {frame:?}, received {got:?}").into());
            }
            Ok(())
        })
    }

    fn lockstep_case() -> Result<(), Failed> {
        let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
        let cases = harness::case::load_paths(&[root.join("cases/seed/power-off-3-4.toml")])
            .map_err(|e| format!("{e:?}"))?;
        let vehicles = harness::run::suite::load_vehicles(&cases).map_err(|e| e.to_string())?;
        let map = Arc::new(
            SignalMap::load(&root.join("harness/data/can/bench-signals.toml"))
                .map_err(|e| e.to_string())?,
        );
        let bus = BusAddress::parse("socketcan:vcan0")?;
        harness::can_bench::tcm_process::spawn(
            bus.clone(),
            map.clone(),
            tcm::Variant::Reference,
            harness::can_bench::tcm_process::Clocking::Lockstep,
        );
        std::thread::sleep(std::time::Duration::from_millis(200));
        let case = &cases[0];
        let vehicle = &vehicles[&case.vehicle];
        let over_can = run_case(case, vehicle, &TcmSpec::bus(bus, map), "vcan0").result;
        let local = run_case(case, vehicle, &TcmSpec::parse("reference")?, "reference").result;
        if let Some(e) = &over_can.error {
            return Err(format!("over vcan0: {e}").into());
        }
        if over_can.verdict() != local.verdict() || over_can.checks.len() != local.checks.len() {
            return Err(format!(
                "over vcan0 {:?} with {} checks, in process {:?} with {}",
                over_can.verdict(),
                over_can.checks.len(),
                local.verdict(),
                local.checks.len()
            )
            .into());
        }
        Ok(())
    }

    pub fn main() {
        let trials = vec![
            Trial::test("vcan0_round_trip", round_trip),
            Trial::test("vcan0_lockstep_case", lockstep_case),
        ];
        // Probe inside a runtime (the async socket registers with it).
        let probe = tokio::runtime::Runtime::new()
            .map_err(|e| e.to_string())
            .and_then(|rt| {
                rt.block_on(async {
                    SocketCanLink::open("vcan0")
                        .map(|_| ())
                        .map_err(|e| e.to_string())
                })
            });
        shiftbench_tests::run_or_skip(trials, probe.err());
    }
}

fn main() {
    #[cfg(target_os = "linux")]
    linux::main();
    #[cfg(not(target_os = "linux"))]
    shiftbench_tests::run_or_skip(
        vec![
            libtest_mimic::Trial::test("vcan0_round_trip", || Ok(())),
            libtest_mimic::Trial::test("vcan0_lockstep_case", || Ok(())),
        ],
        Some("SocketCAN exists only on Linux".into()),
    );
}
