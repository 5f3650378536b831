//! A proportional control valve: a linear static characteristic from its valid current range
//! to its pressure range, and a first-order response whose 90 % rise time is the one the
//! seed measured in its step test (clutch PCV 0.25 s, synchronizer PCV 0.11 s).

use serde::Deserialize;

/// One valve type (vehicle file, per valve family).
#[derive(Debug, Clone, Copy, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PcvParams {
    /// Current at which the characteristic starts (zero pressure below it), mA.
    pub min_current_ma: f64,
    /// Current of full pressure (held above it), mA.
    pub max_current_ma: f64,
    /// Pressure at `max_current_ma`, kPa.
    pub max_pressure_kpa: f64,
    /// Time to 90 % of a step, s.
    pub rise_90_s: f64,
}

impl PcvParams {
    /// The seed's clutch PCV (Hydac PDR10830): linear over 0-1400 mA (its ramp test followed
    /// the catalogue), 90 % in 0.25 s; 2000 kPa at full current is chosen (the seed's supply
    /// was 35 bar; wet tractor clutches apply at 15-20 bar).
    pub const CLUTCH: PcvParams = PcvParams {
        min_current_ma: 0.0,
        max_current_ma: 1400.0,
        max_pressure_kpa: 2000.0,
        rise_90_s: 0.25,
    };
    /// The seed's synchronizer PCV (Hydraforce EHPR-G38A): valid over 400-1000 mA (below 400
    /// it did not follow its catalogue; the TCU commands 500-900), 90 % in 0.11 s; 2000 kPa at
    /// 1000 mA is chosen.
    pub const SYNCHRONIZER: PcvParams = PcvParams {
        min_current_ma: 400.0,
        max_current_ma: 1000.0,
        max_pressure_kpa: 2000.0,
        rise_90_s: 0.11,
    };

    /// The static pressure at `current_ma`, kPa.
    pub fn static_kpa(&self, current_ma: f64) -> f64 {
        let span = self.max_current_ma - self.min_current_ma;
        let frac = ((current_ma - self.min_current_ma) / span).clamp(0.0, 1.0);
        if frac.is_nan() {
            0.0
        } else {
            frac * self.max_pressure_kpa
        }
    }

    /// Whether `current_ma` is inside the range the characteristic holds for.
    pub fn valid(&self, current_ma: f64) -> bool {
        (self.min_current_ma..=self.max_current_ma).contains(&current_ma)
    }

    /// The first-order time constant of the 90 % rise time: `t90 = tau ln 10`.
    pub fn time_constant_s(&self) -> f64 {
        self.rise_90_s / std::f64::consts::LN_10
    }
}

/// One valve's state: its output pressure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pcv {
    params: PcvParams,
    pressure_kpa: f64,
    /// The step of the last call and its lag factor (a plant steps at one size).
    step_s: f64,
    alpha: f64,
}

impl Pcv {
    pub fn new(params: PcvParams) -> Self {
        Pcv {
            params,
            pressure_kpa: 0.0,
            step_s: f64::NAN,
            alpha: 0.0,
        }
    }

    /// Advances `dt_s` at `current_ma` (exact for a current held over the step) and returns
    /// the pressure, kPa.
    pub fn step(&mut self, current_ma: f64, dt_s: f64) -> f64 {
        let target = self.params.static_kpa(current_ma);
        if dt_s != self.step_s {
            self.step_s = dt_s;
            self.alpha = 1.0 - (-dt_s / self.params.time_constant_s()).exp();
        }
        self.pressure_kpa += self.alpha * (target - self.pressure_kpa);
        self.pressure_kpa
    }

    pub fn pressure_kpa(&self) -> f64 {
        self.pressure_kpa
    }
}
