//! MDF4 recordings as asammdf (the reference implementation) writes them: recorder channel
//! names mapped to bench columns, two channel groups at 10 and 20 ms, a raw int16 channel
//! with a linear conversion. The bench reads the file directly and gets the recording the CSV
//! gives, and its replay the same fit. Without asammdf (`pip install asammdf`; `.ci/run`
//! installs it) the tests are reported as ignored with the reason, never passed.

use std::path::{Path, PathBuf};
use std::process::Command;

use harness::measured::channel_map::ChannelMap;
use harness::measured::csv_reader::parse_csv;
use harness::measured::mdf_reader::read_mf4;
use harness::replay::{replay, ReplayOptions};
use libtest_mimic::{Failed, Trial};
use shiftbench_tests::recording_gen::{recording_csv, Hidden};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn asammdf_missing() -> Option<String> {
    shiftbench_tests::python_missing("asammdf", "asammdf")
}

/// A synthetic recording as CSV text and as an MDF4 file written by asammdf.
fn recording(tag: &str) -> Result<(String, Mf4File), Failed> {
    recording_edited(tag, |csv| csv)
}

/// [`recording`] with the CSV text edited before asammdf writes it.
fn recording_edited(
    tag: &str,
    edit: impl Fn(String) -> String,
) -> Result<(String, Mf4File), Failed> {
    recording_written(tag, edit, 0)
}

/// An MDF4 file in a scratch directory of its own, removed with it when dropped.
struct Mf4File {
    _dir: tempfile::TempDir,
    path: PathBuf,
}

impl std::ops::Deref for Mf4File {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.path
    }
}

impl AsRef<Path> for Mf4File {
    fn as_ref(&self) -> &Path {
        &self.path
    }
}

/// [`recording_edited`] written with asammdf's `compression` (0 none, 1 deflate, 2
/// transposition and deflate).
fn recording_written(
    tag: &str,
    edit: impl Fn(String) -> String,
    compression: u8,
) -> Result<(String, Mf4File), Failed> {
    let vehicle = harness::vehicle_file::load_vehicle(&root().join("cases/vehicles/seed-6at.toml"))
        .map_err(|e| e.to_string())?;
    let csv = edit(recording_csv(
        &vehicle,
        Hidden::Mass { factor: 1.1 },
        60.0,
        5,
    ));
    let dir = tempfile::Builder::new()
        .prefix(&format!("shiftbench-mdf-{tag}-"))
        .tempdir()
        .map_err(|e| e.to_string())?;
    let (csv_path, mf4) = (dir.path().join("r.csv"), dir.path().join("r.mf4"));
    std::fs::write(&csv_path, &csv).map_err(|e| e.to_string())?;
    let out = Command::new("python3")
        .arg(root().join("tests/fixtures/mdf/write_mf4.py"))
        .arg(&csv_path)
        .arg(&mf4)
        .arg(compression.to_string())
        .output()
        .map_err(|e| e.to_string())?;
    if !out.status.success() {
        return Err(String::from_utf8_lossy(&out.stderr).into_owned().into());
    }
    Ok((
        csv,
        Mf4File {
            _dir: dir,
            path: mf4,
        },
    ))
}

fn map() -> ChannelMap {
    ChannelMap::load(&root().join("tests/fixtures/mdf/channels.toml")).expect("the map loads")
}

