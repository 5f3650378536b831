//! The validated case: what the runner executes. Produced only by the case loader from TOML
//! (see `case::load`), never half-valid. All quantities are SI (m/s, s, N, N m, fractions);
//! temperatures in degrees Celsius (`_c`); user-facing units (km/h, %, rpm) are converted by
//! the loader.

use std::path::PathBuf;

use crate::case::expr::Expr;
use crate::signals::SignalId;

/// Shift lever position.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Prndl {
    Park,
    Reverse,
    Neutral,
    Drive,
    /// Low range: the TCM holds 1st with LR applied (engine braking).
    Low,
}

impl Prndl {
    /// Code used in the `prndl` signal and the PRNDL constants of expressions.
    pub fn code(self) -> u8 {
        match self {
            Prndl::Park => 0,
            Prndl::Reverse => 1,
            Prndl::Neutral => 2,
            Prndl::Drive => 3,
            Prndl::Low => 4,
        }
    }
}

/// The plant step of a case that states none, s (`step_ms = 1`): the contract's.
pub use contract::timing::DEFAULT_STEP_S;

/// A fully validated case (one matrix point).
#[derive(Debug, Clone)]
pub struct Case {
    /// Unique name; matrix points get a suffix like `name[tft_c=-20,throttle_pct=15]`.
    pub name: String,
    pub description: String,
    /// The TOML file the case came from.
    pub source: PathBuf,
    /// Vehicle file, resolved relative to the case file's directory.
    pub vehicle: PathBuf,
    pub initial: InitialState,
    pub duration_s: f64,
    /// Plant step override (default: the vehicle file's / bench default 1 ms).
    pub step_s: Option<f64>,
    pub timeline: Vec<TimelineEvent>,
    /// Electrical faults on the break-out box.
    pub faults: Vec<fault_injection::Fault>,
    pub checks: Vec<CheckSpec>,
    pub tags: Vec<String>,
    /// Matrix values of this point, in matrix declaration order (empty when no matrix).
    pub matrix_point: Vec<(String, f64)>,
    /// `[tolerances]`: the case's own bands for `shiftbench compare`, by metric.
    pub tolerances: std::collections::BTreeMap<String, crate::compare::tolerance::Band>,
}

/// Initial state of plant and driver.
#[derive(Debug, Clone, PartialEq)]
pub struct InitialState {
    pub speed_mps: f64,
    /// Gear the transmission starts engaged in (1..=6); ignored unless prndl is D or L.
    pub gear: u8,
    pub prndl: Prndl,
    pub tft_c: f64,
    /// Road grade as rise over run (0.05 = 5 %).
    pub grade_frac: f64,
    pub throttle_frac: f64,
}

/// When a timeline event fires. Each event fires once.
#[derive(Debug, Clone)]
pub enum Trigger {
    /// At a fixed simulation time.
    At { time_s: f64 },
    /// The first time the condition holds (evaluated every TCM period), plus an optional delay.
    When { condition: Expr, delay_s: f64 },
}

/// A driver or environment input the timeline can change.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Input {
    /// Accelerator pedal as a fraction 0..=1.
    Throttle,
    /// Brake pedal force in N (the plant's brake formula turns it into torque); 0 releases.
    BrakePedalForce,
    /// Brake switch 0/1: on applies the vehicle file's switch torque (the seed's 2000 N m).
    BrakeSwitch,
    /// Road grade fraction.
    Grade,
    /// Transmission fluid temperature in degrees Celsius.
    Tft,
    /// Engine as a speed source at this speed (rad/s); see [`Action::EngineTorqueSource`].
    EngineSpeed,
}

/// What an event does.
#[derive(Debug, Clone, PartialEq)]
pub enum Action {
    /// Step an input to a value (SI, see [`Input`]).
    Set { input: Input, value: f64 },
    /// Ramp an input linearly from its current value to `to` over `duration_s`.
    Ramp {
        input: Input,
        to: f64,
        duration_s: f64,
    },
    /// Drive an input along a piecewise-linear profile: `(time after the trigger in s, value
    /// in SI)` points with increasing times; the last value holds afterwards.
    Profile {
        input: Input,
        points: Vec<(f64, f64)>,
    },
    /// Move the shift lever.
    Lever(Prndl),
    /// Return the engine from speed source to torque source (throttle-driven).
    EngineTorqueSource,
    /// A request of the bench's diagnostic tester, over UDS.
    Uds(UdsAction),
}

/// What the bench's tester can be told to do in a timeline.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum UdsAction {
    /// ClearDiagnosticInformation of every DTC (`14 FF FF FF`).
    ClearDtcs,
    /// Read the DTCs now (ReadDTCInformation `19 02`), outside the poll period.
    ReadDtcs,
}

