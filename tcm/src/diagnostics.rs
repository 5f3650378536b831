//! On-board diagnostics of the reference TCM: the circuit and plausibility monitors a
//! production TCM runs every task, their diagnostic trouble codes (DTCs), and which of them
//! put the transmission into limp home.
//!
//! Monitors (each debounced by an up/down counter: up by the task period while the condition
//! holds, down by a quarter of it while it does not, so a contact that is bad half the time
//! still trips; a DTC latches until the TCM restarts):
//! - speed sensors: in a forward gear or a shift between two (not during an engagement from
//!   neutral) TISS must be TOSS times a ratio within the gear's (the shift's two gears')
//!   within max(300 rpm, 25 %) once either shows speed; below it is allowed in 1st in D,
//!   where the one-way clutch may overrun. A mismatch for 0.5 s is P0715 (TISS reads
//!   nothing), P0720 (TOSS reads nothing) or P0730 (both read, the ratio is wrong: a slipping
//!   element or crossed sensors);
//!   While a sensor reads implausibly (before and after its DTC) the TCM uses its last
//!   plausible reading instead, so a dropout does not walk the shift schedule down;
//! - fluid temperature: beyond the sensor's range (below -45 or above 155 deg C) for 0.5 s is
//!   P0713 (high input: cut or shorted to battery) or P0712 (low input: shorted to ground);
//!   while out of range the TCM uses 80 deg C instead of the reading;
//! - solenoid circuits: the current feedback against the previous task's command (the one the
//!   coil carried since); for 0.3 s more than max(0.1 A, 30 %) below a command above 0.15 A is
//!   "circuit low" (cut or shorted to ground), more than max(0.15 A, 30 %) above it "circuit
//!   high" (shorted to battery or to another output).
//!
//! - brake switch: closed while the pedal is above 30 % above 15 km/h for 3 s is P0571
//!   (stuck on, or shorted to battery); the TCM then ignores the switch.
//!
//! Limp home: any speed-sensor, ratio or shift-solenoid DTC. In D or L the TCM then holds a
//! fixed gear with no shifting and the converter clutch open: 4th (UD and OD), or if a
//! solenoid fault leaves an element stuck applied or stuck released, the first of 3rd, 5th,
//! 2nd, 6th that the stuck elements allow without a tie-up; neutral if none does. A circuit
//! low (no current) leaves a normally-high element applied and a normally-low one released;
//! a circuit high (full current) the other way round.

use crate::io::{Solenoid, TcmInputs, SOLENOID_COUNT};

pub use contract::dtc::{bit_of, codes, DtcDef, DTCS};

const TISS: usize = 0;
const TOSS: usize = 1;
const RATIO: usize = 2;
const TFT_LOW: usize = 3;
const TFT_HIGH: usize = 4;
const SOL_LOW: usize = 5;
const SOL_HIGH: usize = 11;
const BRAKE_SWITCH: usize = 17;

const RPM: f64 = std::f64::consts::PI / 30.0;
/// TFT readings beyond these are out of the sensor's range, deg C.
pub const TFT_MIN_C: f64 = contract::tft::PLAUSIBLE_MIN_C;
pub const TFT_MAX_C: f64 = contract::tft::PLAUSIBLE_MAX_C;
/// Temperature used while the reading is out of range, deg C.
pub const TFT_SUBSTITUTE_C: f64 = 80.0;

/// What the monitors need to know of the TCM's own state this task.
#[derive(Debug, Clone, Copy)]
pub struct DiagContext {
    /// The ratios TISS / TOSS may take now (lowest, highest): the gear's in a locked
    /// forward gear, between the two gears' in a shift; `None` when not in a forward gear
    /// (neutral, reverse, an engagement from neutral).
    pub ratio_band: Option<(f64, f64)>,
    /// In 1st in D the one-way clutch may overrun (TISS below TOSS times the ratio).
    pub freewheel_possible: bool,
    /// Faster than walking pace (15 km/h): brake and pedal together at standstill are a
    /// hill start, not a fault.
    pub vehicle_moving: bool,
    /// The currents commanded by the previous task (the coils have carried them since).
    pub previous_command_a: [f64; SOLENOID_COUNT],
}

/// Monitor state: one debounce counter per DTC and the latched codes.
#[derive(Debug, Clone, Default)]
pub struct Diagnostics {
    counters: [f64; DTCS.len()],
    latched: u32,
    /// Set on the first bad sample instead of after the debounce time (a faulty variant).
    undebounced: bool,
    /// The last plausible TISS and TOSS, and whether this task's readings are suspect.
    last_good_rad_s: [f64; 2],
    suspect: [bool; 2],
}

