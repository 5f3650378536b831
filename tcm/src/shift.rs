//! Clutch-to-clutch shift control for one shift between forward gears, with explicit phases:
//!
//! - upshifts (power on and off) and power-off downshifts, where the on-coming element
//!   controls the speed change: fill (prefill, hold) -> torque phase (on-coming ramps up,
//!   off-going ramps out) -> inertia phase (on-coming pressure in closed loop on the turbine
//!   speed following a smooth ratio-progress profile) -> end (on-coming ramps to full);
//! - power-on downshifts (kickdown), where engine torque raises the turbine while the
//!   off-going element slips under closed loop: fill -> inertia -> torque -> end.
//!
//! It publishes shift begin (turbine left the old ratio line toward the new one), SYR
//! (synchronous ratio reached) and shift finish. Pure: the caller passes time and inputs.

use crate::calibration::Calibration;
use crate::gears::{self, Swap};
use crate::io::{ShiftPhase, Solenoid};
use crate::pressure::{net_kpa_for_torque, stroke_net_kpa};
use crate::variant::Variant;

/// Which element controls the speed change, and in which direction.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShiftKind {
    PowerOnUpshift,
    PowerOffUpshift,
    PowerOffDownshift,
    PowerOnDownshift,
}

/// Measurements the shift controller uses each task.
#[derive(Debug, Clone, Copy)]
pub struct ShiftInputs {
    pub tiss_rad_s: f64,
    pub toss_rad_s: f64,
    /// Estimated turbine torque, N m.
    pub turbine_torque_nm: f64,
    pub tft_c: f64,
    /// Converter clutch locked: the engine turns with the turbine.
    pub tcc_locked: bool,
    /// Accelerator pedal, 0..1.
    pub pedal_frac: f64,
}

/// Net pressure requests for the two swapping elements, kPa (`on_kpa` is meaningless when
/// the on-coming is the one-way clutch; the caller applies it only to a solenoid).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ShiftCommand {
    pub off_kpa: f64,
    pub on_kpa: f64,
}

/// State of one shift in progress.
#[derive(Debug, Clone)]
pub struct ShiftControl {
    pub from: i8,
    pub to: i8,
    pub swap: Swap,
    pub kind: ShiftKind,
    /// Ratios of the old and the new gear.
    r_old: f64,
    r_new: f64,
    /// Ratio the inertia phase's profile starts from: the turbine's when the phase began
    /// (it has already left the old line by the begin band), so the profile does not pull
    /// it back.
    r_from: f64,
    /// In the L range (1st is UD + LR).
    pub low: bool,
    variant: Variant,
    phase: ShiftPhase,
    t_phase_s: f64,
    /// Time since the inertia phase began (for the late-release variant and the profile).
    t_inertia_s: f64,
    prefill_s: f64,
    fill_s: f64,
    off_hold_kpa: f64,
    on_ramp_from_kpa: f64,
    on_ramp_to_kpa: f64,
    off_ramp_from_kpa: f64,
    /// Length of the end phase's ramp of the on-coming to full pressure, s.
    end_ramp_s: f64,
    last: ShiftCommand,
    /// Integral of the turbine speed error over the inertia phase, rad.
    speed_error_integral_rad: f64,
    sync_count: u8,
    tcc_locked_at_start: bool,
    /// Inertia phase length chosen for a power-on downshift when its inertia phase starts.
    kickdown_inertia_s: f64,
    /// Engine torque reduction asked of the ECM this task, N m.
    torque_reduction_nm: f64,
    /// Turbine torque when the inertia phase began, before any reduction, N m.
    inertia_start_torque_nm: f64,
    pub shift_begin: bool,
    pub syr: bool,
    pub finished: bool,
}

