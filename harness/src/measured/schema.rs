//! The recording's columns: the Delphi paper's play-back signals (time, throttle, gear,
//! brake switch, engine torque, engine speed, calculated brake) and the outputs it compared
//! (TISS, TOSS, vehicle speed), plus optional temperature, grade, solenoid currents and
//! element pressures. Names carry their unit, as in the bench's traces, so a trace CSV is a
//! valid recording.

use contract::io::SOLENOID_COUNT;

use plant::units::{kph_to_mps, rpm_to_rad_s};

/// What a column holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Column {
    Time,
    Throttle,
    GearCmd,
    BrakeOn,
    EngineTorque,
    EngineSpeed,
    BrakeTorque,
    Tiss,
    Toss,
    VehicleSpeed,
    Tft,
    Grade,
    /// Solenoid current, by solenoid index.
    Current(usize),
    /// Element apply-chamber pressure, by solenoid index.
    Pressure(usize),
}

/// One documented column.
#[derive(Debug, Clone, Copy)]
pub struct ColumnDef {
    pub column: Column,
    /// Header name, with its unit suffix.
    pub name: &'static str,
    pub required: bool,
    /// Plausible range in the column's own unit; a value outside is an error.
    pub min: f64,
    pub max: f64,
    /// What the column is, for error messages and the README.
    pub description: &'static str,
}

/// Element names in solenoid order, as the trace columns spell them.
pub const ELEMENT_PREFIXES: [&str; SOLENOID_COUNT] = ["ud", "od", "b26", "c35r", "lr", "tcc"];

const fn def(
    column: Column,
    name: &'static str,
    required: bool,
    min: f64,
    max: f64,
    description: &'static str,
) -> ColumnDef {
    ColumnDef {
        column,
        name,
        required,
        min,
        max,
        description,
    }
}

/// The fixed columns (currents and pressures come from [`element_columns`]).
pub const COLUMNS: &[ColumnDef] = &[
    def(
        Column::Time,
        "time_s",
        true,
        -1e9,
        1e9,
        "sample time, strictly increasing",
    ),
    def(
        Column::Throttle,
        "throttle_pct",
        true,
        0.0,
        100.0,
        "accelerator pedal, 0-100 %",
    ),
    def(
        Column::GearCmd,
        "gear_cmd",
        true,
        -1.0,
        6.0,
        "commanded gear, integer (-1 R, 0 N, 1-6)",
    ),
    def(
        Column::BrakeOn,
        "brake_on",
        true,
        0.0,
        1.0,
        "brake switch, 0 or 1",
    ),
    def(
        Column::EngineTorque,
        "engine_torque_nm",
        true,
        -400.0,
        2000.0,
        "engine torque (ECM)",
    ),
    def(
        Column::EngineSpeed,
        "engine_rpm",
        true,
        0.0,
        10000.0,
        "engine speed",
    ),
    def(
        Column::BrakeTorque,
        "brake_torque_nm",
        true,
        0.0,
        50000.0,
        "calculated brake torque at the wheels",
    ),
    def(
        Column::Tiss,
        "tiss_rpm",
        true,
        -3000.0,
        12000.0,
        "turbine shaft speed sensor",
    ),
    def(
        Column::Toss,
        "toss_rpm",
        true,
        -3000.0,
        12000.0,
        "output shaft speed sensor",
    ),
    def(
        Column::VehicleSpeed,
        "vehicle_speed_kph",
        true,
        -80.0,
        350.0,
        "vehicle speed",
    ),
    def(
        Column::Tft,
        "tft_c",
        false,
        -50.0,
        200.0,
        "transmission fluid temperature (optional)",
    ),
    def(
        Column::Grade,
        "grade_pct",
        false,
        -40.0,
        40.0,
        "road grade, positive uphill (optional)",
    ),
];

/// The optional `<element>_current_ma` and `<element>_pressure_kpa` columns.
pub fn element_columns() -> Vec<(Column, String)> {
    let mut out = Vec::new();
    for (i, p) in ELEMENT_PREFIXES.iter().enumerate() {
        out.push((Column::Current(i), format!("{p}_current_ma")));
        out.push((Column::Pressure(i), format!("{p}_pressure_kpa")));
    }
    out
}

/// Plausible range of an element column in its unit.
pub fn element_range(column: Column) -> (f64, f64) {
    match column {
        Column::Current(_) => (0.0, 1200.0),
        _ => (-100.0, 5000.0),
    }
}

/// A value of `column` in its user unit, converted to SI (rad/s, m/s, fractions, A).
pub fn to_si(column: Column, v: f64) -> f64 {
    match column {
        Column::Throttle | Column::Grade => v / 100.0,
        Column::EngineSpeed | Column::Tiss | Column::Toss => rpm_to_rad_s(v),
        Column::VehicleSpeed => kph_to_mps(v),
        Column::Current(_) => v / 1000.0,
        _ => v,
    }
}

/// Unit suffixes this schema recognises, to tell a misnamed unit from an unknown column.
const UNIT_SUFFIXES: &[&str] = &[
    "_s", "_ms", "_pct", "_frac", "_nm", "_rpm", "_rad_s", "_kph", "_mps", "_mph", "_c", "_f",
    "_k", "_ma", "_a", "_kpa", "_bar", "_psi", "_on",
];

/// The signal a header names without its unit (`tiss_rad_s` -> `tiss`), if it has a unit.
pub fn base_name(header: &str) -> Option<&str> {
    // Longest suffix first, so `_rad_s` wins over `_s`.
    let mut suffixes: Vec<&&str> = UNIT_SUFFIXES.iter().collect();
    suffixes.sort_by_key(|s| std::cmp::Reverse(s.len()));
    suffixes
        .into_iter()
        .find_map(|s| header.strip_suffix(*s))
        .filter(|b| !b.is_empty())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base_names_strip_the_longest_unit() {
        assert_eq!(base_name("tiss_rad_s"), Some("tiss"));
        assert_eq!(base_name("tiss_rpm"), Some("tiss"));
        assert_eq!(base_name("vehicle_speed_mph"), Some("vehicle_speed"));
        assert_eq!(base_name("gear_cmd"), None);
    }

    #[test]
    fn conversions_to_si() {
        assert!((to_si(Column::Tiss, 60.0) - 2.0 * std::f64::consts::PI).abs() < 1e-12);
        assert!((to_si(Column::VehicleSpeed, 36.0) - 10.0).abs() < 1e-12);
        assert_eq!(to_si(Column::Throttle, 25.0), 0.25);
        assert_eq!(to_si(Column::Current(0), 850.0), 0.85);
    }
}
