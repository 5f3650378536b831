//! The replay figure of `shiftbench perf --replay DATA --vehicle FILE`: wall time of
//! `shiftbench replay`'s work on a recording (resampling, play-back through the plant at 1 ms,
//! regimes, metrics), best and median of several runs; reading the CSV is timed apart.

use std::path::Path;
use std::time::{Duration, Instant};

use crate::measured::channel_map::ChannelMap;
use crate::measured::csv_reader::read_csv;
use crate::replay::{replay, ReplayOptions};

/// Measured replay figures.
#[derive(Debug, Clone)]
pub struct ReplayBench {
    pub duration_s: f64,
    pub rows: usize,
    pub read: Duration,
    pub best: Duration,
    pub median: Duration,
}

impl ReplayBench {
    pub fn render(&self) -> String {
        format!(
            "replay of a {:.0} s recording ({} rows): read {:.1} ms; replay best {:.1} ms, median {:.1} ms ({:.0}x real time)\n",
            self.duration_s,
            self.rows,
            self.read.as_secs_f64() * 1e3,
            self.best.as_secs_f64() * 1e3,
            self.median.as_secs_f64() * 1e3,
            self.duration_s / self.best.as_secs_f64()
        )
    }
}

/// Times `repeat` replays of `data` through `vehicle`.
pub fn run(data: &Path, vehicle: &Path, repeat: usize) -> Result<ReplayBench, String> {
    let params = crate::vehicle_file::load_vehicle(vehicle).map_err(|e| e.to_string())?;
    let t0 = Instant::now();
    let rec = read_csv(data, &ChannelMap::default()).map_err(|e| e.to_string())?;
    let read = t0.elapsed();
    let mut times = Vec::new();
    for _ in 0..repeat.max(1) {
        let t0 = Instant::now();
        let r = replay(&rec, &params, &ReplayOptions::default());
        times.push(t0.elapsed());
        if let Some(e) = r.report.error {
            return Err(format!("the replay diverged: {e}"));
        }
    }
    times.sort();
    Ok(ReplayBench {
        duration_s: rec.duration_s(),
        rows: rec.len(),
        read,
        best: times[0],
        median: times[times.len() / 2],
    })
}

/// Wall time of one `diagnose` of `data` against `vehicle` (every candidate, four folds).
pub fn run_diagnose(
    data: &Path,
    vehicle: &Path,
) -> Result<(f64, Duration, crate::diagnose::Verdict), String> {
    let text = std::fs::read_to_string(vehicle).map_err(|e| e.to_string())?;
    let base: toml::Table = text.parse().map_err(|e: toml::de::Error| e.to_string())?;
    let rec = read_csv(data, &ChannelMap::default()).map_err(|e| e.to_string())?;
    let t0 = Instant::now();
    let r = crate::diagnose::diagnose(
        &rec,
        &vehicle.display().to_string(),
        base,
        crate::replay::playback::Sources::default(),
    )
    .map_err(|e| e.to_string())?;
    Ok((rec.duration_s(), t0.elapsed(), r.verdict))
}
