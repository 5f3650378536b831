//! A tractor's recording in MDF 4: the bench's own trace written as MDF 4 reads back as its
//! CSV does, value for value; a file asammdf (the reference implementation) writes as a
//! tractor's logger would (its own channel names through a channel map, two rates, the
//! engine speed as raw counts with a linear conversion) reads onto the currents' 1 ms time
//! base and plays back as the CSV does; a missing driving channel is an error naming every
//! one missing and what the file has, a mistyped map key an error at its line. The two that
//! need asammdf are skipped, saying so, where it is not installed.

use std::path::{Path, PathBuf};
use std::process::Command;

use harness::run::suite::load_full_suite;
use harness::tractor::recording::TractorRecording;
use harness::tractor::replay::replay;
use harness::tractor::run_against_reference;
use harness::tractor::signals::TRACTOR_SIGNALS;
use libtest_mimic::{Failed, Trial};
use tcm::tractor::TractorVariant;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn powertrain() -> plant::powertrain::Powertrain {
    harness::vehicle_file::load_powertrain(
        &root().join("cases/vehicles/dct-tractor-powertrain.toml"),
    )
    .unwrap()
}

/// The seed drive's trace, written as CSV and as the bench's MDF 4 into a scratch directory.
fn seed_drive(dir: &Path) -> Result<(PathBuf, PathBuf), Failed> {
    let s = load_full_suite(&[root().join("cases/tractor")]).map_err(|e| format!("{e:?}"))?;
    let case = s
        .tractor
        .iter()
        .find(|c| c.name == "tractor-seed-drive-1-8-1")
        .ok_or("the seed drive is bundled")?;
    let run = run_against_reference(
        case,
        &s.powertrains[&case.powertrain],
        TractorVariant::Reference,
        "reference",
    );
    if let Some(e) = run.result.error {
        return Err(e.into());
    }
    let (csv, mf4) = (dir.join("trace.csv"), dir.join("trace.mf4"));
    run.trace.write_csv(&csv).map_err(|e| e.to_string())?;
    run.trace.write_mf4(&mf4).map_err(|e| e.to_string())?;
    Ok((csv, mf4))
}

fn read(path: &Path) -> Result<TractorRecording, Failed> {
    TractorRecording::read(path).map_err(|e| e.join("\n").into())
}

fn the_benchs_mdf_trace_reads_as_its_csv() -> Result<(), Failed> {
    let dir = tempfile::tempdir().map_err(|e| e.to_string())?;
    let (csv, mf4) = seed_drive(dir.path())?;
    let (a, b) = (read(&csv)?, read(&mf4)?);
    // The CSV writes time to the microsecond, the MDF 4 as the plant's step count times it.
    if a.time_s.len() != b.time_s.len()
        || a.time_s
            .iter()
            .zip(&b.time_s)
            .any(|(p, q)| (p - q).abs() > 1e-9)
    {
        return Err("the time bases differ".into());
    }
    for (id, s) in TRACTOR_SIGNALS.iter().enumerate().skip(1) {
        let (x, y) = (a.column(id), b.column(id));
        let (Some(x), Some(y)) = (x, y) else {
            return Err(format!("{}: in one recording only", s.name).into());
        };
        // The CSV holds the trace's decimals (three after the point), the MDF 4 every bit.
        if let Some((k, (p, q))) = x
            .iter()
            .zip(y)
            .enumerate()
            .find(|(_, (p, q))| (*p - *q).abs() > 5e-4 * q.abs().max(1.0))
        {
            return Err(format!("{} row {k}: {p} in the CSV, {q} in the MDF 4", s.name).into());
        }
    }
    Ok(())
}

/// The seed drive's CSV trace written by asammdf as a logger's file.
fn logged(dir: &Path) -> Result<(PathBuf, PathBuf), Failed> {
    let (csv, _) = seed_drive(dir)?;
    let mf4 = dir.join("logged.mf4");
    let out = Command::new("python3")
        .arg(root().join("tests/fixtures/mdf/write_tractor_mf4.py"))
        .arg(&csv)
        .arg(&mf4)
        .output()
        .map_err(|e| e.to_string())?;
    if !out.status.success() {
        return Err(String::from_utf8_lossy(&out.stderr).into_owned().into());
    }
    Ok((csv, mf4))
}

fn map() -> harness::measured::channel_map::ChannelMap {
    TractorRecording::load_channel_map(&root().join("tests/fixtures/mdf/tractor-channels.toml"))
        .expect("the map loads")
}

