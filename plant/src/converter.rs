//! Torque converter fluid coupling: impeller and turbine torque from the two speeds through
//! the capacity factor K and the torque ratio, both tables over speed ratio, with a coast
//! branch for a turbine faster than the impeller. The lock-up clutch in parallel is a friction
//! element of the gear-train solver (`Element::Tcc`), not part of this module.

use serde::Deserialize;

use crate::table::Table1;
use crate::units::rad_s_to_rpm;

/// Converter parameters (vehicle file `[converter]`).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConverterParams {
    /// Turbine plus transmission input shaft inertia (seed post-estimation 0.34).
    pub turbine_inertia_kgm2: f64,
    /// Drive capacity factor K in rpm / sqrt(N m) over speed ratio turbine/impeller.
    pub k_factor: Table1,
    /// Drive torque ratio turbine/impeller over speed ratio.
    pub torque_ratio: Table1,
    /// Coast capacity factor in rpm / sqrt(N m) over impeller/turbine speed ratio (turbine
    /// driving); torque ratio is 1 in coast.
    pub coast_k_factor: Table1,
    /// Above this speed ratio (drive or coast) the capacity tapers linearly to zero at 1.0,
    /// where a fluid coupling transmits no torque.
    pub coupling_taper_from: f64,
    /// Multiplier on the torque the fluid transmits at given speeds (drive and coast): 1 is
    /// the tables as they are; a model extension `shiftbench diagnose` fits
    /// (`converter_capacity`). Optional.
    #[serde(default = "one")]
    pub capacity_scale: f64,
    /// Further multiplier on the coast torque alone (turbine driving): a converter whose
    /// coast capacity differs from the file's table (`converter_coast_capacity`). Optional.
    #[serde(default = "one")]
    pub coast_capacity_scale: f64,
}

fn one() -> f64 {
    1.0
}

/// Torques of the fluid path for one step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ConverterTorques {
    /// Torque the impeller takes from the engine (positive loads the engine).
    pub impeller_nm: f64,
    /// Torque the turbine receives (positive drives the transmission input).
    pub turbine_nm: f64,
}

/// The fluid coupling, with tables evaluated per step.
#[derive(Debug, Clone)]
pub struct Converter {
    k_factor: Table1,
    torque_ratio: Table1,
    coast_k_factor: Table1,
    taper_from: f64,
    capacity_scale: f64,
    coast_capacity_scale: f64,
}

impl Converter {
    pub fn new(p: &ConverterParams) -> Self {
        Converter {
            k_factor: p.k_factor.clone(),
            torque_ratio: p.torque_ratio.clone(),
            coast_k_factor: p.coast_k_factor.clone(),
            taper_from: p.coupling_taper_from,
            capacity_scale: p.capacity_scale,
            coast_capacity_scale: p.coast_capacity_scale,
        }
    }

    fn taper(&self, ratio: f64) -> f64 {
        if ratio <= self.taper_from {
            1.0
        } else {
            ((1.0 - ratio) / (1.0 - self.taper_from)).max(0.0)
        }
    }

    /// Torques at impeller speed `pump_rad_s` and turbine speed `turbine_rad_s`.
    pub fn torques(&self, pump_rad_s: f64, turbine_rad_s: f64) -> ConverterTorques {
        let pump = pump_rad_s.max(0.0);
        let turbine = turbine_rad_s;
        if pump >= turbine {
            // Drive: impeller faster. A reversed turbine (garage shift, tie-up) is stall.
            if pump <= 0.0 {
                return ConverterTorques::default();
            }
            let sr = (turbine / pump).clamp(0.0, 1.0);
            let k = self.k_factor.eval(sr);
            let n = rad_s_to_rpm(pump);
            let t_pump = (n / k).powi(2) * self.taper(sr) * self.capacity_scale;
            ConverterTorques {
                impeller_nm: t_pump,
                turbine_nm: self.torque_ratio.eval(sr) * t_pump,
            }
        } else {
            // Coast: turbine faster, fluid drives the impeller; torque ratio 1.
            let sr = (pump / turbine).clamp(0.0, 1.0);
            let k = self.coast_k_factor.eval(sr);
            let n = rad_s_to_rpm(turbine);
            let t =
                -(n / k).powi(2) * self.taper(sr) * self.capacity_scale * self.coast_capacity_scale;
            ConverterTorques {
                impeller_nm: t,
                turbine_nm: t,
            }
        }
    }
}
