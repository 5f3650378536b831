//! Garage shifts and other engagements from neutral (N -> D, N -> R, and D selected while
//! rolling): fill the elements to apply, ramp them so the turbine is brought to the gear's
//! speed softly (the inertia phase), then ramp to full and release what the new gear does
//! not use (LR after N -> D in 1st).

use crate::calibration::Calibration;
use crate::gears;
use crate::io::{ShiftPhase, Solenoid, SOLENOID_COUNT};
use crate::pressure::stroke_net_kpa;

/// An engagement in progress.
#[derive(Debug, Clone)]
pub struct Engagement {
    pub target: i8,
    /// Elements applied at the start (kept), being applied, and to release at the end.
    keep: Vec<Solenoid>,
    apply: Vec<Solenoid>,
    release_at_end: Vec<Solenoid>,
    /// Rolling engagement of a gear other than 1st: LR must go at once (it would lock the box).
    release_now: bool,
    phase: ShiftPhase,
    t_phase_s: f64,
    prefill_s: f64,
    fill_s: f64,
    turbine_at_fill_end_rad_s: f64,
    pub shift_begin: bool,
    pub syr: bool,
    pub finished: bool,
}

impl Engagement {
    /// From neutral (LR applied) to `target` (1..=6 or -1), `low` for the L range.
    pub fn from_neutral(cal: &Calibration, target: i8, low: bool, tft_c: f64) -> Self {
        Self::from_held(cal, target, low, gears::applied(0, false), tft_c)
    }

    /// From the elements `held` (what still holds of a gear a failed element broke: in
    /// effect a neutral) to `target`; every held element the target does not use goes at
    /// once unless the target is 1st or reverse (LR kept to the end there).
    pub fn from_held(
        cal: &Calibration,
        target: i8,
        low: bool,
        held: &[Solenoid],
        tft_c: f64,
    ) -> Self {
        let wanted = gears::applied(target, low);
        let keep: Vec<Solenoid> = held
            .iter()
            .copied()
            .filter(|s| wanted.contains(s))
            .collect();
        let apply: Vec<Solenoid> = wanted
            .iter()
            .copied()
            .filter(|s| !held.contains(s))
            .collect();
        let release_at_end: Vec<Solenoid> = held
            .iter()
            .copied()
            .filter(|s| !wanted.contains(s))
            .collect();
        let prefill_s = cal.prefill_s.eval(tft_c);
        Engagement {
            target,
            keep,
            apply,
            release_at_end,
            release_now: target != 1 && target != -1,
            phase: ShiftPhase::Fill,
            t_phase_s: 0.0,
            prefill_s,
            fill_s: prefill_s + cal.fill_hold_s.eval(tft_c),
            turbine_at_fill_end_rad_s: 0.0,
            shift_begin: false,
            syr: false,
            finished: false,
        }
    }

    pub fn phase(&self) -> ShiftPhase {
        if self.finished {
            ShiftPhase::None
        } else {
            self.phase
        }
    }

    /// One task: net pressure requests for every solenoid.
    pub fn step(
        &mut self,
        cal: &Calibration,
        tiss_rad_s: f64,
        toss_rad_s: f64,
    ) -> [f64; SOLENOID_COUNT] {
        self.t_phase_s += cal.period_s;
        let full = cal.full_net_kpa;
        let mut net = [0.0; SOLENOID_COUNT];
        for s in &self.keep {
            net[s.index()] = full;
        }
        for s in &self.release_at_end {
            net[s.index()] = if self.release_now { 0.0 } else { full };
        }
        let synced = (tiss_rad_s - cal.ratio(self.target) * toss_rad_s).abs() < cal.sync_band_rad_s;
        let applying = match self.phase {
            ShiftPhase::Fill => {
                let p = if self.t_phase_s <= self.prefill_s {
                    full
                } else {
                    stroke_net_kpa(cal)
                };
                if self.t_phase_s >= self.fill_s {
                    self.turbine_at_fill_end_rad_s = tiss_rad_s;
                    self.phase = ShiftPhase::Inertia;
                    self.t_phase_s = 0.0;
                }
                p
            }
            ShiftPhase::Inertia => {
                if (tiss_rad_s - self.turbine_at_fill_end_rad_s).abs() > cal.begin_band_rad_s {
                    self.shift_begin = true;
                }
                let ramp = (self.t_phase_s / cal.garage_ramp_s).min(1.0);
                let p =
                    stroke_net_kpa(cal) + ramp * (cal.garage_ramp_net_kpa - stroke_net_kpa(cal));
                if (synced && self.t_phase_s > 0.05) || self.t_phase_s >= 3.0 * cal.garage_ramp_s {
                    self.syr = synced;
                    self.phase = ShiftPhase::End;
                    self.t_phase_s = 0.0;
                }
                p
            }
            _ => {
                let ramp = (self.t_phase_s / cal.end_phase_s).min(1.0);
                if ramp >= 1.0 {
                    self.finished = true;
                }
                if !self.release_now {
                    for s in &self.release_at_end {
                        net[s.index()] = full * (1.0 - ramp);
                    }
                }
                cal.garage_ramp_net_kpa + ramp * (full - cal.garage_ramp_net_kpa)
            }
        };
        for s in &self.apply {
            net[s.index()] = applying;
        }
        net
    }
}
