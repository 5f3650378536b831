//! The driver and the environment as the closed loop sees them at one step: pedals, lever,
//! grade, fluid temperature, and what a recording prescribes (engine speed or torque, brake
//! torque, a commanded gear). A stimulus ([`super::Stimulus`]) sets them; bench I/O reads
//! them.

use crate::case::model::{InitialState, Input, Prndl, UdsAction};
use crate::link::TcmRequest;

/// Current values of every driver and environment input, SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriverState {
    pub throttle_frac: f64,
    pub brake_pedal_force_n: f64,
    pub brake_switch: bool,
    pub lever: Prndl,
    pub grade_frac: f64,
    pub tft_c: f64,
    /// `Some`: engine is a speed source at this speed.
    pub engine_speed_rad_s: Option<f64>,
    /// `Some`: engine is a torque source at this torque (a recording's ECM torque).
    pub engine_torque_nm: Option<f64>,
    /// `Some`: the brakes are asked for this torque (a recording's calculated brake torque)
    /// instead of answering the pedal force.
    pub brake_demand_nm: Option<f64>,
    /// Play-back's overrides of the TCM's schedules (a recorded commanded gear and
    /// converter-clutch state); only an in-process TCM takes them.
    pub request: TcmRequest,
    /// A request for the bench's diagnostic tester, taken at the next TCM task.
    pub uds: Option<UdsAction>,
}

/// Pedal force above which the brake lamp switch closes, N.
pub const BRAKE_SWITCH_PEDAL_N: f64 = 20.0;

impl DriverState {
    /// The brake lamp switch: the switch input, or the pedal pressed past its free travel.
    pub fn brake_switch_closed(&self) -> bool {
        self.brake_switch || self.brake_pedal_force_n > BRAKE_SWITCH_PEDAL_N
    }

    pub fn from_initial(init: &InitialState) -> Self {
        DriverState {
            throttle_frac: init.throttle_frac,
            brake_pedal_force_n: 0.0,
            brake_switch: false,
            lever: init.prndl,
            grade_frac: init.grade_frac,
            tft_c: init.tft_c,
            engine_speed_rad_s: None,
            engine_torque_nm: None,
            brake_demand_nm: None,
            request: TcmRequest::default(),
            uds: None,
        }
    }

    pub(super) fn get(&self, input: Input, engine_now_rad_s: f64) -> f64 {
        match input {
            Input::Throttle => self.throttle_frac,
            Input::BrakePedalForce => self.brake_pedal_force_n,
            Input::BrakeSwitch => f64::from(u8::from(self.brake_switch)),
            Input::Grade => self.grade_frac,
            Input::Tft => self.tft_c,
            Input::EngineSpeed => self.engine_speed_rad_s.unwrap_or(engine_now_rad_s),
        }
    }

    pub(super) fn set(&mut self, input: Input, value: f64) {
        match input {
            Input::Throttle => self.throttle_frac = value,
            Input::BrakePedalForce => self.brake_pedal_force_n = value,
            Input::BrakeSwitch => self.brake_switch = value >= 0.5,
            Input::Grade => self.grade_frac = value,
            Input::Tft => self.tft_c = value,
            Input::EngineSpeed => self.engine_speed_rad_s = Some(value),
        }
    }
}
