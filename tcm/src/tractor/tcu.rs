//! The tractor TCU's logic: the shuttle, the range, and the main gears' shifts with
//! pre-selection, torque phase and inertia phase (see the module above).

use super::gears::{shaft_of, sibling_sleeve, sleeve_of, Shaft};
use super::io::{Shuttle, TcuInputs, TcuOutputs, TractorPhase};

/// Full current of a clutch valve (0-1400 mA), of a synchronizer valve pressing its sleeve
/// (the seed's TCU commands 500-900 mA of the valve's valid 400-1000), and the out-of-range
/// current of the faulty variant (the valve does not follow below 400 mA).
const CLUTCH_FULL_MA: f64 = 1400.0;
const SYNC_ON_MA: f64 = 900.0;
const SYNC_OUT_OF_RANGE_MA: f64 = 350.0;

/// Calibration (chosen; the seed gives the structure, not its tuning).
const SHUTTLE_RAMP_S: f64 = 0.8;
const SHUTTLE_REVERSAL_PAUSE_S: f64 = 0.3;
const PRESELECT_TIMEOUT_S: f64 = 1.0;
const SLEEVE_ENGAGED_MM: f64 = 9.0;
const TORQUE_PHASE_S: f64 = 0.3;
const INERTIA_PHASE_S: f64 = 0.6;
const SHIFT_TIMEOUT_S: f64 = 1.5;
/// The on-coming's current at the torque phase's end: about 1.6 kN m of capacity, enough to
/// carry the engine's torque through the main gears.
const HOLD_FRAC: f64 = 0.25;
const SYNC_BAND_RAD_S: f64 = 3.0;
const STANDING_RAD_S: f64 = 0.5;

/// The reference and its faulty variants.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TractorVariant {
    #[default]
    Reference,
    /// The off-going clutch held on until the on-coming has synchronized: a tie-up.
    LateRelease,
    /// The handover begun without waiting for the next gear's sleeve.
    NoPreselect,
    /// Synchronizer valves commanded below their valid range (350 mA): the sleeves do not
    /// move.
    SyncCurrentLow,
}

impl TractorVariant {
    /// Every variant, the reference first.
    pub const ALL: [TractorVariant; 4] = [
        TractorVariant::Reference,
        TractorVariant::LateRelease,
        TractorVariant::NoPreselect,
        TractorVariant::SyncCurrentLow,
    ];

    /// The faulty variants' names (as `--tcm reference:<name>` gives them).
    pub const NAMES: &'static [&'static str] =
        &["late-release", "no-preselect", "sync-current-low"];

    /// The name after `reference:` (empty for the reference).
    pub fn name(self) -> &'static str {
        match self {
            TractorVariant::Reference => "",
            TractorVariant::LateRelease => "late-release",
            TractorVariant::NoPreselect => "no-preselect",
            TractorVariant::SyncCurrentLow => "sync-current-low",
        }
    }

    /// The variant named `name` (empty: the reference).
    pub fn parse(name: &str) -> Option<TractorVariant> {
        TractorVariant::ALL.into_iter().find(|v| v.name() == name)
    }
}

/// The TCU's state.
#[derive(Debug, Clone)]
pub struct TractorTcu {
    variant: TractorVariant,
    period_s: f64,
    gear: u8,
    target: u8,
    /// The gear selected on the idle shaft (pre-selected, or the one a shift left).
    idle_gear: Option<u8>,
    phase: TractorPhase,
    t_phase_s: f64,
    sync_count: u8,
    shuttle: Shuttle,
    /// Progress of the shuttle clutch's ramp (negative: the pause of a reversal).
    shuttle_ramp: f64,
    range: Option<usize>,
}

impl TractorTcu {
    /// In 1st with its sleeve selected and the odd clutch on, the shuttle in neutral, no
    /// range: as the seed's tractor starts.
    pub fn new(variant: TractorVariant, period_s: f64) -> Self {
        TractorTcu {
            variant,
            period_s,
            gear: 1,
            target: 1,
            idle_gear: None,
            phase: TractorPhase::Idle,
            t_phase_s: 0.0,
            sync_count: 0,
            shuttle: Shuttle::Neutral,
            shuttle_ramp: 0.0,
            range: None,
        }
    }

    pub fn phase(&self) -> TractorPhase {
        self.phase
    }

