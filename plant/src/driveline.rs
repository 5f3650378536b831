//! Driveline compliance between the transmission output and the driven wheels: half shafts
//! as a torsional spring and damper at the wheel side of the final drive. It carries the
//! output torque the bench reports and produces the shuffle mode after a torque step.

use serde::Deserialize;

/// Driveline parameters (vehicle file `[driveline]`).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DrivelineParams {
    /// Torsional stiffness of the half shafts, at the wheel, N m / rad.
    pub axle_stiffness_nm_per_rad: f64,
    /// Torsional damping at the wheel, N m s / rad.
    pub axle_damping_nms_per_rad: f64,
    /// Multiplier on every rotating inertia behind the converter impeller: turbine, gear-train
    /// members and drums, output, driven and undriven wheels (a model extension `shiftbench
    /// diagnose` fits, `rotating_inertia`). The plant folds it into those inertias when it is
    /// built. Optional, default 1.
    #[serde(default = "one")]
    pub inertia_scale: f64,
}

fn one() -> f64 {
    1.0
}

impl DrivelineParams {
    /// Axle torque at the wheel for twist `twist_rad` and twist rate `rate_rad_s`.
    #[inline]
    pub fn axle_torque_nm(&self, twist_rad: f64, rate_rad_s: f64) -> f64 {
        self.axle_stiffness_nm_per_rad * twist_rad + self.axle_damping_nms_per_rad * rate_rad_s
    }
}
