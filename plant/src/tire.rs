//! One equivalent driven tire: longitudinal force from a transient slip that follows the
//! kinematic slip through the relaxation length (first-order in travelled distance), a
//! magic-formula force curve scaled with vertical load, and low-speed damping so the tire
//! comes to rest without oscillating.

use serde::Deserialize;

/// Tire and wheel parameters (vehicle file `[tire]`).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TireParams {
    /// Rolling radius (seed: 0.340 m).
    pub rolling_radius_m: f64,
    /// Driven wheels, hubs and half shafts, kg m^2.
    pub driven_wheel_inertia_kgm2: f64,
    /// Undriven wheels, kg m^2 (they add rotating mass to the body).
    pub undriven_wheel_inertia_kgm2: f64,
    /// Rated vertical load of the force curve (seed post-estimation 4414 N).
    pub rated_vertical_load_n: f64,
    /// Peak longitudinal force at the rated load (seed post-estimation 4694 N).
    pub peak_force_at_rated_n: f64,
    /// Slip stiffness per unit vertical load (dF/dslip / Fz at zero slip).
    pub slip_stiffness_per_load: f64,
    /// Magic-formula shape factor C.
    pub shape_factor: f64,
    /// Relaxation length, m.
    pub relaxation_length_m: f64,
    /// Damping on slip velocity applied below `low_speed_mps`, N s/m.
    pub low_speed_damping_ns_per_m: f64,
    pub low_speed_mps: f64,
}

/// Tire state: the transient slip.
#[derive(Debug, Clone, Default)]
pub struct Tire {
    slip: f64,
}

impl Tire {
    /// Longitudinal force for vertical load `fz_n` and current slip velocity.
    pub fn force_n(
        &self,
        p: &TireParams,
        fz_n: f64,
        slip_velocity_mps: f64,
        speed_mps: f64,
    ) -> f64 {
        let d = p.peak_force_at_rated_n * fz_n.max(0.0) / p.rated_vertical_load_n;
        let b = p.slip_stiffness_per_load * p.rated_vertical_load_n
            / (p.shape_factor * p.peak_force_at_rated_n);
        let curve = d * (p.shape_factor * (b * self.slip).atan()).sin();
        let fade = (1.0 - speed_mps.abs() / p.low_speed_mps).max(0.0);
        curve + p.low_speed_damping_ns_per_m * fade * slip_velocity_mps
    }

    /// Advances the transient slip: `sigma dk/dt + |v| k = slip velocity`.
    pub fn step(&mut self, p: &TireParams, slip_velocity_mps: f64, speed_mps: f64, dt_s: f64) {
        let v = speed_mps.abs();
        let sigma = p.relaxation_length_m;
        if v > 1e-6 {
            let decay = (-v * dt_s / sigma).exp();
            self.slip = self.slip * decay + slip_velocity_mps / v * (1.0 - decay);
        } else {
            self.slip += dt_s * slip_velocity_mps / sigma;
        }
        self.slip = self.slip.clamp(-2.0, 2.0);
    }

    pub fn slip(&self) -> f64 {
        self.slip
    }
}
