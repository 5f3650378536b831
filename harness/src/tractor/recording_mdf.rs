//! A tractor's recording in MDF 4 (`.mf4`, as the bench's own trace and calibration tools
//! write it): each of the tractor trace's columns is the channel of its name, or the channel
//! the channel map names for it. Channels may sit in groups of other rates: the time base is
//! the group's of the FWD clutch current (the first column that drives the plant); the others
//! are interpolated onto it, and codes (the range command, phases, buttons) hold their last
//! sample. Errors name the file, the channel and the sample.

use std::path::Path;

use mf4_rs::api::mdf::MDF;

use super::recording::{TractorRecording, DRIVING};
use super::signals::{is_code, TIME_S, TRACTOR_SIGNALS};
use crate::measured::channel_map::ChannelMap;
use crate::measured::mdf_reader::{onto, printable, read_channel, records_fit, Read, Series};

/// Reads and checks an MDF 4 tractor recording.
pub(super) fn read_mf4(path: &Path, map: &ChannelMap) -> Result<TractorRecording, Vec<String>> {
    let source = path.display().to_string();
    let bytes = crate::toml_source::read_at_most(path, crate::measured::MAX_RECORDING_BYTES)
        .map_err(|e| vec![format!("{source}: cannot read: {e}")])?;
    let bytes = crate::measured::mdf_inflate::inflate(bytes)
        .map_err(|e| vec![format!("{source}: compressed MDF4 data: {e}")])?;
    let file_len = bytes.len() as u64;
    let mdf = MDF::from_bytes(bytes)
        .map_err(|e| vec![format!("{source}: cannot read as MDF4: {}", printable(&e))])?;
    records_fit(&mdf, file_len).map_err(|e| vec![format!("{source}: {e}")])?;
    let mut names: Vec<String> = mdf
        .channel_groups()
        .iter()
        .flat_map(|g| g.channels())
        .filter_map(|c| c.name().ok().flatten())
        .collect();
    names.sort();
    names.dedup();
    let mut errors = Vec::new();
    let mut missing = Vec::new();
    let mut series: Vec<Option<Series>> = (0..TRACTOR_SIGNALS.len()).map(|_| None).collect();
    for (id, signal) in TRACTOR_SIGNALS.iter().enumerate() {
        if id == TIME_S {
            continue;
        }
        let name = signal.name;
        let channel = map
            .channels
            .get(name)
            .cloned()
            .unwrap_or_else(|| name.to_string());
        let label = if channel == name {
            format!("channel `{channel}`")
        } else {
            format!("channel `{channel}` ({name})")
        };
        match read_channel(&mdf, &source, &channel, &label, |_| None, &mut errors) {
            Read::Absent if DRIVING.contains(&id) => missing.push(if channel == name {
                format!("`{channel}`")
            } else {
                format!("`{channel}` ({name})")
            }),
            Read::Absent | Read::Unreadable => {}
            Read::Series(found) => series[id] = Some(found),
        }
    }
    if !missing.is_empty() {
        errors.insert(
            0,
            format!(
                "{source}: missing {} {}, which {} the tractor's plant (the file has: {}; a \
                 channel map names a recorder's channels for the trace's columns)",
                if missing.len() == 1 {
                    "channel"
                } else {
                    "channels"
                },
                missing.join(", "),
                if missing.len() == 1 {
                    "drives"
                } else {
                    "drive"
                },
                names.join(", ")
            ),
        );
    }
    if !errors.is_empty() {
        return Err(errors);
    }
    let time_s = series[DRIVING[0]]
        .as_ref()
        .expect("a driving channel is present")
        .time_s
        .clone();
    if time_s.len() < 2 {
        return Err(vec![format!(
            "{source}: expected at least two samples of `{}`, got {}",
            TRACTOR_SIGNALS[DRIVING[0]].name,
            time_s.len()
        )]);
    }
    let columns = series
        .iter()
        .enumerate()
        .map(|(id, s)| {
            if id == TIME_S {
                None
            } else {
                s.as_ref().map(|s| onto(s, &time_s, is_code(id)))
            }
        })
        .collect();
    Ok(TractorRecording::from_columns(source, time_s, columns))
}
