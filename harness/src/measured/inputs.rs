//! What `replay`, `fit` and `diagnose` load before they run: the vehicle file (validated into
//! the plant's parameters, and kept as the TOML table estimation edits, from one reading), the
//! channel map and the recording. Every problem is a located message; nothing runs on bad
//! input.

use std::path::Path;

use plant::VehicleParams;

use super::channel_map::ChannelMap;
use super::mdf_reader::read_recording;
use super::{Recording, RecordingErrors};
use crate::toml_source::{LoadErrors, SourceText};

/// Why the inputs could not be loaded.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum InputError {
    /// The vehicle file or the channel map.
    #[error(transparent)]
    File(#[from] LoadErrors),
    #[error(transparent)]
    Recording(#[from] RecordingErrors),
    /// The recording lacks what the options ask of it.
    #[error("{0}")]
    Options(String),
}

impl InputError {
    /// Each problem as shown, one per line.
    pub fn lines(&self) -> Vec<String> {
        match self {
            InputError::File(e) => e.lines(),
            InputError::Recording(e) => e.0.clone(),
            InputError::Options(e) => vec![e.clone()],
        }
    }
}

/// A vehicle and a recording, ready for play-back.
pub struct MeasuredInputs {
    pub params: VehicleParams,
    /// The vehicle file as the TOML table estimation edits.
    pub base: toml::Table,
    pub recording: Recording,
}

impl MeasuredInputs {
    /// Loads `vehicle`, the channel `map` (if any) and the recording `data` (CSV, or MDF4
    /// by its `.mf4` ending); with `need_currents` the recording must hold every solenoid
    /// current (play-back of the recorded currents).
    pub fn load(
        vehicle: &Path,
        data: &Path,
        map: Option<&Path>,
        need_currents: bool,
    ) -> Result<MeasuredInputs, InputError> {
        let src = SourceText::read(vehicle, "vehicle file").map_err(LoadErrors::from)?;
        let params = crate::vehicle_file::vehicle_from(&src)?;
        let base: toml::Table = src.deserialize().map_err(LoadErrors::from)?;
        let map = match map {
            Some(p) => ChannelMap::load(p)?,
            None => ChannelMap::default(),
        };
        let recording = read_recording(data, &map)?;
        if need_currents && !recording.has_all_currents() {
            return Err(InputError::Options(format!(
                "{}: --currents recorded needs all six <element>_current_ma columns",
                data.display()
            )));
        }
        Ok(MeasuredInputs {
            params,
            base,
            recording,
        })
    }
}
