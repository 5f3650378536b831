//! `shiftbench replay`: a bench trace is a recording; replayed through the vehicle that made
//! it the model fits, through a wrong vehicle it does not, and bad data is refused with the
//! file, line and column.

use super::*;

/// Runs a case and returns the path of its trace (a valid recording).
fn recording(tag: &str, case_rel: &str) -> (Scratch, PathBuf) {
    let dir = scratch(tag);
    let out = bin()
        .arg("run")
        .arg(case(case_rel))
        .arg("--trace-dir")
        .arg(&dir)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", text(&out.stdout));
    let name = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .find(|p| p.extension().is_some_and(|x| x == "csv"))
        .expect("a trace");
    (dir, name)
}

fn replay(vehicle: &Path, data: &Path, extra: &[&std::ffi::OsStr]) -> Output {
    bin()
        .arg("replay")
        .arg("--vehicle")
        .arg(vehicle)
        .arg("--data")
        .arg(data)
        .args(extra)
        .output()
        .unwrap()
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn fit(report: &serde_json::Value, signal: &str) -> f64 {
    report["signals"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["name"] == signal)
        .and_then(|s| s["overall"]["fit_pct"].as_f64())
        .unwrap_or_else(|| panic!("no fit for {signal}: {report}"))
}

#[test]
fn a_trace_replayed_through_its_own_vehicle_fits_and_leaves_report_and_plots() {
    let (dir, data) = recording("replay-own", "seed/power-off-3-4.toml");
    let vehicle = case("vehicles/seed-6at.toml");
    let json_path = dir.join("replay.json");
    let out_dir = dir.join("report");
    let out = replay(
        &vehicle,
        &data,
        &[
            "--currents".as_ref(),
            "tcm".as_ref(),
            "--json".as_ref(),
            json_path.as_os_str(),
            "--out".as_ref(),
            out_dir.as_os_str(),
        ],
    );
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{stdout}{}", text(&out.stderr));
    assert!(stdout.contains("currents from reference tcm"), "{stdout}");
    let r = json(&json_path);
    for s in ["tiss_rpm", "toss_rpm", "vehicle_speed_kph"] {
        assert!(fit(&r, s) > 98.0, "{s}: {r}");
    }
    assert_eq!(r["current_source"], "reference_tcm");
    assert!(
        r["signals"][0]["regimes"]["upshift"]["samples"]
            .as_u64()
            .unwrap()
            > 0
    );
    assert_eq!(
        r["signals"][0]["worst_windows"].as_array().unwrap().len(),
        3
    );
    for f in [
        "report.txt",
        "replay.json",
        "tiss_rpm.svg",
        "toss_rpm.svg",
        "vehicle_speed_kph.svg",
    ] {
        assert!(out_dir.join(f).exists(), "{f}");
    }
}

#[test]
fn a_heavier_model_than_the_car_fits_worse() {
    let (dir, data) = recording("replay-heavy", "seed/power-off-3-4.toml");
    let seed = std::fs::read_to_string(case("vehicles/seed-6at.toml")).unwrap();
    let heavy = seed.replace("mass_kg = 2786.0", "mass_kg = 3600.0");
    assert_ne!(heavy, seed, "the seed vehicle states mass_kg = 2786.0");
    let heavy_path = dir.join("heavy.toml");
    std::fs::write(&heavy_path, heavy).unwrap();
    let (own, wrong) = (dir.join("own.json"), dir.join("wrong.json"));
    for (vehicle, j) in [(case("vehicles/seed-6at.toml"), &own), (heavy_path, &wrong)] {
        let out = replay(&vehicle, &data, &["--json".as_ref(), j.as_os_str()]);
        assert!(out.status.success(), "{}", text(&out.stderr));
    }
    let (own, wrong) = (json(&own), json(&wrong));
    let (a, b) = (
        fit(&own, "vehicle_speed_kph"),
        fit(&wrong, "vehicle_speed_kph"),
    );
    assert!(
        b < a - 1.0,
        "vehicle speed fit {a:.2} % with the car's mass, {b:.2} % with 3600 kg"
    );
}

#[test]
fn bad_recordings_are_refused_with_file_line_and_column() {
    let dir = scratch("replay-bad");
    let data = dir.join("bad.csv");
    std::fs::write(
        &data,
        "time_s,throttle_pct,gear_cmd,brake_on,engine_torque_nm,engine_rpm,brake_torque_nm,tiss_rpm,toss_rpm\n0,1,1,0,0,800,0,0,0\n",
    )
    .unwrap();
    let out = replay(&case("vehicles/seed-6at.toml"), &data, &[]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains(&format!(
            "{}:1:1: missing required column `vehicle_speed_kph`",
            data.display()
        )),
        "{stderr}"
    );
    assert!(text(&out.stdout).is_empty(), "nothing ran");
    let out = replay(
        &case("vehicles/seed-6at.toml"),
        &data,
        &["--engine".as_ref(), "diesel".as_ref()],
    );
    assert_eq!(out.status.code(), Some(2));
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains("'diesel'")
            && stderr.contains("--engine")
            && stderr.contains("[possible values: speed, torque]"),
        "{stderr}"
    );
}