fn a_loggers_file_plays_back_as_the_csv_does() -> Result<(), Failed> {
    let dir = tempfile::tempdir().map_err(|e| e.to_string())?;
    let (csv, mf4) = logged(dir.path())?;
    let from_csv = read(&csv)?;
    let rec = TractorRecording::read_mapped(&mf4, &map()).map_err(|e| e.join("\n"))?;
    if rec.time_s.len() != from_csv.time_s.len() {
        return Err(format!(
            "{} samples on the currents' time base, {} in the CSV",
            rec.time_s.len(),
            from_csv.time_s.len()
        )
        .into());
    }
    let id = |name: &str| TRACTOR_SIGNALS.iter().position(|s| s.name == name).unwrap();
    // The currents at 1 ms as they were; the engine speed at 10 ms in 0.25 rpm counts,
    // interpolated between: within a count and what 10 ms of its change make.
    for (name, tol) in [("fwd_ma", 1e-9), ("range_cmd", 0.0), ("engine_rpm", 40.0)] {
        let (x, y) = (
            from_csv.column(id(name)).unwrap(),
            rec.column(id(name)).unwrap(),
        );
        let worst = x
            .iter()
            .zip(y)
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max);
        if worst > tol {
            return Err(format!("{name}: off by {worst} (at most {tol})").into());
        }
    }
    if rec.column(id("sleeve13_mm")).is_some() {
        return Err("a channel the logger did not record is present".into());
    }
    let pt = powertrain();
    let (a, b) = (
        replay(&from_csv, &pt, 1e-3).map_err(|e| e.to_string())?,
        replay(&rec, &pt, 1e-3).map_err(|e| e.to_string())?,
    );
    // What the model misses grows by the logger's resolution at most (10 ms, 0.25 rpm).
    for (name, resolution) in [
        ("vehicle_speed_kph", 0.02),
        ("engine_rpm", 1.0),
        ("odd_shaft_rpm", 1.0),
    ] {
        let (x, y) = (a.signal(name).unwrap(), b.signal(name).unwrap());
        if y.all.fit_pct < 97.0 || y.all.rmse > x.all.rmse + resolution {
            return Err(
                format!("{name}: the logger's file {:?}, the CSV {:?}", y.all, x.all).into(),
            );
        }
    }
    Ok(())
}

fn a_missing_or_bad_channel_is_named() -> Result<(), Failed> {
    let dir = tempfile::tempdir().map_err(|e| e.to_string())?;
    let (_, mf4) = logged(dir.path())?;
    // Without the map, the trace's names are not in the logger's file.
    let e = TractorRecording::read(&mf4).unwrap_err().join("\n");
    if !(e.contains("missing channels `engine_target_rpm`, `range_cmd`, `fwd_ma`, `rev_ma`")
        && e.contains(
            "which drive the tractor's plant (the file has: ENG_N, ENG_N_TGT, HCU_I_EVEN",
        )
        && e.lines().count() == 1)
    {
        return Err(e.into());
    }
    let text = std::fs::read_to_string(root().join("tests/fixtures/mdf/tractor-channels.toml"))
        .map_err(|e| e.to_string())?;
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, text.replace("fwd_ma =", "fwd_mA =")).map_err(|e| e.to_string())?;
    let e = TractorRecording::load_channel_map(&bad)
        .unwrap_err()
        .to_string();
    if !(e.contains("bad.toml:") && e.contains("unknown bench column `fwd_mA`")) {
        return Err(e.into());
    }
    Ok(())
}

fn asammdf_missing() -> Option<String> {
    shiftbench_tests::python_missing("asammdf", "asammdf")
}

fn main() {
    let missing = asammdf_missing();
    if let Some(reason) = &missing {
        println!("skipped: {reason}");
    }
    let trials = vec![
        Trial::test(
            "the_benchs_mdf_trace_reads_as_its_csv",
            the_benchs_mdf_trace_reads_as_its_csv,
        ),
        Trial::test(
            "a_loggers_file_plays_back_as_the_csv_does",
            a_loggers_file_plays_back_as_the_csv_does,
        )
        .with_ignored_flag(missing.is_some()),
        Trial::test(
            "a_missing_or_bad_channel_is_named",
            a_missing_or_bad_channel_is_named,
        )
        .with_ignored_flag(missing.is_some()),
    ];
    libtest_mimic::run(&libtest_mimic::Arguments::from_args(), trials).exit()
}
