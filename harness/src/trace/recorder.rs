//! The recorder: one trace row per plant step from plant signals, TCM outputs and driver
//! state, converted to user-facing units. Acceleration is low-passed like an accelerometer
//! with a 10 ms anti-alias filter; jerk is the derivative of a 20 ms low-passed acceleration,
//! itself low-passed at 20 ms (a plain second difference at 1 ms would be mostly noise).

use contract::io::TcmOutputs;
use plant::numerics::flush_subnormal;
use plant::units::{mps_to_kph, rad_s_to_rpm};
use plant::{Element, PlantSignals};

use crate::closed_loop::driver::DriverState;
use crate::closed_loop::PinReadings;
use crate::signals::*;

const ACCEL_TAU_S: f64 = 0.010;
const JERK_TAU_S: f64 = 0.020;

/// Filter state carried from row to row.
#[derive(Debug, Clone)]
pub struct Recorder {
    dt_s: f64,
    accel_alpha: f64,
    jerk_alpha: f64,
    accel_mps2: f64,
    accel_slow_mps2: f64,
    jerk_mps3: f64,
    started: bool,
}

/// One step of a first-order low-pass; a state at rest stays normal (never subnormal).
fn lowpass(state: &mut f64, input: f64, alpha: f64) {
    *state = flush_subnormal(*state + alpha * (input - *state));
}

impl Recorder {
    pub fn new(dt_s: f64) -> Self {
        Recorder {
            dt_s,
            accel_alpha: 1.0 - (-dt_s / ACCEL_TAU_S).exp(),
            jerk_alpha: 1.0 - (-dt_s / JERK_TAU_S).exp(),
            accel_mps2: 0.0,
            accel_slow_mps2: 0.0,
            jerk_mps3: 0.0,
            started: false,
        }
    }

    /// Builds the row for the current step.
    pub fn row(
        &mut self,
        s: &PlantSignals,
        out: &TcmOutputs,
        d: &DriverState,
        pins: &PinReadings,
    ) -> [f64; SIGNAL_COUNT] {
        if !self.started {
            self.accel_mps2 = s.accel_mps2;
            self.accel_slow_mps2 = s.accel_mps2;
            self.started = true;
        }
        lowpass(&mut self.accel_mps2, s.accel_mps2, self.accel_alpha);
        let before = self.accel_slow_mps2;
        lowpass(&mut self.accel_slow_mps2, s.accel_mps2, self.jerk_alpha);
        let raw_jerk = (self.accel_slow_mps2 - before) / self.dt_s;
        lowpass(&mut self.jerk_mps3, raw_jerk, self.jerk_alpha);

        let mut r = [0.0; SIGNAL_COUNT];
        r[TIME_S] = s.time_s;
        r[THROTTLE_PCT] = d.throttle_frac * 100.0;
        r[BRAKE_ON] = f64::from(u8::from(d.brake_switch_closed()));
        r[BRAKE_TORQUE_NM] = s.brake_torque_nm;
        r[PRNDL] = f64::from(d.lever.code());
        r[GEAR_CMD] = f64::from(out.gear_cmd);
        r[GEAR] = f64::from(out.gear);
        r[TCM_PHASE] = out.phase as u8 as f64;
        r[SHIFT_BEGIN] = f64::from(u8::from(out.shift_begin));
        r[SYR] = f64::from(u8::from(out.syr));
        r[SHIFT_FINISH] = f64::from(u8::from(out.shift_finish));
        r[TISS_RPM] = rad_s_to_rpm(s.turbine_rad_s);
        r[TOSS_RPM] = rad_s_to_rpm(s.output_rad_s);
        r[ENGINE_RPM] = rad_s_to_rpm(s.engine_rad_s);
        r[ENGINE_TORQUE_NM] = s.engine_torque_nm;
        r[TURBINE_TORQUE_NM] = s.turbine_torque_nm;
        r[VEHICLE_SPEED_KPH] = mps_to_kph(s.speed_mps);
        r[ACCEL_MPS2] = self.accel_mps2;
        r[JERK_MPS3] = self.jerk_mps3;
        r[OUTPUT_TORQUE_NM] = s.output_torque_nm;
        r[SPEED_RATIO] = if r[TOSS_RPM].abs() >= 50.0 {
            r[TISS_RPM] / r[TOSS_RPM]
        } else {
            0.0
        };
        r[TFT_C] = d.tft_c;
        r[GRADE_PCT] = d.grade_frac * 100.0;
        let blocks = [
            (Element::Ud, UD_CURRENT_MA),
            (Element::Od, OD_CURRENT_MA),
            (Element::B26, B26_CURRENT_MA),
            (Element::C35r, C35R_CURRENT_MA),
            (Element::Lr, LR_CURRENT_MA),
            (Element::Tcc, TCC_CURRENT_MA),
        ];
        for (e, base) in blocks {
            let i = e.index();
            r[base] = out.solenoid_current_a[i] * 1000.0;
            r[base + 1] = s.chamber_kpa[i];
            r[base + 2] = rad_s_to_rpm(s.element_slip_rad_s[i]);
            r[base + 3] = s.element_torque_nm[i];
        }
        r[F1_SLIP_RPM] = rad_s_to_rpm(s.element_slip_rad_s[Element::F1.index()]);
        r[F1_TORQUE_NM] = s.element_torque_nm[Element::F1.index()];
        r[TCM_TISS_RPM] = rad_s_to_rpm(pins.tiss_rad_s);
        r[TCM_TOSS_RPM] = rad_s_to_rpm(pins.toss_rad_s);
        r[FAULTS_ACTING] = pins.faults_acting as f64;
        r[DTC_COUNT] = f64::from(out.dtc_bits.count_ones());
        r[DTC_BITS] = f64::from(out.dtc_bits);
        r[LIMP_HOME] = f64::from(u8::from(out.limp_home));
        r[TORQUE_REDUCTION_NM] = out.engine_torque_reduction_nm;
        r
    }
}

#[cfg(test)]
mod tests {
    use crate::signals::*;

    #[test]
    fn element_blocks_are_laid_out_current_pressure_slip_torque() {
        for base in [
            UD_CURRENT_MA,
            OD_CURRENT_MA,
            B26_CURRENT_MA,
            C35R_CURRENT_MA,
            LR_CURRENT_MA,
            TCC_CURRENT_MA,
        ] {
            let name = signal_name(base)
                .trim_end_matches("_current_ma")
                .to_string();
            assert_eq!(signal_name(base + 1), format!("{name}_pressure_kpa"));
            assert_eq!(signal_name(base + 2), format!("{name}_slip_rpm"));
            assert_eq!(signal_name(base + 3), format!("{name}_torque_nm"));
        }
    }
}
