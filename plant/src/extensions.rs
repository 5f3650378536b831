//! Optional vehicle-file terms that `shiftbench diagnose` and `fit` add to a model when
//! measured data shows it needs them; every one defaults to "no effect", so a vehicle file
//! without them behaves as before.
//!
//! - `[road] grade_pct`: a road grade the car is driven on, added to any grade a case or a
//!   recording states (a recording without grade was driven on some road).
//! - `[sensors] speed_scale`: what the TISS and TOSS sensors report over the true shaft
//!   speed (a tone wheel with other teeth than the TCM assumes reads off by their ratio).

use serde::Deserialize;

/// Vehicle file `[road]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RoadParams {
    /// Grade added to every step's grade, %, positive uphill.
    #[serde(default)]
    pub grade_pct: f64,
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
