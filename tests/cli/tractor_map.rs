//! The tractor signal map: the reference tractor TCU behind a bus speaking another TCU's
//! DBC (`cases/can/other-tractor-signals.toml`: extended identifiers, other names, units and
//! codes), the bench reaching it through the same map, in lockstep and in real time; a bench
//! and a TCU on different maps do not understand each other; a bad map is a located error.

use super::*;

fn other_map() -> PathBuf {
    case("can/other-tractor-signals.toml")
}

/// `shiftbench tcm --tractor` on the other map, with `extra` arguments.
fn start_tcu_on_the_other_map(port: u16, extra: &[&std::ffi::OsStr]) -> Proc {
    let map = other_map();
    let mut args: Vec<&std::ffi::OsStr> = vec![
        "--tractor".as_ref(),
        "--signal-map".as_ref(),
        map.as_os_str(),
    ];
    args.extend_from_slice(extra);
    start_tcm_with(port, &args)
}

#[test]
fn through_another_tcus_map_the_tractor_cases_give_the_in_process_verdicts() {
    let (_bus, port) = start_bus();
    let map = other_map();
    let _tcu = start_tcu_on_the_other_map(port, &[]);
    let cases = [case("tractor")];
    let over_bus = run_over_bus_with(
        port,
        &cases,
        &["--tractor-signal-map".as_ref(), map.as_os_str()],
    );
    assert_eq!(assert_in_process_verdicts(&over_bus, &cases).len(), 9);
}

#[test]
fn a_bench_on_the_built_in_map_does_not_reach_a_tcu_on_another() {
    let (_bus, port) = start_bus();
    let _tcu = start_tcu_on_the_other_map(port, &[]);
    let out = run_over_bus(port, &[case("tractor/engine-start.toml")]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stdout).contains("not responding"),
        "{}",
        text(&out.stdout)
    );
}

#[test]
fn in_real_time_through_another_map_each_press_is_read_once() {
    // The other map carries the buttons in another message than the task's counter: the
    // free-running TCU latches them as that message arrives.
    let (_bus, port) = start_bus();
    let map = other_map();
    let _tcu = start_tcu_on_the_other_map(port, &["--free-running".as_ref()]);
    let dir = scratch("rt-other-map");
    let file = super::realtime_tractor::two_upshifts(&dir);
    let out = run_over_bus_with(
        port,
        &[file],
        &[
            "--realtime".as_ref(),
            "--max-overruns".as_ref(),
            "5000".as_ref(),
            "--tractor-signal-map".as_ref(),
            map.as_os_str(),
        ],
    );
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{stdout}{}", text(&out.stderr));
    assert!(
        stdout.contains("PASS     tractor-rt-two-upshifts"),
        "{stdout}"
    );
}

#[test]
fn a_bad_tractor_map_is_a_located_error_for_run_and_for_tcm() {
    let dir = scratch("bad-tractor-map");
    let good = std::fs::read_to_string(other_map()).unwrap();
    std::fs::copy(case("can/other-tractor.dbc"), dir.join("other-tractor.dbc")).unwrap();
    let bad = write(
        &dir,
        "bad.toml",
        &good.replacen("signal = \"EngW\"", "signal = \"EngV\"", 1),
    );
    let run_out = bin()
        .arg("run")
        .arg(case("tractor/engine-start.toml"))
        .args([
            "--tcm",
            "bus:socketcand://127.0.0.1:1/vcan0",
            "--tractor-signal-map",
        ])
        .arg(&bad)
        .output()
        .unwrap();
    let tcm_out = bin()
        .args([
            "tcm",
            "--tractor",
            "--bus",
            "socketcand://127.0.0.1:1/vcan0",
            "--signal-map",
        ])
        .arg(&bad)
        .output()
        .unwrap();
    for out in [run_out, tcm_out] {
        assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
        let stderr = text(&out.stderr);
        assert!(
            stderr.contains("bad.toml:15:")
                && stderr.contains(
                    "inputs.engine_speed: message `HIL_ShaftSpeeds` has no signal `EngV`; did you mean `EngW`?"
                ),
            "{stderr}"
        );
    }
}
