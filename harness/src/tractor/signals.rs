//! The tractor's trace columns: every signal a tractor case's checks read and its trace
//! file holds, with its user-facing unit (rpm, km/h, kPa, mA, mm), in column order.
//!
//! Codes: `shuttle` 1 forward, 0 neutral, -1 reverse; `range_lever` and `range_engaged` 0
//! creep, 1 low, 2 middle, 3 high, -1 none; `tcu_phase` 0 idle, 1 pre-selection, 2 torque,
//! 3 inertia; a synchronizer's state 0 open, 1 synchronizing (the blocker ring holds the
//! sleeve), 2 indexing, 3 engaged, negative on the sleeve's A side (1st, 2nd, 5th, 6th).

/// Index of a tractor signal and of its column.
pub type TractorSignalId = usize;

/// One column: name (with unit suffix) and what it holds.
#[derive(Debug, Clone, Copy)]
pub struct TractorSignalDef {
    pub name: &'static str,
    pub description: &'static str,
}

macro_rules! tractor_signals {
    ($( $konst:ident = $name:literal : $desc:literal ;)*) => {
        /// Every tractor signal, in trace column order.
        pub const TRACTOR_SIGNALS: &[TractorSignalDef] = &[
            $( TractorSignalDef { name: $name, description: $desc }, )*
        ];
        tractor_signals!(@ids 0usize; $($konst)*);
    };
    (@ids $n:expr; $first:ident $($rest:ident)*) => {
        #[allow(missing_docs)]
        pub const $first: TractorSignalId = $n;
        tractor_signals!(@ids $n + 1usize; $($rest)*);
    };
    (@ids $n:expr;) => {
        /// Number of tractor signals.
        pub const TRACTOR_SIGNAL_COUNT: usize = $n;
    };
}

tractor_signals! {
    TIME_S = "time_s": "simulation time";
    SHUTTLE = "shuttle": "shuttle lever: 1 forward, 0 neutral, -1 reverse";
    RANGE_LEVER = "range_lever": "range lever: 0 creep, 1 low, 2 middle, 3 high, -1 none";
    UPSHIFT = "upshift": "upshift button pressed this task (1)";
    DOWNSHIFT = "downshift": "downshift button pressed this task (1)";
    ENGINE_TARGET_RPM = "engine_target_rpm": "the driver's target engine speed (hand throttle)";
    GRADE_PCT = "grade_pct": "road grade, positive uphill";
    WORK_FORCE_KN = "work_force_kn": "an implement's draft";
    BRAKE_NM = "brake_nm": "service brake torque at the axle";
    KEY_START = "key_start": "the key held in start (1)";
    GEAR = "gear": "main gear the TCU reports engaged";
    TARGET_GEAR = "target_gear": "main gear the TCU is shifting to";
    TCU_PHASE = "tcu_phase": "TCU shift phase: 0 idle, 1 pre-selection, 2 torque, 3 inertia";
    RANGE_CMD = "range_cmd": "range dog the TCU commands (codes as range_lever)";
    RANGE_REFUSED = "range_refused": "the TCU refused a range change this task (1)";
    PRESELECT_FAILED = "preselect_failed": "the TCU dropped a shift whose sleeve did not arrive (1)";
    FWD_MA = "fwd_ma": "FWD clutch valve current commanded";
    REV_MA = "rev_ma": "REV clutch valve current commanded";
    ODD_MA = "odd_ma": "odd clutch valve current commanded";
    EVEN_MA = "even_ma": "even clutch valve current commanded";
    SYNC13_A_MA = "sync13_a_ma": "1-3 sleeve, A-side (1st) valve current commanded";
    SYNC13_B_MA = "sync13_b_ma": "1-3 sleeve, B-side (3rd) valve current commanded";
    SYNC24_A_MA = "sync24_a_ma": "2-4 sleeve, A-side (2nd) valve current commanded";
    SYNC24_B_MA = "sync24_b_ma": "2-4 sleeve, B-side (4th) valve current commanded";
    SYNC57_A_MA = "sync57_a_ma": "5-7 sleeve, A-side (5th) valve current commanded";
    SYNC57_B_MA = "sync57_b_ma": "5-7 sleeve, B-side (7th) valve current commanded";
    SYNC68_A_MA = "sync68_a_ma": "6-8 sleeve, A-side (6th) valve current commanded";
    SYNC68_B_MA = "sync68_b_ma": "6-8 sleeve, B-side (8th) valve current commanded";
    ENGINE_RPM = "engine_rpm": "engine speed";
    ENGINE_TORQUE_NM = "engine_torque_nm": "engine torque (and the start motor's)";
    ENGINE_RUNNING = "engine_running": "the engine fuelled and firing (1)";
    ODD_SHAFT_RPM = "odd_shaft_rpm": "odd clutch's shaft speed";
    EVEN_SHAFT_RPM = "even_shaft_rpm": "even clutch's shaft speed";
    RANGE_SHAFT_RPM = "range_shaft_rpm": "main gears' output, range shift's input";
    REAR_SHAFT_RPM = "rear_shaft_rpm": "behind the range dogs, before the final drive";
    AXLE_RPM = "axle_rpm": "rear axle speed";
    VEHICLE_SPEED_KPH = "vehicle_speed_kph": "vehicle speed over ground";
    ACCEL_MPS2 = "accel_mps2": "vehicle longitudinal acceleration";
    FWD_KPA = "fwd_kpa": "FWD clutch pressure";
    REV_KPA = "rev_kpa": "REV clutch pressure";
    ODD_KPA = "odd_kpa": "odd clutch pressure";
    EVEN_KPA = "even_kpa": "even clutch pressure";
    SLEEVE13_MM = "sleeve13_mm": "1-3 sleeve position, positive toward 3rd";
    SLEEVE24_MM = "sleeve24_mm": "2-4 sleeve position, positive toward 4th";
    SLEEVE57_MM = "sleeve57_mm": "5-7 sleeve position, positive toward 7th";
    SLEEVE68_MM = "sleeve68_mm": "6-8 sleeve position, positive toward 8th";
    SYNC13_STATE = "sync13_state": "1-3 synchronizer state (codes above)";
    SYNC24_STATE = "sync24_state": "2-4 synchronizer state";
    SYNC57_STATE = "sync57_state": "5-7 synchronizer state";
    SYNC68_STATE = "sync68_state": "6-8 synchronizer state";
    RANGE_ENGAGED = "range_engaged": "range dog engaged in the plant (codes as range_lever)";
}