impl ShiftControl {
    /// Starts a shift; `None` when `from -> to` is not a single swap (`low`: in the L range).
    pub fn start(
        cal: &Calibration,
        variant: Variant,
        from: i8,
        to: i8,
        low: bool,
        pedal: f64,
        inp: &ShiftInputs,
    ) -> Option<Self> {
        let swap = gears::swap(from, to, low)?;
        let kind = if to > from {
            if inp.turbine_torque_nm > cal.power_on_torque_nm {
                ShiftKind::PowerOnUpshift
            } else {
                ShiftKind::PowerOffUpshift
            }
        } else if pedal > cal.power_on_downshift_pedal_frac
            && inp.turbine_torque_nm > cal.power_on_torque_nm
        {
            ShiftKind::PowerOnDownshift
        } else {
            ShiftKind::PowerOffDownshift
        };
        let off_hold_kpa = swap.off.map_or(0.0, |s| {
            let need =
                gears::torque_factor(from, s) * inp.turbine_torque_nm.abs() * cal.offgoing_margin;
            net_kpa_for_torque(cal, s, need).clamp(stroke_net_kpa(cal), cal.full_net_kpa)
        });
        let (prefill_s, fill_s) = match swap.on {
            Some(_) => {
                let scale = if variant == Variant::ShortPrefill {
                    Variant::SHORT_PREFILL_FACTOR
                } else {
                    1.0
                };
                let p = cal.prefill_s.eval(inp.tft_c) * scale;
                (p, p + cal.fill_hold_s.eval(inp.tft_c) * scale)
            }
            None => (0.0, 0.0),
        };
        Some(ShiftControl {
            from,
            to,
            swap,
            kind,
            r_old: cal.ratio(from),
            r_new: cal.ratio(to),
            r_from: cal.ratio(from),
            low,
            variant,
            phase: ShiftPhase::Fill,
            t_phase_s: 0.0,
            t_inertia_s: 0.0,
            prefill_s,
            fill_s,
            off_hold_kpa,
            on_ramp_from_kpa: 0.0,
            on_ramp_to_kpa: 0.0,
            off_ramp_from_kpa: off_hold_kpa,
            end_ramp_s: cal.end_phase_s,
            last: ShiftCommand::default(),
            speed_error_integral_rad: 0.0,
            sync_count: 0,
            tcc_locked_at_start: inp.tcc_locked,
            kickdown_inertia_s: cal.inertia_kickdown_s,
            torque_reduction_nm: 0.0,
            inertia_start_torque_nm: 0.0,
            shift_begin: false,
            syr: false,
            finished: false,
        })
    }

    /// The phase the TCM publishes. In a power-on downshift the off-going starts slipping
    /// before the fill is over; the inertia phase is published once the turbine has left the
    /// old ratio line (shift begin), as in every other shift.
    pub fn phase(&self) -> ShiftPhase {
        if self.finished {
            ShiftPhase::None
        } else if self.phase == ShiftPhase::Inertia && !self.shift_begin {
            ShiftPhase::Fill
        } else {
            self.phase
        }
    }

    /// The engine torque reduction the shift asks the ECM for this task, N m (the inertia
    /// phase of a power-on upshift; 0 otherwise).
    pub fn torque_reduction_nm(&self) -> f64 {
        self.torque_reduction_nm
    }