impl UdsAction {
    /// Every action with its case-language name.
    pub const ALL: [(&'static str, UdsAction); 2] = [
        ("clear_dtcs", UdsAction::ClearDtcs),
        ("read_dtcs", UdsAction::ReadDtcs),
    ];
}

/// One timeline entry.
#[derive(Debug, Clone)]
pub struct TimelineEvent {
    pub trigger: Trigger,
    pub action: Action,
    /// `file:line:col` of the entry, for messages at run time.
    pub location: String,
}

/// A time window [start_s, end_s] in simulation time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Window {
    pub start_s: f64,
    pub end_s: f64,
}

/// Which shift a shift check looks at: the `occurrence`-th (1-based) command from -> to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ShiftSel {
    pub from: i8,
    pub to: i8,
    pub occurrence: u32,
}

/// Shift phases, in the order the TCM publishes them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Phase {
    Fill,
    Torque,
    Inertia,
    End,
}

impl Phase {
    pub fn name(self) -> &'static str {
        match self {
            Phase::Fill => "fill",
            Phase::Torque => "torque",
            Phase::Inertia => "inertia",
            Phase::End => "end",
        }
    }
}

/// Duration limits for one phase.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhaseWindow {
    pub phase: Phase,
    pub min_s: f64,
    pub max_s: f64,
}

/// always / eventually / never.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BoundMode {
    /// Every sample in the window lies within [min, max].
    Always,
    /// At least one sample in the window lies within [min, max].
    Eventually,
    /// No sample in the window lies within [min, max].
    Never,
}

/// A named check with its limits.
#[derive(Debug, Clone)]
pub struct CheckSpec {
    pub name: String,
    pub kind: CheckKind,
    /// `file:line:col` of the check table.
    pub location: String,
}

/// The closed set of checks. Limits are SI except rpm-valued flare, kept in rad/s too.
#[derive(Debug, Clone)]
pub enum CheckKind {
    /// The shift is commanded within the window.
    ShiftOccurs { shift: ShiftSel, window: Window },
    /// Command to synchronous ratio (plant-derived) takes at most `max_s`.
    ShiftTime { shift: ShiftSel, max_s: f64 },
    /// Plant-derived phases occur in `order`, each within its duration window.
    Phases {
        shift: ShiftSel,
        order: Vec<Phase>,
        windows: Vec<PhaseWindow>,
    },
    /// TCM-published phase instants agree with plant-derived ones within `tolerance_s`.
    PhaseAgreement { shift: ShiftSel, tolerance_s: f64 },
    /// While in a gear (no shift in progress, settled), TISS/TOSS is within `tolerance_frac`
    /// of the engaged gear's ratio. Samples with TOSS below `min_toss_rad_s` are ignored.
    SpeedRatio {
        window: Option<Window>,
        tolerance_frac: f64,
        min_toss_rad_s: f64,
    },
    /// Flare (turbine above old-ratio line) during the selected shift(s) <= max.
    Flare {
        shift: Option<ShiftSel>,
        max_rad_s: f64,
    },
    /// Tie-up: output torque dip below its pre-shift level during the shift(s) <= max.
    TieUp {
        shift: Option<ShiftSel>,
        max_nm: f64,
    },
    /// Peak |jerk| <= max (m/s^3), over the window (or the whole case).
    PeakJerk {
        window: Option<Window>,
        max_mps3: f64,
    },
    /// Peak |acceleration| <= max (m/s^2).
    PeakAccel {
        window: Option<Window>,
        max_mps2: f64,
    },
    /// The TCM's attained gear at the end of the case.
    FinalGear { gear: i8 },
    /// A diagnostic trouble code (`code`, or any when `None`): with `set`, first set inside
    /// the window (by the end of the case without one); without, not set by the window's end.
    Dtc {
        code: Option<&'static str>,
        set: bool,
        window: Option<Window>,
    },
    /// The vehicle speed at the shift's command within `[min, max]` m/s (a shift line).
    ShiftSpeed {
        shift: ShiftSel,
        min_mps: Option<f64>,
        max_mps: Option<f64>,
    },
    /// In the inertia phase the ratio moves back toward the old one by at most this share of
    /// the ratio step, for the selected shift or every forward shift.
    RatioProgress {
        shift: Option<ShiftSel>,
        max_reversal_frac: f64,
    },
    /// During the shift the output torque rises above the higher of its steady levels before
    /// and after by at most `max_swell_frac` of it, and falls below the lower by at most
    /// `max_dip_frac` of it.
    TorqueExcursion {
        shift: Option<ShiftSel>,
        max_swell_frac: Option<f64>,
        max_dip_frac: Option<f64>,
    },
    /// Signal bounds over a window, in the signal's user-facing unit.
    Bounds {
        signal: SignalId,
        min: Option<f64>,
        max: Option<f64>,
        mode: BoundMode,
        window: Option<Window>,
    },
}
