//! Wet multi-plate friction element: torque capacity from net apply pressure,
//! `T = mu n R_m A p` with the mean radius `R_m = 2/3 (Ro^3 - Ri^3)/(Ro^2 - Ri^2)`, and a
//! friction coefficient that falls from its static to its dynamic value with slip speed,
//! `mu = mu_d + (mu_s - mu_d) / (1 + |slip| / slip_scale)`.

use serde::Deserialize;

use crate::hydraulics::{ChannelParams, SolenoidParams};

/// One element's parameters (vehicle file `[elements.<name>]`).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ElementParams {
    pub solenoid: SolenoidParams,
    /// Equation 3's Gain.
    pub clutch_gain: f64,
    /// Equation 3's P_offset (return spring preload), kPa.
    pub preload_kpa: f64,
    pub fill_time_s: f64,
    pub exhaust_time_s: f64,
    pub piston_area_m2: f64,
    /// Number of friction surfaces (2 per friction plate).
    pub friction_surfaces: f64,
    pub outer_radius_m: f64,
    pub inner_radius_m: f64,
    pub mu_static: f64,
    pub mu_dynamic: f64,
    /// Slip speed at which mu is half-way from static to dynamic, rad/s.
    pub mu_slip_scale_rad_s: f64,
}

impl ElementParams {
    pub fn channel(&self) -> ChannelParams {
        ChannelParams {
            solenoid: self.solenoid.clone(),
            gain: self.clutch_gain,
            preload_kpa: self.preload_kpa,
            fill_time_s: self.fill_time_s,
            exhaust_time_s: self.exhaust_time_s,
        }
    }

    /// Mean friction radius.
    pub fn mean_radius_m(&self) -> f64 {
        let (ro, ri) = (self.outer_radius_m, self.inner_radius_m);
        2.0 / 3.0 * (ro.powi(3) - ri.powi(3)) / (ro.powi(2) - ri.powi(2))
    }

    /// Capacity per kPa of net pressure at unit friction coefficient, N m / kPa.
    pub fn geometry_nm_per_kpa(&self) -> f64 {
        self.friction_surfaces * self.mean_radius_m() * self.piston_area_m2 * 1000.0
    }

    /// Problems with this element's values, each starting with its key path.
    pub fn validate(&self, name: &str) -> Vec<String> {
        let mut problems = Vec::new();
        let pos = [
            ("clutch_gain", self.clutch_gain),
            ("piston_area_m2", self.piston_area_m2),
            ("friction_surfaces", self.friction_surfaces),
            ("mu_static", self.mu_static),
            ("mu_dynamic", self.mu_dynamic),
            ("mu_slip_scale_rad_s", self.mu_slip_scale_rad_s),
            ("fill_time_s", self.fill_time_s),
            ("exhaust_time_s", self.exhaust_time_s),
        ];
        for (k, v) in pos {
            if !(v.is_finite() && v > 0.0) {
                problems.push(format!("elements.{name}.{k} must be positive, got {v}"));
            }
        }
        if !(self.inner_radius_m > 0.0 && self.outer_radius_m > self.inner_radius_m) {
            problems.push(format!(
                "elements.{name}.outer_radius_m must exceed inner_radius_m, which must be positive"
            ));
        }
        if !(self.preload_kpa.is_finite() && self.preload_kpa >= 0.0) {
            problems.push(format!(
                "elements.{name}.preload_kpa must be zero or positive"
            ));
        }
        let s = &self.solenoid;
        let tables_ok = s.current_ma.len() == s.up_kpa.len()
            && s.current_ma.len() == s.down_kpa.len()
            && !s.current_ma.is_empty()
            && s.current_ma.windows(2).all(|w| w[1] > w[0])
            && s.up_kpa
                .iter()
                .chain(&s.down_kpa)
                .all(|p| p.is_finite() && *p >= 0.0);
        if !tables_ok {
            problems.push(format!(
                "elements.{name}.solenoid needs increasing current_ma and as many non-negative \
                 up_kpa and down_kpa values"
            ));
        }
        problems
    }
}

/// Capacity model of one element, precomputed.
#[derive(Debug, Clone, Copy)]
pub struct Friction {
    geometry_nm_per_kpa: f64,
    mu_static: f64,
    mu_dynamic: f64,
    slip_scale_rad_s: f64,
}

impl Friction {
    pub fn new(p: &ElementParams) -> Self {
        Friction {
            geometry_nm_per_kpa: p.geometry_nm_per_kpa(),
            mu_static: p.mu_static,
            mu_dynamic: p.mu_dynamic,
            slip_scale_rad_s: p.mu_slip_scale_rad_s,
        }
    }

    /// Torque capacity at `net_kpa` and slip speed `slip_rad_s`, N m.
    #[inline]
    pub fn capacity_nm(&self, net_kpa: f64, slip_rad_s: f64) -> f64 {
        if net_kpa <= 0.0 {
            return 0.0;
        }
        // Static-to-dynamic transition 1 / (1 + |slip| / scale): the same shape near lock-up
        // as an exponential decay, and cheaper (this runs for every engaged pack every step).
        let decay = 1.0 / (1.0 + slip_rad_s.abs() / self.slip_scale_rad_s);
        let mu = self.mu_dynamic + (self.mu_static - self.mu_dynamic) * decay;
        mu * self.geometry_nm_per_kpa * net_kpa
    }
}
