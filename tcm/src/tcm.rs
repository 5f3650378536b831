//! The reference TCM: lever handling (P, R, N, D, L with garage shifts and reverse inhibit),
//! the shift schedule, clutch-to-clutch shifts, converter clutch, and the pressure-to-current
//! outputs. Stepped at its task period by the harness; pure and deterministic.

use crate::calibration::Calibration;
use crate::converter_model;
use crate::diagnostics::{self, DiagContext, Diagnostics};
use crate::garage::Engagement;
use crate::gears;
use crate::io::{Lever, ShiftPhase, Solenoid, TcmInputs, TcmOutputs, SOLENOID_COUNT};
use crate::pressure::current_for_net_kpa;
use crate::schedule;
use crate::schedule_speed::ScheduleSpeed;
use crate::shift::{ShiftControl, ShiftInputs, ShiftKind};
use crate::tcc::ConverterClutch;
use crate::uds_server::{Live, UdsServer};
use crate::variant::Variant;

/// Limp-home gears in order of preference.
const LIMP_HOME_GEARS: [i8; 5] = [4, 3, 5, 2, 6];

/// Reverse is inhibited above this forward speed, km/h.
const REVERSE_INHIBIT_KPH: f64 = 8.0;

/// What the lever has engaged.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Range {
    Neutral,
    Reverse,
    Forward { low: bool },
}

/// How limp home goes on this task ([`Tcm::limp_walk`]).
enum LimpWalk {
    /// A controlled shift toward the limp gear to this gear (or, the current gear: wait).
    Shift(i8),
    /// Engage the limp gear from what still holds of a gear a failed element broke.
    Engage,
    /// A broken gear and the car too fast for the limp gear: neutral until it is not.
    Neutral,
    /// Hold the limp gear directly.
    Hold,
}

/// The reference TCM and its state.
#[derive(Debug, Clone)]
pub struct Tcm {
    cal: Calibration,
    variant: Variant,
    range: Range,
    /// Attained gear: 1..=6 forward, -1 reverse, 0 neutral.
    gear: i8,
    shift: Option<ShiftControl>,
    engagement: Option<Engagement>,
    since_shift_s: f64,
    /// Time since the last tip-out, and whether the pedal was pressed before it.
    since_tip_out_s: f64,
    pedal_was_pressed: bool,
    tcc: ConverterClutch,
    low_lr_kpa: f64,
    /// A gear asked for from outside the shift schedule (play-back of a recording's commanded
    /// gear, as a calibration tool's gear override does); `None`: the schedule decides.
    gear_request: Option<i8>,
    tcc_request: Option<bool>,
    diagnostics: Diagnostics,
    out: TcmOutputs,
    uds: UdsServer,
    /// The output speed the shift schedule reads ([`crate::schedule_speed`]), and its value
    /// this task.
    schedule_speed: ScheduleSpeed,
    schedule_toss_rad_s: f64,
    /// In limp home on the way to the limp gear by controlled shifts: the gear the next one
    /// goes to (`Some(current)`: wait in this gear until the car is slow enough).
    limp_next: Option<i8>,
    /// In limp home holding neutral out of a broken gear ([`LimpWalk::Neutral`]): no gear
    /// ratio for the diagnostics to expect.
    limp_neutral: bool,
}

