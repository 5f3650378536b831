//! Fuzzing that stays: every reader of a user's bytes gets mutated versions of the bundled
//! files and must answer with a value or an error, never a panic (a located error is the
//! loaders' contract; the unit tests check the locations). Mutations: bit flips, bytes
//! inserted, deleted and duplicated, splices of two corpus files, numbers swapped for
//! extreme ones (`1e308`, `nan`, `-0`, `1e-300`, huge integers), truncation.
//!
//! Deterministic: `SHIFTBENCH_FUZZ_ITERS` mutations per target (default 2000, what the test command and CI run)
//! from `SHIFTBENCH_FUZZ_SEED` (default 1). A longer run:
//! `SHIFTBENCH_FUZZ_ITERS=200000 SHIFTBENCH_FUZZ_SEED=7 cargo test --release -p shiftbench-tests --test fuzz`.
//! An input that panics is written to `target/fuzz-crashes/` and the test names it; it then
//! becomes a regression test of its reader.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn iterations() -> usize {
    std::env::var("SHIFTBENCH_FUZZ_ITERS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(2000)
}

fn seed() -> u64 {
    std::env::var("SHIFTBENCH_FUZZ_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1)
}

/// Every file under `dir` (recursively) whose name ends with `ext`, sorted.
fn files(dir: &Path, ext: &str) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.to_string_lossy().ends_with(ext) {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

/// The corpus: the files' bytes, each at most `max` bytes (the head of a long recording).
fn corpus(paths: &[PathBuf], max: usize) -> Vec<Vec<u8>> {
    paths
        .iter()
        .map(|p| {
            let mut b = std::fs::read(p).unwrap();
            b.truncate(max);
            b
        })
        .collect()
}

const EXTREMES: &[&str] = &[
    "1e308",
    "-1e308",
    "nan",
    "inf",
    "-0",
    "1e-300",
    "0",
    "-1",
    "18446744073709551616",
    "999999999",
    "\"\"",
    "[]",
    "{}",
];

/// One mutation of a corpus entry.
fn mutate(rng: &mut StdRng, corpus: &[Vec<u8>]) -> Vec<u8> {
    let mut b = corpus[rng.random_range(0..corpus.len())].clone();
    for _ in 0..rng.random_range(1..=4) {
        let len = b.len().max(1);
        match rng.random_range(0..7) {
            0 if !b.is_empty() => {
                let i = rng.random_range(0..b.len());
                b[i] ^= 1 << rng.random_range(0..8);
            }
            1 => {
                let i = rng.random_range(0..=b.len());
                b.insert(i, rng.random());
            }
            2 if !b.is_empty() => {
                let i = rng.random_range(0..b.len());
                let n = rng.random_range(1..=16).min(b.len() - i);
                b.drain(i..i + n);
            }
            3 if !b.is_empty() => {
                let i = rng.random_range(0..b.len());
                let n = rng.random_range(1..=64).min(b.len() - i);
                let chunk: Vec<u8> = b[i..i + n].to_vec();
                let at = rng.random_range(0..=b.len());
                for _ in 0..rng.random_range(1..=8) {
                    b.splice(at..at, chunk.iter().copied());
                }
            }
            4 => {
                let other = &corpus[rng.random_range(0..corpus.len())];
                let cut = rng.random_range(0..=b.len());
                let from = rng.random_range(0..=other.len());
                b.truncate(cut);
                b.extend_from_slice(&other[from..]);
            }
            5 => {
                // A number swapped for an extreme one.
                let digits: Vec<usize> = (0..b.len()).filter(|&i| b[i].is_ascii_digit()).collect();
                if let Some(&i) = digits.get(rng.random_range(0..digits.len().max(1))) {
                    let mut j = i;
                    while j < b.len() && (b[j].is_ascii_digit() || b[j] == b'.') {
                        j += 1;
                    }
                    let x = EXTREMES[rng.random_range(0..EXTREMES.len())];
                    b.splice(i..j, x.bytes());
                }
            }
            _ => b.truncate(rng.random_range(0..len)),
        }
    }
    b
}

/// Runs `target` on `iterations()` mutations of `corpus` (and on the corpus itself);
/// panics naming the saved input of the first input that made it panic.
fn fuzz(name: &str, corpus: &[Vec<u8>], target: impl Fn(&[u8])) {
    assert!(!corpus.is_empty(), "{name}: no corpus");
    let mut rng = StdRng::seed_from_u64(seed() ^ name.len() as u64);
    let inputs = corpus
        .iter()
        .cloned()
        .chain((0..iterations()).map(|_| mutate(&mut rng, corpus)));
    for (n, input) in inputs.enumerate() {
        if catch_unwind(AssertUnwindSafe(|| target(&input))).is_err() {
            let dir = root().join("target/fuzz-crashes");
            std::fs::create_dir_all(&dir).unwrap();
            let file = dir.join(format!("{name}-{}-{n}.bin", seed()));
            std::fs::write(&file, &input).unwrap();
            panic!("{name}: input {n} panicked; saved as {}", file.display());
        }
    }
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

#[test]
fn the_case_loader_and_the_expression_parser() {
    let corpus = corpus(&files(&root().join("cases"), ".toml"), 64 * 1024);
    let file = root().join("cases/seed/fuzz.toml");
    fuzz("case", &corpus, |b| {
        let _ = harness::case::load_str(&text(b), &file);
    });
}

#[test]
fn the_vehicle_loader_and_a_plant_built_from_what_it_accepts() {
    let corpus = corpus(&files(&root().join("cases/vehicles"), ".toml"), 64 * 1024);
    fuzz("vehicle", &corpus, |b| {
        if let Ok(v) = harness::vehicle_file::parse_vehicle(&text(b), Path::new("v.toml")) {
            // What validation accepts, the plant must run without a panic (diverging is an
            // answer: an error naming the state).
            let ic = plant::InitialConditions {
                speed_mps: 10.0,
                gear: 3,
                throttle_frac: 0.3,
            };
            if let Ok(mut p) = plant::Plant::new(v, 0.001, ic) {
                let inp = plant::PlantInputs {
                    throttle_frac: 0.3,
                    ..Default::default()
                };
                for _ in 0..200 {
                    if p.step(&inp).is_err() {
                        break;
                    }
                }
            }
        }
    });
}

#[test]
fn the_csv_recording_reader() {
    let corpus = corpus(&files(&root().join("cases/recordings"), ".csv"), 16 * 1024);
    fuzz("csv", &corpus, |b| {
        if let Ok(r) = harness::measured::csv_reader::parse_csv("r.csv", &text(b)) {
            let _ = harness::measured::resample::resample(&r, 0.001);
        }
    });
}

#[test]
fn the_socketcand_parser() {
    let corpus: Vec<Vec<u8>> = [
        "< hi >< open vcan0 >< rawmode >",
        "< send 123 3 1 a ff >< send 1FFFFFFF 8 0 1 2 3 4 5 6 7 >",
        "< frame 123 1700000000.000100 010AFF >< echo >",
        "< error something went wrong >< ok >",
    ]
    .iter()
    .map(|s| s.as_bytes().to_vec())
    .collect();
    fuzz("socketcand", &corpus, |b| {
        let mut s = can_protocol::socketcand::Splitter::new(256);
        for piece in s.push(b) {
            if let can_protocol::socketcand::Piece::Element(t) = piece {
                let _ = can_protocol::socketcand::parse(&t);
            }
        }
    });
}

#[test]
fn the_dbc_loader_and_the_signal_map() {
    let dbc = corpus(&[root().join("harness/data/can/bench.dbc")], 1 << 20);
    fuzz("dbc", &dbc, |b| {
        let _ = can_protocol::database::Database::parse(&text(b));
    });
    let map = corpus(
        &[root().join("harness/data/can/bench-signals.toml")],
        1 << 20,
    );
    fuzz("signal-map", &map, |b| {
        let _ = harness::can_bench::signal_map::SignalMap::parse(&text(b), Path::new("m.toml"));
    });
}

#[test]
fn the_candidate_file() {
    let corpus = vec![br#"[[candidate]]
name = "pump_drag"
description = "the open clutches and the pump drag more than the file says"

[[candidate.parameter]]
key = "gearbox.spin_loss_nms_per_rad"
min = 0.0
max = 0.05
start = 0.01
"#
    .to_vec()];
    let vehicle: toml::Table = std::fs::read_to_string(root().join("cases/vehicles/seed-6at.toml"))
        .unwrap()
        .parse()
        .unwrap();
    fuzz("candidates", &corpus, |b| {
        let src = harness::toml_source::SourceText::new(Path::new("c.toml"), text(b));
        let _ = harness::diagnose::user_candidates::parse(&src, &vehicle);
    });
}

#[test]
fn the_mdf4_reader() {
    // The seed file is what asammdf writes (as tests/tests/mdf.rs makes them).
    let dir = std::env::temp_dir().join(format!("shiftbench-fuzz-mdf-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let vehicle =
        harness::vehicle_file::load_vehicle(&root().join("cases/vehicles/seed-6at.toml")).unwrap();
    let csv = shiftbench_tests::recording_gen::recording_csv(
        &vehicle,
        shiftbench_tests::recording_gen::Hidden::Clean,
        10.0,
        3,
    );
    let (csv_path, seed_mf4) = (dir.join("r.csv"), dir.join("r.mf4"));
    std::fs::write(&csv_path, csv).unwrap();
    let mut corpus = Vec::new();
    for compression in ["0", "1"] {
        let out = std::process::Command::new("python3")
            .arg(root().join("tests/fixtures/mdf/write_mf4.py"))
            .arg(&csv_path)
            .arg(&seed_mf4)
            .arg(compression)
            .output()
            .expect("python3 runs");
        assert!(
            out.status.success(),
            "asammdf (installed by .ci/run) writes the seed: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        corpus.push(std::fs::read(&seed_mf4).unwrap());
    }
    let map = harness::measured::channel_map::ChannelMap::load(
        &root().join("tests/fixtures/mdf/channels.toml"),
    )
    .unwrap();
    let input = dir.join("fuzzed.mf4");
    fuzz("mdf4", &corpus, |b| {
        std::fs::write(&input, b).unwrap();
        let _ = harness::measured::mdf_reader::read_mf4(&input, &map);
    });
    let _ = std::fs::remove_dir_all(&dir);
}
