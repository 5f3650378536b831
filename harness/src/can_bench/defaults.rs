//! The bench's own CAN database and signal map, built into the binary so that `--tcm bus:...`,
//! `shiftbench tcm` and `shiftbench perf --bus` work from any directory and from an installed
//! binary. The files are `harness/data/can/bench.dbc` and `bench-signals.toml` in the
//! repository; a map given with `--signal-map` replaces the built-in one.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use can_protocol::database::Database;

use super::signal_map::SignalMap;
use crate::toml_source::LoadErrors;

/// The bench's DBC.
pub const BENCH_DBC: &str = include_str!("../../data/can/bench.dbc");
/// The bench's signal map (it names `bench.dbc`).
pub const BENCH_SIGNALS: &str = include_str!("../../data/can/bench-signals.toml");
/// How the built-in map is named in messages and reports.
pub const BUILT_IN_MAP: &str = "<built-in>/bench-signals.toml";
const BUILT_IN_DBC: &str = "<built-in>/bench.dbc";

/// The built-in signal map with the built-in DBC.
pub fn signal_map() -> SignalMap {
    SignalMap::parse_with(BENCH_SIGNALS, Path::new(BUILT_IN_MAP), &|name| {
        assert_eq!(name, "bench.dbc", "the built-in map names the built-in DBC");
        Ok((PathBuf::from(BUILT_IN_DBC), Database::parse(BENCH_DBC)?))
    })
    .expect("the built-in signal map and DBC are valid (tested)")
}

/// The map at `path`, or the built-in one when `None`.
pub fn load_signal_map(path: Option<&Path>) -> Result<Arc<SignalMap>, LoadErrors> {
    match path {
        Some(p) => SignalMap::load(p).map(Arc::new),
        None => Ok(Arc::new(signal_map())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_built_in_map_is_the_repositorys_file() {
        let built_in = signal_map();
        let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("data/can/bench-signals.toml");
        let from_file = SignalMap::load(&path).unwrap();
        assert_eq!(built_in.inputs.tiss, from_file.inputs.tiss);
        assert_eq!(built_in.outputs.currents, from_file.outputs.currents);
        assert_eq!(built_in.db.messages.len(), from_file.db.messages.len());
        assert_eq!(built_in.dbc_path, PathBuf::from(BUILT_IN_DBC));
    }
}
