//! The arguments `replay`, `fit` and `diagnose` share, and what they load.

use std::path::PathBuf;
use std::process::ExitCode;

use harness::measured::inputs::MeasuredInputs;
use harness::replay::playback::{ConverterSource, CurrentSource, EngineSource, Sources};
use harness::replay::ReplayOptions;
use harness::report::{write_atomic, write_files};

use crate::common::invalid;

/// What drives the model's engine.
#[derive(Clone, Copy, clap::ValueEnum)]
pub enum EngineArg {
    /// The recorded engine speed.
    Speed,
    /// The recorded ECM torque.
    Torque,
}

/// What drives the converter clutch with the reference TCM.
#[derive(Clone, Copy, clap::ValueEnum)]
pub enum TccArg {
    /// As recorded: applied where the recorded engine and turbine turn together.
    Recorded,
    /// The reference TCM's own lock-up schedule.
    Schedule,
}

/// Where the solenoid currents come from.
#[derive(Clone, Copy, clap::ValueEnum)]
pub enum CurrentsArg {
    /// Recorded if all six are, else the reference TCM executing the recorded gear.
    Auto,
    /// The reference TCM executing the recorded gear.
    Tcm,
    /// The recorded currents (all six needed).
    Recorded,
}

/// The recording, the vehicle file and how to play one through the other.
#[derive(clap::Args)]
pub struct InputArgs {
    /// Vehicle file of the model.
    #[arg(long)]
    pub vehicle: PathBuf,
    /// The recording: CSV with the documented columns, or MDF4 (`.mf4`) with `--map`.
    #[arg(long)]
    pub data: PathBuf,
    /// Channel map: recorder channel names to bench columns (TOML `[channels]`).
    #[arg(long)]
    pub map: Option<PathBuf>,
    /// What drives the engine.
    #[arg(long, value_enum, default_value_t = EngineArg::Speed)]
    pub engine: EngineArg,
    /// Where the solenoid currents come from.
    #[arg(long, value_enum, default_value_t = CurrentsArg::Auto)]
    pub currents: CurrentsArg,
    /// What drives the converter clutch when the reference TCM drives the hydraulics.
    #[arg(long, value_enum, default_value_t = TccArg::Recorded)]
    pub tcc: TccArg,
}

/// The inputs and where the reports go.
#[derive(clap::Args)]
pub struct MeasuredArgs {
    #[command(flatten)]
    pub input: InputArgs,
    /// Write the report as JSON here.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Write the report, its JSON and its plots into this directory.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

impl std::ops::Deref for MeasuredArgs {
    type Target = InputArgs;
    fn deref(&self) -> &InputArgs {
        &self.input
    }
}

impl InputArgs {
    pub fn engine(&self) -> EngineSource {
        match self.engine {
            EngineArg::Speed => EngineSource::Speed,
            EngineArg::Torque => EngineSource::Torque,
        }
    }

    /// `None`: decided by what the recording holds.
    pub fn currents(&self) -> Option<CurrentSource> {
        match self.currents {
            CurrentsArg::Auto => None,
            CurrentsArg::Tcm => Some(CurrentSource::ReferenceTcm),
            CurrentsArg::Recorded => Some(CurrentSource::Recorded),
        }
    }

    /// What the play-back takes from the recording.
    pub fn sources(&self) -> Sources {
        Sources {
            engine: self.engine(),
            currents: self.currents(),
            converter: match self.tcc {
                TccArg::Recorded => ConverterSource::Recorded,
                TccArg::Schedule => ConverterSource::Schedule,
            },
            ..Sources::default()
        }
    }

    pub fn replay_options(&self) -> ReplayOptions {
        ReplayOptions {
            sources: self.sources(),
            ..ReplayOptions::default()
        }
    }

    /// Vehicle, channel map and recording; every problem printed, exit code 2.
    pub fn load(&self) -> Result<MeasuredInputs, ExitCode> {
        MeasuredInputs::load(
            &self.vehicle,
            &self.data,
            self.map.as_deref(),
            self.currents() == Some(CurrentSource::Recorded),
        )
        .map_err(|e| invalid(e.lines()))
    }

    /// Another recording (`--baseline`) through the same channel map.
    pub fn load_recording(
        &self,
        data: &std::path::Path,
    ) -> Result<harness::measured::Recording, ExitCode> {
        let map = match &self.map {
            Some(p) => harness::measured::channel_map::ChannelMap::load(p)
                .map_err(|e| invalid(e.lines()))?,
            None => Default::default(),
        };
        harness::measured::mdf_reader::read_recording(data, &map).map_err(|e| invalid(e.0))
    }
}

impl MeasuredArgs {
    /// Writes `json` to `--json` and `files` into `--out`, each atomically.
    pub fn write(&self, json: &str, files: &[(String, String)]) -> Result<(), ExitCode> {
        if let Some(path) = &self.json {
            write_atomic(path, json.as_bytes())
                .map_err(|e| invalid([format!("cannot write {}: {e}", path.display())]))?;
        }
        if let Some(dir) = &self.out {
            write_files(dir, files).map_err(|e| invalid([e]))?;
        }
        Ok(())
    }
}

/// The candidate causes diagnose and calibrate choose among.
#[derive(clap::Args)]
pub struct CandidateArgs {
    /// Candidates of your own (TOML: `[[candidate]]` with `name`, `description` and
    /// `[[candidate.parameter]]` of `key`, `min`, `max`, `start?`), tried with the built-in
    /// ones.
    #[arg(long)]
    candidates: Option<PathBuf>,
}

impl CandidateArgs {
    /// The built-in candidates and the file's, checked against the vehicle file `base`.
    pub fn load(
        &self,
        base: &toml::Table,
    ) -> Result<Vec<harness::diagnose::candidates::Candidate>, ExitCode> {
        match &self.candidates {
            None => Ok(harness::diagnose::candidates::builtin()),
            Some(path) => {
                harness::diagnose::user_candidates::load(path, base).map_err(|e| invalid(e.lines()))
            }
        }
    }
}
