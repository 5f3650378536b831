//! Integration tests of the `shiftbench` binary: exit codes, reports, traces, errors.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

mod compare;
mod junit;
mod partition;
mod powertrain;
mod realtime;
mod realtime_tractor;
mod replay;
mod replay_tractor;
mod report;
mod tractor_map;
mod uds;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_shiftbench"))
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The bundled cars' case directories: every one under `cases/` but the tractor's (whose TCU
/// speaks the tractor DBC, not a car's signal map).
fn car_case_dirs() -> Vec<PathBuf> {
    ["seed", "drive", "environment", "faults", "garage"]
        .iter()
        .map(|d| root().join("cases").join(d))
        .collect()
}

fn case(rel: &str) -> PathBuf {
    root().join("cases").join(rel)
}

fn run(args: &[&std::ffi::OsStr]) -> Output {
    bin().args(args).output().expect("binary runs")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// A fresh scratch directory under the system temp dir, removed with what is in it when
/// the test that made it ends.
struct Scratch(tempfile::TempDir);

impl std::ops::Deref for Scratch {
    type Target = Path;
    fn deref(&self) -> &Path {
        self.0.path()
    }
}

impl AsRef<Path> for Scratch {
    fn as_ref(&self) -> &Path {
        self.0.path()
    }
}

impl AsRef<std::ffi::OsStr> for Scratch {
    fn as_ref(&self) -> &std::ffi::OsStr {
        self.0.path().as_os_str()
    }
}

fn scratch(tag: &str) -> Scratch {
    let dir = tempfile::Builder::new()
        .prefix(&format!("shiftbench-cli-{tag}-"))
        .tempdir()
        .expect("scratch dir");
    Scratch(dir)
}

#[test]
fn a_passing_case_exits_0_with_a_summary() {
    let out = run(&["run".as_ref(), case("seed/power-off-3-4.toml").as_os_str()]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert!(
        stdout.contains("PASS")
            && stdout
                .lines()
                .any(|l| l.trim() == "1 passed, 0 failed, 0 errored"),
        "{stdout}"
    );
}

#[test]
fn a_failing_check_exits_1_and_names_the_effect() {
    let out = bin()
        .arg("run")
        .arg(case("seed/upshift-1-6-light.toml"))
        .args(["--tcm", "reference:late-release"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let stdout = text(&out.stdout);
    assert!(stdout.contains("tie-up"), "{stdout}");
}

fn write(dir: &Path, name: &str, body: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, body).unwrap();
    p
}

#[test]
fn a_tractor_case_runs_with_its_trace_junit_and_store_and_a_bad_one_exits_2() {
    let dir = scratch("tractor");
    let seed = case("tractor/seed-drive-1-8-1.toml");
    let (junit, traces, store) = (
        dir.0.path().join("j.xml"),
        dir.0.path().join("traces"),
        dir.0.path().join("store"),
    );
    let out = bin()
        .arg("run")
        .arg(&seed)
        .arg("--junit")
        .arg(&junit)
        .arg("--trace-dir")
        .arg(&traces)
        .arg("--results")
        .arg(&store)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}{}",
        text(&out.stdout),
        text(&out.stderr)
    );
    assert!(text(&out.stdout).contains("PASS     tractor-seed-drive-1-8-1"));
    let xml = std::fs::read_to_string(&junit).unwrap();
    assert!(xml.contains("tractor-seed-drive-1-8-1"), "{xml}");
    let csv = std::fs::read_to_string(traces.join("tractor-seed-drive-1-8-1.csv")).unwrap();
    assert!(csv.starts_with("time_s,shuttle,range_lever,"));
    assert_eq!(csv.lines().count(), 45_001);
    let record =
        std::fs::read_to_string(store.join("cases/tractor-seed-drive-1-8-1.json")).unwrap();
    assert!(record.contains("\"verdict\": \"pass\""), "{record}");
    assert!(store.join("traces/tractor-seed-drive-1-8-1.csv").is_file());
    let both = dir.0.path().join("both");
    let out = bin()
        .arg("run")
        .arg(case("tractor/engine-start.toml"))
        .arg("--trace-dir")
        .arg(&both)
        .args(["--trace-format", "both"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", text(&out.stderr));
    let mf4 = std::fs::read(both.join("tractor-engine-start.mf4")).unwrap();
    assert_eq!(&mf4[..3], b"MDF");
    assert!(both.join("tractor-engine-start.csv").is_file());
    // A faulty variant fails it (exit 1); a car's variant it lacks is an error (exit 1).
    let late = bin()
        .arg("run")
        .arg(&seed)
        .args(["--tcm", "reference:late-release"])
        .output()
        .unwrap();
    assert_eq!(late.status.code(), Some(1));
    assert!(text(&late.stdout).contains("FAIL     tractor-seed-drive-1-8-1"));
    let early = bin()
        .arg("run")
        .arg(&seed)
        .args(["--tcm", "reference:early-release"])
        .output()
        .unwrap();
    assert_eq!(early.status.code(), Some(1));
    assert!(text(&early.stdout).contains("has no variant `early-release`"));
    // A misspelled input is refused at its line and column, nothing run.
    let body = std::fs::read_to_string(&seed)
        .unwrap()
        .replace("set = \"shuttle\"", "set = \"shutle\"")
        .replace("../vehicles/", &format!("{}/", case("vehicles").display()));
    let bad = write(dir.0.path(), "bad-tractor.toml", &body);
    let out = bin().arg("run").arg(&bad).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = text(&out.stderr);
    let line = body.lines().position(|l| l.contains("shutle")).unwrap() + 1;
    assert!(
        stderr.contains(&format!("{}:{line}:7:", bad.display()))
            && stderr.contains("did you mean `shuttle`"),
        "{stderr}"
    );
}

#[test]
fn invalid_input_exits_2_with_file_line_column_and_runs_nothing() {
    let dir = scratch("invalid");
    let vehicle = case("vehicles/seed-6at.toml");
    let body = format!(
        "[case]\nname = \"bad\"\nvehicle = \"{}\"\nduration_s = 5.0\n\n[[check]]\nname = \"x\"\nkind = \"flare\"\nmax_rpmm = 10\n",
        vehicle.display()
    );
    let file = write(&dir, "bad.toml", &body);
    let out = bin().arg("run").arg(&file).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains(&format!("{}:9:1:", file.display())),
        "{stderr}"
    );
    assert!(stderr.contains("max_rpmm"), "{stderr}");
    assert!(!text(&out.stdout).contains("VERDICT"), "nothing may run");
    let out = bin().arg("check").arg(&file).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn a_bad_vehicle_file_exits_2_naming_it() {
    let dir = scratch("vehicle");
    let seed = std::fs::read_to_string(case("vehicles/seed-6at.toml")).unwrap();
    let v = write(
        &dir,
        "v.toml",
        &seed.replace("mass_kg = 2786.0", "mass_kg = \"heavy\""),
    );
    let c = write(
        &dir,
        "c.toml",
        "[case]\nname = \"c\"\nvehicle = \"v.toml\"\nduration_s = 1.0\n",
    );
    let out = bin().arg("run").arg(&c).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = text(&out.stderr);
    let line = seed.lines().position(|l| l.starts_with("mass_kg")).unwrap() + 1;
    assert!(
        stderr.contains(&format!("{}:{line}:", v.display())),
        "{stderr}"
    );
}

#[test]
fn vehicle_values_that_once_panicked_the_plant_are_located_errors() {
    // Both passed validation and panicked in the plant ("internal error (bench bug)").
    let dir = scratch("hostile-vehicle");
    let seed = std::fs::read_to_string(case("vehicles/seed-6at.toml")).unwrap();
    let v = write(
        &dir,
        "v.toml",
        &seed
            .replace("idle_max_nm = 60.0", "idle_max_nm = -1")
            .replace("master_cylinder_mm = 25.4", "master_cylinder_mm = 1e-300"),
    );
    let c = write(
        &dir,
        "c.toml",
        "[case]\nname = \"c\"\nvehicle = \"v.toml\"\nduration_s = 1.0\n",
    );
    for sub in ["check", "run"] {
        let out = bin().arg(sub).arg(&c).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{sub}");
        let stderr = text(&out.stderr);
        for (key, msg) in [
            (
                "idle_max_nm",
                "engine.idle_max_nm must be within 0..=2000, got -1.0",
            ),
            (
                "master_cylinder_mm",
                "brakes.master_cylinder_mm must be within 1..=1000, got 1e-300",
            ),
        ] {
            let line = seed.lines().position(|l| l.starts_with(key)).unwrap() + 1;
            assert!(
                stderr.contains(&format!("{}:{line}:", v.display())) && stderr.contains(msg),
                "{sub}: {stderr}"
            );
        }
    }
}

#[test]
fn a_step_longer_than_the_vehicle_is_stable_at_is_a_located_error() {
    // 20 of the 39 bundled cases diverged at step_ms = 10, which check accepted.
    let dir = scratch("long-step");
    let vehicle = case("vehicles/seed-6at.toml");
    let c = write(
        &dir,
        "c.toml",
        &format!(
            "[case]\nname = \"c\"\nvehicle = \"{}\"\nduration_s = 1.0\nstep_ms = 10\n",
            vehicle.display()
        ),
    );
    let out = bin().arg("check").arg(&c).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains(&format!(
            "{}:5:11: a plant step of 10 ms is too long",
            c.display()
        )) && stderr.contains("stable up to 5.1"),
        "{stderr}"
    );
    // A half shaft no step can integrate: refused at the default step, before it runs.
    let stiff = root().join("tests/fixtures/vehicles/unstable-axle.toml");
    let c = write(
        &dir,
        "stiff.toml",
        &format!(
            "[case]\nname = \"stiff\"\nvehicle = \"{}\"\nduration_s = 1.0\n",
            stiff.display()
        ),
    );
    let out = bin().arg("run").arg(&c).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains("a plant step of 1 ms is too long") && stderr.contains("nothing was run"),
        "{stderr}"
    );
}

#[cfg(unix)]
#[test]
fn an_interrupted_run_leaves_a_valid_partial_junit_and_no_temporary_files() {
    // SIGINT once left `.NAME.csv.tmp.PID.N` files in 21 of 22 trials and no JUnit.
    let dir = scratch("interrupt");
    let seed = std::fs::read_to_string(case("seed/upshift-1-6-light.toml")).unwrap();
    let vehicle = case("vehicles/seed-6at.toml");
    for i in 0..300 {
        let body = seed
            .replace(
                "name = \"upshift-1-6-light\"",
                &format!("name = \"copy-{i:03}\""),
            )
            .replace(
                "vehicle = \"../vehicles/seed-6at.toml\"",
                &format!("vehicle = \"{}\"", vehicle.display()),
            );
        write(&dir, &format!("copy-{i:03}.toml"), &body);
    }
    let (junit, traces) = (dir.join("out/junit.xml"), dir.join("traces"));
    let child = bin()
        .arg("run")
        .arg(&dir)
        .args(["-j", "2", "--junit"])
        .arg(&junit)
        .arg("--trace-dir")
        .arg(&traces)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Once the first case has written its trace (loading 300 files takes a moment).
    for _ in 0..2000 {
        let whole = |e: std::io::Result<std::fs::DirEntry>| {
            e.is_ok_and(|e| !e.file_name().to_string_lossy().starts_with('.'))
        };
        if std::fs::read_dir(&traces).is_ok_and(|mut d| d.any(whole)) {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    let killed = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let out = child.wait_with_output().unwrap();
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{stderr}");
    assert!(stderr.contains("interrupted (signal 2)"), "{stderr}");
    let xml = std::fs::read_to_string(&junit).unwrap();
    let cases = xml.matches("<testcase").count();
    let interrupted = xml
        .matches("message=\"interrupted: not run (the run was stopped)\"")
        .count();
    assert_eq!(cases, 300, "every case is in the report");
    assert!(
        interrupted > 0 && interrupted < 300,
        "{interrupted} interrupted"
    );
    let leftovers: Vec<String> = [dir.join("out"), traces.clone()]
        .iter()
        .flat_map(|d| std::fs::read_dir(d).unwrap())
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".tmp.") || n.contains(".probe."))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    // Every trace written is whole: one per case that ran.
    let written = std::fs::read_dir(&traces).unwrap().count();
    assert_eq!(written, 300 - interrupted);
}

#[test]
fn an_unwritable_junit_is_found_before_the_first_case_runs() {
    let dir = scratch("unwritable");
    let blocker = write(&dir, "file", "");
    let out = bin()
        .arg("run")
        .arg(case("seed/upshift-1-6-light.toml"))
        .arg("--junit")
        .arg(blocker.join("junit.xml"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains("cannot write JUnit report") && stderr.contains("nothing was run"),
        "{stderr}"
    );
    assert!(!text(&out.stdout).contains("passed"), "nothing may run");
}

#[test]
fn check_validates_the_bundled_cases() {
    let out = bin()
        .arg("check")
        .arg(root().join("cases"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(text(&out.stdout).contains("cases valid"));
}

#[test]
fn junit_and_traces_are_written_completely() {
    let dir = scratch("reports");
    let junit = dir.join("out/junit.xml");
    let traces = dir.join("traces");
    let out = bin()
        .arg("run")
        .arg(case("seed/power-off-3-4.toml"))
        .arg(case("garage/n-to-d.toml"))
        .arg("--junit")
        .arg(&junit)
        .arg("--trace-dir")
        .arg(&traces)
        .args(["-j", "2"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", text(&out.stderr));
    let xml = std::fs::read_to_string(&junit).unwrap();
    assert!(
        xml.contains("<testsuite")
            && xml.contains("name=\"power-off-3-4\"")
            && xml.contains("name=\"garage-n-to-d\""),
        "{xml}"
    );
    let csv = std::fs::read_to_string(traces.join("power-off-3-4.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    for col in [
        "time_s",
        "throttle_pct",
        "brake_on",
        "prndl",
        "gear_cmd",
        "tiss_rpm",
        "toss_rpm",
        "engine_rpm",
        "vehicle_speed_kph",
        "accel_mps2",
        "output_torque_nm",
        "tcm_phase",
        "ud_current_ma",
        "ud_pressure_kpa",
        "ud_slip_rpm",
        "tcc_slip_rpm",
    ] {
        assert!(header.split(',').any(|h| h == col), "missing column {col}");
    }
    assert_eq!(
        csv.lines().count(),
        12_001,
        "header + one row per 1 ms step of 12 s"
    );
    let leftovers: Vec<_> = std::fs::read_dir(&traces)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
}

#[test]
fn an_unknown_tcm_exits_2() {
    let out = bin()
        .arg("run")
        .arg(case("seed/power-off-3-4.toml"))
        .args(["--tcm", "reference:sloppy"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("late-release"));
}

#[test]
fn every_subcommand_has_help() {
    for sub in [&["--help"][..], &["run", "--help"], &["check", "--help"]] {
        let out = bin().args(sub).output().unwrap();
        assert!(out.status.success(), "{sub:?}");
        assert!(text(&out.stdout).contains("Usage"), "{sub:?}");
    }
    let out = bin().args(["run", "--help"]).output().unwrap();
    for flag in ["--tcm", "--junit", "--trace-dir", "--jobs"] {
        assert!(text(&out.stdout).contains(flag), "run --help lacks {flag}");
    }
}

#[test]
fn parallel_and_serial_runs_agree() {
    let one = bin()
        .arg("run")
        .arg(root().join("cases/garage"))
        .args(["-j", "1"])
        .output()
        .unwrap();
    let two = bin()
        .arg("run")
        .arg(root().join("cases/garage"))
        .args(["-j", "2"])
        .output()
        .unwrap();
    let strip = |o: &Output| -> Vec<String> {
        text(&o.stdout)
            .lines()
            .map(|l| l.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
            .collect()
    };
    assert_eq!(strip(&one), strip(&two));
    assert!(one.status.success());
}

/// A child process killed when dropped.
struct Proc(std::process::Child);

impl Drop for Proc {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// `shiftbench bus` on an ephemeral loopback port; returns the process and the port.
fn start_bus() -> (Proc, u16) {
    bus_from(bin().args(["bus", "--listen", "127.0.0.1:0"]))
}

/// The bus `command` starts (`shiftbench bus` on an ephemeral loopback port, maybe wrapped).
fn bus_from(command: &mut Command) -> (Proc, u16) {
    let mut child = command
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("bus starts");
    let mut line = String::new();
    std::io::BufRead::read_line(
        &mut std::io::BufReader::new(child.stderr.take().unwrap()),
        &mut line,
    )
    .unwrap();
    let port = line
        .trim()
        .rsplit(':')
        .next()
        .and_then(|p| p.parse().ok())
        .unwrap_or_else(|| panic!("bus said {line:?}"));
    (Proc(child), port)
}

#[cfg(unix)]
#[test]
fn the_bus_out_of_file_descriptors_refuses_and_goes_on() {
    // 100 idle connections under a 32-descriptor limit once made the server exit.
    let mut sh = Command::new("sh");
    sh.arg("-c").arg(format!(
        "ulimit -n 32 && exec {} bus --listen 127.0.0.1:0",
        env!("CARGO_BIN_EXE_shiftbench")
    ));
    let (mut bus, port) = bus_from(&mut sh);
    let idle: Vec<std::net::TcpStream> = (0..100)
        .filter_map(|_| std::net::TcpStream::connect(("127.0.0.1", port)).ok())
        .collect();
    std::thread::sleep(std::time::Duration::from_millis(300));
    assert!(
        bus.0.try_wait().unwrap().is_none(),
        "the bus exited with {} connections",
        idle.len()
    );
    drop(idle);
    std::thread::sleep(std::time::Duration::from_millis(300));
    let mut s = std::net::TcpStream::connect(("127.0.0.1", port)).unwrap();
    s.set_read_timeout(Some(std::time::Duration::from_secs(5)))
        .unwrap();
    let mut hi = [0u8; 6];
    std::io::Read::read_exact(&mut s, &mut hi).unwrap();
    assert_eq!(&hi, b"< hi >");
}

/// `shiftbench tcm` behind the bus on `port`; `variant` empty for the reference TCM. The
/// TCM uses its built-in signal map (the bench's own).
fn start_tcm(port: u16, variant: &str) -> Proc {
    if variant.is_empty() {
        start_tcm_with(port, &[])
    } else {
        start_tcm_with(port, &["--variant".as_ref(), variant.as_ref()])
    }
}

/// `shiftbench tcm` behind the bus on `port` with `extra` arguments.
fn start_tcm_with(port: u16, extra: &[&std::ffi::OsStr]) -> Proc {
    let child = bin()
        .args([
            "tcm",
            "--bus",
            &format!("socketcand://127.0.0.1:{port}/vcan0"),
        ])
        .args(extra)
        .spawn()
        .expect("tcm starts");
    std::thread::sleep(std::time::Duration::from_millis(300));
    Proc(child)
}

/// Asserts `out` (a run over a bus) passed and gave the verdicts `shiftbench run` gives the
/// same `cases` in process; returns them.
fn assert_in_process_verdicts(out: &Output, cases: &[PathBuf]) -> Vec<String> {
    let in_process = bin().arg("run").args(cases).output().unwrap();
    assert!(
        out.status.success(),
        "{}{}",
        text(&out.stdout),
        text(&out.stderr)
    );
    let got = verdicts(out);
    assert_eq!(got, verdicts(&in_process));
    got
}

fn verdicts(out: &Output) -> Vec<String> {
    text(&out.stdout)
        .lines()
        .filter(|l| l.starts_with("PASS") || l.starts_with("FAIL") || l.starts_with("ERROR"))
        .map(|l| l.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .collect()
}

fn run_over_bus(port: u16, cases: &[PathBuf]) -> Output {
    run_over_bus_with(port, cases, &[])
}

/// `shiftbench run` over the bus on `port` with the built-in signal map, from a directory
/// outside the repository (the defaults need none of its files).
fn run_over_bus_with(port: u16, cases: &[PathBuf], extra: &[&std::ffi::OsStr]) -> Output {
    bin()
        .current_dir(std::env::temp_dir())
        .arg("run")
        .args(extra)
        .args(cases)
        .args(["--tcm", &format!("bus:socketcand://127.0.0.1:{port}/vcan0")])
        .output()
        .unwrap()
}

#[test]
fn a_faulty_tractor_tcu_on_the_bus_is_caught_and_a_silent_one_is_not_responding() {
    let (_bus, port) = start_bus();
    let seed = root().join("cases/tractor/seed-drive-1-8-1.toml");
    let tcu = start_tcm_with(
        port,
        &[
            "--tractor".as_ref(),
            "--variant".as_ref(),
            "late-release".as_ref(),
        ],
    );
    let out = run_over_bus(port, std::slice::from_ref(&seed));
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert!(
        stdout.contains("FAIL tractor-seed-drive-1-8-1 :: no stall"),
        "{stdout}"
    );
    drop(tcu);
    std::thread::sleep(std::time::Duration::from_millis(200));
    let out = run_over_bus(port, std::slice::from_ref(&seed));
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stdout).contains("not responding"),
        "{}",
        text(&out.stdout)
    );
}

#[test]
fn the_whole_suite_over_the_bus_gives_the_in_process_verdicts() {
    let (_bus, port) = start_bus();
    // The car's TCM and the tractor's TCU share the bus: each answers its own DBC's frames.
    let _tcm = start_tcm(port, "");
    let _tcu = start_tcm_with(port, &["--tractor".as_ref()]);
    let cases = [root().join("cases")];
    let over_bus = run_over_bus(port, &cases);
    // Every bundled case (matrix points included) ran, the tractor's too.
    assert_eq!(assert_in_process_verdicts(&over_bus, &cases).len(), 49);
}

#[test]
fn a_faulty_tcm_process_fails_the_checks_it_should() {
    let (_bus, port) = start_bus();
    let _tcm = start_tcm(port, "late-release");
    let out = run_over_bus(port, &[case("seed/upshift-1-6-light.toml")]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stdout).contains("tie-up"),
        "{}",
        text(&out.stdout)
    );
}

/// Asserts the run failed with "TCM not responding" on the test bus; returns its stdout.
fn assert_not_responding(out: &Output, port: u16) -> String {
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{stdout}");
    assert!(
        stdout.contains(&format!(
            "TCM not responding on socketcand://127.0.0.1:{port}/vcan0"
        )),
        "{stdout}"
    );
    stdout
}

#[test]
fn a_tcm_killed_mid_case_gives_not_responding_in_bounded_time() {
    let (_bus, port) = start_bus();
    let mut tcm = start_tcm(port, "");
    let started = std::time::Instant::now();
    let killer = std::thread::spawn(move || {
        // Well inside the 45 s maneuver (about 0.5 s wall at best over the bus); if the
        // machine is slow the kill only lands earlier, and both cases still error.
        std::thread::sleep(std::time::Duration::from_millis(150));
        let _ = tcm.0.kill();
        let _ = tcm.0.wait();
    });
    let out = run_over_bus(
        port,
        &[
            case("seed/upshift-1-6-light.toml"),
            case("garage/n-to-d.toml"),
        ],
    );
    killer.join().unwrap();
    let stdout = assert_not_responding(&out, port);
    assert!(
        stdout.contains("2 errored"),
        "both cases end in an error, the suite goes on: {stdout}"
    );
    assert!(
        started.elapsed() < std::time::Duration::from_secs(20),
        "bounded time"
    );
}

#[test]
fn perf_bus_reports_lockstep_and_throughput_figures() {
    // The built-in signal map: no file of the repository is needed for the bus.
    let out = run(&[
        "perf".as_ref(),
        "bus".as_ref(),
        "--repeat".as_ref(),
        "1".as_ref(),
        "--case".as_ref(),
        case("garage/n-to-d.toml").as_os_str(),
    ]);
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{stdout}{}", text(&out.stderr));
    assert!(
        stdout.contains("lockstep over the userspace bus"),
        "{stdout}"
    );
    assert!(
        stdout.contains("100000 frames from 1 sender to 3 listeners"),
        "{stdout}"
    );
}

#[test]
fn bench_is_the_old_name_of_perf_and_says_so() {
    let missing = scratch("legacy-bench").join("missing.csv");
    let out = run(&[
        "bench".as_ref(),
        "--replay".as_ref(),
        missing.as_os_str(),
        "--vehicle".as_ref(),
        case("vehicles/seed-6at.toml").as_os_str(),
    ]);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("`shiftbench bench` is now `shiftbench perf`"),
        "{stderr}"
    );
    assert!(
        stderr.contains("missing.csv"),
        "the replay figure was asked for: {stderr}"
    );
}

#[test]
fn a_case_over_the_bus_leaves_a_repeatable_candump_log_next_to_its_trace() {
    let (_bus, port) = start_bus();
    let _tcm = start_tcm(port, "");
    let dirs = [scratch("canlog-a"), scratch("canlog-b")];
    let mut logs = Vec::new();
    for dir in &dirs {
        let out = run_over_bus_with(
            port,
            &[case("garage/n-to-d.toml")],
            &["--trace-dir".as_ref(), dir.as_os_str()],
        );
        assert!(out.status.success(), "{}", text(&out.stdout));
        assert!(dir.join("garage-n-to-d.csv").exists());
        logs.push(std::fs::read_to_string(dir.join("garage-n-to-d.candump.log")).unwrap());
    }
    // Stamped with simulated time, and the TCM's counters restart with its reset: the log
    // repeats line for line.
    let first_difference = logs[0]
        .lines()
        .zip(logs[1].lines())
        .position(|(a, b)| a != b);
    assert_eq!(first_difference, None, "the two logs differ");
    assert_eq!(logs[0].len(), logs[1].len());
    let lines: Vec<_> = logs[0]
        .lines()
        .map(|l| can_protocol::candump::parse_line(l).unwrap_or_else(|e| panic!("{e}")))
        .collect();
    // 4 s at a 10 ms task: a reset and 400 SYNCs, each answered.
    assert!(lines.len() > 400 * 3, "{} lines", lines.len());
    assert_eq!(lines[0].0, 0.0);
    assert!(lines.iter().all(|(_, iface, _)| iface == "vcan0"));
    let last = lines.last().unwrap().0;
    assert!((3.98..4.0).contains(&last), "last frame at {last} s");
    assert!(lines.windows(2).all(|w| w[0].0 <= w[1].0), "in time order");
    // Each message at its DBC cycle time: ECM_Engine (0xC8) 10 ms, Bench_Inputs (0x1F0)
    // 20 ms, TCM_Status (0x190) 10 ms (after the power-up outputs the reset asks for, at 0 s
    // with the first task's), TCM_Identity (0x7D0) 1000 ms with its pages in turn.
    let gaps = |id: u32| -> Vec<f64> {
        let times: Vec<f64> = lines
            .iter()
            .filter(|(_, _, f)| f.id() == id)
            .map(|(t, _, _)| *t)
            .collect();
        let skip = usize::from(id == 0x190);
        times.windows(2).skip(skip).map(|w| w[1] - w[0]).collect()
    };
    for (id, cycle_s) in [(0xC8, 0.01), (0x1F0, 0.02), (0x190, 0.01), (0x7D0, 1.0)] {
        let g = gaps(id);
        assert!(
            !g.is_empty() && g.iter().all(|d| (d - cycle_s).abs() < 1e-9),
            "{id:#x} every {cycle_s} s: {g:?}"
        );
    }
    let pages: Vec<u8> = lines
        .iter()
        .filter(|(_, _, f)| f.id() == 0x7D0)
        .map(|(_, _, f)| f.data()[0])
        .collect();
    assert_eq!(pages, [0, 1, 2, 0]);
    // An in-process run has no bus, so no log.
    let plain = scratch("canlog-none");
    let out = run(&[
        "run".as_ref(),
        case("garage/n-to-d.toml").as_os_str(),
        "--trace-dir".as_ref(),
        plain.as_os_str(),
    ]);
    assert!(out.status.success());
    assert!(!plain.join("garage-n-to-d.candump.log").exists());
}

/// The column `name` of a trace CSV as (time, value) pairs.
fn trace_column(path: &Path, name: &str) -> Vec<(f64, f64)> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<_> = lines.next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == name).unwrap();
    lines
        .map(|l| {
            let f: Vec<_> = l.split(',').collect();
            (f[0].parse().unwrap(), f[col].parse().unwrap())
        })
        .collect()
}

/// (time, new value) at every change of a column.
fn changes(col: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = Vec::new();
    for &(t, v) in col {
        if out.last().is_none_or(|&(_, last)| last != v) {
            out.push((t, v));
        }
    }
    out
}

#[test]
fn over_the_bus_the_trace_matches_in_process_within_one_tcm_task() {
    // The TCM over the bus sees its inputs quantised by the DBC's scaling, so a decision
    // may fall one 10 ms task earlier or later; nothing more may differ.
    let (_bus, port) = start_bus();
    let _tcm = start_tcm(port, "");
    let (bus_dir, local_dir) = (scratch("tol-bus"), scratch("tol-local"));
    let maneuver = case("seed/upshift-1-6-light.toml");
    let out = run_over_bus_with(
        port,
        std::slice::from_ref(&maneuver),
        &["--trace-dir".as_ref(), bus_dir.as_os_str()],
    );
    assert!(out.status.success(), "{}", text(&out.stdout));
    let out = run(&[
        "run".as_ref(),
        maneuver.as_os_str(),
        "--trace-dir".as_ref(),
        local_dir.as_os_str(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stdout));
    let file = "upshift-1-6-light.csv";
    for name in ["gear_cmd", "gear"] {
        let a = changes(&trace_column(&bus_dir.join(file), name));
        let b = changes(&trace_column(&local_dir.join(file), name));
        assert_eq!(
            a.iter().map(|c| c.1).collect::<Vec<_>>(),
            b.iter().map(|c| c.1).collect::<Vec<_>>(),
            "{name}: same sequence"
        );
        assert_eq!(a.len(), 6, "{name}: 1 to 6");
        for (x, y) in a.iter().zip(&b) {
            assert!(
                (x.0 - y.0).abs() <= 0.0105,
                "{name} -> {}: {} s over the bus, {} s in process",
                x.1,
                x.0,
                y.0
            );
        }
    }
    let a = trace_column(&bus_dir.join(file), "vehicle_speed_kph");
    let b = trace_column(&local_dir.join(file), "vehicle_speed_kph");
    assert_eq!(a.len(), b.len());
    let worst = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (x.1 - y.1).abs())
        .fold(0.0, f64::max);
    assert!(worst < 0.1, "vehicle speed differs by up to {worst} km/h");
    // The TCM's torque intervention reaches the plant's ECM over the bus (TCM_Status): the
    // same requests, at the signal's resolution and a task apart at most.
    let peak = |dir: &std::path::Path| {
        trace_column(&dir.join(file), "torque_reduction_nm")
            .iter()
            .map(|p| p.1)
            .fold(0.0, f64::max)
    };
    let (over_bus, local) = (peak(&bus_dir), peak(&local_dir));
    assert!(
        local > 20.0,
        "in process the TCM asks for up to {local} N m"
    );
    assert!(
        (over_bus - local).abs() < 0.05 * local,
        "peak reduction {over_bus} N m over the bus, {local} in process"
    );
}

#[test]
fn a_socketcan_tcm_that_cannot_be_reached_errors_with_the_reason() {
    let out = run(&[
        "run".as_ref(),
        case("seed/power-off-3-4.toml").as_os_str(),
        "--tcm".as_ref(),
        "bus:socketcan:shiftbench-none".as_ref(),
        "--signal-map".as_ref(),
        root()
            .join("harness/data/can/bench-signals.toml")
            .as_os_str(),
    ]);
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{stdout}");
    // Without kernel CAN the kernel says so; with it, the interface does not exist.
    #[cfg(target_os = "linux")]
    let reason = if harness::transport::socketcan::kernel_can_probe().is_err() {
        "kernel has no CAN (EAFNOSUPPORT)"
    } else {
        "no such CAN interface (ENODEV)"
    };
    #[cfg(not(target_os = "linux"))]
    let reason = "SocketCAN exists only on Linux";
    assert!(
        stdout.contains(&format!(
            "cannot reach the TCM: socketcan:shiftbench-none: {reason}"
        )),
        "{stdout}"
    );
    let out = run(&[
        "run".as_ref(),
        case("seed/power-off-3-4.toml").as_os_str(),
        "--tcm".as_ref(),
        "bus:socketcan:".as_ref(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("socketcan:IFACE"));
}

#[test]
fn the_dtcs_a_fault_case_set_are_in_the_summary_and_the_junit_report() {
    let dir = scratch("dtcs");
    let junit = dir.join("j.xml");
    let out = bin()
        .arg("run")
        .arg(case("faults/tiss-open-cruising.toml"))
        .arg("--junit")
        .arg(&junit)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert!(
        stdout.contains("  DTC tiss-open-cruising: P0715 at 3.")
            && stdout.contains("; limp home from 3."),
        "{stdout}"
    );
    let xml = std::fs::read_to_string(&junit).unwrap();
    assert!(xml.contains("DTCs: P0715 at 3."), "{xml}");
    // A case without faults reports none.
    let out = bin()
        .arg("run")
        .arg(case("drive/cruise-lockup.toml"))
        .output()
        .unwrap();
    assert!(!text(&out.stdout).contains("DTC "), "{}", text(&out.stdout));
}

/// Runs the bundled case `rel` over a bus against the reference TCM with the bench's signal
/// map edited by `edit` (in a scratch directory named by `tag`, next to a copy of the DBC);
/// expects an error verdict whose message starts with `error_start`.
fn expect_bus_map_error(tag: &str, rel: &str, edit: impl Fn(String) -> String, error_start: &str) {
    let (_bus, port) = start_bus();
    let _tcm = start_tcm(port, "");
    let dir = scratch(tag);
    let map = std::fs::read_to_string(root().join("harness/data/can/bench-signals.toml")).unwrap();
    std::fs::write(dir.join("map.toml"), edit(map)).unwrap();
    std::fs::copy(
        root().join("harness/data/can/bench.dbc"),
        dir.join("bench.dbc"),
    )
    .unwrap();
    let out = bin()
        .arg("run")
        .arg(case(rel))
        .args(["--tcm", &format!("bus:socketcand://127.0.0.1:{port}/vcan0")])
        .arg("--signal-map")
        .arg(dir.join("map.toml"))
        .output()
        .unwrap();
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{stdout}{}", text(&out.stderr));
    assert!(stdout.contains(error_start), "{stdout}");
}

#[test]
fn a_bus_map_without_dtcs_cannot_judge_a_fault_case() {
    // The bench's map without the TCM's DTC and limp-home signals and without a limp-home
    // identifier for UDS (as a real TCM's map may be): a case judging them is an error, never
    // a pass on zeros.
    expect_bus_map_error(
        "nodtc",
        "faults/tiss-open-cruising.toml",
        |map| {
            map.lines()
                .filter(|l| {
                    !["dtc_bits", "limp_home", "dtcs ="]
                        .iter()
                        .any(|k| l.starts_with(k))
                })
                .map(|l| format!("{l}\n"))
                .collect()
        },
        "ERROR tiss-open-cruising: the case judges the TCM's DTCs",
    );
}

#[test]
fn a_bench_expecting_another_e2e_data_id_than_the_tcm_uses_stops_the_case_on_the_crc() {
    // The TCM protects TCM_Status with the convention's data ID (0x90, the low byte of
    // 0x190); a bench told 0x91 must refuse the frames, not decode them.
    expect_bus_map_error(
        "e2eid",
        "garage/n-to-d.toml",
        |map| format!("{map}\n[e2e]\nTCM_Status = {{ profile = \"crc8\", data_id = 0x91 }}\n"),
        "ERROR garage-n-to-d: cannot reach the TCM: TCM_Status from the TCM: CRC",
    );
}

#[test]
fn a_bus_map_whose_tft_curve_stops_short_of_the_rails_cannot_carry_a_tft_fault() {
    expect_bus_map_error(
        "tftcurve",
        "faults/tft-short-to-ground.toml",
        |map| {
            map.replace("temp_c = [-50, -40,", "temp_c = [-40,")
                .replace("counts = [4095, 4000,", "counts = [4000,")
        },
        "ERROR tft-short-to-ground: the case puts a fault on the TFT pin",
    );
}

#[test]
fn completions_are_printed_for_each_shell() {
    for shell in ["bash", "zsh", "fish", "powershell", "elvish"] {
        let out = run(&["completions".as_ref(), shell.as_ref()]);
        let script = text(&out.stdout);
        assert!(out.status.success(), "{shell}: {}", text(&out.stderr));
        for word in ["shiftbench", "diagnose", "perf", "completions"] {
            assert!(script.contains(word), "{shell} completion lacks {word}");
        }
    }
    let out = run(&["completions".as_ref(), "tcsh".as_ref()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("possible values"),
        "{}",
        text(&out.stderr)
    );
}

#[test]
fn help_lists_every_choice_from_its_one_source() {
    let out = run(&["tcm".as_ref(), "--help".as_ref()]);
    let help = text(&out.stdout);
    for v in tcm::Variant::NAMES {
        assert!(help.contains(v), "tcm --help lacks {v}: {help}");
    }
    let out = run(&["run".as_ref(), "--help".as_ref()]);
    let help = text(&out.stdout);
    for v in tcm::Variant::NAMES {
        assert!(
            help.contains(&format!("reference:{v}")),
            "run --help lacks {v}: {help}"
        );
    }
    let out = run(&["replay".as_ref(), "--help".as_ref()]);
    let help = text(&out.stdout);
    for v in ["speed", "torque", "auto", "tcm", "recorded"] {
        assert!(help.contains(v), "replay --help lacks {v}: {help}");
    }
}

#[test]
fn a_case_that_fails_every_retry_says_so_and_a_passing_one_runs_once() {
    let out = bin()
        .arg("run")
        .arg(case("seed/upshift-1-6-light.toml"))
        .arg(case("garage/n-to-d.toml"))
        .args(["--tcm", "reference:late-release", "--retries", "2"])
        .output()
        .unwrap();
    let stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{stdout}");
    assert!(
        stdout.contains("RETRIED upshift-1-6-light: did not pass in 3 attempts; attempt 1: fail: "),
        "{stdout}"
    );
    assert!(
        !stdout.contains("RETRIED garage-n-to-d"),
        "a passing case is not rerun: {stdout}"
    );
    assert!(!stdout.contains("flaky"), "{stdout}");
}

#[test]
fn can_export_writes_the_built_in_map_and_dbc_which_load_as_the_built_in_map() {
    let dir = scratch("canexport");
    let out = dir.join("can");
    let export = |force: bool| {
        let mut cmd = bin();
        cmd.args(["can", "export"]).arg(&out);
        if force {
            cmd.arg("--force");
        }
        cmd.output().unwrap()
    };
    let first = export(false);
    assert!(first.status.success(), "{}", text(&first.stderr));
    let map = harness::can_bench::signal_map::SignalMap::load(&out.join("bench-signals.toml"))
        .expect("the exported map loads with its DBC");
    let built_in = harness::can_bench::defaults::signal_map();
    assert_eq!(map.inputs, built_in.inputs);
    assert_eq!(map.outputs, built_in.outputs);
    assert_eq!(map.db.messages, built_in.db.messages);
    let again = export(false);
    assert_eq!(
        again.status.code(),
        Some(2),
        "nothing is overwritten unasked"
    );
    assert!(text(&again.stderr).contains("exists; give --force"));
    assert!(export(true).status.success());
}