impl Tcm {
    /// A TCM at rest with `lever` selected and, for D/L, `gear` already engaged.
    pub fn new(cal: Calibration, variant: Variant, lever: Lever, gear: i8) -> Self {
        let (range, gear) = match lever {
            Lever::Park | Lever::Neutral => (Range::Neutral, 0),
            Lever::Reverse => (Range::Reverse, -1),
            Lever::Drive => (Range::Forward { low: false }, gear.clamp(1, 6)),
            Lever::Low => (Range::Forward { low: true }, gear.clamp(1, 6)),
        };
        let mut tcm = Tcm {
            cal: variant.calibrate(cal),
            variant,
            range,
            gear,
            shift: None,
            engagement: None,
            since_shift_s: 10.0,
            since_tip_out_s: 10.0,
            pedal_was_pressed: false,
            tcc: ConverterClutch::default(),
            low_lr_kpa: 0.0,
            gear_request: None,
            tcc_request: None,
            limp_next: None,
            limp_neutral: false,
            diagnostics: if variant == Variant::NoDebounce {
                Diagnostics::undebounced()
            } else {
                Diagnostics::default()
            },
            out: TcmOutputs::default(),
            uds: UdsServer::default(),
            schedule_speed: ScheduleSpeed::default(),
            schedule_toss_rad_s: 0.0,
        };
        if matches!(range, Range::Forward { low: true }) && gear == 1 {
            tcm.low_lr_kpa = tcm.cal.full_net_kpa;
        }
        tcm.out = tcm.outputs(&tcm.held_pressures(), ShiftPhase::None);
        tcm
    }

    /// Overrides the shift schedule with this forward gear (1..=6) from the next task on;
    /// `None` hands the choice back to the schedule. Shifts still run one at a time through
    /// the shift control, and the shift interval and tip-out hold do not apply.
    pub fn request_gear(&mut self, gear: Option<i8>) {
        self.gear_request = gear.map(|g| g.clamp(1, 6));
    }

    /// Overrides the converter-clutch schedule from the next task on: `Some(true)` applies it
    /// (ramped), `Some(false)` opens it, `None` hands it back to the schedule (play-back of a
    /// recording's converter-clutch state).
    pub fn request_tcc(&mut self, applied: Option<bool>) {
        self.tcc_request = applied;
    }

    pub fn calibration(&self) -> &Calibration {
        &self.cal
    }

    /// Outputs of the latest task (or the initial ones).
    pub fn outputs_now(&self) -> &TcmOutputs {
        &self.out
    }

    fn held_pressures(&self) -> [f64; SOLENOID_COUNT] {
        let mut net = [0.0; SOLENOID_COUNT];
        let low = matches!(self.range, Range::Forward { low: true });
        for s in gears::applied(self.gear, false) {
            net[s.index()] = self.cal.full_net_kpa;
        }
        if low && self.gear == 1 {
            net[Solenoid::Lr.index()] = self.low_lr_kpa;
        }
        net
    }

    fn outputs(&self, net: &[f64; SOLENOID_COUNT], phase: ShiftPhase) -> TcmOutputs {
        let mut current = [0.0; SOLENOID_COUNT];
        for s in Solenoid::ALL {
            current[s.index()] = current_for_net_kpa(&self.cal, s, net[s.index()]);
        }
        let (gear_cmd, begin, syr, finish) = if let Some(sh) = &self.shift {
            (sh.to, sh.shift_begin, sh.syr, sh.finished)
        } else if let Some(en) = &self.engagement {
            (en.target, en.shift_begin, en.syr, en.finished)
        } else {
            (self.gear, false, false, false)
        };
        TcmOutputs {
            solenoid_current_a: current,
            gear_cmd,
            gear: self.gear,
            phase,
            shift_begin: begin,
            syr,
            shift_finish: finish,
            dtc_bits: self.diagnostics.bits(),
            limp_home: self.diagnostics.limp_home(),
            engine_torque_reduction_nm: self
                .shift
                .as_ref()
                .map_or(0.0, |sh| sh.torque_reduction_nm()),
        }
    }

    /// The range the lever asks for, with reverse inhibited at forward speed.
    fn lever_range(&self, inp: &TcmInputs) -> Range {
        match inp.lever {
            Lever::Park | Lever::Neutral => Range::Neutral,
            Lever::Reverse => {
                if schedule::vehicle_kph(&self.cal, inp.toss_rad_s) > REVERSE_INHIBIT_KPH {
                    Range::Neutral
                } else {
                    Range::Reverse
                }
            }
            Lever::Drive => Range::Forward { low: false },
            Lever::Low => Range::Forward { low: true },
        }
    }

