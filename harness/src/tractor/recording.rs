//! A tractor's recording: a CSV whose header names the tractor trace's columns
//! ([`super::signals`]; a trace the bench wrote is one), one row per sample; or an MDF 4
//! file of those channels ([`super::recording_mdf`]); in either, a channel map may name the
//! recorder's channels for the trace's columns. It must carry
//! what drives the plant (the TCU's twelve valve currents and range command, the driver's
//! target engine speed) and may carry the field's inputs (grade, draft, brake, the key) and
//! any of the measured signals a play-back compares (speeds, pressures, sleeve positions).
//! Columns the tractor's trace does not know are ignored; a number that is not finite, time
//! that does not increase, and a missing column that drives the plant are errors naming the
//! file, line, column and what was expected, every one at once (up to a limit).

use std::path::Path;

use super::signals::{self as sig, TractorSignalId, TRACTOR_SIGNALS};
use crate::measured::channel_map::ChannelMap;
use crate::toml_source::{LoadErrors, SourceText};

/// Errors reported before giving up.
const MAX_ERRORS: usize = 20;
/// The largest recording read, bytes (about 40 minutes of a full trace at 1 ms).
const MAX_BYTES: u64 = 2 << 30;

/// The columns that drive the plant: a recording without one cannot be played back.
pub const DRIVING: [TractorSignalId; 14] = [
    sig::FWD_MA,
    sig::FWD_MA + 1,
    sig::FWD_MA + 2,
    sig::FWD_MA + 3,
    sig::SYNC13_A_MA,
    sig::SYNC13_A_MA + 1,
    sig::SYNC13_A_MA + 2,
    sig::SYNC13_A_MA + 3,
    sig::SYNC13_A_MA + 4,
    sig::SYNC13_A_MA + 5,
    sig::SYNC13_A_MA + 6,
    sig::SYNC13_A_MA + 7,
    sig::RANGE_CMD,
    sig::ENGINE_TARGET_RPM,
];

/// A tractor recording: time and whichever of the trace's columns it has, in the trace's
/// user units.
#[derive(Debug, Clone, PartialEq)]
pub struct TractorRecording {
    pub source: String,
    pub time_s: Vec<f64>,
    /// By the trace's signal id; `None` where the recording lacks the column.
    columns: Vec<Option<Vec<f64>>>,
}

impl TractorRecording {
    pub fn len(&self) -> usize {
        self.time_s.len()
    }

    pub fn is_empty(&self) -> bool {
        self.time_s.is_empty()
    }

    /// A column, when the recording has it.
    pub fn column(&self, id: TractorSignalId) -> Option<&[f64]> {
        self.columns.get(id).and_then(|c| c.as_deref())
    }

    /// A column's value at row `k`, or `default` when the recording lacks the column.
    pub fn at(&self, id: TractorSignalId, k: usize, default: f64) -> f64 {
        self.column(id).map_or(default, |c| c[k])
    }

    /// The same recording with column `id` holding `values` (one per sample).
    pub fn with_column(mut self, id: TractorSignalId, values: Vec<f64>) -> TractorRecording {
        assert_eq!(values.len(), self.len(), "a value per sample");
        self.columns[id] = Some(values);
        self
    }

    /// Reads and checks the CSV at `path`.
    pub fn read(path: &Path) -> Result<TractorRecording, Vec<String>> {
        Self::read_mapped(path, &ChannelMap::default())
    }

