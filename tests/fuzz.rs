//! The mutation fuzzer of the workspace tests (`tests/tests/fuzz.rs`, and the MDF4 reader's
//! target in `tests/tests/mdf.rs`, which needs asammdf for its seed): every reader of a
//! user's bytes gets mutated versions of a corpus and must answer with a value or an error,
//! never a panic. Mutations: bit flips, bytes inserted, deleted and duplicated, splices of
//! two corpus files, numbers swapped for extreme ones (`1e308`, `nan`, `-0`, `1e-300`, huge
//! integers), truncation.
//!
//! Deterministic: `SHIFTBENCH_FUZZ_ITERS` mutations per target (default 2000, what the test
//! command and CI run) from `SHIFTBENCH_FUZZ_SEED` (default 1). An input that panics is
//! written to `target/fuzz-crashes/` and the target's test names it.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Mutations per target.
pub fn iterations() -> usize {
    std::env::var("SHIFTBENCH_FUZZ_ITERS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(2000)
}

/// The seed of the mutations.
pub fn seed() -> u64 {
    std::env::var("SHIFTBENCH_FUZZ_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1)
}

/// Every file under `dir` (recursively) whose name ends with `ext`, sorted.
pub fn files(dir: &Path, ext: &str) -> Vec<PathBuf> {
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
pub fn corpus(paths: &[PathBuf], max: usize) -> Vec<Vec<u8>> {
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
pub fn mutate(rng: &mut StdRng, corpus: &[Vec<u8>]) -> Vec<u8> {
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
pub fn fuzz(name: &str, corpus: &[Vec<u8>], target: impl Fn(&[u8])) {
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

/// The bytes as text, invalid UTF-8 replaced.
pub fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}