    /// Ratio progress along the smootherstep profile at `tau` (0..1 of the inertia phase),
    /// and its rate per second for a phase of `duration_s`: speed, acceleration and its rate
    /// all start and end at zero, so the inertia torque fades in and out.
    fn profile(tau: f64, duration_s: f64) -> (f64, f64) {
        let p = tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau);
        let dp = 30.0 * tau * tau * (1.0 - tau) * (1.0 - tau) / duration_s;
        (p, dp)
    }

    /// Inertia on the turbine side of the shifting elements: the turbine's, and the
    /// engine's with the converter clutch locked.
    fn shifting_inertia_kgm2(cal: &Calibration, inp: &ShiftInputs) -> f64 {
        cal.input_inertia_kgm2
            + if inp.tcc_locked {
                cal.engine_inertia_kgm2
            } else {
                0.0
            }
    }

    /// The reduction a power-on upshift's inertia phase asks for: the torque the profile's
    /// deceleration of the turbine (and the engine, locked) releases into the on-coming,
    /// at most [`Calibration::torque_reduction_max_frac`] of the turbine torque when the
    /// phase began (the torque reported later is already lowered by the request, or not at
    /// all by an ECM that ignores it: neither may raise the request).
    fn reduction_for(&self, cal: &Calibration, inp: &ShiftInputs, duration_s: f64) -> f64 {
        let tau = (self.t_inertia_s / duration_s).clamp(0.0, 1.0);
        let (_, dp) = Self::profile(tau, duration_s);
        let decel = inp.toss_rad_s * (self.r_from - self.r_new) * dp;
        let released = Self::shifting_inertia_kgm2(cal, inp) * decel.max(0.0);
        released.min(cal.torque_reduction_max_frac * self.inertia_start_torque_nm)
    }

    fn enter(&mut self, phase: ShiftPhase) {
        self.phase = phase;
        self.t_phase_s = 0.0;
    }

    /// Turbine speed distance from the old line toward the new one (positive = progress).
    fn progress_rad_s(&self, inp: &ShiftInputs) -> f64 {
        let old = self.r_old * inp.toss_rad_s;
        let dir = (self.r_new - self.r_old).signum();
        (inp.tiss_rad_s - old) * dir
    }

    fn synchronous(&mut self, cal: &Calibration, inp: &ShiftInputs) -> bool {
        let new = self.r_new * inp.toss_rad_s;
        if (inp.tiss_rad_s - new).abs() < cal.sync_band_rad_s {
            self.sync_count = self.sync_count.saturating_add(1);
        } else {
            self.sync_count = 0;
        }
        self.sync_count >= 2
    }

    /// Static torque the on-coming needs in the new gear, as net pressure.
    fn on_static_kpa(&self, cal: &Calibration, inp: &ShiftInputs) -> f64 {
        self.swap.on.map_or(0.0, |s| {
            let t = gears::torque_factor(self.to, s) * inp.turbine_torque_nm.abs();
            net_kpa_for_torque(cal, s, t)
        })
    }

    /// Whether the on-coming holds the turbine back in the inertia phase (an upshift's) rather
    /// than pulling it up (a power-off downshift's).
    fn on_coming_holds(&self) -> bool {
        self.kind != ShiftKind::PowerOffDownshift
    }

    /// Bumpless transfer from the torque phase's ramp to the inertia phase's speed loop: the
    /// profile starts at the turbine's ratio now, and the loop's integral starts where its
    /// first output is the torque the on-coming carries at `on_kpa` (the ramp's last
    /// request). The turbine only moved once the on-coming carried more than the estimated
    /// turbine torque; that difference is the estimate's error, which the integral holds,
    /// so the request carries on from the ramp instead of stepping down to the estimate.
    fn hand_over_to_speed_loop(&mut self, cal: &Calibration, inp: &ShiftInputs, on_kpa: f64) {
        if inp.toss_rad_s.abs() > 1.0 {
            let (lo, hi) = (self.r_old.min(self.r_new), self.r_old.max(self.r_new));
            self.r_from = (inp.tiss_rad_s / inp.toss_rad_s).clamp(lo, hi);
        }
        let Some(s) = self.swap.on else { return };
        let factor = gears::torque_factor(self.to, s);
        if factor <= 0.0 {
            return;
        }
        let carried_nm = on_kpa * cal.torque_per_kpa[s.index()] / factor;
        let sign = if self.on_coming_holds() { 1.0 } else { -1.0 };
        // The loop's output: sign x (T_turbine - j I / (tau Ti)) = carried.
        let gain = Self::shifting_inertia_kgm2(cal, inp)
            / (cal.speed_loop_tau_s * cal.speed_loop_integral_s);
        self.speed_error_integral_rad = (inp.turbine_torque_nm - sign * carried_nm) / gain;
    }

    /// Closed-loop torque (turbine side) that makes the turbine follow the profile, for an
    /// element that holds the turbine back (`holds`) or pulls it up.
    fn speed_loop_torque_nm(
        &mut self,
        cal: &Calibration,
        inp: &ShiftInputs,
        duration_s: f64,
        holds: bool,
    ) -> f64 {
        let tau = (self.t_inertia_s / duration_s).clamp(0.0, 1.0);
        let (p, dp) = Self::profile(tau, duration_s);
        let (r_from, r_new) = (self.r_from, self.r_new);
        let target = inp.toss_rad_s * (r_from + (r_new - r_from) * p);
        let accel_demand = inp.toss_rad_s * (r_new - r_from) * dp;
        let error = target - inp.tiss_rad_s;
        let j = Self::shifting_inertia_kgm2(cal, inp);
        let hold = inp.turbine_torque_nm
            - j * (accel_demand
                + error / cal.speed_loop_tau_s
                + self.speed_error_integral_rad
                    / (cal.speed_loop_tau_s * cal.speed_loop_integral_s));
        let torque = if holds { hold } else { -hold };
        // Integrate only while the output is not pinned at zero (anti-windup).
        if torque > 0.0 || (error > 0.0) != holds {
            self.speed_error_integral_rad += error * cal.period_s;
        }
        torque.max(0.0)
    }

    fn inertia_duration_s(&self, cal: &Calibration) -> f64 {
        let base = match self.kind {
            ShiftKind::PowerOnUpshift => {
                cal.inertia_upshift_s[(self.from.clamp(1, 5) - 1) as usize]
            }
            ShiftKind::PowerOffUpshift => cal.inertia_power_off_upshift_s,
            ShiftKind::PowerOffDownshift => cal.inertia_downshift_s,
            ShiftKind::PowerOnDownshift => return self.kickdown_inertia_s,
        };
        // With the converter locked the engine's inertia changes speed too: a longer phase
        // keeps the inertia torque (and the shift shock) in bounds.
        if self.tcc_locked_at_start {
            base * cal.inertia_locked_tcc_factor
        } else {
            base
        }
    }

    /// One TCM task: returns the pressure requests for the swapping elements.
    pub fn step(&mut self, cal: &Calibration, inp: &ShiftInputs) -> ShiftCommand {
        let dt = cal.period_s;
        self.t_phase_s += dt;
        let reducing = self.kind == ShiftKind::PowerOnUpshift && self.phase == ShiftPhase::Inertia;
        let old_line = self.r_old * inp.toss_rad_s;
        let band = cal
            .begin_band_rad_s
            .max(cal.begin_band_frac * old_line.abs());
        if !self.shift_begin && self.progress_rad_s(inp) > band {
            self.shift_begin = true;
        }
        // A tip-in while a power-off downshift fills (the driver back on the pedal after a
        // coast or a brake): the engine is about to raise the turbine, so the off-going
        // controls the shift as in a kickdown (a TCM's change of mind). Decided over the fill,
        // as an upshift's kind is decided at its end: a threshold crossed a task earlier or
        // later must not choose between two strategies that far apart.
        if self.kind == ShiftKind::PowerOffDownshift
            && self.phase == ShiftPhase::Fill
            && inp.pedal_frac > cal.power_on_downshift_pedal_frac
            && inp.turbine_torque_nm > cal.power_on_torque_nm
        {
            self.kind = ShiftKind::PowerOnDownshift;
        }
        let cmd = if self.kind == ShiftKind::PowerOnDownshift {
            self.step_off_controlled(cal, inp)
        } else {
            self.step_on_controlled(cal, inp)
        };
        // Asked for the inertia phase's tasks (the one it ended in included: the profile's
        // rate is zero there anyway).
        self.torque_reduction_nm = if reducing {
            self.reduction_for(cal, inp, self.inertia_duration_s(cal))
        } else {
            0.0
        };
        self.last = cmd;
        cmd
    }

    /// Starts the torque phase: the on-coming ramps from stroke pressure to `margin` times
    /// its static need in the new gear, the off-going from `off_kpa` down.
    fn begin_torque_phase(
        &mut self,
        cal: &Calibration,
        inp: &ShiftInputs,
        off_kpa: f64,
        margin: f64,
    ) {
        self.on_ramp_from_kpa = stroke_net_kpa(cal);
        self.on_ramp_to_kpa = self.on_static_kpa(cal, inp).max(stroke_net_kpa(cal)) * margin;
        self.off_ramp_from_kpa = off_kpa;
        self.enter(ShiftPhase::Torque);
    }

    fn fill_command(&self, cal: &Calibration) -> f64 {
        if self.t_phase_s <= self.prefill_s {
            cal.full_net_kpa
        } else {
            stroke_net_kpa(cal)
        }
    }

    fn ramp(from: f64, to: f64, t: f64, duration: f64) -> f64 {
        from + (to - from) * (t / duration).clamp(0.0, 1.0)
    }

    /// Upshifts and power-off downshifts: the on-coming element controls the inertia phase.
    fn step_on_controlled(&mut self, cal: &Calibration, inp: &ShiftInputs) -> ShiftCommand {
        let early = self.variant == Variant::EarlyRelease;
        let late = self.variant == Variant::LateRelease;
        let full = cal.full_net_kpa;
        match self.phase {
            ShiftPhase::Fill => {
                let off = if early {
                    0.0
                } else {
                    Self::ramp(
                        full,
                        self.off_hold_kpa,
                        self.t_phase_s,
                        self.fill_s.max(cal.period_s),
                    )
                };
                let on = self.fill_command(cal);
                if self.t_phase_s >= self.fill_s {
                    // Power on or off is decided from the torque when the on-coming is ready:
                    // a tip-out just before the command leaves the turbine still driven.
                    if self.to > self.from {
                        self.kind = if inp.turbine_torque_nm > cal.power_on_torque_nm {
                            ShiftKind::PowerOnUpshift
                        } else {
                            ShiftKind::PowerOffUpshift
                        };
                    }
                    self.begin_torque_phase(cal, inp, off, 1.0);
                }
                ShiftCommand {
                    off_kpa: off,
                    on_kpa: on,
                }
            }
            ShiftPhase::Torque => {
                let t = self.t_phase_s;
                let d = cal.torque_phase_s;
                // Keep ramping the on-coming past its static level until the turbine moves.
                let on = Self::ramp(self.on_ramp_from_kpa, self.on_ramp_to_kpa, t, d)
                    + (t - d).max(0.0) / d * 0.5 * self.on_ramp_to_kpa;
                let off = if early {
                    0.0
                } else if late {
                    self.off_ramp_from_kpa.max(self.off_hold_kpa)
                } else {
                    Self::ramp(self.off_ramp_from_kpa, 0.0, t, d)
                };
                let on = on.min(full);
                let done = self.shift_begin || t >= 3.0 * d || self.synchronous(cal, inp);
                if done {
                    self.t_inertia_s = 0.0;
                    self.inertia_start_torque_nm = inp.turbine_torque_nm.max(0.0);
                    self.shift_begin = true;
                    self.hand_over_to_speed_loop(cal, inp, on);
                    self.enter(ShiftPhase::Inertia);
                }
                ShiftCommand {
                    off_kpa: off,
                    on_kpa: on,
                }
            }
            ShiftPhase::Inertia => {
                self.t_inertia_s += cal.period_s;
                let duration = self.inertia_duration_s(cal);
                let torque = self.speed_loop_torque_nm(cal, inp, duration, self.on_coming_holds());
                let on = self.swap.on.map_or(0.0, |s| {
                    let t = gears::torque_factor(self.to, s) * torque;
                    net_kpa_for_torque(cal, s, t).clamp(stroke_net_kpa(cal), full)
                });
                let off = if late && self.t_inertia_s < Variant::LATE_HOLD_S {
                    self.off_ramp_from_kpa.max(self.off_hold_kpa)
                } else {
                    0.0
                };
                let synced = self.synchronous(cal, inp);
                if synced || self.t_phase_s >= cal.inertia_timeout_s {
                    self.syr = synced;
                    self.on_ramp_from_kpa = on;
                    self.enter(ShiftPhase::End);
                }
                ShiftCommand {
                    off_kpa: off,
                    on_kpa: on,
                }
            }
            ShiftPhase::End | ShiftPhase::None => self.end_phase(cal),
        }
    }

    /// Power-on downshift: the off-going element slips under closed loop while engine
    /// torque raises the turbine; the on-coming takes over at synchronous speed.
    fn step_off_controlled(&mut self, cal: &Calibration, inp: &ShiftInputs) -> ShiftCommand {
        let full = cal.full_net_kpa;
        let early = self.variant == Variant::EarlyRelease;
        let late = self.variant == Variant::LateRelease;
        let off_elem = self.swap.off.expect("a downshift releases an element");
        match self.phase {
            ShiftPhase::Fill => {
                let on = self.fill_command(cal);
                let off = if early {
                    0.0
                } else {
                    Self::ramp(
                        full,
                        self.off_hold_kpa,
                        self.t_phase_s,
                        0.5 * self.fill_s.max(cal.period_s),
                    )
                };
                // The off-going lets the turbine go as soon as it is down to its holding level.
                if self.t_phase_s >= 0.5 * self.fill_s {
                    // Only the turbine torque can raise the turbine: give the profile (peak
                    // acceleration 1.875 x mean) the time that torque needs, keeping a fifth
                    // of it for the off-going to hold.
                    let rise_rad_s = inp.toss_rad_s * (self.r_new - self.r_old);
                    let drive_nm = 0.8 * inp.turbine_torque_nm.max(50.0);
                    let needed_s = 1.875 * cal.input_inertia_kgm2 * rise_rad_s / drive_nm;
                    self.kickdown_inertia_s =
                        needed_s.clamp(cal.inertia_kickdown_s, cal.inertia_kickdown_max_s);
                    self.t_inertia_s = 0.0;
                    self.off_ramp_from_kpa = off;
                    self.enter(ShiftPhase::Inertia);
                }
                ShiftCommand {
                    off_kpa: off,
                    on_kpa: on,
                }
            }
            ShiftPhase::Inertia => {
                self.t_inertia_s += cal.period_s;
                let duration = self.inertia_duration_s(cal);
                let torque = self.speed_loop_torque_nm(cal, inp, duration, true);
                let mut off = net_kpa_for_torque(
                    cal,
                    off_elem,
                    gears::torque_factor(self.from, off_elem) * torque,
                )
                .min(full);
                if early {
                    off = 0.0;
                }
                if late && self.t_inertia_s < Variant::LATE_HOLD_S {
                    off = self.off_hold_kpa;
                }
                // On-coming: finish the fill, then wait stroked at the kiss point (no drag on
                // the turbine it is waiting for).
                let t_fill = self.t_phase_s + 0.5 * self.fill_s;
                let on = if t_fill <= self.prefill_s {
                    full
                } else if t_fill <= self.fill_s {
                    stroke_net_kpa(cal)
                } else {
                    cal.kiss_net_kpa
                };
                let new = self.r_new * inp.toss_rad_s;
                let near = (inp.tiss_rad_s - new).abs() < 3.0 * cal.sync_band_rad_s;
                if near || self.t_phase_s >= cal.inertia_timeout_s {
                    self.syr = near;
                    self.begin_torque_phase(cal, inp, off, 1.2);
                }
                ShiftCommand {
                    off_kpa: off,
                    on_kpa: on,
                }
            }
            ShiftPhase::Torque => {
                let t = self.t_phase_s;
                let d = cal.torque_phase_s;
                // The off-going is out in half the phase: the torque has changed hands and the
                // end phase begins; the on-coming's ramp carries on into it, the time its
                // torque-phase ramp had left added to the end phase's.
                let release_s = 0.5 * d;
                let on = Self::ramp(self.on_ramp_from_kpa, self.on_ramp_to_kpa, t, d);
                let off = if late {
                    self.off_ramp_from_kpa
                } else {
                    Self::ramp(self.off_ramp_from_kpa, 0.0, t, release_s)
                };
                if !self.syr && self.synchronous(cal, inp) {
                    self.syr = true;
                }
                if t >= release_s {
                    self.on_ramp_from_kpa = on;
                    self.end_ramp_s = cal.end_phase_s + (d - t).max(0.0);
                    self.enter(ShiftPhase::End);
                }
                ShiftCommand {
                    off_kpa: off,
                    on_kpa: on,
                }
            }
            ShiftPhase::End | ShiftPhase::None => self.end_phase(cal),
        }
    }

    fn end_phase(&mut self, cal: &Calibration) -> ShiftCommand {
        let on = Self::ramp(
            self.on_ramp_from_kpa,
            cal.full_net_kpa,
            self.t_phase_s,
            self.end_ramp_s,
        );
        if self.t_phase_s >= self.end_ramp_s {
            self.finished = true;
        }
        ShiftCommand {
            off_kpa: 0.0,
            on_kpa: on,
        }
    }

    /// The element held through the shift (common to both gears), if any besides F1.
    pub fn held(&self) -> impl Iterator<Item = Solenoid> + '_ {
        let from = gears::applied(self.from, self.low);
        let to = gears::applied(self.to, self.low);
        from.iter().copied().filter(move |s| to.contains(s))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn inputs(pedal_frac: f64, turbine_torque_nm: f64) -> ShiftInputs {
        // 3rd at about 20 km/h.
        ShiftInputs {
            tiss_rad_s: 95.0,
            toss_rad_s: 55.0,
            turbine_torque_nm,
            tft_c: 80.0,
            tcc_locked: false,
            pedal_frac,
        }
    }

    fn coast_downshift(cal: &Calibration) -> ShiftControl {
        let inp = inputs(0.0, -10.0);
        let s = ShiftControl::start(cal, Variant::Reference, 3, 2, false, 0.0, &inp).unwrap();
        assert_eq!(s.kind, ShiftKind::PowerOffDownshift);
        s
    }

    #[test]
    fn a_tip_in_while_a_coast_downshift_fills_hands_it_to_the_off_going() {
        let cal = Calibration::default();
        let mut s = coast_downshift(&cal);
        s.step(&cal, &inputs(0.0, -10.0));
        assert_eq!(s.kind, ShiftKind::PowerOffDownshift);
        // Back on the pedal with the turbine driven: a kickdown's strategy from here.
        s.step(&cal, &inputs(0.6, 150.0));
        assert_eq!(s.kind, ShiftKind::PowerOnDownshift);
        // Pedal alone (the turbine not yet driven) or torque alone does not change it.
        let mut s = coast_downshift(&cal);
        s.step(&cal, &inputs(0.6, 0.0));
        s.step(&cal, &inputs(0.0, 150.0));
        assert_eq!(s.kind, ShiftKind::PowerOffDownshift);
    }

    /// The reductions a 3->4 upshift asks for over its phases, with the turbine torque
    /// `turbine_torque_nm` and the turbine held where it is (the profile, not the turbine,
    /// sets the request): (phase, request) per task until the shift ends.
    fn reductions(cal: &Calibration, turbine_torque_nm: f64) -> Vec<(ShiftPhase, f64)> {
        let inp = ShiftInputs {
            // On the 3rd-gear line: the profile starts from the ratio the turbine is at.
            tiss_rad_s: 55.0 * cal.ratio(3),
            ..inputs(0.5, turbine_torque_nm)
        };
        let mut s = ShiftControl::start(cal, Variant::Reference, 3, 4, false, 0.5, &inp).unwrap();
        let mut out = Vec::new();
        while !s.finished {
            s.step(cal, &inp);
            out.push((s.phase, s.torque_reduction_nm()));
            assert!(out.len() < 2000, "the shift never ends");
        }
        out
    }

    #[test]
    fn a_power_on_upshift_asks_for_the_inertia_torque_off_the_engine_in_its_inertia_phase() {
        let cal = Calibration::default();
        let r = reductions(&cal, 200.0);
        // None outside the inertia phase.
        assert!(r
            .iter()
            .filter(|(p, _)| *p != ShiftPhase::Inertia)
            .all(|&(_, nm)| nm == 0.0));
        // In it: the turbine inertia times the profile's deceleration, at most half the
        // turbine torque. The profile's peak rate is 1.875 x the mean: the 3->4 step at
        // this output speed over the phase's length.
        let peak = r.iter().map(|&(_, nm)| nm).fold(0.0, f64::max);
        let duration = cal.inertia_upshift_s[2];
        let step_rad_s = 55.0 * (cal.ratio(3) - cal.ratio(4));
        let expected = cal.input_inertia_kgm2 * 1.875 * step_rad_s / duration;
        assert!(
            (peak - expected.min(100.0)).abs() < 0.02 * expected,
            "peak {peak} N m, expected {expected}"
        );
        // It fades in and out with the profile (no step at either end).
        let inertia: Vec<f64> = r
            .iter()
            .filter(|(p, _)| *p == ShiftPhase::Inertia)
            .map(|&(_, nm)| nm)
            .collect();
        assert!(inertia[0] < 0.05 * peak && inertia[inertia.len() - 1] < 0.05 * peak);
        // The cap: with little torque to take off, half of it.
        let small = reductions(&cal, 40.0);
        let small_peak = small.iter().map(|&(_, nm)| nm).fold(0.0, f64::max);
        assert!((small_peak - 20.0).abs() < 1e-9, "{small_peak}");
    }

    #[test]
    fn a_power_off_upshift_or_the_variant_without_it_asks_for_no_reduction() {
        let cal = Calibration::default();
        assert!(reductions(&cal, 5.0).iter().all(|&(_, nm)| nm == 0.0));
        let off = Variant::NoTorqueReduction.calibrate(Calibration::default());
        assert!(reductions(&off, 200.0).iter().all(|&(_, nm)| nm == 0.0));
    }

    #[test]
    fn after_the_fill_a_coast_downshift_keeps_its_strategy() {
        let cal = Calibration::default();
        let mut s = coast_downshift(&cal);
        let mut steps = 0;
        while s.phase == ShiftPhase::Fill {
            s.step(&cal, &inputs(0.0, -10.0));
            steps += 1;
            assert!(steps < 1000, "the fill never ends");
        }
        s.step(&cal, &inputs(0.6, 150.0));
        assert_eq!(s.kind, ShiftKind::PowerOffDownshift);
    }
}
