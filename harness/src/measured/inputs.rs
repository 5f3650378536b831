//! What `replay`, `fit` and `diagnose` load before they run: the vehicle file (validated into
//! the plant's parameters, and kept as the TOML table estimation edits, from one reading), the
//! channel map and the recording. Every problem is a located message; nothing runs on bad
//! input.

use std::path::Path;

use plant::VehicleParams;

use super::channel_map::ChannelMap;
use super::mdf_reader::read_recording;
use super::Recording;
use crate::replay::playback::CurrentSource;
use crate::toml_source::SourceText;

/// A vehicle and a recording, ready for play-back.
pub struct MeasuredInputs {
    pub params: VehicleParams,
    /// The vehicle file as the TOML table estimation edits.
    pub base: toml::Table,
    pub recording: Recording,
}

impl MeasuredInputs {
    /// Loads `vehicle`, the channel `map` (if any) and the recording `data` (CSV, or MDF4
    /// by its `.mf4` ending); `currents` is checked against what the recording holds.
    pub fn load(
        vehicle: &Path,
        data: &Path,
        map: Option<&Path>,
        currents: Option<CurrentSource>,
    ) -> Result<MeasuredInputs, Vec<String>> {
        let src = SourceText::read(vehicle, "vehicle file").map_err(|e| vec![e.to_string()])?;
        let params = crate::vehicle_file::vehicle_from(&src)?;
        let base: toml::Table = src.deserialize().map_err(|e| vec![e.to_string()])?;
        let map = match map {
            Some(p) => ChannelMap::load(p)?,
            None => ChannelMap::default(),
        };
        let recording = read_recording(data, &map)?;
        if currents == Some(CurrentSource::Recorded) && !recording.has_all_currents() {
            return Err(vec![format!(
                "{}: --currents recorded needs all six <element>_current_ma columns",
                data.display()
            )]);
        }
        Ok(MeasuredInputs {
            params,
            base,
            recording,
        })
    }
}
