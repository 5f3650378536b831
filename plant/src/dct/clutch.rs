//! The tractor's wet multi-disk clutches (seed table 6): capacity
//! `mu(slip) x faces x R_mean x max(0, p A - F_spring)`, with the mean friction radius of a
//! uniformly worn annulus and a friction coefficient that moves from the static to the
//! kinetic value as the pack slips (the seed's table gives 0.1 static and 0.15 kinetic for
//! FWD/REV: a coefficient rising with slip, as wet packs are made to avoid judder).

use serde::Deserialize;

/// One clutch type.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct WetClutchParams {
    /// Friction disks (seed table 6); each has two faces.
    pub disks: u32,
    pub outer_diameter_mm: f64,
    pub inner_diameter_mm: f64,
    /// Piston area (seed table 6's area column), m^2.
    pub piston_area_m2: f64,
    /// Return spring force at the stroked piston, N.
    pub return_spring_n: f64,
    pub mu_static: f64,
    pub mu_kinetic: f64,
    /// Slip over which the coefficient moves most of the way to the kinetic value, rad/s.
    pub mu_slip_scale_rad_s: f64,
}

impl WetClutchParams {
    /// FWD / REV: 8 disks, 175/120 mm, 0.0126 m^2, mu 0.1 static and 0.15 kinetic (seed
    /// table 6); a return spring of 1.5 kN (about 120 kPa before the pack carries torque) is
    /// chosen.
    pub const SHUTTLE: WetClutchParams = WetClutchParams {
        disks: 8,
        outer_diameter_mm: 175.0,
        inner_diameter_mm: 120.0,
        piston_area_m2: 0.0126,
        return_spring_n: 1500.0,
        mu_static: 0.1,
        mu_kinetic: 0.15,
        mu_slip_scale_rad_s: 5.0,
    };
    /// Odd / even: 10 disks, 178/118 mm, 0.0186 m^2 (seed table 6, which gives them no
    /// coefficients: the shuttle's are used).
    pub const SHIFT: WetClutchParams = WetClutchParams {
        disks: 10,
        outer_diameter_mm: 178.0,
        inner_diameter_mm: 118.0,
        piston_area_m2: 0.0186,
        return_spring_n: 2200.0,
        mu_static: 0.1,
        mu_kinetic: 0.15,
        mu_slip_scale_rad_s: 5.0,
    };

    /// Mean friction radius of a uniformly worn annulus `2/3 (Ro^3 - Ri^3)/(Ro^2 - Ri^2)`, m.
    pub fn mean_radius_m(&self) -> f64 {
        let (ro, ri) = (
            self.outer_diameter_mm * 0.5e-3,
            self.inner_diameter_mm * 0.5e-3,
        );
        2.0 / 3.0 * (ro.powi(3) - ri.powi(3)) / (ro * ro - ri * ri)
    }

    /// Torque capacity at `pressure_kpa` and `slip_rad_s`, N m.
    pub fn capacity_nm(&self, pressure_kpa: f64, slip_rad_s: f64) -> f64 {
        self.capacity_at_radius_nm(pressure_kpa, slip_rad_s, self.mean_radius_m())
    }

    /// [`WetClutchParams::capacity_nm`] with the mean radius given (a plant computes it once).
    pub fn capacity_at_radius_nm(
        &self,
        pressure_kpa: f64,
        slip_rad_s: f64,
        mean_radius_m: f64,
    ) -> f64 {
        let clamp_n = (pressure_kpa * 1e3 * self.piston_area_m2 - self.return_spring_n).max(0.0);
        let blend = 1.0 - 1.0 / (1.0 + slip_rad_s.abs() / self.mu_slip_scale_rad_s);
        let mu = self.mu_static + (self.mu_kinetic - self.mu_static) * blend;
        mu * f64::from(2 * self.disks) * mean_radius_m * clamp_n
    }
}
