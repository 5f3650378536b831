//! Service brakes: torque from pedal force by the seed's brake formula, and the brake switch
//! that applies the seed's fixed brake torque, both through a first-order build-up.
//!
//! The seed (Delphi closed-loop paper, table 1) prints 1989.90 N m for a 33 kgf pedal force.
//! The only reading of its formula that reproduces the figure: line pressure
//! `p = Q g r_p / A_M`, per-wheel torque `T = p A_W BEF r` (front 1707.06, rear 548.16 N m),
//! and the figure `2 (T_f r_f + T_r r_r) / R_r` — the printed `r_f / R_r^2` being a misprint
//! for `r^2 / R_r`. Physically the four wheel brakes make about 4510 N m (13.27 kN at the
//! tire); the seed's model applied its printed figure as the brake torque of its single
//! equivalent tire, and so does this plant, to stay comparable with the seed.

use serde::Deserialize;

use crate::units::G_MPS2;

/// Brake parameters (vehicle file `[brakes]`), dimensions as the seed's table 1 gives them.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BrakeParams {
    pub pedal_ratio: f64,
    pub master_cylinder_mm: f64,
    pub front_cylinder_mm: f64,
    pub front_effective_radius_mm: f64,
    pub front_factor: f64,
    pub rear_cylinder_mm: f64,
    pub rear_effective_radius_mm: f64,
    pub rear_factor: f64,
    /// Tire rolling radius used by the formula, mm.
    pub rolling_radius_mm: f64,
    /// Torque the brake switch applies (the seed: 2000 N m), at the equivalent wheel.
    pub switch_torque_nm: f64,
    /// Build-up time constant of the brake torque, s.
    pub time_constant_s: f64,
    /// Delivered over calculated brake torque (pads, temperature, the calculation's own
    /// error): scales every brake torque demand. Optional, 1 by default; a fitted model
    /// extension (`shiftbench diagnose`'s `brake_level`).
    #[serde(default = "one")]
    pub torque_scale: f64,
}

fn one() -> f64 {
    1.0
}

fn area_m2(diameter_mm: f64) -> f64 {
    std::f64::consts::PI * (diameter_mm / 1000.0).powi(2) / 4.0
}

impl BrakeParams {
    /// The seed's brake figure for a pedal force of `pedal_kgf` (kilogram-force).
    pub fn seed_figure_nm(&self, pedal_kgf: f64) -> f64 {
        let line_pa = pedal_kgf * G_MPS2 * self.pedal_ratio / area_m2(self.master_cylinder_mm);
        let r_f = self.front_effective_radius_mm / 1000.0;
        let r_r = self.rear_effective_radius_mm / 1000.0;
        let t_front = line_pa * area_m2(self.front_cylinder_mm) * self.front_factor * r_f;
        let t_rear = line_pa * area_m2(self.rear_cylinder_mm) * self.rear_factor * r_r;
        2.0 * (t_front * r_f + t_rear * r_r) / (self.rolling_radius_mm / 1000.0)
    }

    /// Per-wheel brake torques (front, rear) for `pedal_kgf`: the physical quantities.
    pub fn wheel_torques_nm(&self, pedal_kgf: f64) -> (f64, f64) {
        let line_pa = pedal_kgf * G_MPS2 * self.pedal_ratio / area_m2(self.master_cylinder_mm);
        (
            line_pa
                * area_m2(self.front_cylinder_mm)
                * self.front_factor
                * self.front_effective_radius_mm
                / 1000.0,
            line_pa
                * area_m2(self.rear_cylinder_mm)
                * self.rear_factor
                * self.rear_effective_radius_mm
                / 1000.0,
        )
    }
}

/// Brake state: the built-up torque.
#[derive(Debug, Clone, Default)]
pub struct Brakes {
    torque_nm: f64,
    /// Build-up factor cached for the step size last used: (dt, 1 - exp(-dt / tau)).
    lag_factor: (f64, f64),
}

impl Brakes {
    /// Torque requested by pedal force (N) or switch, whichever is larger.
    pub fn demand_nm(p: &BrakeParams, pedal_force_n: f64, switch_on: bool) -> f64 {
        let pedal = p.seed_figure_nm(pedal_force_n.max(0.0) / G_MPS2);
        let switch = if switch_on { p.switch_torque_nm } else { 0.0 };
        pedal.max(switch)
    }

    /// Advances the build-up toward `demand_nm` times the torque scale and returns the brake
    /// torque capacity at the wheel.
    pub fn step(&mut self, p: &BrakeParams, demand_nm: f64, dt_s: f64) -> f64 {
        let demand_nm = demand_nm * p.torque_scale;
        if self.lag_factor.0 != dt_s {
            self.lag_factor = (dt_s, 1.0 - (-dt_s / p.time_constant_s).exp());
        }
        self.torque_nm += self.lag_factor.1 * (demand_nm - self.torque_nm);
        self.torque_nm
    }

    pub fn torque_nm(&self) -> f64 {
        self.torque_nm
    }
}