fn same_as_the_csv() -> Result<(), Failed> {
    let (csv, mf4) = recording("same")?;
    let from_csv = parse_csv("r.csv", &csv).map_err(|e| e.to_string())?;
    let from_mf4 = read_mf4(&mf4, &map()).map_err(|e| e.to_string())?;
    if from_csv.len() != from_mf4.len() {
        return Err(format!(
            "{} rows from CSV, {} from MDF4",
            from_csv.len(),
            from_mf4.len()
        )
        .into());
    }
    let worst = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    };
    // The 10 ms group: stored as float64 or int16 counts with a linear conversion: exact.
    for (name, a, b) in [
        ("time", &from_csv.time_s, &from_mf4.time_s),
        ("tiss", &from_csv.tiss_rad_s, &from_mf4.tiss_rad_s),
        ("speed", &from_csv.speed_mps, &from_mf4.speed_mps),
        (
            "engine torque",
            &from_csv.engine_torque_nm,
            &from_mf4.engine_torque_nm,
        ),
    ] {
        let w = worst(a, b);
        if w > 1e-9 {
            return Err(format!("{name} differs by up to {w}").into());
        }
    }
    // The 20 ms group: every other sample is the recorded one; the gear holds in between.
    for k in (0..from_csv.len()).step_by(2) {
        if from_csv.gear_cmd[k] != from_mf4.gear_cmd[k] {
            return Err(format!("gear at sample {k}").into());
        }
    }
    if from_mf4.tft_c.is_none() {
        return Err("the optional tft_c channel was not read".into());
    }
    // And the replay fits the same.
    let model = harness::vehicle_file::load_vehicle(&root().join("cases/vehicles/seed-6at.toml"))
        .map_err(|e| e.to_string())?;
    let fit = |r: &harness::measured::Recording| {
        replay(r, &model, &ReplayOptions::default()).report.signals[2]
            .overall
            .map(|o| o.fit_pct)
            .unwrap_or(f64::NAN)
    };
    let (a, b) = (fit(&from_csv), fit(&from_mf4));
    if (a - b).abs() > 0.5 {
        return Err(format!("vehicle speed fit {a:.2} % from CSV, {b:.2} % from MDF4").into());
    }
    Ok(())
}

fn unmapped_channels_are_named() -> Result<(), Failed> {
    let (_, mf4) = recording("unmapped")?;
    let e = match read_mf4(&mf4, &ChannelMap::default()) {
        Ok(_) => return Err("read without its channel map".into()),
        Err(e) => e,
    };
    let want = format!(
        "{}: missing channel `tiss_rpm`, required (the file has: ",
        mf4.display()
    );
    if !e
        .iter()
        .any(|m| m.starts_with(&want) && m.contains("VTINSPDF"))
    {
        return Err(format!("{e:?}").into());
    }
    let bad = Path::new(env!("CARGO_MANIFEST_DIR")).join("Cargo.toml");
    match read_mf4(&bad, &map()) {
        Err(e) if e[0].contains("cannot read as MDF4") => Ok(()),
        other => Err(format!("a TOML file read as MDF4: {other:?}").into()),
    }
}

/// The CSV text with every value of column `name` replaced by `f(value)`.
fn with_column(csv: &str, name: &str, f: impl Fn(f64) -> String) -> String {
    let mut lines = csv.lines();
    let header = lines.next().unwrap_or_default().to_string();
    let col = header
        .split(',')
        .position(|h| h == name)
        .expect("the column");
    let mut out = header + "\n";
    for l in lines {
        let mut fields: Vec<String> = l.split(',').map(str::to_string).collect();
        fields[col] = f(fields[col].parse().unwrap_or(0.0));
        out.push_str(&fields.join(","));
        out.push('\n');
    }
    out
}

/// Reads `mf4` with the map and expects an error containing every one of `want`.
fn expect_error(mf4: &Path, want: &[&str]) -> Result<(), Failed> {
    match read_mf4(mf4, &map()) {
        Err(e) if e.iter().any(|m| want.iter().all(|w| m.contains(w))) => Ok(()),
        other => Err(format!("expected an error with {want:?}, got {other:?}").into()),
    }
}

/// A gear command out of range is named with its channel, sample and time.
fn a_bad_sample_is_located() -> Result<(), Failed> {
    let (_, mf4) = recording_edited("gear", |c| with_column(&c, "gear_cmd", |_| "9".into()))?;
    expect_error(
        &mf4,
        &[
            "channel `GEARCMD` (gear_cmd), sample 0 (t = ",
            "expected a gear -1..6 (an integer), got 9",
        ],
    )
}

