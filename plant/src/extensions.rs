//! Optional vehicle-file terms that `shiftbench diagnose` and `fit` add to a model when
//! measured data shows it needs them; every one defaults to "no effect", so a vehicle file
//! without them behaves as before.
//!
//! - `[road] grade_pct`: a road grade the car is driven on, added to any grade a case or a
//!   recording states (a recording without grade was driven on some road).
//! - `[road] section_grade_pct`, `section_start_m`, `section_end_m`: a stretch of the route
//!   (by distance driven since the start) with a further grade, reached and left over
//!   [`SECTION_RAMP_M`] (a hill on part of a measured route). An end before the start is an
//!   empty section.
//! - `[sensors] speed_scale`: what the TISS and TOSS sensors report over the true shaft
//!   speed (a tone wheel with other teeth than the TCM assumes reads off by their ratio).

use serde::Deserialize;

/// Length over which a road section's grade builds up and falls away, m.
pub const SECTION_RAMP_M: f64 = 20.0;

/// Vehicle file `[road]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RoadParams {
    /// Grade added to every step's grade, %, positive uphill.
    #[serde(default)]
    pub grade_pct: f64,
    /// Further grade on the section, %.
    #[serde(default)]
    pub section_grade_pct: f64,
    /// Where the section's grade starts building up, m from the start.
    #[serde(default)]
    pub section_start_m: f64,
    /// Where it has fallen away again, m from the start.
    #[serde(default)]
    pub section_end_m: f64,
}

impl RoadParams {
    /// The grade this adds at `distance_m` along the route, as rise over run. Exactly zero
    /// off the section and without one.
    pub fn grade_frac_at(&self, distance_m: f64) -> f64 {
        let base = self.grade_pct / 100.0;
        if self.section_grade_pct == 0.0 {
            return base;
        }
        let up = ((distance_m - self.section_start_m) / SECTION_RAMP_M).clamp(0.0, 1.0);
        let down = ((self.section_end_m - distance_m) / SECTION_RAMP_M).clamp(0.0, 1.0);
        base + self.section_grade_pct / 100.0 * up.min(down)
    }
}

/// Vehicle file `[sensors]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorParams {
    /// Reported over true TISS and TOSS.
    #[serde(default = "one")]
    pub speed_scale: f64,
}

impl Default for SensorParams {
    fn default() -> Self {
        SensorParams { speed_scale: 1.0 }
    }
}

fn one() -> f64 {
    1.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_section_ramps_in_and_out_and_an_inverted_one_is_empty() {
        let road = RoadParams {
            grade_pct: 1.0,
            section_grade_pct: 4.0,
            section_start_m: 100.0,
            section_end_m: 300.0,
        };
        assert_eq!(road.grade_frac_at(50.0), 0.01);
        assert!((road.grade_frac_at(110.0) - 0.03).abs() < 1e-12);
        assert!((road.grade_frac_at(200.0) - 0.05).abs() < 1e-12);
        assert!((road.grade_frac_at(290.0) - 0.03).abs() < 1e-12);
        assert_eq!(road.grade_frac_at(400.0), 0.01);
        let inverted = RoadParams {
            section_start_m: 300.0,
            section_end_m: 100.0,
            ..road
        };
        for d in [0.0, 100.0, 200.0, 300.0] {
            assert_eq!(inverted.grade_frac_at(d), 0.01);
        }
        assert_eq!(RoadParams::default().grade_frac_at(123.0), 0.0);
    }
}