    /// Reads a recording by its extension (`.mf4` or `.mdf` as MDF 4, anything else as
    /// CSV), its channels named as `map` says.
    pub fn read_mapped(path: &Path, map: &ChannelMap) -> Result<TractorRecording, Vec<String>> {
        let mf4 = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("mf4") || e.eq_ignore_ascii_case("mdf"));
        if mf4 {
            return super::recording_mdf::read_mf4(path, map);
        }
        let src = SourceText::read_at_most(path, "tractor recording", MAX_BYTES)
            .map_err(|e| vec![e.to_string()])?;
        Self::parse_mapped(&path.display().to_string(), src.text(), map)
    }

    /// A channel map for a tractor's recording: `[channels]`, each key a column of the
    /// tractor's trace, each value the recorder's channel name.
    pub fn load_channel_map(path: &Path) -> Result<ChannelMap, LoadErrors> {
        let src = SourceText::read(path, "channel map")?;
        let known: Vec<String> = TRACTOR_SIGNALS.iter().map(|s| s.name.to_string()).collect();
        ChannelMap::parse_for(src.text(), &path.display().to_string(), &known)
    }

    /// A recording of these columns (by the trace's signal id; the time's among them).
    pub(super) fn from_columns(
        source: String,
        time_s: Vec<f64>,
        columns: Vec<Option<Vec<f64>>>,
    ) -> TractorRecording {
        TractorRecording {
            source,
            time_s,
            columns,
        }
    }

    /// Parses CSV text; `source` names it in errors.
    pub fn parse(source: &str, text: &str) -> Result<TractorRecording, Vec<String>> {
        Self::parse_mapped(source, text, &ChannelMap::default())
    }

    /// [`TractorRecording::parse`] with the header's names as `map` renames them.
    pub fn parse_mapped(
        source: &str,
        text: &str,
        map: &ChannelMap,
    ) -> Result<TractorRecording, Vec<String>> {
        let mut reader = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .flexible(false)
            .from_reader(text.as_bytes());
        let headers = reader
            .headers()
            .map_err(|e| vec![format!("{source}:1:1: cannot read the header row: {e}")])?
            .clone();
        // Each known column's field index.
        let mut field: Vec<Option<usize>> = vec![None; TRACTOR_SIGNALS.len()];
        let mut errors = Vec::new();
        for (i, h) in headers.iter().enumerate() {
            let h = map.bench_name(h);
            if let Some(id) = TRACTOR_SIGNALS.iter().position(|s| s.name == h) {
                if field[id].is_some() {
                    errors.push(format!("{source}:1:{}: column `{h}` appears twice", i + 1));
                }
                field[id] = Some(i);
            }
        }
        let mut missing: Vec<&str> = std::iter::once(sig::TIME_S)
            .chain(DRIVING)
            .filter(|&id| field[id].is_none())
            .map(|id| TRACTOR_SIGNALS[id].name)
            .collect();
        missing.dedup();
        if !missing.is_empty() {
            errors.push(format!(
                "{source}:1:1: the header lacks {} (the columns that drive the tractor's \
                 plant: time_s, the twelve valve currents *_ma, range_cmd, engine_target_rpm)",
                missing.join(", ")
            ));
        }
        if !errors.is_empty() {
            return Err(errors);
        }
        let mut columns: Vec<Option<Vec<f64>>> =
            field.iter().map(|f| f.map(|_| Vec::new())).collect();
        let mut last_time: Option<f64> = None;
        for record in reader.records() {
            if errors.len() >= MAX_ERRORS {
                errors.push(format!("{source}: more errors not shown"));
                break;
            }
            let record = match record {
                Ok(r) => r,
                Err(e) => {
                    let line = e.position().map_or(0, |p| p.line());
                    errors.push(format!("{source}:{line}:1: {e}"));
                    continue;
                }
            };
            let line = record.position().map_or(0, |p| p.line());
            for (id, f) in field.iter().enumerate() {
                let Some(i) = *f else { continue };
                let raw = record.get(i).unwrap_or("");
                let at = format!(
                    "{source}:{line}:{}: column `{}`",
                    i + 1,
                    TRACTOR_SIGNALS[id].name
                );
                let v = match raw.parse::<f64>() {
                    Ok(v) if v.is_finite() => v,
                    _ => {
                        errors.push(format!("{at}: expected a finite number, got `{raw}`"));
                        continue;
                    }
                };
                if id == sig::TIME_S {
                    if let Some(t0) = last_time.filter(|&t0| v <= t0) {
                        errors.push(format!(
                            "{at}: expected a time after the row before's {t0}, got {v}"
                        ));
                    }
                    last_time = Some(v);
                }
                if let Some(c) = columns[id].as_mut() {
                    c.push(v);
                }
            }
        }
        if !errors.is_empty() {
            return Err(errors);
        }
        let time_s = columns[sig::TIME_S].take().unwrap_or_default();
        if time_s.len() < 2 {
            return Err(vec![format!(
                "{source}:{}:1: expected at least two rows of samples, got {}",
                time_s.len() + 2,
                time_s.len()
            )]);
        }
        Ok(TractorRecording {
            source: source.to_string(),
            time_s,
            columns,
        })
    }
}