impl Diagnostics {
    /// Monitors that trip on the first bad sample (the `no-debounce` faulty variant).
    pub fn undebounced() -> Diagnostics {
        Diagnostics {
            undebounced: true,
            ..Diagnostics::default()
        }
    }

    /// Latched DTC bits.
    pub fn bits(&self) -> u32 {
        self.latched
    }

    /// The shift elements a latched solenoid DTC leaves stuck: `(applied, released)`, indexed
    /// like the solenoids.
    pub fn stuck_elements(&self) -> ([bool; SOLENOID_COUNT], [bool; SOLENOID_COUNT]) {
        let mut applied = [false; SOLENOID_COUNT];
        let mut released = [false; SOLENOID_COUNT];
        for s in Solenoid::ALL {
            let i = s.index();
            let low = self.latched & (1 << (SOL_LOW + i)) != 0;
            let high = self.latched & (1 << (SOL_HIGH + i)) != 0;
            // No current: a normally-high element applies; full current: it releases.
            if low {
                if s.normally_high() {
                    applied[i] = true;
                } else {
                    released[i] = true;
                }
            }
            if high {
                if s.normally_high() {
                    released[i] = true;
                } else {
                    applied[i] = true;
                }
            }
        }
        (applied, released)
    }

    /// Latches `bits` as if their monitors had tripped (tests of the reactions).
    #[cfg(test)]
    pub(crate) fn latch(&mut self, bits: u32) {
        self.latched |= bits;
    }

    /// Whether the shaft speeds can be trusted for closed-loop shift control: no speed-sensor
    /// or ratio code latched (without them a shift cannot see its phases).
    pub fn speeds_trusted(&self) -> bool {
        self.latched & (1 << TISS | 1 << TOSS | 1 << RATIO) == 0
    }

    /// Whether the brake switch is known bad (P0571 latched): its reading is to be ignored.
    pub fn brake_switch_failed(&self) -> bool {
        self.latched & (1 << BRAKE_SWITCH) != 0
    }

    /// TISS and TOSS for the control this task: a suspect reading replaced by the last
    /// plausible one.
    pub fn plausible_speeds(&self, inp: &TcmInputs) -> (f64, f64) {
        let pick = |i: usize, v: f64| {
            if self.suspect[i] {
                self.last_good_rad_s[i]
            } else {
                v
            }
        };
        (pick(0, inp.tiss_rad_s), pick(1, inp.toss_rad_s))
    }

    /// Whether a latched DTC calls for limp home.
    pub fn limp_home(&self) -> bool {
        (0..DTCS.len()).any(|i| self.latched & (1 << i) != 0 && DTCS[i].limp)
    }

    fn debounce(&mut self, i: usize, failing: bool, dt: f64, trip_s: f64) {
        let c = &mut self.counters[i];
        *c = if failing {
            *c + dt
        } else {
            (*c - 0.25 * dt).max(0.0)
        };
        let trip_s = if self.undebounced { dt } else { trip_s };
        if *c >= trip_s - 1e-9 {
            self.latched |= 1 << i;
        }
    }

    /// Forgets every latched code and debounce count (a tester cleared the DTCs): the
    /// monitors start again, and a fault still present latches after its debounce time.
    pub fn clear(&mut self) {
        self.counters = [0.0; DTCS.len()];
        self.latched = 0;
    }

