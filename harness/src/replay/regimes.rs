//! Driving regimes of a recording, found from the recorded signals alone (so that the same
//! samples are judged before and after a model change). A sample can be in several regimes
//! (a power-off downshift is a downshift; converter open or locked cuts across the rest).
//!
//! | regime | samples |
//! |---|---|
//! | `launch` | below 20 km/h with the pedal above 5 % and no brake |
//! | `steady_gear` | above 5 km/h, outside every shift window and every launch |
//! | `upshift` | the 1.5 s after the commanded gear goes up |
//! | `downshift` | the 1.5 s after it goes down |
//! | `power_off_downshift` | a downshift window that began with the pedal below 5 % |
//! | `braking` | brake switch on, or calculated brake torque above 10 N m |
//! | `coast` | above 5 km/h, pedal below 3 %, no brake |
//! | `converter_open` | above 2 km/h with engine and turbine apart by more than 30 rpm |
//! | `converter_locked` | turbine above 500 rpm with engine and turbine within 30 rpm |

use plant::units::{kph_to_mps, rpm_to_rad_s};
use serde::Serialize;

use crate::measured::Recording;

/// How long after a gear command change its shift window lasts, s.
pub const SHIFT_WINDOW_S: f64 = 1.5;

/// A regime.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Regime {
    Launch,
    SteadyGear,
    Upshift,
    Downshift,
    PowerOffDownshift,
    Braking,
    Coast,
    ConverterOpen,
    ConverterLocked,
}

impl Regime {
    pub const ALL: [Regime; 9] = [
        Regime::Launch,
        Regime::SteadyGear,
        Regime::Upshift,
        Regime::Downshift,
        Regime::PowerOffDownshift,
        Regime::Braking,
        Regime::Coast,
        Regime::ConverterOpen,
        Regime::ConverterLocked,
    ];

    /// The stable name used in reports and JSON.
    pub fn name(self) -> &'static str {
        match self {
            Regime::Launch => "launch",
            Regime::SteadyGear => "steady_gear",
            Regime::Upshift => "upshift",
            Regime::Downshift => "downshift",
            Regime::PowerOffDownshift => "power_off_downshift",
            Regime::Braking => "braking",
            Regime::Coast => "coast",
            Regime::ConverterOpen => "converter_open",
            Regime::ConverterLocked => "converter_locked",
        }
    }
}

/// Shift phases a comparison of model and recording leaves out (a structural gap of the
/// model found on a baseline drive, [`crate::diagnose::change`]): their samples, the
/// [`SHIFT_WINDOW_S`] after each such change of the recorded gear command, are not compared,
/// and the car is re-synchronised to the recording where each ends, so that what the model
/// misses in them is not carried into the driving after.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ShiftPhases {
    pub upshifts: bool,
    pub downshifts: bool,
}

impl ShiftPhases {
    /// Nothing left out.
    pub const NONE: ShiftPhases = ShiftPhases {
        upshifts: false,
        downshifts: false,
    };

    pub fn is_empty(&self) -> bool {
        !self.upshifts && !self.downshifts
    }

    /// The regime names left out (`upshift`, `downshift`).
    pub fn names(&self) -> Vec<&'static str> {
        [
            (self.upshifts, Regime::Upshift),
            (self.downshifts, Regime::Downshift),
        ]
        .into_iter()
        .filter(|(on, _)| *on)
        .map(|(_, r)| r.name())
        .collect()
    }

    /// Per sample of `rec` (on the step `step_s`): whether it is left out.
    pub fn mask(&self, rec: &Recording, step_s: f64) -> Vec<bool> {
        if self.is_empty() {
            return vec![false; rec.len()];
        }
        let regimes = Regimes::find(rec, step_s);
        let (up, down) = (
            regimes.mask(Regime::Upshift),
            regimes.mask(Regime::Downshift),
        );
        (0..rec.len())
            .map(|k| (self.upshifts && up[k]) || (self.downshifts && down[k]))
            .collect()
    }
}

/// Serialised as the names left out.
impl Serialize for ShiftPhases {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_seq(self.names())
    }
}

/// One mask per regime, one flag per sample.
#[derive(Debug, Clone)]
pub struct Regimes {
    pub masks: Vec<(Regime, Vec<bool>)>,
}

impl Regimes {
    /// Finds the regimes of a recording on a fixed step `step_s`.
    pub fn find(rec: &Recording, step_s: f64) -> Regimes {
        let n = rec.len();
        let window = (SHIFT_WINDOW_S / step_s).round() as usize;
        let mut up = vec![false; n];
        let mut down = vec![false; n];
        let mut power_off_down = vec![false; n];
        for k in 1..n {
            let (a, b) = (rec.gear_cmd[k - 1], rec.gear_cmd[k]);
            if a == b || a < 1 || b < 1 {
                continue;
            }
            let end = (k + window).min(n);
            let power_off = rec.throttle_frac[k] < 0.05;
            for j in k..end {
                if b > a {
                    up[j] = true;
                } else {
                    down[j] = true;
                    power_off_down[j] |= power_off;
                }
            }
        }
        let braking: Vec<bool> = (0..n)
            .map(|k| rec.brake_on[k] || rec.brake_torque_nm[k] > 10.0)
            .collect();
        let v = |k: usize| rec.speed_mps[k];
        let launch: Vec<bool> = (0..n)
            .map(|k| v(k) < kph_to_mps(20.0) && rec.throttle_frac[k] > 0.05 && !braking[k])
            .collect();
        let steady = (0..n)
            .map(|k| v(k) > kph_to_mps(5.0) && !up[k] && !down[k] && !launch[k])
            .collect();
        let coast = (0..n)
            .map(|k| v(k) > kph_to_mps(5.0) && rec.throttle_frac[k] < 0.03 && !braking[k])
            .collect();
        let slip = |k: usize| (rec.engine_rad_s[k] - rec.tiss_rad_s[k]).abs();
        let band = rpm_to_rad_s(30.0);
        let open = (0..n)
            .map(|k| v(k) > kph_to_mps(2.0) && slip(k) > band)
            .collect();
        let locked = (0..n)
            .map(|k| rec.tiss_rad_s[k] > rpm_to_rad_s(500.0) && slip(k) <= band)
            .collect();
        Regimes {
            masks: vec![
                (Regime::Launch, launch),
                (Regime::SteadyGear, steady),
                (Regime::Upshift, up),
                (Regime::Downshift, down),
                (Regime::PowerOffDownshift, power_off_down),
                (Regime::Braking, braking),
                (Regime::Coast, coast),
                (Regime::ConverterOpen, open),
                (Regime::ConverterLocked, locked),
            ],
        }
    }

    pub fn mask(&self, r: Regime) -> &[bool] {
        &self
            .masks
            .iter()
            .find(|(x, _)| *x == r)
            .expect("every regime has a mask")
            .1
    }
}
