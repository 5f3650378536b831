//! The bench's signal registry: every named signal a case can read (in `when` conditions and
//! signal-bound checks) and every column of a trace, with its user-facing unit.
//!
//! The registry is the one list both the case language (to reject unknown signals) and the
//! recorder (to lay out trace columns) use. Names carry their unit suffix; values are in the
//! user-facing unit (rpm, km/h, %, mA), converted from SI at the edge by the recorder.

/// Index of a signal in [`SIGNALS`] and of its column in a trace.
pub type SignalId = usize;

/// One named signal: its name (with unit suffix) and a one-line description.
#[derive(Debug, Clone, Copy)]
pub struct SignalDef {
    pub name: &'static str,
    pub description: &'static str,
}

macro_rules! signals {
    ($( $konst:ident = $name:literal : $desc:literal ;)*) => {
        /// Every signal, in trace column order.
        pub const SIGNALS: &[SignalDef] = &[
            $( SignalDef { name: $name, description: $desc }, )*
        ];
        signals!(@ids 0usize; $($konst)*);
    };
    (@ids $n:expr; $first:ident $($rest:ident)*) => {
        #[allow(missing_docs)]
        pub const $first: SignalId = $n;
        signals!(@ids $n + 1usize; $($rest)*);
    };
    (@ids $n:expr;) => {
        /// Number of signals.
        pub const SIGNAL_COUNT: usize = $n;
    };
}

signals! {
    TIME_S = "time_s": "simulation time";
    THROTTLE_PCT = "throttle_pct": "accelerator pedal, 0-100 %";
    BRAKE_ON = "brake_on": "brake switch, 0 or 1";
    BRAKE_TORQUE_NM = "brake_torque_nm": "service brake torque at the equivalent wheel";
    PRNDL = "prndl": "shift lever code: P=0 R=1 N=2 D=3 L=4";
    GEAR_CMD = "gear_cmd": "gear commanded by the TCM (0 neutral, -1 reverse)";
    GEAR = "gear": "gear the TCM reports as attained (0 neutral, -1 reverse)";
    TCM_PHASE = "tcm_phase": "TCM shift phase: 0 none, 1 fill, 2 torque, 3 inertia, 4 end";
    SHIFT_BEGIN = "shift_begin": "TCM flag: shift begun (inertia phase detected)";
    SYR = "syr": "TCM flag: synchronous ratio reached";
    SHIFT_FINISH = "shift_finish": "TCM flag: shift finished";
    TISS_RPM = "tiss_rpm": "turbine (transmission input) shaft speed sensor";
    TOSS_RPM = "toss_rpm": "transmission output shaft speed sensor";
    ENGINE_RPM = "engine_rpm": "engine speed";
    ENGINE_TORQUE_NM = "engine_torque_nm": "engine brake torque (ECM estimate)";
    TURBINE_TORQUE_NM = "turbine_torque_nm": "torque converter turbine torque";
    VEHICLE_SPEED_KPH = "vehicle_speed_kph": "vehicle speed over ground";
    ACCEL_MPS2 = "accel_mps2": "vehicle longitudinal acceleration";
    JERK_MPS3 = "jerk_mps3": "vehicle longitudinal jerk (filtered derivative of acceleration)";
    OUTPUT_TORQUE_NM = "output_torque_nm": "transmission output shaft torque";
    SPEED_RATIO = "speed_ratio": "TISS / TOSS (0 when TOSS is below 50 rpm)";
    TFT_C = "tft_c": "transmission fluid temperature";
    GRADE_PCT = "grade_pct": "road grade, positive uphill";
    UD_CURRENT_MA = "ud_current_ma": "UD solenoid current";
    UD_PRESSURE_KPA = "ud_pressure_kpa": "UD clutch apply-chamber pressure (P_control / Gain; net clamping pressure once stroked is this minus the preload)";
    UD_SLIP_RPM = "ud_slip_rpm": "UD clutch slip speed, in the gear train's normalized coordinates (ARCHITECTURE.md)";
    UD_TORQUE_NM = "ud_torque_nm": "UD clutch transmitted torque, in the gear train's normalized coordinates";
    OD_CURRENT_MA = "od_current_ma": "OD solenoid current";
    OD_PRESSURE_KPA = "od_pressure_kpa": "OD clutch apply-chamber pressure (P_control / Gain; net clamping pressure once stroked is this minus the preload)";
    OD_SLIP_RPM = "od_slip_rpm": "OD clutch slip speed, in the gear train's normalized coordinates (ARCHITECTURE.md)";
    OD_TORQUE_NM = "od_torque_nm": "OD clutch transmitted torque, in the gear train's normalized coordinates";
    B26_CURRENT_MA = "b26_current_ma": "2-6 brake solenoid current";
    B26_PRESSURE_KPA = "b26_pressure_kpa": "2-6 brake apply-chamber pressure (P_control / Gain; net clamping pressure once stroked is this minus the preload)";
    B26_SLIP_RPM = "b26_slip_rpm": "2-6 brake slip speed, in the gear train's normalized coordinates (ARCHITECTURE.md)";
    B26_TORQUE_NM = "b26_torque_nm": "2-6 brake transmitted torque, in the gear train's normalized coordinates";
    C35R_CURRENT_MA = "c35r_current_ma": "3-5-R clutch solenoid current";
    C35R_PRESSURE_KPA = "c35r_pressure_kpa": "3-5-R clutch apply-chamber pressure (P_control / Gain; net clamping pressure once stroked is this minus the preload)";
    C35R_SLIP_RPM = "c35r_slip_rpm": "3-5-R clutch slip speed, in the gear train's normalized coordinates (ARCHITECTURE.md)";
    C35R_TORQUE_NM = "c35r_torque_nm": "3-5-R clutch transmitted torque, in the gear train's normalized coordinates";
    LR_CURRENT_MA = "lr_current_ma": "low/reverse brake solenoid current";
    LR_PRESSURE_KPA = "lr_pressure_kpa": "low/reverse brake apply-chamber pressure (P_control / Gain; net clamping pressure once stroked is this minus the preload)";
    LR_SLIP_RPM = "lr_slip_rpm": "low/reverse brake slip speed, in the gear train's normalized coordinates (ARCHITECTURE.md)";
    LR_TORQUE_NM = "lr_torque_nm": "low/reverse brake transmitted torque, in the gear train's normalized coordinates";
    TCC_CURRENT_MA = "tcc_current_ma": "torque converter clutch solenoid current";
    TCC_PRESSURE_KPA = "tcc_pressure_kpa": "torque converter clutch apply-chamber pressure (P_control / Gain; net clamping pressure once stroked is this minus the preload)";
    TCC_SLIP_RPM = "tcc_slip_rpm": "torque converter slip (engine - turbine)";
    TCC_TORQUE_NM = "tcc_torque_nm": "torque converter clutch transmitted torque (engine to turbine)";
    F1_SLIP_RPM = "f1_slip_rpm": "one-way clutch F1 slip (negative = overrunning)";
    F1_TORQUE_NM = "f1_torque_nm": "one-way clutch F1 transmitted torque, in the gear train's normalized coordinates";
    TCM_TISS_RPM = "tcm_tiss_rpm": "TISS as the TCM's pin reads it (through the break-out box)";
    TCM_TOSS_RPM = "tcm_toss_rpm": "TOSS as the TCM's pin reads it (through the break-out box)";
    FAULTS_ACTING = "faults_acting": "break-out box faults whose contact is made now";
    DTC_COUNT = "dtc_count": "diagnostic trouble codes the TCM has set";
    DTC_BITS = "dtc_bits": "the TCM's DTCs, one bit each (README, Diagnostics)";
    LIMP_HOME = "limp_home": "TCM in limp home, 0 or 1";
    TORQUE_REDUCTION_NM = "torque_reduction_nm": "engine torque reduction the TCM asks the ECM for (torque intervention)";
}

