//! Reads a recording from MDF4 (`.mf4`, as calibration tools and asammdf write it) directly,
//! through the `mf4-rs` crate (compressed data blocks inflated first, `mdf_inflate`): each schema column is the channel the channel map names (or
//! the channel of the column's own name), in the column's unit, with the channel's
//! conversion applied. Channels may sit in groups of different rates: the TISS channel's
//! time base is the recording's, continuous channels are interpolated onto it, the gear
//! command and the brake switch hold their last sample. Errors name the file, the channel
//! and the sample.

use std::path::Path;

use mf4_rs::api::mdf::MDF;

use super::channel_map::ChannelMap;
use super::csv_reader::{
    assemble, time_step_problem, unit_plausibility, value_problem, wanted_columns, Found,
    MAX_ERRORS,
};
use super::schema::{to_si, Column};
use super::{Recording, RecordingErrors};

/// One channel's samples with their own time stamps.
pub(crate) struct Series {
    pub(crate) time_s: Vec<f64>,
    pub(crate) values: Vec<f64>,
}

/// `series` at the times `t`: linear between samples, or the last sample for events.
pub(crate) fn onto(series: &Series, t: &[f64], hold: bool) -> Vec<f64> {
    let (ts, vs) = (&series.time_s, &series.values);
    let mut i = 0;
    t.iter()
        .map(|&x| {
            while i + 1 < ts.len() && ts[i + 1] <= x {
                i += 1;
            }
            if hold || i + 1 >= ts.len() || x <= ts[i] {
                vs[i]
            } else {
                let f = (x - ts[i]) / (ts[i + 1] - ts[i]);
                vs[i] + f * (vs[i + 1] - vs[i])
            }
        })
        .collect()
}

/// The library's message with the file's raw bytes it quotes shown as `?` (not as control
/// characters and replacement glyphs on the user's terminal).
pub(crate) fn printable(e: &dyn std::fmt::Display) -> String {
    e.to_string()
        .chars()
        .map(|c| {
            if c.is_control() || c == '\u{FFFD}' {
                '?'
            } else {
                c
            }
        })
        .collect()
}

/// Whether every channel group's records fit in the file: a hostile record count made the
/// MDF4 library reserve room for it before reading (found by `tests/tests/fuzz.rs`).
pub(crate) fn records_fit(mdf: &MDF, file_len: u64) -> Result<(), String> {
    for (i, g) in mdf.channel_groups().iter().enumerate() {
        let cg = &g.raw_channel_group().block;
        let id_len = u64::from(g.raw_data_group().block.record_id_len);
        let record = id_len + u64::from(cg.samples_byte_nr) + u64::from(cg.invalidation_bytes_nr);
        let needed = cg.cycles_nr.checked_mul(record.max(1));
        if needed.is_none_or(|n| n > file_len) {
            return Err(format!(
                "channel group {}: {} records of {record} bytes do not fit in the file's {file_len} bytes",
                i + 1,
                cg.cycles_nr
            ));
        }
    }
    Ok(())
}

/// What reading one channel gave.
pub(crate) enum Read {
    /// The file has no channel of that name.
    Absent,
    /// It has, but it cannot be read (the error is in the list).
    Unreadable,
    /// Its samples, every bad one reported in the list.
    Series(Series),
}

/// The samples of `channel` (`label` names it in errors) with their own time stamps; a
/// sample that is not finite, a time that does not increase and what `problem` finds in a
/// value go into `errors`, three per channel.
pub(crate) fn read_channel(
    mdf: &MDF,
    source: &str,
    channel: &str,
    label: &str,
    problem: impl Fn(f64) -> Option<String>,
    errors: &mut Vec<String>,
) -> Read {
    let signal = match mdf.signal(channel) {
        Ok(Some(s)) => s,
        Ok(None) => return Read::Absent,
        Err(e) => {
            errors.push(format!("{source}: {label}: cannot decode: {e}"));
            return Read::Unreadable;
        }
    };
    if !signal.has_timestamps() || signal.timestamps.len() != signal.values.len() {
        errors.push(format!("{source}: {label}: has no time stamps of its own"));
        return Read::Unreadable;
    }
    let values = signal.values_f64();
    let mut bad = 0;
    for (k, (&t, &v)) in signal.timestamps.iter().zip(&values).enumerate() {
        let found = if !v.is_finite() {
            Some(format!("expected a finite number, got {v}"))
        } else if !t.is_finite() || (k > 0 && t <= signal.timestamps[k - 1]) {
            Some(format!("time stamps must increase, got {t} s"))
        } else {
            problem(v)
        };
        if let Some(p) = found {
            if bad < 3 {
                errors.push(format!("{source}: {label}, sample {k} (t = {t} s): {p}"));
            }
            bad += 1;
        }
    }
    Read::Series(Series {
        time_s: signal.timestamps.clone(),
        values,
    })
}

