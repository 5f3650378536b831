//! The DCT tractor TCU's signals as the bench exchanges them (the third seed's tables 2-4),
//! SI inside: what the reference tractor TCU (`tcm::tractor`) and a real one on the bus are
//! judged by, owned by the bench as [`crate::io`] is for the car.

/// The shuttle lever.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Shuttle {
    Forward,
    #[default]
    Neutral,
    Reverse,
}

/// What the TCU reads each task.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TcuInputs {
    /// Driver (table 2): a press of the upshift or downshift button this task.
    pub upshift: bool,
    pub downshift: bool,
    /// Range lever: creep, low, middle, high (0..=3), or none.
    pub range_lever: Option<usize>,
    pub shuttle: Shuttle,
    /// The driver's target engine speed (hand throttle), rad/s.
    pub target_engine_rad_s: f64,
    /// Feedback (table 4): engine, odd and even shaft, range shaft and rear shaft speeds.
    pub engine_rad_s: f64,
    pub odd_shaft_rad_s: f64,
    pub even_shaft_rad_s: f64,
    pub range_shaft_rad_s: f64,
    pub rear_shaft_rad_s: f64,
    /// Sleeve positions, mm (positive toward the B side).
    pub sleeve_mm: [f64; 4],
    /// FWD, REV, odd, even clutch pressures, kPa.
    pub clutch_kpa: [f64; 4],
}

/// What the TCU commands each task (table 3).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TcuOutputs {
    /// FWD, REV, odd, even clutch valve currents, mA.
    pub clutch_ma: [f64; 4],
    /// Synchronizer valve currents by sleeve, A then B side, mA.
    pub sync_ma: [[f64; 2]; 4],
    /// The range dog the HCU is to engage.
    pub range: Option<usize>,
    /// The engine's target speed, rad/s.
    pub engine_target_rad_s: f64,
    /// The main gear engaged and the one a shift is heading for.
    pub gear: u8,
    pub target_gear: u8,
    /// A range change the TCU refused this task (the tractor was moving).
    pub range_refused: bool,
    /// A pre-selection whose sleeve did not reach its gear in time (the shift was dropped).
    pub preselect_failed: bool,
    /// Where the main-gear shift is, as the TCU publishes it.
    pub phase: TractorPhase,
}

/// Where a main-gear shift is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TractorPhase {
    #[default]
    Idle,
    Preselect,
    Torque,
    Inertia,
}

impl TractorPhase {
    /// The code a trace and a bus carry: 0 idle, 1 pre-selection, 2 torque, 3 inertia.
    pub fn code(self) -> u8 {
        match self {
            TractorPhase::Idle => 0,
            TractorPhase::Preselect => 1,
            TractorPhase::Torque => 2,
            TractorPhase::Inertia => 3,
        }
    }

    /// The phase of `code`.
    pub fn from_code(code: u8) -> Option<TractorPhase> {
        [
            TractorPhase::Idle,
            TractorPhase::Preselect,
            TractorPhase::Torque,
            TractorPhase::Inertia,
        ]
        .into_iter()
        .find(|p| p.code() == code)
    }
}