#[test]
fn recordings_too_short_for_their_use_are_located_errors() {
    // One row: once an error with no place; a few rows: once a diagnosis of nothing, exit 0.
    let dir = scratch("replay-short");
    let sample = std::fs::read_to_string(case("recordings/route-unknown-effect.csv")).unwrap();
    let rows = |n: usize| sample.lines().take(n + 1).collect::<Vec<_>>().join("\n") + "\n";
    let (one, few) = (dir.join("one.csv"), dir.join("few.csv"));
    std::fs::write(&one, rows(1)).unwrap();
    std::fs::write(&few, rows(500)).unwrap();
    let out = replay(&case("vehicles/seed-6at.toml"), &one, &[]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains(&format!(
            "{}:3:1: expected at least two rows of samples, got 1",
            one.display()
        )),
        "{stderr}"
    );
    for sub in ["diagnose", "fit"] {
        let mut c = bin();
        c.arg(sub)
            .arg("--vehicle")
            .arg(case("vehicles/seed-6at.toml"))
            .arg("--data")
            .arg(&few);
        if sub == "fit" {
            c.args(["--param", "body.mass_kg"]);
        }
        let out = c.output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{sub}");
        let stderr = text(&out.stderr);
        assert!(
            stderr.contains(&format!("{}: the recording is", few.display()))
                && stderr.contains("an estimate needs 4 windows of 8 s"),
            "{sub}: {stderr}"
        );
    }
}

/// `shiftbench SUB --vehicle <seed> --data <the sample recording>`, to be completed.
fn on_the_sample(sub: &str) -> std::process::Command {
    let mut c = bin();
    c.arg(sub)
        .arg("--vehicle")
        .arg(case("vehicles/seed-6at.toml"))
        .arg("--data")
        .arg(case("recordings/route-unknown-effect.csv"));
    c
}

#[test]
fn fit_estimates_a_parameter_and_writes_its_report() {
    let dir = scratch("fit");
    let json_path = dir.join("fit.json");
    let out = on_the_sample("fit")
        .args(["--param", "body.mass_kg=1500:5000"])
        .arg("--json")
        .arg(&json_path)
        .arg("--out")
        .arg(dir.join("out"))
        .output()
        .unwrap();
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{stdout}{}", text(&out.stderr));
    assert!(stdout.contains("body.mass_kg"), "{stdout}");
    let r = json(&json_path);
    let p = &r["parameters"][0];
    assert_eq!(p["name"], "body.mass_kg");
    assert_eq!(p["initial"], 2786.0);
    assert!(p["fitted"].as_f64().unwrap() > 3000.0, "{r}");
    assert!(
        r["held_out"]["after"]["vehicle_speed_kph"]
            .as_f64()
            .unwrap()
            < r["held_out"]["before"]["vehicle_speed_kph"]
                .as_f64()
                .unwrap()
    );
    assert!(r["iterations"].as_array().unwrap().len() >= 2);
    for f in [
        "report.txt",
        "fit.json",
        "body.mass_kg.trajectory.svg",
        "sensitivities.svg",
    ] {
        assert!(dir.join("out").join(f).exists(), "{f}");
    }
}

