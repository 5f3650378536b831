//! Vehicle body: longitudinal dynamics with road load `F0 + F1 v + F2 v^2` (coast-down
//! coefficients; F0 acts as rolling friction that can hold the car at rest), grade, and the
//! driven axle's vertical load with longitudinal load transfer.

use serde::Deserialize;

use crate::units::G_MPS2;

/// The road's inclination for one step, from its grade (rise over run).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Road {
    pub sin: f64,
    pub cos: f64,
}

impl Road {
    pub fn from_grade(grade_frac: f64) -> Self {
        let (sin, cos) = grade_frac.atan().sin_cos();
        Road { sin, cos }
    }
}

/// Body parameters (vehicle file `[body]`).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyParams {
    /// Vehicle mass (seed post-estimation 2786 kg).
    pub mass_kg: f64,
    /// Constant road load (rolling resistance), N.
    pub f0_n: f64,
    /// Linear road load, N per m/s.
    pub f1_n_per_mps: f64,
    /// Quadratic road load (aerodynamic drag 1/2 rho Cd A), N per (m/s)^2.
    pub f2_n_per_mps2: f64,
    /// Static share of weight on the driven axle.
    pub driven_axle_load_frac: f64,
    pub cg_height_m: f64,
    pub wheelbase_m: f64,
    /// Front-wheel drive: acceleration unloads the driven axle (rear drive loads it).
    pub front_wheel_drive: bool,
}

impl BodyParams {
    /// Smooth part of the road load at speed `v` (sign follows motion), N.
    #[inline]
    pub fn smooth_load_n(&self, v_mps: f64) -> f64 {
        self.f1_n_per_mps * v_mps + self.f2_n_per_mps2 * v_mps * v_mps.abs()
    }

    /// Gravity along the road, N, positive resisting forward motion.
    #[inline]
    pub fn grade_force_n(&self, road: &Road) -> f64 {
        self.mass_kg * G_MPS2 * road.sin
    }

    /// Rolling resistance magnitude on this road, N.
    #[inline]
    pub fn rolling_n(&self, road: &Road) -> f64 {
        self.f0_n * road.cos
    }

    /// Driven axle vertical load at acceleration `accel_mps2`, N.
    #[inline]
    pub fn driven_axle_load_n(&self, road: &Road, accel_mps2: f64) -> f64 {
        let weight = self.mass_kg * G_MPS2 * road.cos;
        let transfer = self.mass_kg * accel_mps2 * self.cg_height_m / self.wheelbase_m;
        let sign = if self.front_wheel_drive { -1.0 } else { 1.0 };
        (weight * self.driven_axle_load_frac + sign * transfer).max(0.0)
    }
}
