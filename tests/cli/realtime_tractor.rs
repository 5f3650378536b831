//! `shiftbench run --realtime` with the tractor's cases against `shiftbench tcm --tractor
//! --free-running`: paced, jitter reported, a press read once (neither lost between the
//! TCU's ticks nor read twice), a faulty TCU still caught, a silent one not responding.

use super::*;

fn start_free_running_tractor_tcu(port: u16, variant: Option<&str>) -> Proc {
    let mut extra: Vec<&std::ffi::OsStr> = vec!["--tractor".as_ref(), "--free-running".as_ref()];
    if let Some(v) = variant {
        extra.push("--variant".as_ref());
        extra.push(v.as_ref());
    }
    start_tcm_with(port, &extra)
}

/// A 5 s tractor case: FWD at 0.5 s in range M, two presses up; 3rd at the end only if
/// each press is read exactly once.
pub(crate) fn two_upshifts(dir: &Path) -> PathBuf {
    let powertrain = case("vehicles/dct-tractor-powertrain.toml");
    let body = format!(
        r#"[case]
name = "tractor-rt-two-upshifts"
powertrain = "{}"
duration_s = 5.0

[initial]
engine_target_rpm = 2000
shuttle = "N"
range = "M"

[[timeline]]
at_s = 0.5
set = "shuttle"
value = "F"

[[timeline]]
at_s = 2.0
set = "shift"
value = "up"
every_s = 1.2
count = 2

[[check]]
name = "each press read once"
kind = "final_gear"
gear = 3

[[check]]
name = "next gear pre-selected before each handover"
kind = "preselect_before_handover"

[[check]]
name = "no stall"
kind = "signal"
signal = "engine_rpm"
min = 600
"#,
        powertrain.display()
    );
    write(dir, "two-upshifts.toml", &body)
}

fn run_tractor_in_real_time(port: u16, file: &Path, extra: &[&std::ffi::OsStr]) -> Output {
    let mut args: Vec<&std::ffi::OsStr> = vec![
        "--realtime".as_ref(),
        "--max-overruns".as_ref(),
        "5000".as_ref(),
    ];
    args.extend_from_slice(extra);
    run_over_bus_with(port, &[file.to_path_buf()], &args)
}

#[test]
fn a_tractor_case_runs_in_real_time_against_a_free_running_tcu() {
    let (_bus, port) = start_bus();
    let _tcu = start_free_running_tractor_tcu(port, None);
    let dir = scratch("rt-tractor");
    let junit = dir.join("report.xml");
    let file = two_upshifts(&dir);
    let out = run_tractor_in_real_time(port, &file, &["--junit".as_ref(), junit.as_os_str()]);
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{stdout}{}", text(&out.stderr));
    assert!(
        stdout.lines().any(|l| l.split_whitespace().take(3).eq([
            "PASS",
            "tractor-rt-two-upshifts",
            "3/3"
        ])),
        "{stdout}"
    );
    let line = stdout
        .lines()
        .find(|l| {
            l.starts_with(
                "  REAL TIME tractor-rt-two-upshifts: plant step 1.0 ms on the wall clock",
            )
        })
        .unwrap_or_else(|| panic!("no real-time line: {stdout}"));
    assert!(line.contains("in 5000 steps"), "{line}");
    let wall_ms = super::realtime::passed_wall_ms(&stdout);
    assert!(wall_ms >= 5000.0, "not paced: {wall_ms} ms");
    let xml = std::fs::read_to_string(&junit).unwrap();
    assert!(xml.contains("plant step 1.0 ms on the wall clock"), "{xml}");
}

#[test]
fn in_real_time_a_faulty_tractor_tcu_is_still_caught() {
    let (_bus, port) = start_bus();
    let _tcu = start_free_running_tractor_tcu(port, Some("no-preselect"));
    let dir = scratch("rt-tractor-variant");
    let file = two_upshifts(&dir);
    let out = run_tractor_in_real_time(port, &file, &["-v".as_ref()]);
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{stdout}");
    assert!(
        stdout.contains("FAIL     tractor-rt-two-upshifts"),
        "{stdout}"
    );
    assert!(
        stdout.contains("next gear pre-selected before each handover"),
        "{stdout}"
    );
}

#[test]
fn a_free_running_tractor_tcu_killed_mid_case_gives_not_responding_in_bounded_time() {
    let (_bus, port) = start_bus();
    let mut tcu = start_free_running_tractor_tcu(port, None);
    let dir = scratch("rt-tractor-killed");
    let file = two_upshifts(&dir);
    let started = std::time::Instant::now();
    let killer = std::thread::spawn(move || {
        std::thread::sleep(std::time::Duration::from_millis(1500));
        let _ = tcu.0.kill();
        let _ = tcu.0.wait();
    });
    let out = run_tractor_in_real_time(port, &file, &[]);
    killer.join().unwrap();
    assert_not_responding(&out, port);
    // Killed at 1.5 s of a 5 s case; the timeout is half a second.
    assert!(
        started.elapsed() < std::time::Duration::from_millis(4500),
        "the case did not stop when the TCU went silent"
    );
}