    /// One task period: the diagnostics on what the pins read, then limp home or normal
    /// control; the UDS server learns the latched codes and the live values.
    pub fn step(&mut self, inp: &TcmInputs) -> TcmOutputs {
        let out = self.control(inp);
        let rpm = converter_model::RPM_PER_RAD_S;
        self.uds.update(
            self.diagnostics.bits(),
            Live {
                tft_c: inp.tft_c,
                gear: self.gear,
                tiss_rpm: inp.tiss_rad_s * rpm,
                toss_rpm: inp.toss_rad_s * rpm,
                limp_home: out.limp_home,
            },
        );
        out
    }

    /// A UDS request from a tester ([`crate::uds_server`]): its response, if one is due.
    /// Clearing DTCs clears the monitors too: a fault still present latches again.
    pub fn uds(&mut self, request: &[u8]) -> Option<Vec<u8>> {
        let handled = self.uds.handle(request);
        if handled.clear && self.variant != Variant::ClearKeepsDtcs {
            self.diagnostics.clear();
        }
        handled.response
    }

    fn control(&mut self, inp: &TcmInputs) -> TcmOutputs {
        let mut inp = *inp;
        if self.variant != Variant::NoDiagnostics {
            let forward = self.engagement.is_none()
                && !self.limp_neutral
                && matches!(self.range, Range::Forward { .. })
                && (1..=6).contains(&self.gear);
            let (a, b) = match &self.shift {
                Some(s) => (gears::ratio(s.from), gears::ratio(s.to)),
                None => (gears::ratio(self.gear), gears::ratio(self.gear)),
            };
            let ctx = DiagContext {
                ratio_band: forward.then_some((a.min(b), a.max(b))),
                freewheel_possible: self.gear == 1
                    && !matches!(self.range, Range::Forward { low: true }),
                vehicle_moving: schedule::vehicle_kph(&self.cal, inp.toss_rad_s) > 15.0,
                previous_command_a: self.out.solenoid_current_a,
            };
            self.diagnostics.step(&inp, &ctx, self.cal.period_s);
            (inp.tiss_rad_s, inp.toss_rad_s) = self.diagnostics.plausible_speeds(&inp);
            if !(diagnostics::TFT_MIN_C..=diagnostics::TFT_MAX_C).contains(&inp.tft_c) {
                inp.tft_c = diagnostics::TFT_SUBSTITUTE_C;
            }
            if self.diagnostics.brake_switch_failed() {
                inp.brake_switch = false;
            }
        }
        self.schedule_toss_rad_s = if self.variant == Variant::UnfilteredToss {
            inp.toss_rad_s
        } else {
            self.schedule_speed
                .update(inp.toss_rad_s, self.cal.period_s)
        };
        self.limp_neutral = false;
        if self.diagnostics.limp_home() {
            let wanted = self.lever_range(&inp);
            if let (Range::Forward { .. }, Range::Forward { .. }) = (self.range, wanted) {
                match self.limp_walk(&inp) {
                    LimpWalk::Shift(next) => {
                        self.limp_next = Some(next);
                        return self.control_step(&inp);
                    }
                    LimpWalk::Engage => {
                        let target = self.limp_home_gear();
                        let (_, released) = self.diagnostics.stuck_elements();
                        let held: Vec<Solenoid> = gears::applied(self.gear, false)
                            .iter()
                            .copied()
                            .filter(|s| !released[s.index()])
                            .collect();
                        self.engagement = Some(Engagement::from_held(
                            &self.cal, target, false, &held, inp.tft_c,
                        ));
                        self.limp_next = Some(target);
                        return self.control_step(&inp);
                    }
                    LimpWalk::Neutral => {
                        // Nothing applied (the broken gear's elements released too) until
                        // the car is slow enough to engage the limp gear.
                        self.limp_next = Some(self.gear);
                        self.limp_neutral = true;
                        self.out = self.outputs(&[0.0; SOLENOID_COUNT], ShiftPhase::None);
                        return self.out;
                    }
                    LimpWalk::Hold => {
                        self.limp_next = None;
                        return self.limp_home_step();
                    }
                }
            }
        }
        self.limp_next = None;
        self.control_step(&inp)
    }

