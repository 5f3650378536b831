//! Hydraulics of one solenoid-driven element, from solenoid current to clutch pressure:
//!
//! 1. The variable-force solenoid's static P-I characteristic with separate up and down
//!    branches (hysteresis): the static pressure is held between the two branches and pushed
//!    along whichever one the current moves it onto.
//! 2. A temperature effect on the static pressure (gain table over TFT).
//! 3. A first-order valve lag whose time constant depends on TFT (cold oil is slow).
//! 4. The seed's equation 3, `P_clutch = P_control / Gain - P_offset`: the regulator boosts the
//!    control pressure by `1/Gain` and the return spring preload `P_offset` is subtracted.
//! 5. Piston fill: until the piston has stroked (fill volume displaced) the element has no
//!    capacity. The stroke advances with a flow that grows with the square root of the
//!    supply pressure above the preload (and with oil temperature), and retracts when the
//!    supply drops below the preload. A prefill that is too short therefore leaves the
//!    element unstroked when the TCM expects torque: a late, flared shift.

use serde::Deserialize;

use crate::numerics::flush_subnormal;
use crate::table::Table1;

/// Solenoid and element hydraulic parameters (part of `[elements.<name>]`).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolenoidParams {
    /// Current breakpoints in mA (0-850).
    pub current_ma: Vec<f64>,
    /// Control pressure in kPa on the rising-current branch.
    pub up_kpa: Vec<f64>,
    /// Control pressure in kPa on the falling-current branch.
    pub down_kpa: Vec<f64>,
}

/// Temperature dependence shared by all hydraulic channels (vehicle file `[hydraulics]`).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HydraulicsParams {
    /// Valve first-order time constant in s over TFT in deg C.
    pub valve_time_constant_s: Table1,
    /// Multiplier on the static control pressure over TFT in deg C.
    pub pressure_gain: Table1,
    /// Multiplier on the fill flow over TFT in deg C (viscosity).
    pub fill_flow_factor: Table1,
    /// Supply-over-preload pressure difference at which `fill_time_s` is specified, kPa.
    pub fill_reference_kpa: f64,
    /// Multiplier on the valve time constant (a slower or faster hydraulic response than the
    /// table's): a model extension `shiftbench diagnose` fits (`hydraulic_lag`). Optional.
    #[serde(default = "one")]
    pub lag_scale: f64,
}

fn one() -> f64 {
    1.0
}

/// Per-element hydraulic parameters (the hydraulic part of `[elements.<name>]`).
#[derive(Debug, Clone)]
pub struct ChannelParams {
    pub solenoid: SolenoidParams,
    /// Equation 3's Gain (control / clutch pressure ratio).
    pub gain: f64,
    /// Equation 3's P_offset: return-spring preload, kPa.
    pub preload_kpa: f64,
    /// Time to stroke the piston from empty at the reference pressure difference, s.
    pub fill_time_s: f64,
    /// Time for the spring to push the piston back from full stroke at the reference
    /// pressure difference below preload, s.
    pub exhaust_time_s: f64,
}

/// Conditions shared by every channel during one step (temperature-dependent values
/// evaluated once per step).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepConditions {
    pub dt_s: f64,
    /// Valve lag factor `1 - exp(-dt / tau)` for this step's time constant.
    pub valve_alpha: f64,
    pub pressure_gain: f64,
    pub fill_factor: f64,
    pub fill_reference_kpa: f64,
}

impl StepConditions {
    /// Conditions for step `dt_s` at valve time constant `time_constant_s`.
    pub fn new(
        dt_s: f64,
        time_constant_s: f64,
        pressure_gain: f64,
        fill_factor: f64,
        fill_reference_kpa: f64,
    ) -> Self {
        StepConditions {
            dt_s,
            valve_alpha: 1.0 - (-dt_s / time_constant_s).exp(),
            pressure_gain,
            fill_factor,
            fill_reference_kpa,
        }
    }
}

/// State of one hydraulic channel.
#[derive(Debug, Clone)]
pub struct Channel {
    up: Table1,
    down: Table1,
    gain: f64,
    preload_kpa: f64,
    fill_rate_per_s: f64,
    exhaust_rate_per_s: f64,
    /// Static (hysteretic) control pressure, kPa.
    static_kpa: f64,
    /// Control pressure after the valve lag, kPa.
    control_kpa: f64,
    /// Piston stroke fraction, 0 (empty) to 1 (stroked).
    stroke_frac: f64,
    /// The P-I band at the last current (tables are evaluated only when it changes).
    band_cache: (f64, (f64, f64)),
}

/// What a channel delivers after a step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ChannelOutput {
    /// Pressure in the apply chamber, kPa (what a pressure transducer would read).
    pub chamber_kpa: f64,
    /// Net apply pressure producing clamp force (0 until stroked), kPa.
    pub net_kpa: f64,
}

impl Channel {
    pub fn new(p: &ChannelParams) -> Result<Self, String> {
        let s = &p.solenoid;
        let up = Table1::new(s.current_ma.clone(), s.up_kpa.clone())?;
        let down = Table1::new(s.current_ma.clone(), s.down_kpa.clone())?;
        if p.gain <= 0.0 || p.fill_time_s <= 0.0 || p.exhaust_time_s <= 0.0 {
            return Err("gain, fill_time_s and exhaust_time_s must be positive".into());
        }
        Ok(Channel {
            up,
            down,
            gain: p.gain,
            preload_kpa: p.preload_kpa,
            fill_rate_per_s: 1.0 / p.fill_time_s,
            exhaust_rate_per_s: 1.0 / p.exhaust_time_s,
            static_kpa: 0.0,
            control_kpa: 0.0,
            stroke_frac: 0.0,
            band_cache: (f64::NAN, (0.0, 0.0)),
        })
    }

