//! What a TCM sees and what it drives: the same signals a production TCM has on its pins
//! and on powertrain CAN, in SI units. Its solenoids come in the order of the plant's
//! hydraulic elements ([`Solenoid::element_name`]: the harness checks it against the plant).

/// Number of solenoid outputs.
pub const SOLENOID_COUNT: usize = 6;

/// Solenoid outputs, one per hydraulically applied element.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Solenoid {
    /// Underdrive clutch (normally high).
    Ud = 0,
    /// Overdrive clutch (normally high).
    Od = 1,
    /// 2-6 brake (normally low).
    B26 = 2,
    /// 3-5-R clutch (normally high).
    C35r = 3,
    /// Low/reverse brake (normally low).
    Lr = 4,
    /// Converter clutch (normally low).
    Tcc = 5,
}

impl Solenoid {
    pub const ALL: [Solenoid; SOLENOID_COUNT] = [
        Solenoid::Ud,
        Solenoid::Od,
        Solenoid::B26,
        Solenoid::C35r,
        Solenoid::Lr,
        Solenoid::Tcc,
    ];

    #[inline]
    pub fn index(self) -> usize {
        self as usize
    }

    /// The plant element the solenoid applies, by the plant's element name (`ud`, `b26`, ...).
    pub fn element_name(self) -> &'static str {
        match self {
            Solenoid::Ud => "ud",
            Solenoid::Od => "od",
            Solenoid::B26 => "b26",
            Solenoid::C35r => "c35r",
            Solenoid::Lr => "lr",
            Solenoid::Tcc => "tcc",
        }
    }

    /// Normally-high solenoids give full pressure at zero current.
    pub fn normally_high(self) -> bool {
        matches!(self, Solenoid::Ud | Solenoid::Od | Solenoid::C35r)
    }
}

/// Shift lever position as the PRNDL switch reports it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Lever {
    Park,
    Reverse,
    #[default]
    Neutral,
    Drive,
    Low,
}

/// Inputs sampled at each TCM task.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TcmInputs {
    /// Turbine (input) shaft speed sensor.
    pub tiss_rad_s: f64,
    /// Output shaft speed sensor.
    pub toss_rad_s: f64,
    /// Accelerator pedal 0..1 (from the ECM).
    pub throttle_frac: f64,
    pub brake_switch: bool,
    pub lever: Lever,
    /// Transmission fluid temperature.
    pub tft_c: f64,
    /// Engine speed and delivered torque (from the ECM over CAN).
    pub engine_rad_s: f64,
    pub engine_torque_nm: f64,
    /// Each solenoid driver's current feedback (the coil current measured in its return),
    /// A: what the coil carried since the previous task.
    pub solenoid_sense_a: [f64; SOLENOID_COUNT],
}

/// Shift phase the TCM publishes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ShiftPhase {
    #[default]
    None = 0,
    Fill = 1,
    Torque = 2,
    Inertia = 3,
    End = 4,
}

/// Outputs after each TCM task.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TcmOutputs {
    /// Commanded solenoid currents, A.
    pub solenoid_current_a: [f64; SOLENOID_COUNT],
    /// Gear commanded (target of the shift in progress); 0 neutral/park, -1 reverse.
    pub gear_cmd: i8,
    /// Gear attained (the last completed shift's target).
    pub gear: i8,
    pub phase: ShiftPhase,
    /// Shift state flags, latched from their event to the end of the shift.
    pub shift_begin: bool,
    pub syr: bool,
    pub shift_finish: bool,
    /// Latched diagnostic trouble codes, one bit each ([`crate::dtc::DTCS`]).
    pub dtc_bits: u32,
    /// The transmission is in limp home (a fixed default gear).
    pub limp_home: bool,
    /// Engine torque reduction the TCM asks the ECM for (torque intervention over CAN), N m
    /// at the crankshaft, 0 for none: the ECM delivers the driver's torque less this (by
    /// spark, at once), never below the engine's motoring torque.
    pub engine_torque_reduction_nm: f64,
}