    /// Whether gear `g` can be held with the elements the latched solenoid codes leave
    /// stuck: each stuck-applied element is one of the gear's, no stuck-released one is.
    fn holdable(&self, g: i8) -> bool {
        let (applied, released) = self.diagnostics.stuck_elements();
        let uses = gears::applied(g, false);
        Solenoid::ALL.iter().all(|s| {
            let i = s.index();
            let in_gear = uses.contains(s);
            let tie_up = applied[i] && !in_gear;
            let missing = released[i] && in_gear;
            !(tie_up || missing)
        })
    }

    /// The way to the limp gear by controlled shifts, one single-swap shift at a time into
    /// gears it can hold, a downshift only where the turbine lands at most at
    /// [`Calibration::limp_max_turbine_rad_s`]: the gear the next shift goes to, or the
    /// current one to wait in it. From a gear a failed element broke with no such shift out
    /// of it (in effect a neutral), an engagement of the limp gear from what still holds,
    /// once the turbine would land at most at the same speed (neutral until then).
    /// The limp gear is held directly where it is reached, where there is none, or where
    /// the speeds a shift is controlled by cannot be trusted.
    fn limp_walk(&self, inp: &TcmInputs) -> LimpWalk {
        if self.variant == Variant::LimpDrop {
            return LimpWalk::Hold;
        }
        let target = self.limp_home_gear();
        if let Some(sh) = &self.shift {
            // A shift under way: finish it (the walk's own, or one the fault came in).
            return LimpWalk::Shift(sh.to);
        }
        if let (Some(en), Some(_)) = (&self.engagement, self.limp_next) {
            return LimpWalk::Shift(en.target);
        }
        let walkable = target != 0
            && (1..=6).contains(&self.gear)
            && self.engagement.is_none()
            && self.diagnostics.speeds_trusted();
        if !walkable || self.gear == target {
            return LimpWalk::Hold;
        }
        let dir = (target - self.gear).signum();
        let lands_low =
            |g: i8| inp.toss_rad_s * self.cal.ratio(g) <= self.cal.limp_max_turbine_rad_s;
        let permitted = |g: i8| dir > 0 || lands_low(g);
        let mut g = target;
        while g != self.gear {
            if gears::swap(self.gear, g, false).is_some() && self.holdable(g) && permitted(g) {
                return LimpWalk::Shift(g);
            }
            g -= dir;
        }
        if self.holdable(self.gear) {
            LimpWalk::Shift(self.gear)
        } else if lands_low(target) {
            LimpWalk::Engage
        } else {
            LimpWalk::Neutral
        }
    }

    /// The limp-home gear the stuck elements allow: each stuck-applied element is one of
    /// the gear's, no stuck-released one is (0, neutral, when no gear qualifies).
    fn limp_home_gear(&self) -> i8 {
        LIMP_HOME_GEARS
            .into_iter()
            .find(|&g| self.holdable(g))
            .unwrap_or(0)
    }

    /// Limp home in D or L: a fixed gear held (its elements applied directly, as a
    /// hydraulic default gear would be), the converter clutch open, no shifts.
    fn limp_home_step(&mut self) -> TcmOutputs {
        self.shift = None;
        self.engagement = None;
        self.gear_request = None;
        self.gear = self.limp_home_gear();
        self.range = Range::Forward { low: false };
        self.low_lr_kpa = 0.0;
        let net = self.held_pressures();
        self.out = self.outputs(&net, ShiftPhase::None);
        self.out
    }

