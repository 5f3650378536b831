//! The candidate model extensions `shiftbench diagnose` chooses among (besides `fill_delay`,
//! searched on a grid per element in `super`): each names a cause,
//! the vehicle-file numbers that express it (with bounds), and the driving that would tell it
//! apart from the causes it is most easily confused with.

/// One candidate cause.
#[derive(Debug, Clone, Copy)]
pub struct Candidate {
    /// Stable name (JSON `cause`).
    pub name: &'static str,
    /// Vehicle-file keys with bounds, as `--param` takes them; `{route_m}` stands for the
    /// recording's route length, `{route_beyond_m}` for 100 m more.
    pub params: &'static [&'static str],
    /// What it means, for the report.
    pub meaning: &'static str,
    /// Where its fit starts.
    pub start: Start,
    /// Indices into `params` of the numbers that say *where* on the route the cause acts.
    /// No other window can predict a place, so the cross-validation does not refit them:
    /// they keep the all-window fit's values, and the fold fits refit the rest from the
    /// file's values.
    pub place_params: &'static [usize],
}

/// Where a candidate's fit starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Start {
    /// At the values the parameter strings state (the file's, unless `@START`).
    Stated,
    /// At the grade section [`super::grade_section::search`] finds (parameters: section
    /// grade, start, end).
    GradeSectionSearch,
}

/// Every candidate, in report order.
pub const CANDIDATES: &[Candidate] = &[
    Candidate {
        name: "grade",
        // A section of the route with a grade, starting as the whole route (a constant grade)
        // and free to shrink to the stretch where the data says the road climbs or falls.
        params: &[
            "road.section_grade_pct=-15:15",
            "road.section_start_m=-100:{route_m}",
            "road.section_end_m=0:{route_beyond_m}",
        ],
        meaning: "the road was not flat (constant or along part of the route)",
        start: Start::GradeSectionSearch,
        place_params: &[1, 2],
    },
    Candidate {
        name: "mass",
        params: &["body.mass_kg"],
        meaning: "the car is heavier or lighter than the model",
        start: Start::Stated,
        place_params: &[],
    },
    Candidate {
        name: "rolling_resistance",
        params: &["body.f0_n=0:5000"],
        meaning: "rolling resistance differs",
        start: Start::Stated,
        place_params: &[],
    },
    Candidate {
        name: "aero_drag",
        params: &["body.f2_n_per_mps2=0.05:5"],
        meaning: "aerodynamic drag differs",
        start: Start::Stated,
        place_params: &[],
    },
    Candidate {
        name: "brake_level",
        params: &["brakes.torque_scale=0.3:3"],
        meaning: "the brakes deliver another torque than the calculated brake torque",
        start: Start::Stated,
        place_params: &[],
    },
    Candidate {
        name: "tire_slip",
        params: &["tire.slip_stiffness_per_load=2:60"],
        meaning: "the tires slip more or less than the model's",
        start: Start::Stated,
        place_params: &[],
    },
    Candidate {
        name: "driveline_compliance",
        params: &[
            "driveline.axle_stiffness_nm_per_rad=1000:60000",
            "driveline.axle_damping_nms_per_rad=5:2000",
        ],
        meaning: "the driveline is softer or stiffer (shuffle)",
        start: Start::Stated,
        place_params: &[],
    },
    Candidate {
        name: "converter_capacity",
        params: &["converter.capacity_scale=0.5:2"],
        meaning: "the torque converter transmits more or less torque at given speeds",
        start: Start::Stated,
        place_params: &[],
    },
    Candidate {
        name: "hydraulic_lag",
        params: &["hydraulics.lag_scale=0.2:10"],
        meaning: "the hydraulics answer slower or faster than the model",
        start: Start::Stated,
        place_params: &[],
    },
    Candidate {
        name: "speed_sensor_scale",
        params: &["sensors.speed_scale=0.7:1.4"],
        meaning: "TISS and TOSS read off by a constant factor (tone wheel teeth)",
        start: Start::Stated,
        place_params: &[],
    },
];

/// Driving that separates two causes that this recording cannot tell apart.
pub fn separating_drive(a: &str, b: &str) -> &'static str {
    let pair = |x: &str, y: &str| (a == x && b == y) || (a == y && b == x);
    if pair("grade", "rolling_resistance") {
        "drive the same road both ways (out and back): a grade changes sign, rolling resistance does not"
    } else if pair("mass", "grade") || pair("mass", "rolling_resistance") {
        "add hard accelerations and steady cruising: mass acts only while the speed changes"
    } else if pair("mass", "brake_level") {
        "add power-off coasting without brakes: mass slows coasting too, brake level does not"
    } else if a == "fill_delay" || b == "fill_delay" {
        "add shifts of that element cold and warm: a fill delay moves every shift using it"
    } else if pair("aero_drag", "rolling_resistance") || pair("aero_drag", "grade") {
        "add steady driving above 100 km/h: drag grows with the square of speed"
    } else {
        "add driving where only one of them acts (see the residual signatures in the README)"
    }
}