#[test]
fn fit_refuses_unknown_parameters_and_bad_bounds() {
    let out = on_the_sample("fit")
        .args(["--param", "body.mass", "body.f0_n=500:600"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains("--param `body.mass`: not a number in the vehicle file"),
        "{stderr}"
    );
    assert!(
        stderr.contains(
            "`body.f0_n`: bounds 500..600 must be increasing and hold the file's value 300"
        ),
        "{stderr}"
    );
}

#[test]
fn diagnose_names_the_cause_of_the_sample_recording_and_writes_its_report() {
    let dir = scratch("diagnose");
    let json_path = dir.join("d.json");
    let out = on_the_sample("diagnose")
        .arg("--json")
        .arg(&json_path)
        .arg("--out")
        .arg(dir.join("out"))
        .output()
        .unwrap();
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{stdout}{}", text(&out.stderr));
    assert!(stdout.contains("cause: mass"), "{stdout}");
    let r = json(&json_path);
    assert_eq!(r["verdict"], "cause");
    assert_eq!(r["cause"], "mass");
    assert!(r["ambiguous_between"].as_array().unwrap().is_empty());
    let c = &r["candidates"][0];
    assert_eq!(c["name"], "mass");
    assert!(c["parameters"][0]["ci95"].as_array().unwrap().len() == 2);
    assert!(r["candidates"].as_array().unwrap().len() >= 8);
    let speed = r["gain"]
        .as_array()
        .unwrap()
        .iter()
        .find(|g| g["signal"] == "vehicle_speed_kph")
        .unwrap();
    assert!(speed["after_rmse"].as_f64().unwrap() < speed["before_rmse"].as_f64().unwrap() / 5.0);
    assert!(r["extension"]
        .as_str()
        .unwrap()
        .starts_with("[body]\nmass_kg"));
    let braking = r["gain_by_regime"]
        .as_array()
        .unwrap()
        .iter()
        .find(|g| g["regime"] == "braking" && g["signal"] == "vehicle_speed_kph")
        .expect("a braking row");
    let (before, after) = (
        braking["before_rmse"].as_f64(),
        braking["after_rmse"].as_f64(),
    );
    assert!(after.unwrap() < before.unwrap() / 5.0, "{braking}");
    for f in [
        "report.txt",
        "diagnose.json",
        "before/vehicle_speed_kph.svg",
        "after/tiss_rpm.svg",
    ] {
        assert!(dir.join("out").join(f).exists(), "{f}");
    }
    // The held-out gain plots: measured, nominal and held-out extended, improved windows
    // shaded.
    for signal in ["tiss_rpm", "toss_rpm", "vehicle_speed_kph"] {
        let svg =
            std::fs::read_to_string(dir.join("out/gain").join(format!("{signal}.svg"))).unwrap();
        assert_eq!(svg.matches("<polyline").count(), 3, "{signal}");
        assert!(svg.contains("extended, held out") && svg.contains("opacity"));
    }
}

#[test]
fn calibrate_writes_the_vehicle_file_with_the_fitted_values_and_its_comments() {
    let dir = scratch("calibrate");
    let (out_path, json_path) = (dir.join("calibrated.toml"), dir.join("calibration.json"));
    let out = on_the_sample("calibrate")
        .arg("--out")
        .arg(&out_path)
        .arg("--json")
        .arg(&json_path)
        .output()
        .unwrap();
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{stdout}{}", text(&out.stderr));
    assert!(stdout.contains("calibration of"), "{stdout}");
    let written = std::fs::read_to_string(&out_path).unwrap();
    // The sample car is 15 % heavier; the file keeps its comments.
    let t: toml::Table = written.parse().unwrap();
    let mass = t["body"]["mass_kg"].as_float().unwrap();
    assert!((mass / 3204.0 - 1.0).abs() < 0.03, "{mass}");
    assert!(written.contains("# seed"), "comments kept");
    harness::vehicle_file::load_vehicle(&out_path).expect("a valid vehicle file");
    let j = json(&json_path);
    assert_eq!(j["steps"][0]["cause"], "mass");
    assert!(j["floor"].as_array().unwrap().len() == 3);
    // The calibrated file leaves nothing to explain on the same drive.
    let again = bin()
        .arg("diagnose")
        .arg("--vehicle")
        .arg(&out_path)
        .arg("--data")
        .arg(case("recordings/route-unknown-effect.csv"))
        .output()
        .unwrap();
    let stdout = text(&again.stdout);
    assert!(stdout.contains("no deficiency"), "{stdout}");
}

#[test]
fn replay_writes_the_model_next_to_the_measurement() {
    let dir = scratch("replay-trace");
    let path = dir.join("both.csv");
    let out = on_the_sample("replay")
        .arg("--trace")
        .arg(&path)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", text(&out.stderr));
    let csv = std::fs::read_to_string(&path).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "time_s,tiss_rpm_measured,tiss_rpm_model,toss_rpm_measured,toss_rpm_model,\
         vehicle_speed_kph_measured,vehicle_speed_kph_model"
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert!(rows.len() > 100_000, "one row per 1 ms step of 120 s");
    // The sample car is heavier than the model: the model is faster somewhere.
    assert!(rows.iter().any(|r| r[6] - r[5] > 1.0));
}

#[test]
fn a_candidate_of_your_own_is_fitted_and_ranked_with_the_built_in_ones() {
    let dir = scratch("user-candidates");
    let file = dir.join("candidates.toml");
    // The sample car is 15 % heavier: a payload hypothesis on the mass is the built-in
    // `mass` under another name, so the two cannot be told apart.
    std::fs::write(
        &file,
        "[[candidate]]\nname = \"payload\"\ndescription = \"someone loaded the car\"\n\
         [[candidate.parameter]]\nkey = \"body.mass_kg\"\nmin = 2000.0\nmax = 5000.0\n",
    )
    .unwrap();
    let json_path = dir.join("d.json");
    let out = on_the_sample("diagnose")
        .arg("--candidates")
        .arg(&file)
        .arg("--json")
        .arg(&json_path)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", text(&out.stderr));
    let j = json(&json_path);
    let score = |name: &str| {
        j["candidates"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["name"] == name)
            .and_then(|c| c["score"].as_f64())
            .unwrap_or_else(|| panic!("no {name}: {j}"))
    };
    assert!(score("payload") > 0.5, "{j}");
    assert!((score("payload") - score("mass")).abs() < 0.02, "{j}");
    assert_eq!(j["verdict"], "ambiguous", "{j}");
    let between: Vec<&str> = j["ambiguous_between"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|v| v.as_str())
        .collect();
    assert!(
        between.contains(&"payload") && between.contains(&"mass"),
        "{j}"
    );

    // A bad file: located, exit 2, nothing diagnosed.
    std::fs::write(
        &file,
        "[[candidate]]\nname = \"payload\"\ndescription = \"x\"\n\
         [[candidate.parameter]]\nkey = \"body.payload_kg\"\nmin = 0.0\nmax = 1.0\n",
    )
    .unwrap();
    let out = on_the_sample("diagnose")
        .arg("--candidates")
        .arg(&file)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = text(&out.stderr);
    assert!(
        err.contains("candidates.toml:5:7:") && err.contains("body.payload_kg"),
        "{err}"
    );
}