    /// Normal control for one task period.
    fn control_step(&mut self, inp: &TcmInputs) -> TcmOutputs {
        let dt = self.cal.period_s;
        self.since_shift_s += dt;
        self.since_tip_out_s += dt;
        if inp.throttle_frac > 0.10 {
            self.pedal_was_pressed = true;
        } else if inp.throttle_frac < 0.05 && self.pedal_was_pressed {
            self.pedal_was_pressed = false;
            self.since_tip_out_s = 0.0;
        }
        let wanted = self.lever_range(inp);
        self.handle_lever(wanted, inp);
        let kph = schedule::vehicle_kph(&self.cal, inp.toss_rad_s);
        let turbine_torque = converter_model::turbine_torque_nm(
            &self.cal,
            inp.engine_rad_s,
            inp.tiss_rad_s,
            inp.engine_torque_nm,
            self.tcc.locked(),
        );
        let shift_in = ShiftInputs {
            tiss_rad_s: inp.tiss_rad_s,
            toss_rad_s: inp.toss_rad_s,
            turbine_torque_nm: turbine_torque,
            tft_c: inp.tft_c,
            tcc_locked: self.tcc.locked(),
            pedal_frac: inp.throttle_frac,
        };

        // Engagement from neutral in progress.
        if let Some(en) = &mut self.engagement {
            let net = en.step(&self.cal, inp.tiss_rad_s, inp.toss_rad_s);
            let phase = en.phase();
            if en.finished {
                self.gear = en.target;
                self.since_shift_s = 0.0;
            }
            self.out = self.outputs(&net, phase);
            if self.engagement.as_ref().is_some_and(|e| e.finished) {
                self.engagement = None;
            }
            return self.out;
        }

        let low = matches!(self.range, Range::Forward { low: true });
        if let Range::Forward { .. } = self.range {
            let requested = self.gear_request;
            let interval_over = self.since_shift_s >= self.cal.shift_interval_s;
            if self.shift.is_none() && (interval_over || requested.is_some()) {
                // On the way to the limp gear its walk decides, not the schedule.
                let desired = requested.or(self.limp_next).unwrap_or_else(|| {
                    schedule::desired_gear(
                        &self.cal,
                        self.gear,
                        inp.throttle_frac,
                        self.schedule_toss_rad_s,
                        low,
                    )
                });
                let next = schedule::next_step(self.gear, desired, low);
                let tip_out_hold = requested.is_none()
                    && self.limp_next.is_none()
                    && next > self.gear
                    && self.since_tip_out_s < self.cal.tip_out_delay_s;
                if next != self.gear && !tip_out_hold {
                    self.shift = ShiftControl::start(
                        &self.cal,
                        self.variant,
                        self.gear,
                        next,
                        low,
                        inp.throttle_frac,
                        &shift_in,
                    );
                    if self.shift.is_some() {
                        self.low_lr_kpa = 0.0;
                    }
                }
            }
            if low && self.gear == 1 && self.shift.is_none() {
                self.low_lr_kpa =
                    (self.low_lr_kpa + dt / 0.3 * self.cal.full_net_kpa).min(self.cal.full_net_kpa);
            }
        }

        let mut net = self.held_pressures();
        let mut phase = ShiftPhase::None;
        if let Some(sh) = &mut self.shift {
            let cmd = sh.step(&self.cal, &shift_in);
            net = [0.0; SOLENOID_COUNT];
            for s in sh.held() {
                net[s.index()] = self.cal.full_net_kpa;
            }
            if let Some(off) = sh.swap.off {
                net[off.index()] = cmd.off_kpa;
            }
            if let Some(on) = sh.swap.on {
                net[on.index()] = cmd.on_kpa;
            }
            phase = sh.phase();
            if sh.finished {
                self.gear = sh.to;
                self.since_shift_s = 0.0;
                if sh.low && sh.to == 1 {
                    // LR came on as the shift's on-coming element and is at full pressure.
                    self.low_lr_kpa = self.cal.full_net_kpa;
                }
            }
        }
        // The converter clutch stays applied through upshifts and coast downshifts (opening
        // it at the start of a shift would leave a torque hole); a kickdown opens it.
        let kickdown = self
            .shift
            .as_ref()
            .is_some_and(|s| s.kind == ShiftKind::PowerOnDownshift);
        let gear_for_tcc = self.shift.as_ref().map_or(self.gear, |s| s.from.min(s.to));
        net[Solenoid::Tcc.index()] = self.tcc.step(
            &self.cal,
            gear_for_tcc,
            kph,
            inp.throttle_frac,
            inp.brake_switch,
            kickdown,
            // Limp home runs with the converter open.
            if self.limp_next.is_some() {
                Some(false)
            } else {
                self.tcc_request
            },
        );
        self.out = self.outputs(&net, phase);
        if self.shift.as_ref().is_some_and(|s| s.finished) {
            self.shift = None;
        }
        self.out
    }