/// The first of the four commanded clutch currents (FWD, REV, odd, even follow).
pub const CLUTCH_MA: TractorSignalId = FWD_MA;
/// The first of the eight synchronizer valve currents (by sleeve, A then B side).
pub const SYNC_MA: TractorSignalId = SYNC13_A_MA;
/// The first of the four clutch pressures.
pub const CLUTCH_KPA: TractorSignalId = FWD_KPA;
/// The first of the four sleeve positions.
pub const SLEEVE_MM: TractorSignalId = SLEEVE13_MM;
/// The first of the four synchronizer states.
pub const SYNC_STATE: TractorSignalId = SYNC13_STATE;

/// The signal named `name`.
pub fn tractor_signal(name: &str) -> Option<TractorSignalId> {
    TRACTOR_SIGNALS.iter().position(|s| s.name == name)
}

/// Columns holding whole codes (written without decimals).
pub fn is_code(id: TractorSignalId) -> bool {
    matches!(
        id,
        SHUTTLE
            | RANGE_LEVER
            | UPSHIFT
            | DOWNSHIFT
            | GEAR
            | TARGET_GEAR
            | TCU_PHASE
            | RANGE_CMD
            | RANGE_REFUSED
            | PRESELECT_FAILED
            | RANGE_ENGAGED
            | KEY_START
            | ENGINE_RUNNING
    ) || (SYNC_STATE..SYNC_STATE + 4).contains(&id)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn groups_are_in_their_order() {
        let names = |from: usize, n: usize| -> Vec<&str> {
            TRACTOR_SIGNALS[from..from + n]
                .iter()
                .map(|s| s.name)
                .collect()
        };
        assert_eq!(
            names(CLUTCH_MA, 4),
            ["fwd_ma", "rev_ma", "odd_ma", "even_ma"]
        );
        assert_eq!(names(SYNC_MA + 6, 2), ["sync68_a_ma", "sync68_b_ma"]);
        assert_eq!(
            names(CLUTCH_KPA, 4),
            ["fwd_kpa", "rev_kpa", "odd_kpa", "even_kpa"]
        );
        assert_eq!(names(SLEEVE_MM + 3, 1), ["sleeve68_mm"]);
        assert_eq!(names(SYNC_STATE, 1), ["sync13_state"]);
        assert_eq!(
            tractor_signal("range_engaged"),
            Some(TRACTOR_SIGNAL_COUNT - 1)
        );
        let mut all: Vec<&str> = TRACTOR_SIGNALS.iter().map(|s| s.name).collect();
        all.sort_unstable();
        all.dedup();
        assert_eq!(all.len(), TRACTOR_SIGNAL_COUNT);
    }
}
