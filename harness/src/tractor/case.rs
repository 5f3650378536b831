//! A tractor case as the bench runs it: the validated model of a tractor case file (its
//! powertrain description, the driver's and the field's inputs over time, the faults on the
//! TCU's pins, the checks). [`super::case_load`] builds it from the file; user units (rpm,
//! %, kN) are kept as the file states them and converted to SI where the case is run.

use std::path::PathBuf;

use fault_injection::tractor::TractorFault;

use super::signals::TractorSignalId;

/// The shuttle lever.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShuttleLever {
    Forward,
    Neutral,
    Reverse,
}

impl ShuttleLever {
    /// Names in case files.
    pub const NAMES: [&'static str; 3] = ["F", "N", "R"];

    pub fn parse(s: &str) -> Option<ShuttleLever> {
        Some(match s {
            "F" => ShuttleLever::Forward,
            "N" => ShuttleLever::Neutral,
            "R" => ShuttleLever::Reverse,
            _ => return None,
        })
    }

    /// The trace's code: 1, 0, -1.
    pub fn code(self) -> f64 {
        match self {
            ShuttleLever::Forward => 1.0,
            ShuttleLever::Neutral => 0.0,
            ShuttleLever::Reverse => -1.0,
        }
    }
}

/// Range lever names in case files, by position (creep, low, middle, high), and `none`.
pub const RANGE_NAMES: [&str; 4] = ["C", "L", "M", "H"];

/// The range lever position `s` names (`C`, `L`, `M`, `H`; `none` is `Some(None)`).
pub fn parse_range(s: &str) -> Option<Option<usize>> {
    if s == "none" {
        return Some(None);
    }
    RANGE_NAMES.iter().position(|r| *r == s).map(Some)
}

/// The driver's and the field's inputs at the start.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TractorInitial {
    pub engine_target_rpm: f64,
    pub shuttle: ShuttleLever,
    pub range: Option<usize>,
    pub grade_pct: f64,
    pub work_force_kn: f64,
    pub brake_nm: f64,
    /// The engine running at idle (else stopped: a start begins with the key).
    pub engine_running: bool,
}

impl Default for TractorInitial {
    /// Idle speed, the engine running, shuttle in neutral, range M, level, no draft, no
    /// brake.
    fn default() -> Self {
        TractorInitial {
            engine_target_rpm: 900.0,
            shuttle: ShuttleLever::Neutral,
            range: Some(2),
            grade_pct: 0.0,
            work_force_kn: 0.0,
            brake_nm: 0.0,
            engine_running: true,
        }
    }
}

/// One input a timeline event sets.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TractorInput {
    EngineTargetRpm(f64),
    Shuttle(ShuttleLever),
    Range(Option<usize>),
    /// A press of the upshift (true) or downshift (false) button.
    Shift {
        up: bool,
    },
    GradePct(f64),
    WorkForceKn(f64),
    BrakeNm(f64),
    /// The key held in start (true) or back at on.
    Key {
        start: bool,
    },
}

/// An input set at a time (a repeated event is expanded into one per time).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TractorEvent {
    pub at_s: f64,
    pub input: TractorInput,
}

/// How a signal bound holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// At every sample of the window.
    Always,
    /// At some sample of the window.
    Ever,
}

/// What a tractor check measures and holds against its limit.
#[derive(Debug, Clone, PartialEq)]
pub enum TractorCheckKind {
    /// In every steady gear, the engine-to-axle speed ratio against the one the powertrain
    /// description gives for the engaged shuttle clutch, main gear and range.
    RatioInGear { tolerance_pct: f64 },
    /// In every steady gear, the vehicle's speed against the engine's over that ratio.
    VehicleSpeedInGear { tolerance_pct: f64 },
    /// After each engagement of the shuttle, the engine back within `band_pct` of its
    /// target, for good, within `within_s`.
    EngineRecovery { within_s: f64, band_pct: f64 },
    /// Every handover between the odd and even clutches finds the gear the TCU shifts to
    /// engaged (by the plant's synchronizer) on the on-coming clutch's shaft.
    PreselectBeforeHandover,
    /// Every shift from its handover (the on-coming clutch's first current) to the TCU
    /// reporting the new gear within `max_s`.
    ShiftTime { max_s: f64 },
    /// Every synchronization (the cone from first contact to the teeth engaged) within
    /// `max_s`.
    SynchronizationTime { max_s: f64 },
    /// A sleeve held at its blocker ring for longer than `hold_s` (default 1 s): expected
    /// or not.
    SleeveBlocked { expect: bool, hold_s: f64 },
    /// The largest longitudinal acceleration in the window.
    PeakAccel {
        max_mps2: f64,
        window_s: Option<(f64, f64)>,
    },
    /// The largest acceleration of each shift (from its handover to the next or 2 s);
    /// with `rising_with_gear`, the upshifts' and the downshifts' peaks each grow with the
    /// gear (the seed's observation).
    ShiftShock {
        max_mps2: f64,
        rising_with_gear: bool,
    },
    /// The TCU reports this main gear engaged at some time.
    GearReached { gear: u8 },
    /// The TCU reports this main gear engaged at the end.
    FinalGear { gear: u8 },
    /// A bound on a trace signal.
    Signal {
        signal: TractorSignalId,
        min: Option<f64>,
        max: Option<f64>,
        mode: Mode,
        window_s: Option<(f64, f64)>,
    },
}

impl TractorCheckKind {
    /// Names in case files.
    pub const NAMES: [&'static str; 12] = [
        "ratio_in_gear",
        "vehicle_speed_in_gear",
        "engine_recovery",
        "preselect_before_handover",
        "shift_time",
        "synchronization_time",
        "sleeve_blocked",
        "peak_accel",
        "shift_shock",
        "gear_reached",
        "final_gear",
        "signal",
    ];

    /// The name in case files.
    pub fn name(&self) -> &'static str {
        let i = match self {
            TractorCheckKind::RatioInGear { .. } => 0,
            TractorCheckKind::VehicleSpeedInGear { .. } => 1,
            TractorCheckKind::EngineRecovery { .. } => 2,
            TractorCheckKind::PreselectBeforeHandover => 3,
            TractorCheckKind::ShiftTime { .. } => 4,
            TractorCheckKind::SynchronizationTime { .. } => 5,
            TractorCheckKind::SleeveBlocked { .. } => 6,
            TractorCheckKind::PeakAccel { .. } => 7,
            TractorCheckKind::ShiftShock { .. } => 8,
            TractorCheckKind::GearReached { .. } => 9,
            TractorCheckKind::FinalGear { .. } => 10,
            TractorCheckKind::Signal { .. } => 11,
        };
        Self::NAMES[i]
    }
}

/// One check.
#[derive(Debug, Clone, PartialEq)]
pub struct TractorCheck {
    pub name: String,
    pub kind: TractorCheckKind,
}

/// A tractor case.
#[derive(Debug, Clone, PartialEq)]
pub struct TractorCase {
    pub name: String,
    pub description: String,
    /// The case file.
    pub source: PathBuf,
    /// The powertrain description (relative paths resolved against the case file).
    pub powertrain: PathBuf,
    pub duration_s: f64,
    /// The plant step.
    pub step_s: f64,
    pub tags: Vec<String>,
    pub initial: TractorInitial,
    /// In time order (a stable sort: events at one time keep the file's order).
    pub timeline: Vec<TractorEvent>,
    pub faults: Vec<TractorFault>,
    pub checks: Vec<TractorCheck>,
}