    /// Reacts to a lever change: garage shift, drop to neutral, or change of forward range.
    fn handle_lever(&mut self, wanted: Range, inp: &TcmInputs) {
        if wanted == self.range {
            return;
        }
        match (self.range, wanted) {
            (Range::Forward { .. }, Range::Forward { low }) => {
                // D <-> L: same gear, the schedule takes it from here.
                self.range = Range::Forward { low };
                if !low {
                    self.low_lr_kpa = 0.0;
                }
            }
            (_, Range::Neutral) => {
                self.range = Range::Neutral;
                self.gear = 0;
                self.shift = None;
                self.engagement = None;
                self.low_lr_kpa = 0.0;
            }
            (Range::Neutral, target) => {
                let (gear, low) = match target {
                    Range::Reverse => (-1, false),
                    Range::Forward { low } => (
                        schedule::gear_for_speed(&self.cal, inp.toss_rad_s, inp.throttle_frac),
                        low,
                    ),
                    Range::Neutral => unreachable!("handled above"),
                };
                self.range = target;
                self.gear = 0;
                self.engagement = Some(Engagement::from_neutral(&self.cal, gear, low, inp.tft_c));
            }
            (_, _) => {
                // D <-> R directly: pass through neutral this task, engage next task.
                self.range = Range::Neutral;
                self.gear = 0;
                self.shift = None;
                self.engagement = None;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tcm_with(codes: &[&str]) -> Tcm {
        let mut t = Tcm::new(Calibration::default(), Variant::Reference, Lever::Drive, 5);
        let bits = codes
            .iter()
            .map(|c| 1 << diagnostics::bit_of(c).expect("a DTC"))
            .fold(0, |a, b| a | b);
        t.diagnostics.latch(bits);
        t
    }

    #[test]
    fn the_limp_gear_avoids_a_tie_up_and_a_missing_element() {
        // A sensor fault: the default 4th.
        assert_eq!(tcm_with(&["P0715"]).limp_home_gear(), 4);
        // 3-5-R cut: it stays applied, so 4th (UD + OD) would tie up: 3rd (UD + 3-5-R).
        assert_eq!(tcm_with(&["P0982"]).limp_home_gear(), 3);
        // OD shorted to battery: released, so 3rd.
        assert_eq!(tcm_with(&["P0977"]).limp_home_gear(), 3);
        // UD and 3-5-R both released: 6th (OD + 2-6).
        assert_eq!(tcm_with(&["P0974", "P0983"]).limp_home_gear(), 6);
        // 2-6 and LR both stuck applied: no gear has both: neutral.
        assert_eq!(tcm_with(&["P0980", "P0986"]).limp_home_gear(), 0);
    }

    fn cruising(toss_rad_s: f64, ratio: f64) -> TcmInputs {
        TcmInputs {
            toss_rad_s,
            tiss_rad_s: toss_rad_s * ratio,
            throttle_frac: 0.2,
            lever: Lever::Drive,
            tft_c: 80.0,
            ..TcmInputs::default()
        }
    }

    #[test]
    fn limp_home_with_a_speed_sensor_fault_holds_its_gear_at_once() {
        // Without a trusted TISS no shift can be controlled: the default gear directly.
        let mut t = tcm_with(&["P0715"]);
        let out = t.step(&cruising(100.0, 1.0));
        assert!(out.limp_home);
        assert_eq!((out.gear, out.gear_cmd), (4, 4));
    }

    #[test]
    fn limp_home_walks_to_its_gear_by_a_controlled_shift_when_the_speed_permits() {
        // 3-5-R stuck applied in 5th: the limp gear 3rd (UD and 3-5-R) is one swap away.
        let cal = Calibration::default();
        let mut t = tcm_with(&["P0982"]);
        let inp = cruising(100.0, cal.ratio(5));
        let out = t.step(&inp);
        assert!(out.limp_home);
        assert_eq!(
            (out.gear, out.gear_cmd, out.phase),
            (5, 3, ShiftPhase::Fill)
        );
        let (mut inp, mut steps) = (inp, 0);
        loop {
            let out = t.step(&inp);
            if out.gear == 3 {
                break;
            }
            inp.solenoid_sense_a = out.solenoid_current_a;
            steps += 1;
            assert!(steps < 500, "the walk never reached 3rd");
        }
        assert_eq!(
            t.outputs_now().dtc_bits.count_ones(),
            1,
            "no other code set"
        );
        // Too fast for 3rd (the turbine would land above 4500 rpm): it waits in 5th.
        let mut t = tcm_with(&["P0982"]);
        let fast = cruising(400.0, cal.ratio(5));
        assert!(fast.toss_rad_s * cal.ratio(3) > cal.limp_max_turbine_rad_s);
        let mut inp = fast;
        for _ in 0..200 {
            let out = t.step(&inp);
            assert_eq!((out.gear, out.gear_cmd), (5, 5));
            // The drivers' feedback carries what was commanded (no circuit fault).
            inp.solenoid_sense_a = out.solenoid_current_a;
        }
    }

    #[test]
    fn a_gear_a_failed_element_broke_engages_the_limp_gear_or_waits_in_neutral() {
        // OD released in 6th (OD and 2-6): no single swap reaches 3rd, so 3rd is engaged
        // from what still holds; too fast for 3rd, nothing is applied.
        let cal = Calibration::default();
        let broken = || {
            let mut t = Tcm::new(Calibration::default(), Variant::Reference, Lever::Drive, 6);
            t.diagnostics
                .latch(1 << diagnostics::bit_of("P0977").expect("a DTC"));
            t
        };
        let mut t = broken();
        let out = t.step(&cruising(100.0, cal.ratio(6)));
        assert!(out.limp_home);
        assert_eq!((out.gear_cmd, out.phase), (3, ShiftPhase::Fill));
        let mut t = broken();
        let out = t.step(&cruising(400.0, cal.ratio(6)));
        for s in Solenoid::ALL {
            let released = current_for_net_kpa(&cal, s, 0.0);
            assert_eq!(out.solenoid_current_a[s.index()], released, "{s:?}");
        }
    }

    #[test]
    fn driveline_shuffle_across_a_shift_line_does_not_command_a_shift() {
        // Cruising in 3rd at 35 % pedal, 3 % below the 3-4 line, with the output speed
        // ringing +-6 % at 5 Hz: the filtered schedule stays in 3rd; read raw, a swing above
        // the line asks for 4th. The solenoids' sense currents follow their commands.
        let highest = |variant| {
            let cal = Calibration::default();
            let line = cal.upshift_kph[2];
            let line_kph = line[1] + 0.4 * (line[2] - line[1]);
            let mean = 0.97 * line_kph / 3.6 / cal.rolling_radius_m * cal.final_drive;
            let mut t = Tcm::new(cal, variant, Lever::Drive, 3);
            let mut sense = t.step(&TcmInputs::default()).solenoid_current_a;
            let mut highest = 3;
            for k in 0..300 {
                let time = k as f64 * 0.01;
                let toss = mean * (1.0 + 0.06 * (std::f64::consts::TAU * 5.0 * time).sin());
                let out = t.step(&TcmInputs {
                    toss_rad_s: toss,
                    tiss_rad_s: toss * gears::ratio(3),
                    engine_rad_s: toss * gears::ratio(3) + 20.0,
                    throttle_frac: 0.35,
                    lever: Lever::Drive,
                    tft_c: 80.0,
                    solenoid_sense_a: sense,
                    ..TcmInputs::default()
                });
                assert!(!out.limp_home, "{variant:?} at {time} s");
                sense = out.solenoid_current_a;
                highest = highest.max(out.gear_cmd);
            }
            highest
        };
        assert_eq!(highest(Variant::Reference), 3);
        assert_eq!(highest(Variant::UnfilteredToss), 4);
    }
}
