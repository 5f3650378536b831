//! The driver and environment: the inputs a case's timeline sets (pedals, lever, grade, TFT,
//! engine speed source), advanced by time-triggered and condition-triggered events with
//! steps and ramps.

use crate::case::model::{Action, InitialState, Input, Prndl, TimelineEvent, Trigger};
use crate::signals::SIGNAL_COUNT;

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
        }
    }

    fn get(&self, input: Input, engine_now_rad_s: f64) -> f64 {
        match input {
            Input::Throttle => self.throttle_frac,
            Input::BrakePedalForce => self.brake_pedal_force_n,
            Input::BrakeSwitch => f64::from(u8::from(self.brake_switch)),
            Input::Grade => self.grade_frac,
            Input::Tft => self.tft_c,
            Input::EngineSpeed => self.engine_speed_rad_s.unwrap_or(engine_now_rad_s),
        }
    }

    fn set(&mut self, input: Input, value: f64) {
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

#[derive(Debug, Clone, Copy)]
struct Ramp {
    input: Input,
    from: f64,
    to: f64,
    start_s: f64,
    duration_s: f64,
}

/// The timeline of one case run.
#[derive(Debug, Clone)]
pub struct Timeline {
    events: Vec<TimelineEvent>,
    /// Per event: not yet, waiting (fires at time), or done.
    due_s: Vec<Option<f64>>,
    done: Vec<bool>,
    ramps: Vec<Ramp>,
}

impl Timeline {
    pub fn new(events: &[TimelineEvent]) -> Self {
        Timeline {
            events: events.to_vec(),
            due_s: events
                .iter()
                .map(|e| match e.trigger {
                    Trigger::At { time_s } => Some(time_s),
                    Trigger::When { .. } => None,
                })
                .collect(),
            done: vec![false; events.len()],
            ramps: Vec::new(),
        }
    }

    /// Evaluates `when` conditions on the latest recorded signals (call once per TCM task).
    pub fn evaluate_conditions(&mut self, time_s: f64, signals: &[f64; SIGNAL_COUNT]) {
        for (i, e) in self.events.iter().enumerate() {
            if self.done[i] || self.due_s[i].is_some() {
                continue;
            }
            if let Trigger::When { condition, delay_s } = &e.trigger {
                if condition.eval(signals) {
                    self.due_s[i] = Some(time_s + delay_s);
                }
            }
        }
    }

    /// Fires due events and advances ramps at `time_s`.
    pub fn apply(&mut self, time_s: f64, state: &mut DriverState, engine_now_rad_s: f64) {
        for i in 0..self.events.len() {
            if self.done[i] {
                continue;
            }
            let Some(due) = self.due_s[i] else { continue };
            if time_s + 1e-9 < due {
                continue;
            }
            self.done[i] = true;
            match &self.events[i].action {
                Action::Set { input, value } => {
                    self.ramps.retain(|r| r.input != *input);
                    state.set(*input, *value);
                }
                Action::Ramp {
                    input,
                    to,
                    duration_s,
                } => {
                    self.ramps.retain(|r| r.input != *input);
                    self.ramps.push(Ramp {
                        input: *input,
                        from: state.get(*input, engine_now_rad_s),
                        to: *to,
                        start_s: due,
                        duration_s: *duration_s,
                    });
                }
                Action::Lever(p) => state.lever = *p,
                Action::EngineTorqueSource => state.engine_speed_rad_s = None,
            }
        }
        self.ramps.retain(|r| {
            let f = ((time_s - r.start_s) / r.duration_s).clamp(0.0, 1.0);
            state.set(r.input, r.from + f * (r.to - r.from));
            f < 1.0
        });
    }
}