/// Names of the PRNDL positions, usable as constants in expressions (`prndl == D`).
pub const PRNDL_CONSTANTS: &[(&str, f64)] =
    &[("P", 0.0), ("R", 1.0), ("N", 2.0), ("D", 3.0), ("L", 4.0)];

/// Looks a signal up by name.
pub fn signal_by_name(name: &str) -> Option<SignalId> {
    SIGNALS.iter().position(|s| s.name == name)
}

/// The signal's name.
pub fn signal_name(id: SignalId) -> &'static str {
    SIGNALS[id].name
}

/// The unit a signal's name ends in, as written in reports (`rpm`, `km/h`, `N m`); empty
/// for flags, codes and counts.
pub fn signal_unit(id: SignalId) -> &'static str {
    unit_of_name(signal_name(id))
}

/// The unit a name with a unit suffix is in (`tiss_rpm`, `shift_time_s`), as reports write
/// it; empty when the name has none.
pub fn unit_of_name(name: &str) -> &'static str {
    const SUFFIXES: &[(&str, &str)] = &[
        ("_rpm", "rpm"),
        ("_kph", "km/h"),
        ("_nm", "N m"),
        ("_mps2", "m/s^2"),
        ("_mps3", "m/s^3"),
        ("_pct", "%"),
        ("_ma", "mA"),
        ("_kpa", "kPa"),
        ("_c", "deg C"),
        ("_s", "s"),
    ];
    SUFFIXES
        .iter()
        .find(|(suffix, _)| name.ends_with(suffix))
        .map_or("", |(_, unit)| unit)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_match_positions_and_names_are_unique() {
        assert_eq!(SIGNALS.len(), SIGNAL_COUNT);
        assert_eq!(signal_by_name("tiss_rpm"), Some(TISS_RPM));
        assert_eq!(signal_by_name("f1_torque_nm"), Some(F1_TORQUE_NM));
        for (i, s) in SIGNALS.iter().enumerate() {
            assert_eq!(signal_by_name(s.name), Some(i), "duplicate {}", s.name);
        }
        assert_eq!(signal_by_name("nope"), None);
    }

    #[test]
    fn units_follow_the_name_suffix() {
        assert_eq!(signal_unit(TISS_RPM), "rpm");
        assert_eq!(signal_unit(VEHICLE_SPEED_KPH), "km/h");
        assert_eq!(signal_unit(JERK_MPS3), "m/s^3");
        assert_eq!(signal_unit(TFT_C), "deg C");
        assert_eq!(signal_unit(GEAR), "");
        assert_eq!(signal_unit(DTC_BITS), "");
    }
}
