//! The TCM connector pins the break-out box reaches, by the circuit behind each: the two
//! shaft speed sensors (frequency inputs), the fluid temperature thermistor (an analog input
//! with a pull-up), the brake switch (a switch to battery with a pull-down) and the six
//! solenoid drivers (high-side switched, current measured in the coil's return).

use serde::Serialize;

/// The circuit behind a pin.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum PinClass {
    /// A speed sensor: the TCM counts its edges.
    Frequency,
    /// The fluid temperature thermistor in a divider with a pull-up.
    Analog,
    /// The brake switch (closed to battery when pressed, pulled down when open).
    Switch,
    /// A solenoid driver and its coil.
    Solenoid,
}

/// A TCM pin on the break-out box.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub enum Pin {
    Tiss,
    Toss,
    Tft,
    BrakeSwitch,
    SolUd,
    SolOd,
    SolB26,
    SolC35r,
    SolLr,
    SolTcc,
}

impl Pin {
    pub const ALL: [Pin; 10] = [
        Pin::Tiss,
        Pin::Toss,
        Pin::Tft,
        Pin::BrakeSwitch,
        Pin::SolUd,
        Pin::SolOd,
        Pin::SolB26,
        Pin::SolC35r,
        Pin::SolLr,
        Pin::SolTcc,
    ];

    /// The name in case files.
    pub fn name(self) -> &'static str {
        match self {
            Pin::Tiss => "tiss",
            Pin::Toss => "toss",
            Pin::Tft => "tft",
            Pin::BrakeSwitch => "brake_switch",
            Pin::SolUd => "sol_ud",
            Pin::SolOd => "sol_od",
            Pin::SolB26 => "sol_b26",
            Pin::SolC35r => "sol_c35r",
            Pin::SolLr => "sol_lr",
            Pin::SolTcc => "sol_tcc",
        }
    }

    pub fn parse(name: &str) -> Option<Pin> {
        Pin::ALL.into_iter().find(|p| p.name() == name)
    }

    pub fn class(self) -> PinClass {
        match self {
            Pin::Tiss | Pin::Toss => PinClass::Frequency,
            Pin::Tft => PinClass::Analog,
            Pin::BrakeSwitch => PinClass::Switch,
            _ => PinClass::Solenoid,
        }
    }

    /// For a solenoid pin, its driver's index (UD, OD, 2-6, 3-5-R, LR, TCC).
    pub fn solenoid_index(self) -> Option<usize> {
        match self {
            Pin::SolUd => Some(0),
            Pin::SolOd => Some(1),
            Pin::SolB26 => Some(2),
            Pin::SolC35r => Some(3),
            Pin::SolLr => Some(4),
            Pin::SolTcc => Some(5),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_classes() {
        for p in Pin::ALL {
            assert_eq!(Pin::parse(p.name()), Some(p));
        }
        assert_eq!(Pin::parse("sol_xx"), None);
        assert_eq!(Pin::SolTcc.solenoid_index(), Some(5));
        assert_eq!(Pin::Tft.class(), PinClass::Analog);
        assert_eq!(Pin::Tiss.solenoid_index(), None);
    }
}