    fn shaft_speed(inp: &TcuInputs, shaft: Shaft) -> f64 {
        match shaft {
            Shaft::Odd => inp.odd_shaft_rad_s,
            Shaft::Even => inp.even_shaft_rad_s,
        }
    }

    fn sleeve_at_gear(inp: &TcuInputs, gear: u8) -> bool {
        let (s, side) = sleeve_of(gear);
        if side == 0 {
            inp.sleeve_mm[s] <= -SLEEVE_ENGAGED_MM
        } else {
            inp.sleeve_mm[s] >= SLEEVE_ENGAGED_MM
        }
    }

    fn enter(&mut self, phase: TractorPhase) {
        self.phase = phase;
        self.t_phase_s = 0.0;
        self.sync_count = 0;
    }

    /// One task.
    pub fn step(&mut self, inp: &TcuInputs) -> TcuOutputs {
        let dt = self.period_s;
        self.t_phase_s += dt;
        let mut out = TcuOutputs {
            engine_target_rad_s: inp.target_engine_rad_s,
            ..TcuOutputs::default()
        };
        // Shuttle: a ramp on the selected direction's clutch, a pause when it reverses.
        if inp.shuttle != self.shuttle {
            let reversal = self.shuttle != Shuttle::Neutral && inp.shuttle != Shuttle::Neutral;
            self.shuttle = inp.shuttle;
            self.shuttle_ramp = if reversal {
                -SHUTTLE_REVERSAL_PAUSE_S / SHUTTLE_RAMP_S
            } else {
                0.0
            };
        }
        self.shuttle_ramp = (self.shuttle_ramp + dt / SHUTTLE_RAMP_S).min(1.0);
        let shuttle_ma = CLUTCH_FULL_MA * self.shuttle_ramp.max(0.0);
        match self.shuttle {
            Shuttle::Forward => out.clutch_ma[0] = shuttle_ma,
            Shuttle::Reverse => out.clutch_ma[1] = shuttle_ma,
            Shuttle::Neutral => {}
        }
        // Range: the dogs have no synchronizer; a change only at standstill.
        if inp.range_lever != self.range {
            if inp.rear_shaft_rad_s.abs() <= STANDING_RAD_S || inp.range_lever.is_none() {
                self.range = inp.range_lever;
            } else {
                out.range_refused = true;
            }
        }
        out.range = self.range;
        // Main gears.
        if self.phase == TractorPhase::Idle {
            let next = if inp.upshift && self.gear < 8 {
                Some(self.gear + 1)
            } else if inp.downshift && self.gear > 1 {
                Some(self.gear - 1)
            } else {
                None
            };
            if let Some(to) = next {
                self.target = to;
                self.idle_gear = Some(to);
                if self.variant == TractorVariant::NoPreselect {
                    self.enter(TractorPhase::Torque);
                } else {
                    self.enter(TractorPhase::Preselect);
                }
            }
        }
        let (from_clutch, to_clutch) =
            (shaft_of(self.gear).clutch(), shaft_of(self.target).clutch());
        match self.phase {
            TractorPhase::Idle => out.clutch_ma[from_clutch] = CLUTCH_FULL_MA,
            TractorPhase::Preselect => {
                out.clutch_ma[from_clutch] = CLUTCH_FULL_MA;
                if Self::sleeve_at_gear(inp, self.target) {
                    self.enter(TractorPhase::Torque);
                } else if self.t_phase_s >= PRESELECT_TIMEOUT_S {
                    out.preselect_failed = true;
                    self.target = self.gear;
                    self.idle_gear = None;
                    self.enter(TractorPhase::Idle);
                }
            }
            TractorPhase::Torque => {
                let x = (self.t_phase_s / TORQUE_PHASE_S).min(1.0);
                out.clutch_ma[to_clutch] = CLUTCH_FULL_MA * HOLD_FRAC * x;
                out.clutch_ma[from_clutch] = if self.variant == TractorVariant::LateRelease {
                    CLUTCH_FULL_MA
                } else {
                    CLUTCH_FULL_MA * (1.0 - x)
                };
                if x >= 1.0 {
                    self.enter(TractorPhase::Inertia);
                }
            }
            TractorPhase::Inertia => {
                let x = (self.t_phase_s / INERTIA_PHASE_S).min(1.0);
                out.clutch_ma[to_clutch] = CLUTCH_FULL_MA * (HOLD_FRAC + (1.0 - HOLD_FRAC) * x);
                if self.variant == TractorVariant::LateRelease {
                    out.clutch_ma[from_clutch] = CLUTCH_FULL_MA;
                }
                let slip = inp.engine_rad_s - Self::shaft_speed(inp, shaft_of(self.target));
                if slip.abs() < SYNC_BAND_RAD_S {
                    self.sync_count = self.sync_count.saturating_add(1);
                } else {
                    self.sync_count = 0;
                }
                if self.sync_count >= 2 || self.t_phase_s >= SHIFT_TIMEOUT_S {
                    let old = self.gear;
                    self.gear = self.target;
                    self.idle_gear = Some(old);
                    self.enter(TractorPhase::Idle);
                }
            }
        }
        // Sleeves: neutral (both valves) but the engaged gear's and the idle shaft's gear.
        let on = if self.variant == TractorVariant::SyncCurrentLow {
            SYNC_OUT_OF_RANGE_MA
        } else {
            SYNC_ON_MA
        };
        out.sync_ma = [[on, on]; 4];
        for gear in std::iter::once(self.gear).chain(self.idle_gear) {
            let (s, side) = sleeve_of(gear);
            out.sync_ma[s] = [0.0; 2];
            out.sync_ma[s][side] = on;
            let sib = sibling_sleeve(gear);
            out.sync_ma[sib] = [on, on];
        }
        out.gear = self.gear;
        out.target_gear = self.target;
        out.phase = self.phase;
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn standing(range_lever: Option<usize>) -> TcuInputs {
        TcuInputs {
            range_lever,
            ..TcuInputs::default()
        }
    }

    #[test]
    fn variants_are_named_and_parsed_back() {
        for v in TractorVariant::ALL {
            assert_eq!(TractorVariant::parse(v.name()), Some(v));
        }
        assert_eq!(TractorVariant::NAMES.len(), TractorVariant::ALL.len() - 1);
        assert_eq!(TractorVariant::parse("bogus"), None);
    }

    #[test]
    fn a_range_change_is_refused_while_the_tractor_moves() {
        let mut tcu = TractorTcu::new(TractorVariant::Reference, 0.01);
        assert_eq!(tcu.step(&standing(Some(1))).range, Some(1));
        let moving = TcuInputs {
            rear_shaft_rad_s: 5.0,
            ..standing(Some(3))
        };
        let out = tcu.step(&moving);
        assert!(out.range_refused);
        assert_eq!(out.range, Some(1));
        // Stopped again: the change goes through.
        let out = tcu.step(&standing(Some(3)));
        assert!(!out.range_refused);
        assert_eq!(out.range, Some(3));
    }

    #[test]
    fn the_shuttle_ramps_on_and_pauses_when_reversed() {
        let mut tcu = TractorTcu::new(TractorVariant::Reference, 0.01);
        let fwd = TcuInputs {
            shuttle: Shuttle::Forward,
            ..TcuInputs::default()
        };
        let ramp: Vec<f64> = (0..100).map(|_| tcu.step(&fwd).clutch_ma[0]).collect();
        assert!(ramp.windows(2).all(|w| w[1] >= w[0]));
        assert!((ramp[79] - CLUTCH_FULL_MA).abs() < 1e-9 && ramp[40] < CLUTCH_FULL_MA);
        let rev = TcuInputs {
            shuttle: Shuttle::Reverse,
            ..TcuInputs::default()
        };
        let first = tcu.step(&rev);
        assert_eq!(first.clutch_ma[0], 0.0);
        assert_eq!(first.clutch_ma[1], 0.0, "no pause before reverse");
        let after: Vec<f64> = (0..60).map(|_| tcu.step(&rev).clutch_ma[1]).collect();
        assert!(after[25] == 0.0 && after[59] > 0.0);
    }

    #[test]
    fn a_sleeve_that_does_not_arrive_drops_the_shift() {
        let mut tcu = TractorTcu::new(TractorVariant::Reference, 0.01);
        let press = TcuInputs {
            upshift: true,
            ..TcuInputs::default()
        };
        assert_eq!(tcu.step(&press).target_gear, 2);
        assert_eq!(tcu.phase(), TractorPhase::Preselect);
        let mut failed = false;
        for _ in 0..150 {
            failed |= tcu.step(&TcuInputs::default()).preselect_failed;
        }
        assert!(failed);
        assert_eq!(tcu.phase(), TractorPhase::Idle);
    }
}