/// The pedal logged as a fraction (0..1) in the channel the map calls `throttle_pct`.
fn a_channel_in_another_unit_is_caught() -> Result<(), Failed> {
    let (_, mf4) = recording_edited("fraction", |c| {
        with_column(&c, "throttle_pct", |v| format!("{}", v / 100.0))
    })?;
    expect_error(
        &mf4,
        &["channel `PEDAL` (throttle_pct)", "looks like a fraction"],
    )
}

/// Files asammdf compressed (deflate, and transposition and deflate) read as the
/// uncompressed one does.
fn compressed_files_read_as_uncompressed_ones() -> Result<(), Failed> {
    let (_, plain) = recording("plain")?;
    let plain = read_mf4(&plain, &map()).map_err(|e| e.to_string())?;
    for compression in [1, 2] {
        let (_, mf4) = recording_written(&format!("zip{compression}"), |c| c, compression)?;
        let bytes = std::fs::read(&mf4).map_err(|e| e.to_string())?;
        if !bytes.windows(4).any(|w| w == b"##DZ") {
            return Err(format!("compression {compression}: asammdf wrote no DZ block").into());
        }
        let r = read_mf4(&mf4, &map()).map_err(|e| e.to_string())?;
        let same = r.time_s == plain.time_s
            && r.tiss_rad_s == plain.tiss_rad_s
            && r.speed_mps == plain.speed_mps
            && r.engine_torque_nm == plain.engine_torque_nm
            && r.gear_cmd == plain.gear_cmd
            && r.tft_c == plain.tft_c;
        if !same {
            return Err(format!("compression {compression}: another recording").into());
        }
    }
    Ok(())
}

/// A record count no file can hold (found by tests/tests/fuzz.rs: the MDF4 library reserved
/// room for it and the reader panicked) is an error naming the channel group.
fn a_record_count_beyond_the_file_is_an_error() -> Result<(), Failed> {
    let (_, mf4) = recording("huge-count")?;
    let mut bytes = std::fs::read(&mf4).map_err(|e| e.to_string())?;
    let cg = bytes
        .windows(4)
        .position(|w| w == b"##CG")
        .ok_or("no channel group block")?;
    let links = u64::from_le_bytes(bytes[cg + 16..cg + 24].try_into().unwrap()) as usize;
    let cycles = cg + 24 + 8 * links + 8;
    bytes[cycles..cycles + 8].copy_from_slice(&(u64::MAX / 3).to_le_bytes());
    let bad = mf4.with_file_name("huge-count.mf4");
    std::fs::write(&bad, bytes).map_err(|e| e.to_string())?;
    match read_mf4(&bad, &map()) {
        Err(e) if e[0].contains("records of") && e[0].contains("do not fit in the file") => Ok(()),
        other => Err(format!("{other:?}").into()),
    }
}

/// The MDF4 reader's fuzz target ([`shiftbench_tests::fuzz`]), seeded with what asammdf
/// writes, plain and compressed.
fn the_reader_survives_mutated_files() -> Result<(), Failed> {
    let mut corpus = Vec::new();
    for compression in [0, 1] {
        let (_, mf4) = recording_written("fuzz-seed", |c| c, compression)?;
        corpus.push(std::fs::read(&mf4).map_err(|e| e.to_string())?);
    }
    let scratch = tempfile::tempdir().map_err(|e| e.to_string())?;
    let input = scratch.path().join("fuzz.mf4");
    let map = map();
    shiftbench_tests::fuzz::fuzz("mdf4", &corpus, |b| {
        std::fs::write(&input, b).unwrap();
        let _ = read_mf4(&input, &map);
    });
    Ok(())
}