    /// Runs every monitor for one task of `dt` seconds.
    pub fn step(&mut self, inp: &TcmInputs, ctx: &DiagContext, dt: f64) {
        // Speed sensors and ratio.
        let (mut tiss_bad, mut toss_bad, mut ratio_bad) = (false, false, false);
        if let Some((lo, hi)) = ctx.ratio_band {
            let (min, max) = (inp.toss_rad_s * lo, inp.toss_rad_s * hi);
            let moving = max > 600.0 * RPM || inp.tiss_rad_s > 600.0 * RPM;
            // The one-way clutch overruns with the turbine still turning; a dead sensor reads 0.
            let overrun =
                ctx.freewheel_possible && inp.tiss_rad_s < min && inp.tiss_rad_s > 50.0 * RPM;
            let margin = (300.0 * RPM).max(0.25 * max);
            let off = inp.tiss_rad_s < min - margin || inp.tiss_rad_s > max + margin;
            if moving && off && !overrun {
                if inp.tiss_rad_s < 50.0 * RPM {
                    tiss_bad = true;
                } else if inp.toss_rad_s < 20.0 * RPM {
                    toss_bad = true;
                } else {
                    ratio_bad = true;
                }
            }
        }
        self.suspect = [tiss_bad, toss_bad];
        if !tiss_bad {
            self.last_good_rad_s[0] = inp.tiss_rad_s;
        }
        if !toss_bad {
            self.last_good_rad_s[1] = inp.toss_rad_s;
        }
        self.debounce(TISS, tiss_bad, dt, 0.5);
        self.debounce(TOSS, toss_bad, dt, 0.5);
        self.debounce(RATIO, ratio_bad, dt, 0.5);
        // Fluid temperature.
        self.debounce(TFT_LOW, inp.tft_c > TFT_MAX_C, dt, 0.5);
        // An unreadable input (not a number) counts as the open-circuit high rail.
        self.debounce(
            TFT_HIGH,
            inp.tft_c < TFT_MIN_C || inp.tft_c.is_nan(),
            dt,
            0.5,
        );
        // Brake switch.
        self.debounce(
            BRAKE_SWITCH,
            inp.brake_switch && inp.throttle_frac > 0.3 && ctx.vehicle_moving,
            dt,
            3.0,
        );
        // Solenoid circuits.
        for i in 0..SOLENOID_COUNT {
            let cmd = ctx.previous_command_a[i];
            let sense = inp.solenoid_sense_a[i];
            let low = cmd > 0.15 && sense < cmd - (0.1f64).max(0.3 * cmd);
            let high = sense > cmd + (0.15f64).max(0.3 * cmd);
            self.debounce(SOL_LOW + i, low, dt, 0.3);
            self.debounce(SOL_HIGH + i, high, dt, 0.3);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gears;

    fn ctx(gear: Option<i8>, cmd: [f64; SOLENOID_COUNT]) -> DiagContext {
        DiagContext {
            ratio_band: gear.map(|g| (gears::ratio(g), gears::ratio(g))),
            vehicle_moving: true,
            freewheel_possible: false,
            previous_command_a: cmd,
        }
    }

    fn run(d: &mut Diagnostics, inp: &TcmInputs, c: &DiagContext, seconds: f64) {
        for _ in 0..(seconds / 0.01).round() as usize {
            d.step(inp, c, 0.01);
        }
    }

    fn in_3rd(tiss_rpm: f64, toss_rpm: f64) -> TcmInputs {
        TcmInputs {
            tiss_rad_s: tiss_rpm * RPM,
            toss_rad_s: toss_rpm * RPM,
            tft_c: 80.0,
            ..TcmInputs::default()
        }
    }

    #[test]
    fn a_dead_sensor_trips_after_half_a_second_and_latches() {
        let mut d = Diagnostics::default();
        let c = ctx(Some(3), [0.0; SOLENOID_COUNT]);
        run(&mut d, &in_3rd(0.0, 1000.0), &c, 0.45);
        assert_eq!(d.bits(), 0, "not yet");
        run(&mut d, &in_3rd(0.0, 1000.0), &c, 0.1);
        assert_eq!(codes(d.bits()), vec!["P0715"]);
        assert!(d.limp_home());
        run(&mut d, &in_3rd(1800.0, 1000.0), &c, 2.0);
        assert_eq!(codes(d.bits()), vec!["P0715"], "latched");
        let mut d = Diagnostics::default();
        run(&mut d, &in_3rd(1800.0, 0.0), &c, 1.0);
        assert_eq!(codes(d.bits()), vec!["P0720"]);
        let mut d = Diagnostics::default();
        run(&mut d, &in_3rd(1400.0, 1400.0), &c, 1.0);
        assert_eq!(codes(d.bits()), vec!["P0730"]);
    }

    #[test]
    fn a_dropping_sensor_is_replaced_by_its_last_plausible_reading() {
        let c = ctx(Some(3), [0.0; 6]);
        let mut d = Diagnostics::default();
        d.step(&in_3rd(1800.0, 1000.0), &c, 0.01);
        let dropped = in_3rd(1800.0, 0.0);
        d.step(&dropped, &c, 0.01);
        let (tiss, toss) = d.plausible_speeds(&dropped);
        assert_eq!((tiss, toss), (1800.0 * RPM, 1000.0 * RPM));
        let back = in_3rd(1836.0, 1020.0);
        d.step(&back, &c, 0.01);
        assert_eq!(d.plausible_speeds(&back), (1836.0 * RPM, 1020.0 * RPM));
    }

    #[test]
    fn no_false_trips_in_gear_shifting_or_freewheeling() {
        let mut d = Diagnostics::default();
        run(
            &mut d,
            &in_3rd(1800.0, 1000.0),
            &ctx(Some(3), [0.0; 6]),
            5.0,
        );
        run(&mut d, &in_3rd(0.0, 1000.0), &ctx(None, [0.0; 6]), 5.0);
        let free = DiagContext {
            freewheel_possible: true,
            ..ctx(Some(1), [0.0; 6])
        };
        run(&mut d, &in_3rd(900.0, 1000.0), &free, 5.0);
        assert_eq!(d.bits(), 0);
    }

    #[test]
    fn an_intermittent_contact_bad_half_the_time_trips_one_bad_a_tenth_does_not() {
        let c = ctx(Some(3), [0.0; 6]);
        let mut d = Diagnostics::default();
        for k in 0..1000 {
            let tiss = if k % 10 < 5 { 0.0 } else { 1800.0 };
            d.step(&in_3rd(tiss, 1000.0), &c, 0.01);
        }
        assert_eq!(codes(d.bits()), vec!["P0715"]);
        let mut d = Diagnostics::default();
        for k in 0..1000 {
            let tiss = if k % 10 == 0 { 0.0 } else { 1800.0 };
            d.step(&in_3rd(tiss, 1000.0), &c, 0.01);
        }
        assert_eq!(d.bits(), 0);
    }

    #[test]
    fn stuck_elements_follow_each_solenoids_kind() {
        let mut d = Diagnostics::default();
        // 3-5-R (normally high) without current, 2-6 (normally low) at full current: both
        // applied; UD (normally high) at full current: released.
        d.latch(1 << (SOL_LOW + 3) | 1 << (SOL_HIGH + 2) | 1 << SOL_HIGH);
        let (applied, released) = d.stuck_elements();
        assert_eq!(applied, [false, false, true, true, false, false]);
        assert_eq!(released, [true, false, false, false, false, false]);
    }

    #[test]
    fn a_brake_switch_closed_under_pedal_for_3_s_is_p0571() {
        let c = ctx(Some(3), [0.0; 6]);
        let stuck = TcmInputs {
            brake_switch: true,
            throttle_frac: 0.35,
            ..in_3rd(1800.0, 1000.0)
        };
        let mut d = Diagnostics::default();
        run(&mut d, &stuck, &c, 2.9);
        assert_eq!(d.bits(), 0, "left-foot braking for a moment is fine");
        run(&mut d, &stuck, &c, 0.2);
        assert_eq!(codes(d.bits()), vec!["P0571"]);
        assert!(d.brake_switch_failed() && !d.limp_home());
        let braking = TcmInputs {
            throttle_frac: 0.0,
            ..stuck
        };
        let mut d = Diagnostics::default();
        run(&mut d, &braking, &c, 10.0);
        assert_eq!(d.bits(), 0, "braking with the pedal off is plausible");
    }

    #[test]
    fn temperature_and_solenoid_circuits() {
        let mut d = Diagnostics::default();
        let cold = TcmInputs {
            tft_c: -50.0,
            ..in_3rd(1800.0, 1000.0)
        };
        run(&mut d, &cold, &ctx(Some(3), [0.0; 6]), 0.6);
        assert_eq!(codes(d.bits()), vec!["P0713"]);
        assert!(!d.limp_home(), "a temperature fault does not limp");
        let mut cmd = [0.0; 6];
        cmd[2] = 0.8;
        let mut open = in_3rd(1800.0, 1000.0);
        open.solenoid_sense_a = [0.0; 6];
        let mut d = Diagnostics::default();
        run(&mut d, &open, &ctx(Some(3), cmd), 0.35);
        assert_eq!(codes(d.bits()), vec!["P0979"]);
        let mut bat = in_3rd(1800.0, 1000.0);
        bat.solenoid_sense_a = cmd;
        bat.solenoid_sense_a[1] = 2.5;
        let mut d = Diagnostics::default();
        run(&mut d, &bat, &ctx(Some(3), cmd), 0.35);
        assert_eq!(codes(d.bits()), vec!["P0977"]);
        assert_eq!(bit_of("P0977"), Some(12));
        assert_eq!(bit_of("P9999"), None);
    }
}