/// Reads and checks an MDF4 recording.
pub fn read_mf4(path: &Path, map: &ChannelMap) -> Result<Recording, RecordingErrors> {
    let source = path.display().to_string();
    let bytes = crate::toml_source::read_at_most(path, super::MAX_RECORDING_BYTES)
        .map_err(|e| vec![format!("{source}: cannot read: {e}")])?;
    let bytes = super::mdf_inflate::inflate(bytes)
        .map_err(|e| vec![format!("{source}: compressed MDF4 data: {e}")])?;
    let file_len = bytes.len() as u64;
    let mdf = MDF::from_bytes(bytes)
        .map_err(|e| vec![format!("{source}: cannot read as MDF4: {}", printable(&e))])?;
    records_fit(&mdf, file_len).map_err(|e| vec![format!("{source}: {e}")])?;
    let names: Vec<String> = mdf
        .channel_groups()
        .iter()
        .flat_map(|g| g.channels())
        .filter_map(|c| c.name().ok().flatten())
        .collect();
    let mut errors = Vec::new();
    let mut found = Vec::new();
    let mut raw: Vec<Series> = Vec::new();
    for (column, name, required, min, max) in wanted_columns() {
        if column == Column::Time {
            // Time comes from each channel group's master.
            continue;
        }
        let channel = map
            .channels
            .get(&name)
            .cloned()
            .unwrap_or_else(|| name.clone());
        let label = if channel == name {
            format!("channel `{channel}`")
        } else {
            format!("channel `{channel}` ({name})")
        };
        let f = Found {
            column,
            name: name.clone(),
            index: found.len(),
            min,
            max,
        };
        match read_channel(
            &mdf,
            &source,
            &channel,
            &label,
            |v| value_problem(&f, v),
            &mut errors,
        ) {
            Read::Absent => {
                if required {
                    errors.push(format!(
                        "{source}: missing {label}, required (the file has: {})",
                        names.join(", ")
                    ));
                }
            }
            Read::Unreadable => {}
            Read::Series(s) => {
                found.push(f);
                raw.push(s);
            }
        }
    }
    if !errors.is_empty() {
        return Err(errors.into());
    }
    let base = found
        .iter()
        .position(|f| f.column == Column::Tiss)
        .expect("tiss_rpm is required");
    let time = raw[base].time_s.clone();
    if time.len() < 2 {
        return Err(vec![format!("{source}: expected at least two samples")].into());
    }
    let steps: Vec<String> = time
        .windows(2)
        .filter_map(|w| time_step_problem(w[0], w[1]))
        .take(MAX_ERRORS)
        .map(|why| format!("{source}: the time of `tiss_rpm`: {why}"))
        .collect();
    if !steps.is_empty() {
        return Err(steps.into());
    }
    let series: Vec<Vec<f64>> = found
        .iter()
        .zip(&raw)
        .map(|(f, s)| {
            onto(
                s,
                &time,
                matches!(f.column, Column::GearCmd | Column::BrakeOn),
            )
        })
        .collect();
    // In SI from here on, as the CSV reader's columns are: the unit checks expect it.
    let mut si: Vec<Vec<f64>> = found
        .iter()
        .zip(series)
        .map(|(f, s)| s.into_iter().map(|v| to_si(f.column, v)).collect())
        .collect();
    let problems = unit_plausibility(&found, &si, |f| {
        let channel = map.channels.get(&f.name).unwrap_or(&f.name);
        format!("{source}: channel `{channel}` ({})", f.name)
    });
    if !problems.is_empty() {
        return Err(problems.into());
    }
    found.push(Found {
        column: Column::Time,
        name: "time_s".into(),
        index: found.len(),
        min: f64::MIN,
        max: f64::MAX,
    });
    si.push(time);
    Ok(assemble(&source, &found, si))
}

/// Reads a recording by its extension: `.mf4` as MDF4, anything else as CSV.
pub fn read_recording(path: &Path, map: &ChannelMap) -> Result<Recording, RecordingErrors> {
    let mf4 = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("mf4") || e.eq_ignore_ascii_case("mdf"));
    if mf4 {
        read_mf4(path, map)
    } else {
        super::csv_reader::read_csv(path, map)
    }
}
