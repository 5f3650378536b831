//! Deliberately faulty variants of the reference TCM, so the suite can prove its checks fail.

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
}

impl Variant {
    /// Every variant, the reference first.
    pub const ALL: [Variant; 6] = [
        Variant::Reference,
        Variant::LateRelease,
        Variant::EarlyRelease,
        Variant::ShortPrefill,
        Variant::NoDiagnostics,
        Variant::NoDebounce,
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
        }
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
