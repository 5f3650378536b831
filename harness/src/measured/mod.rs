//! Measured vehicle data: a recording of the play-back inputs (the Delphi paper's table 2)
//! and the outputs the model is judged against, in SI, on one time base.
//!
//! - [`schema`]: the documented columns (name with unit, required or optional, conversion).
//! - [`channel_map`]: recorder channel names to bench columns (TOML).
//! - [`csv_reader`]: a CSV recording, with errors that name the column and the row.
//! - [`mdf_reader`]: an MDF4 recording (`.mf4`), channels renamed by the channel map.
//! - [`resample`]: onto the bench's fixed step.
//! - [`inputs`]: a vehicle file and a recording loaded together, as replay, fit and diagnose
//!   take them.

/// Largest recording file read (CSV or MDF4), bytes: hours of a car's bus at 10 ms are a
/// few hundred MB.
pub const MAX_RECORDING_BYTES: u64 = 2 << 30;

pub mod channel_map;
pub mod csv_reader;
pub mod inputs;
pub mod mdf_inflate;
pub mod mdf_reader;
pub mod resample;
pub mod schema;

use contract::io::SOLENOID_COUNT;

/// Why a recording could not be read: every problem found, each naming the file and the row
/// and column (CSV) or the channel and sample (MDF4).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{}", .0.join("\n"))]
pub struct RecordingErrors(pub Vec<String>);

impl From<Vec<String>> for RecordingErrors {
    fn from(errors: Vec<String>) -> Self {
        RecordingErrors(errors)
    }
}

impl std::ops::Deref for RecordingErrors {
    type Target = [String];
    fn deref(&self) -> &[String] {
        &self.0
    }
}

/// A recording in SI units. Every series has one value per `time_s` sample.
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    /// Where it came from (for messages and reports).
    pub source: String,
    /// Sample times, s, strictly increasing.
    pub time_s: Vec<f64>,
    pub throttle_frac: Vec<f64>,
    /// Commanded gear (0 neutral, -1 reverse), as recorded.
    pub gear_cmd: Vec<i8>,
    pub brake_on: Vec<bool>,
    /// Engine torque as the ECM reports it, N m.
    pub engine_torque_nm: Vec<f64>,
    pub engine_rad_s: Vec<f64>,
    /// The calculated brake torque at the wheels, N m.
    pub brake_torque_nm: Vec<f64>,
    pub tiss_rad_s: Vec<f64>,
    pub toss_rad_s: Vec<f64>,
    pub speed_mps: Vec<f64>,
    /// Optional: transmission fluid temperature, °C.
    pub tft_c: Option<Vec<f64>>,
    /// Optional: road grade as rise over run.
    pub grade_frac: Option<Vec<f64>>,
    /// Optional: solenoid currents, A, indexed like `contract::io::Solenoid`.
    pub current_a: [Option<Vec<f64>>; SOLENOID_COUNT],
    /// Optional: element apply-chamber pressures, kPa, indexed like the currents.
    pub pressure_kpa: [Option<Vec<f64>>; SOLENOID_COUNT],
}

impl Recording {
    pub fn len(&self) -> usize {
        self.time_s.len()
    }

    pub fn is_empty(&self) -> bool {
        self.time_s.is_empty()
    }

    /// Recorded duration, s.
    pub fn duration_s(&self) -> f64 {
        match (self.time_s.first(), self.time_s.last()) {
            (Some(a), Some(b)) => b - a,
            _ => 0.0,
        }
    }

    /// Distance driven from the first sample to each sample, m (the recorded vehicle speed
    /// integrated by the trapezoid rule; where a road section is along the route).
    pub fn distance_m(&self) -> Vec<f64> {
        let mut d = 0.0;
        let mut out = Vec::with_capacity(self.len());
        for k in 0..self.len() {
            if k > 0 {
                let dt = self.time_s[k] - self.time_s[k - 1];
                d += 0.5 * dt * (self.speed_mps[k] + self.speed_mps[k - 1]);
            }
            out.push(d);
        }
        out
    }

    /// Whether every solenoid current was recorded.
    pub fn has_all_currents(&self) -> bool {
        self.current_a.iter().all(Option::is_some)
    }
}
