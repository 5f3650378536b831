//! `shiftbench can export DIR`: the bench's built-in CAN database and signal map written
//! out, to read, to hand to a TCM supplier, or to edit into a map for a real TCM.

use std::path::PathBuf;
use std::process::ExitCode;

use harness::can_bench::defaults::{BENCH_DBC, BENCH_SIGNALS};
use harness::report::write_files;

use crate::common::{fail, INVALID_INPUT};

/// The bench's CAN files.
#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    what: What,
}

#[derive(clap::Subcommand)]
enum What {
    /// Write the built-in `bench.dbc` and `bench-signals.toml` into DIR (created if missing;
    /// files already there are kept unless `--force`).
    Export {
        dir: PathBuf,
        /// Replace files of those names in DIR.
        #[arg(long)]
        force: bool,
    },
}

/// The files and their contents.
const FILES: [(&str, &str); 2] = [
    ("bench.dbc", BENCH_DBC),
    ("bench-signals.toml", BENCH_SIGNALS),
];

pub fn main(a: Args) -> ExitCode {
    let What::Export { dir, force } = a.what;
    if !force {
        if let Some((name, _)) = FILES.iter().find(|(n, _)| dir.join(n).exists()) {
            return fail(
                INVALID_INPUT,
                format!(
                    "{} exists; give --force to replace it",
                    dir.join(name).display()
                ),
            );
        }
    }
    let files: Vec<(String, String)> = FILES
        .iter()
        .map(|(n, body)| (n.to_string(), body.to_string()))
        .collect();
    match write_files(&dir, &files) {
        Ok(()) => {
            for (n, _) in FILES {
                println!("{}", dir.join(n).display());
            }
            ExitCode::SUCCESS
        }
        Err(e) => fail(INVALID_INPUT, e),
    }
}