    /// Static control pressure band at this current: (lower, upper) branch values.
    fn band(&self, current_ma: f64) -> (f64, f64) {
        let (a, b) = (self.up.eval(current_ma), self.down.eval(current_ma));
        (a.min(b), a.max(b))
    }

    /// Puts the channel in steady state at `current_ma` (initial conditions): pressure settled,
    /// piston stroked if the supply exceeds the preload.
    pub fn settle(&mut self, current_ma: f64, pressure_gain: f64) {
        let (lo, hi) = self.band(current_ma);
        self.static_kpa = 0.5 * (lo + hi);
        self.control_kpa = self.static_kpa * pressure_gain;
        self.stroke_frac = if self.control_kpa / self.gain > self.preload_kpa {
            1.0
        } else {
            0.0
        };
    }

    /// Advances one step under `c`.
    pub fn step(&mut self, current_ma: f64, c: &StepConditions) -> ChannelOutput {
        if self.band_cache.0 != current_ma {
            self.band_cache = (current_ma, self.band(current_ma));
        }
        let (lo, hi) = self.band_cache.1;
        self.static_kpa = self.static_kpa.clamp(lo, hi);
        let target = self.static_kpa * c.pressure_gain;
        self.control_kpa =
            flush_subnormal(self.control_kpa + c.valve_alpha * (target - self.control_kpa));
        let (dt_s, fill_reference_kpa) = (c.dt_s, c.fill_reference_kpa);
        let supply_kpa = self.control_kpa / self.gain;
        let over = supply_kpa - self.preload_kpa;
        if over > 0.0 && self.stroke_frac < 1.0 {
            let rate = self.fill_rate_per_s * c.fill_factor * (over / fill_reference_kpa).sqrt();
            self.stroke_frac = (self.stroke_frac + rate * dt_s).min(1.0);
        } else if over < 0.0 && self.stroke_frac > 0.0 {
            let rate = self.exhaust_rate_per_s * (-over / fill_reference_kpa).sqrt();
            self.stroke_frac = (self.stroke_frac - rate * dt_s).max(0.0);
        }
        self.output(supply_kpa)
    }

    fn output(&self, supply_kpa: f64) -> ChannelOutput {
        if self.stroke_frac >= 1.0 {
            ChannelOutput {
                chamber_kpa: supply_kpa.max(0.0),
                net_kpa: (supply_kpa - self.preload_kpa).max(0.0),
            }
        } else {
            // Filling or exhausting: the chamber holds the spring pressure at this stroke.
            ChannelOutput {
                chamber_kpa: supply_kpa.clamp(0.0, self.preload_kpa * self.stroke_frac),
                net_kpa: 0.0,
            }
        }
    }

    /// Control pressure after the valve lag, kPa.
    pub fn control_kpa(&self) -> f64 {
        self.control_kpa
    }

    /// Piston stroke fraction.
    pub fn stroke_frac(&self) -> f64 {
        self.stroke_frac
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn channel() -> Channel {
        Channel::new(&ChannelParams {
            solenoid: SolenoidParams {
                current_ma: vec![0.0, 850.0],
                up_kpa: vec![0.0, 480.0],
                down_kpa: vec![20.0, 500.0],
            },
            gain: 0.4,
            preload_kpa: 100.0,
            fill_time_s: 0.1,
            exhaust_time_s: 0.05,
        })
        .unwrap()
    }

    #[test]
    fn hysteresis_follows_the_branch_of_the_current_direction() {
        let mut c = channel();
        c.settle(0.0, 1.0);
        for _ in 0..1000 {
            c.step(425.0, &StepConditions::new(1e-3, 0.01, 1.0, 1.0, 400.0));
        }
        let rising = c.control_kpa();
        assert!((rising - 240.0).abs() < 1e-6, "up branch {rising}");
        for _ in 0..1000 {
            c.step(850.0, &StepConditions::new(1e-3, 0.01, 1.0, 1.0, 400.0));
        }
        for _ in 0..1000 {
            c.step(425.0, &StepConditions::new(1e-3, 0.01, 1.0, 1.0, 400.0));
        }
        assert!((c.control_kpa() - 260.0).abs() < 1e-6, "down branch");
    }

    #[test]
    fn no_capacity_until_stroked() {
        let mut c = channel();
        c.settle(0.0, 1.0);
        let mut t_stroked = None;
        for i in 0..1000 {
            let out = c.step(850.0, &StepConditions::new(1e-3, 0.005, 1.0, 1.0, 400.0));
            if out.net_kpa > 0.0 && t_stroked.is_none() {
                t_stroked = Some(i);
            }
            if t_stroked.is_none() {
                assert_eq!(out.net_kpa, 0.0);
            }
        }
        let t = t_stroked.expect("strokes eventually") as f64 * 1e-3;
        // 480/0.4 - 100 = 1100 kPa over preload: faster than the 400 kPa reference time.
        assert!(t > 0.03 && t < 0.1, "stroke time {t}");
    }
}
