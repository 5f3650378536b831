//! The synchronizer actuator: two valve pressures on a stepped piston give the sleeve force
//! (the seed's equations 1-2), a detent holds neutral, end stops at the sleeve's travel, and a
//! blocker ring may hold the sleeve short of its side while the synchronizer's speeds differ.
//!
//! Signs, as the seed defines them: positive toward the B side (3rd, 4th, 7th, 8th engage at
//! +10 mm), side A (1st, 2nd, 5th, 6th) at -10 mm. The A valve's pressure pushes negative on
//! area 3 when the sleeve is on the positive side and on area 2 when it is on the negative
//! side; the B valve's pushes positive on area 1 wherever the sleeve is:
//! `F = p_B A1 - p_A A3` (x > 0), `F = p_B A1 - p_A A2` (x <= 0). The seed prints the two
//! terms with the opposite signs and says in words that the A pressure acts negative; with
//! `A2 < A1 < A3` equal pressures on both valves centre the sleeve (neutral), as the seed's
//! actuator does, and one valve alone drives it to its side.

use serde::Deserialize;

/// Actuator parameters (the seed gives the principle, not the sizes: these are chosen).
#[derive(Debug, Clone, Copy, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SleeveParams {
    /// Piston areas 1, 2, 3 of the seed's figure 10, mm^2.
    pub area1_mm2: f64,
    pub area2_mm2: f64,
    pub area3_mm2: f64,
    /// Sleeve, fork and piston, kg.
    pub mass_kg: f64,
    /// Viscous damping of the piston in its bore, N s/m.
    pub damping_ns_per_m: f64,
    /// Travel from neutral to either end stop, mm (the seed: 10).
    pub travel_mm: f64,
    /// The detent's reach either side of neutral, mm, and its largest holding force, N.
    pub detent_mm: f64,
    pub detent_n: f64,
}

impl SleeveParams {
    /// The values used for the tractor: 750/500/1000 mm^2 (at 1500 kPa, 1125 N toward B and
    /// 750 N toward A, in the 300-1500 N of passenger-car and tractor synchronizers), 0.6 kg,
    /// 150 N s/m, +-10 mm, a detent of 60 N within 1.5 mm.
    pub const TRACTOR: SleeveParams = SleeveParams {
        area1_mm2: 750.0,
        area2_mm2: 500.0,
        area3_mm2: 1000.0,
        mass_kg: 0.6,
        damping_ns_per_m: 150.0,
        travel_mm: 10.0,
        detent_mm: 1.5,
        detent_n: 60.0,
    };

    /// The pressure force on the sleeve at `x_m` (positive toward B), N.
    pub fn pressure_force_n(&self, p_a_kpa: f64, p_b_kpa: f64, x_m: f64) -> f64 {
        let a_area = if x_m > 0.0 {
            self.area3_mm2
        } else {
            self.area2_mm2
        };
        // kPa x mm^2 = 1e3 Pa x 1e-6 m^2 = 1e-3 N.
        (p_b_kpa * self.area1_mm2 - p_a_kpa * a_area) * 1e-3
    }

    /// The detent's force at `x_m`, N: a spring toward neutral within its reach.
    pub fn detent_force_n(&self, x_m: f64) -> f64 {
        let reach_m = self.detent_mm * 1e-3;
        if x_m.abs() < reach_m {
            -self.detent_n * x_m / reach_m
        } else {
            0.0
        }
    }
}

/// The sleeve's position and speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sleeve {
    params: SleeveParams,
    x_m: f64,
    v_mps: f64,
    /// The step of the last call and its damping divisor `1 + h c / m`.
    step_s: f64,
    damping_divisor: f64,
}

impl Sleeve {
    pub fn new(params: SleeveParams) -> Self {
        Sleeve {
            params,
            x_m: 0.0,
            v_mps: 0.0,
            step_s: f64::NAN,
            damping_divisor: 1.0,
        }
    }

    pub fn position_m(&self) -> f64 {
        self.x_m
    }

    /// The force the valves and the detent put on the sleeve now, N.
    pub fn force_n(&self, p_a_kpa: f64, p_b_kpa: f64) -> f64 {
        self.params.pressure_force_n(p_a_kpa, p_b_kpa, self.x_m)
            + self.params.detent_force_n(self.x_m)
    }

    /// Advances `dt_s` under the two pressures, the sleeve kept within `[min_m, max_m]` (the
    /// end stops, or a blocker ring's position on the side it holds): damping implicit, a
    /// stop or a blocker takes the sleeve's speed into it.
    pub fn step(&mut self, p_a_kpa: f64, p_b_kpa: f64, min_m: f64, max_m: f64, dt_s: f64) {
        let f = self.force_n(p_a_kpa, p_b_kpa);
        self.step_under(f, min_m, max_m, dt_s);
    }

    /// [`Sleeve::step`] under the force [`Sleeve::force_n`] gave for this step's pressures.
    pub fn step_under(&mut self, force_n: f64, min_m: f64, max_m: f64, dt_s: f64) {
        let p = &self.params;
        let travel_m = p.travel_mm * 1e-3;
        let (lo, hi) = (min_m.max(-travel_m), max_m.min(travel_m));
        if dt_s != self.step_s {
            self.step_s = dt_s;
            self.damping_divisor = 1.0 + dt_s * p.damping_ns_per_m / p.mass_kg;
        }
        self.v_mps = (self.v_mps + dt_s * force_n / p.mass_kg) / self.damping_divisor;
        let x = self.x_m + dt_s * self.v_mps;
        if x > hi {
            self.x_m = hi.max(self.x_m.min(hi));
            self.v_mps = self.v_mps.min(0.0);
        } else if x < lo {
            self.x_m = lo.min(self.x_m.max(lo));
            self.v_mps = self.v_mps.max(0.0);
        } else {
            self.x_m = x;
        }
    }
}
