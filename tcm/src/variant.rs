//! Deliberately faulty variants of the reference TCM, so the suite can prove its checks fail
//! and a comparison with the reference run can prove it catches calibration regressions.

use crate::calibration::Calibration;
use crate::io::Solenoid;

/// Which behaviour of the off-going element the TCM uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Variant {
    /// Coordinated release (correct).
    #[default]
    Reference,
    /// Off-going held through the torque phase and well into the inertia phase: tie-up.
    LateRelease,
    /// Off-going exhausted at the start of the fill, before the on-coming has capacity: flare.
    EarlyRelease,
    /// Prefill and fill hold cut to a third (a fill calibration for the wrong oil or a worn
    /// valve): the torque phase starts before the on-coming piston has stroked, so the
    /// off-going lets go with nothing holding: a late, flared shift.
    ShortPrefill,
    /// Diagnostics disabled (a release where the monitors were calibrated out): no trouble
    /// codes, no limp home, whatever the break-out box does.
    NoDiagnostics,
    /// Diagnostics without debounce: a fault is set on the first bad sample, so a brief
    /// dropout a production TCM must ride out sets a DTC and limps.
    NoDebounce,
    /// Calibration regression: every upshift line 25 % higher (shifts late, at higher
    /// engine speed); the suite's windows may still pass it.
    HighShiftLines,
    /// Calibration regression: the 2-6 brake's control gain 30 % high (a piston area or
    /// valve gain entered wrong): its modulated pressure, in fill and shift, is too high.
    B26PressureHigh,
    /// Calibration regression: a kickdown goes one gear below what the lines and the engine
    /// speed limit allow (a 5->3 goes on to 2nd).
    DeepKickdown,
    /// Calibration regression: the torque-phase ramp in half the time (a harsher handover).
    ShortTorquePhase,
    /// A tester's ClearDiagnosticInformation is answered positively but the monitors keep
    /// their latched codes (a clear that clears only the UDS statuses): the DTC is back at
    /// the next task, with no debounce.
    ClearKeepsDtcs,
    /// The shift schedule reads TOSS raw, without its filter ([`crate::schedule_speed`]):
    /// driveline shuffle across a shift line commands a shift the car's speed does not ask
    /// for.
    UnfilteredToss,
    /// Calibration regression: no engine torque reduction in the inertia phase of a
    /// power-on upshift (the intervention calibrated out): the inertia the engine and the
    /// turbine give up swells the output torque.
    NoTorqueReduction,
    /// Limp home as the previous release entered it: the limp gear's elements applied at
    /// once, from whatever gear and speed (no controlled shift, no wait, no engagement).
    LimpDrop,
}

impl Variant {
    /// Every variant, the reference first.
    pub const ALL: [Variant; 14] = [
        Variant::Reference,
        Variant::LateRelease,
        Variant::EarlyRelease,
        Variant::ShortPrefill,
        Variant::NoDiagnostics,
        Variant::NoDebounce,
        Variant::HighShiftLines,
        Variant::B26PressureHigh,
        Variant::DeepKickdown,
        Variant::ShortTorquePhase,
        Variant::ClearKeepsDtcs,
        Variant::UnfilteredToss,
        Variant::NoTorqueReduction,
        Variant::LimpDrop,
    ];

    /// The variant's name after `reference:` (empty for the reference itself).
    pub fn name(self) -> &'static str {
        match self {
            Variant::Reference => "",
            Variant::LateRelease => "late-release",
            Variant::EarlyRelease => "early-release",
            Variant::ShortPrefill => "short-prefill",
            Variant::NoDiagnostics => "no-diagnostics",
            Variant::NoDebounce => "no-debounce",
            Variant::HighShiftLines => "high-shift-lines",
            Variant::B26PressureHigh => "b26-pressure-high",
            Variant::DeepKickdown => "deep-kickdown",
            Variant::ShortTorquePhase => "short-torque-phase",
            Variant::ClearKeepsDtcs => "clear-keeps-dtcs",
            Variant::UnfilteredToss => "unfiltered-toss",
            Variant::NoTorqueReduction => "no-torque-reduction",
            Variant::LimpDrop => "limp-drop",
        }
    }

    /// The calibration this variant runs: `cal` itself, or `cal` with the variant's
    /// calibration regression in it.
    pub fn calibrate(self, mut cal: Calibration) -> Calibration {
        match self {
            Variant::HighShiftLines => cal.upshift_line_scale = 1.25,
            Variant::B26PressureHigh => cal.clutch_gain[Solenoid::B26.index()] *= 1.3,
            Variant::DeepKickdown => cal.kickdown_extra_gears = 1,
            Variant::ShortTorquePhase => cal.torque_phase_s *= 0.5,
            Variant::NoTorqueReduction => cal.torque_reduction_max_frac = 0.0,
            _ => {}
        }
        cal
    }

    /// Parses the part after `reference:` (`late-release`, `early-release`); empty = reference.
    pub fn parse(name: &str) -> Option<Variant> {
        Variant::ALL.into_iter().find(|v| v.name() == name)
    }

    /// Names accepted by [`Variant::parse`].
    pub const NAMES: &'static [&'static str] = &[
        "late-release",
        "early-release",
        "short-prefill",
        "no-diagnostics",
        "no-debounce",
        "high-shift-lines",
        "b26-pressure-high",
        "deep-kickdown",
        "short-torque-phase",
        "clear-keeps-dtcs",
        "unfiltered-toss",
        "no-torque-reduction",
        "limp-drop",
    ];

    /// How long the late-release variant keeps the off-going applied into the inertia
    /// phase, s.
    pub const LATE_HOLD_S: f64 = 0.25;

    /// Share of the calibrated prefill and hold the short-prefill variant uses.
    pub const SHORT_PREFILL_FACTOR: f64 = 0.33;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_back_and_the_list_is_complete() {
        for v in Variant::ALL {
            assert_eq!(Variant::parse(v.name()), Some(v));
        }
        let names: Vec<&str> = Variant::ALL[1..].iter().map(|v| v.name()).collect();
        assert_eq!(names, Variant::NAMES);
        assert_eq!(Variant::parse("bogus"), None);
    }
}