/// A case's trace written as MDF 4 by the bench and read by asammdf: every signal a channel
/// under its trace name, `time_s` the master, the values those of the CSV trace.
fn asammdf_reads_the_benchs_mdf_trace() -> Result<(), Failed> {
    use harness::run::case_run::simulate;
    use harness::run::tcm_spec::TcmSpec;
    let cases = harness::case::load_paths(&[root().join("cases/seed/upshift-1-6-light.toml")])
        .map_err(|e| format!("{e:?}"))?;
    let vehicle =
        harness::vehicle_file::load_vehicle(&cases[0].vehicle).map_err(|e| e.to_string())?;
    let (trace, error) = simulate(
        &cases[0],
        &vehicle,
        &TcmSpec::Reference(tcm::Variant::Reference),
    );
    if let Some(e) = error {
        return Err(e.into());
    }
    let dir = tempfile::tempdir().map_err(|e| e.to_string())?;
    let (mf4, csv) = (dir.path().join("t.mf4"), dir.path().join("t.csv"));
    harness::report::write_trace_mdf(&trace, &mf4).map_err(|e| e.to_string())?;
    harness::report::write_trace_csv(&trace, &csv).map_err(|e| e.to_string())?;
    let script = r#"
import sys, csv, asammdf
m = asammdf.MDF(sys.argv[1])
rows = list(csv.DictReader(open(sys.argv[2])))
names = [n for n in rows[0].keys()]
worst = 0.0
for n in names:
    if n == "time_s":
        continue
    s = m.get(n)
    if len(s.samples) != len(rows):
        print("length", n, len(s.samples), len(rows)); sys.exit(1)
    for k in (0, len(rows) // 3, len(rows) - 1):
        worst = max(worst, abs(float(s.samples[k]) - float(rows[k][n])))
        worst = max(worst, abs(float(s.timestamps[k]) - float(rows[k]["time_s"])))
print(len(names), worst)
"#;
    let out = Command::new("python3")
        .args(["-c", script])
        .arg(&mf4)
        .arg(&csv)
        .output()
        .map_err(|e| e.to_string())?;
    let _ = std::fs::remove_dir_all(&dir);
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    if !out.status.success() {
        return Err(format!("{text}{}", String::from_utf8_lossy(&out.stderr)).into());
    }
    let mut parts = text.split_whitespace();
    let columns: usize = parts.next().and_then(|p| p.parse().ok()).unwrap_or(0);
    let worst: f64 = parts
        .next()
        .and_then(|p| p.parse().ok())
        .unwrap_or(f64::NAN);
    if columns != harness::signals::SIGNAL_COUNT || worst.is_nan() || worst >= 1e-6 {
        return Err(format!("asammdf saw {columns} columns, worst difference {worst}").into());
    }
    Ok(())
}

fn main() {
    let trials = vec![
        Trial::test(
            "asammdf_reads_the_benchs_mdf_trace",
            asammdf_reads_the_benchs_mdf_trace,
        ),
        Trial::test(
            "the_reader_survives_mutated_files",
            the_reader_survives_mutated_files,
        ),
        Trial::test(
            "a_record_count_beyond_the_file_is_an_error",
            a_record_count_beyond_the_file_is_an_error,
        ),
        Trial::test("an_asammdf_file_reads_as_its_csv_does", same_as_the_csv),
        Trial::test(
            "unmapped_channels_are_named_with_what_the_file_has",
            unmapped_channels_are_named,
        ),
        Trial::test(
            "a_bad_sample_is_named_with_its_channel_and_time",
            a_bad_sample_is_located,
        ),
        Trial::test(
            "a_channel_in_another_unit_than_its_column_is_caught",
            a_channel_in_another_unit_is_caught,
        ),
        Trial::test(
            "compressed_files_read_as_uncompressed_ones",
            compressed_files_read_as_uncompressed_ones,
        ),
    ];
    shiftbench_tests::run_or_skip(trials, asammdf_missing());
}
