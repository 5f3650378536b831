//! The driver and environment inputs a timeline can `set` or `ramp`, with their user units,
//! ranges and conversion to the model's SI values; and the shift lever positions.

use crate::case::model::{Input, Prndl};

/// One settable input.
#[derive(Debug)]
pub(crate) struct InputDef {
    /// Name in the case file, with its unit suffix.
    pub name: &'static str,
    pub input: Input,
    /// Allowed range in the user unit.
    pub lo: f64,
    pub hi: f64,
    /// Factor from the user unit to the model's unit.
    pub to_si: f64,
    /// Only 0 or 1, and only `set` (a switch cannot be ramped).
    pub switch: bool,
}

const RPM_TO_RAD_S: f64 = 2.0 * std::f64::consts::PI / 60.0;

/// Every input, in documentation order.
pub(crate) const INPUTS: &[InputDef] = &[
    InputDef {
        name: "throttle_pct",
        input: Input::Throttle,
        lo: 0.0,
        hi: 100.0,
        to_si: 0.01,
        switch: false,
    },
    InputDef {
        name: "brake_pedal_n",
        input: Input::BrakePedalForce,
        lo: 0.0,
        hi: 2000.0,
        to_si: 1.0,
        switch: false,
    },
    InputDef {
        name: "brake_switch",
        input: Input::BrakeSwitch,
        lo: 0.0,
        hi: 1.0,
        to_si: 1.0,
        switch: true,
    },
    InputDef {
        name: "grade_pct",
        input: Input::Grade,
        lo: -30.0,
        hi: 30.0,
        to_si: 0.01,
        switch: false,
    },
    InputDef {
        name: "tft_c",
        input: Input::Tft,
        lo: -40.0,
        hi: 150.0,
        to_si: 1.0,
        switch: false,
    },
    InputDef {
        name: "engine_rpm",
        input: Input::EngineSpeed,
        lo: 0.0,
        hi: 8000.0,
        to_si: RPM_TO_RAD_S,
        switch: false,
    },
];

/// Looks an input up by its case-file name.
pub(crate) fn input(name: &str) -> Option<&'static InputDef> {
    INPUTS.iter().find(|d| d.name == name)
}

/// The names of all inputs.
pub(crate) fn input_names() -> impl Iterator<Item = &'static str> {
    INPUTS.iter().map(|d| d.name)
}

/// Lever positions by their case-file letter.
pub(crate) const LEVER: &[(&str, Prndl)] = &[
    ("P", Prndl::Park),
    ("R", Prndl::Reverse),
    ("N", Prndl::Neutral),
    ("D", Prndl::Drive),
    ("L", Prndl::Low),
];

/// Parses `P`, `R`, `N`, `D` or `L`.
pub(crate) fn lever(name: &str) -> Option<Prndl> {
    LEVER.iter().find(|(n, _)| *n == name).map(|(_, p)| *p)
}

/// rpm to rad/s.
pub(crate) fn rpm_to_rad_s(rpm: f64) -> f64 {
    rpm * RPM_TO_RAD_S
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lever_letters_agree_with_the_expression_constants() {
        for (name, code) in crate::signals::PRNDL_CONSTANTS {
            assert_eq!(lever(name).map(|p| f64::from(p.code())), Some(*code));
        }
    }
}
