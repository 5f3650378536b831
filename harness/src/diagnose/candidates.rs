//! The candidate model extensions `shiftbench diagnose` chooses among, all in one list: each
//! names a cause, the vehicle-file numbers that express it (with bounds), how it is
//! estimated ([`Method`]), and the driving that would tell it apart from the causes it is
//! most easily confused with.

/// One candidate cause: one of [`builtin`], or a user's ([`super::user_candidates`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    /// Stable name (JSON `cause`).
    pub name: String,
    /// Vehicle-file keys with bounds, as `--param` takes them; `{route_m}` stands for the
    /// recording's route length, `{route_beyond_m}` for 100 m more. For a grid search, the
    /// keys searched (one at a time).
    pub params: Vec<String>,
    /// What it means, for the report.
    pub meaning: String,
    /// How it is estimated.
    pub method: Method,
    /// Indices into `params` of the numbers that say *where* on the route the cause acts.
    /// No other window can predict a place, so the cross-validation does not refit them:
    /// they keep the all-window fit's values, and the fold fits refit the rest from the
    /// file's values.
    pub place_params: Vec<usize>,
    /// Whether the cause acts only through the engine's own torque (its map or the ECM's
    /// torque signal): with the recorded engine speed played back (the default source),
    /// the engine's torque moves nothing and the candidate is not tried.
    pub engine_model: bool,
    /// Whether a lower bound of 0 is the term's absence (no drag at all), a value a fit may
    /// end on, rather than a limit of the search: a car without that loss is the answer, not
    /// a fit that wanted to go further.
    pub zero_is_absence: bool,
    /// Indices into `params` of the values whose effect on the signals goes as their
    /// reciprocal (a stiffness: the twist is the torque over it). Between two drives they
    /// are compared as reciprocals (a compliance), the scale on which the model is close to
    /// linear in them: a stiff spring the data bounds only from below has an interval that
    /// reaches past zero in stiffness and a narrow one in compliance.
    pub reciprocal_params: Vec<usize>,
}

/// A built-in candidate as written in [`BUILTIN`].
struct BuiltIn {
    name: &'static str,
    params: &'static [&'static str],
    meaning: &'static str,
    method: Method,
    place_params: &'static [usize],
    engine_model: bool,
    zero_is_absence: bool,
    reciprocal_params: &'static [usize],
}

/// Every built-in candidate, in report order.
pub fn builtin() -> Vec<Candidate> {
    BUILTIN
        .iter()
        .map(|b| Candidate {
            name: b.name.to_string(),
            params: b.params.iter().map(|p| p.to_string()).collect(),
            meaning: b.meaning.to_string(),
            method: b.method,
            place_params: b.place_params.to_vec(),
            engine_model: b.engine_model,
            zero_is_absence: b.zero_is_absence,
            reciprocal_params: b.reciprocal_params.to_vec(),
        })
        .collect()
}

/// The candidates of `all` that can act in a play-back of `rec` from `sources`: without the
/// ones that act through the engine's torque when the engine speed is played back, and
/// without the grade section when the recording carries the road's grade (the road is
/// measured: a test track logged flat is flat, not a hypothesis).
pub fn acting(all: &[Candidate], sources: &Sources, rec: &Recording) -> Vec<Candidate> {
    all.iter()
        .filter(|c| !(c.engine_model && sources.engine == EngineSource::Speed))
        .filter(|c| !(c.method == Method::GradeSection && rec.grade_frac.is_some()))
        .cloned()
        .collect()
}

use crate::measured::Recording;
use crate::replay::playback::{EngineSource, Sources};

/// How a candidate's parameters are estimated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Method {
    /// Levenberg-Marquardt over all the parameters, started at the values the parameter
    /// strings state (the file's, unless `@START`).
    LeastSquares,
    /// Levenberg-Marquardt started at the grade section [`super::grade_section::search`]
    /// finds (parameters: section grade, start, end).
    GradeSection,
    /// Levenberg-Marquardt started, for each parameter, at the file's value times the factor
    /// of the grid with the lowest error on all windows: a cost with steps where events move
    /// by whole TCM tasks (a valve lag that the TCM's closed loops mostly compensate) gives
    /// finite differences near the file's value nothing to follow, while its trend over a
    /// factor of two is clear.
    LeastSquaresFromGrid(&'static [f64]),
    /// Each parameter alone, as the file's value times each factor of the grid (a cause
    /// that makes the cost flat between instants, like a fill delay moving shifts by whole
    /// TCM tasks, has no gradient to follow); the parameter with the lowest held-out error
    /// stands for the candidate.
    Grid(&'static [f64]),
}

impl Method {
    /// Whether the method fits by least squares (and can be refitted jointly with others).
    pub fn least_squares(self) -> bool {
        matches!(self, Method::LeastSquares | Method::LeastSquaresFromGrid(_))
    }
}

const BUILTIN: &[BuiltIn] = &[
    BuiltIn {
        name: "grade",
        // A section of the route with a grade, starting as the whole route (a constant grade)
        // and free to shrink to the stretch where the data says the road climbs or falls.
        params: &[
            "road.section_grade_pct=-15:15",
            "road.section_start_m=-100:{route_m}",
            "road.section_end_m=0:{route_beyond_m}",
        ],
        meaning: "the road was not flat (constant or along part of the route)",
        method: Method::GradeSection,
        place_params: &[1, 2],
        engine_model: false,
        zero_is_absence: false,
        reciprocal_params: &[],
    },
    BuiltIn {
        name: "mass",
        params: &["body.mass_kg"],
        meaning: "the car is heavier or lighter than the model",
        method: Method::LeastSquares,
        place_params: &[],
        engine_model: false,
        zero_is_absence: false,
        reciprocal_params: &[],
    },
    BuiltIn {
        name: "rolling_resistance",
        params: &["body.f0_n=0:5000"],
        meaning: "rolling resistance differs",
        method: Method::LeastSquares,
        place_params: &[],
        engine_model: false,
        zero_is_absence: false,
        reciprocal_params: &[],
    },
    BuiltIn {
        name: "aero_drag",
        params: &["body.f2_n_per_mps2=0.05:5"],
        meaning: "aerodynamic drag differs",
        method: Method::LeastSquares,
        place_params: &[],
        engine_model: false,
        zero_is_absence: false,
        reciprocal_params: &[],
    },
    BuiltIn {
        name: "brake_level",
        params: &["brakes.torque_scale=0.3:3"],
        meaning: "the brakes deliver another torque than the calculated brake torque",
        method: Method::LeastSquares,
        place_params: &[],
        engine_model: false,
        zero_is_absence: false,
        reciprocal_params: &[],
    },
    BuiltIn {
        name: "tire_slip",
        params: &["tire.slip_stiffness_per_load=2:60"],
        meaning: "the tires slip more or less than the model's",
        method: Method::LeastSquares,
        place_params: &[],
        engine_model: false,
        zero_is_absence: false,
        reciprocal_params: &[],
    },
    BuiltIn {
        name: "driveline_compliance",
        params: &[
            "driveline.axle_stiffness_nm_per_rad=1000:60000",
            "driveline.axle_damping_nms_per_rad=0:2000",
        ],
        meaning: "the driveline is softer or stiffer (shuffle)",
        method: Method::LeastSquares,
        place_params: &[],
        engine_model: false,
        // The half shafts' own damping may be absent: the tires' relaxation and the
        // clutches damp the twist too.
        zero_is_absence: true,
        reciprocal_params: &[0],
    },
    BuiltIn {
        name: "converter_capacity",
        params: &["converter.capacity_scale=0.5:2"],
        meaning: "the torque converter transmits more or less torque at given speeds",
        method: Method::LeastSquares,
        place_params: &[],
        engine_model: false,
        zero_is_absence: false,
        reciprocal_params: &[],
    },
    BuiltIn {
        name: "hydraulic_lag",
        params: &["hydraulics.lag_scale=0.2:10"],
        meaning: "the hydraulics answer slower or faster than the model",
        method: Method::LeastSquaresFromGrid(&[0.5, 1.0, 2.0, 4.0]),
        place_params: &[],
        engine_model: false,
        zero_is_absence: false,
        reciprocal_params: &[],
    },
    BuiltIn {
        name: "speed_sensor_scale",
        params: &["sensors.speed_scale=0.7:1.4"],
        meaning: "TISS and TOSS read off by a constant factor (tone wheel teeth)",
        method: Method::LeastSquares,
        place_params: &[],
        engine_model: false,
        zero_is_absence: false,
        reciprocal_params: &[],
    },
    BuiltIn {
        name: "driveline_losses",
        params: &["gearbox.mesh_efficiency=0.8:1.0@0.97"],
        meaning: "the gear train loses torque in its meshes and bearings (the file has none)",
        method: Method::LeastSquares,
        place_params: &[],
        engine_model: false,
        zero_is_absence: false,
        reciprocal_params: &[],
    },
    BuiltIn {
        name: "open_clutch_drag",
        params: &["gearbox.spin_loss_nms_per_rad=0:0.05"],
        meaning: "the open wet clutches drag more or less than the file says (their spin loss \
                  grows with their slip: most of what slows a car coasting in neutral at speed, \
                  besides the road and the air)",
        method: Method::LeastSquares,
        place_params: &[],
        engine_model: false,
        zero_is_absence: true,
        reciprocal_params: &[],
    },
    BuiltIn {
        name: "converter_coast_capacity",
        params: &["converter.coast_capacity_scale=0.3:3"],
        meaning:
            "the converter transmits more or less torque in coast (turbine driving the engine)",
        method: Method::LeastSquares,
        place_params: &[],
        engine_model: false,
        zero_is_absence: false,
        reciprocal_params: &[],
    },
    BuiltIn {
        name: "rotating_inertia",
        params: &["driveline.inertia_scale=0.5:2.5"],
        meaning:
            "the wheels and the driveline behind the converter have more or less rotating inertia",
        method: Method::LeastSquares,
        place_params: &[],
        engine_model: false,
        zero_is_absence: false,
        reciprocal_params: &[],
    },
    BuiltIn {
        name: "rolling_radius",
        params: &["tire.rolling_radius_m=0.15:0.6"],
        meaning: "the tires' dynamic rolling radius differs (size, pressure, wear)",
        method: Method::LeastSquares,
        place_params: &[],
        engine_model: false,
        zero_is_absence: false,
        reciprocal_params: &[],
    },
    BuiltIn {
        name: "engine_drag",
        params: &["engine.drag_scale=0.2:3"],
        meaning: "the engine's motoring torque (closed-throttle drag) differs",
        method: Method::LeastSquares,
        place_params: &[],
        engine_model: true,
        zero_is_absence: false,
        reciprocal_params: &[],
    },
    BuiltIn {
        name: "ecm_torque_bias",
        params: &["engine.torque_scale=0.5:1.5"],
        meaning:
            "the engine delivers more or less torque than its map or the ECM's torque signal says",
        method: Method::LeastSquares,
        place_params: &[],
        engine_model: true,
        zero_is_absence: false,
        reciprocal_params: &[],
    },
    BuiltIn {
        name: "fill_delay",
        params: &[
            "elements.ud.fill_time_s",
            "elements.od.fill_time_s",
            "elements.b26.fill_time_s",
            "elements.c35r.fill_time_s",
            "elements.lr.fill_time_s",
        ],
        meaning: "one element fills late (its shifts start late)",
        method: Method::Grid(&FILL_GRID),
        place_params: &[],
        engine_model: false,
        zero_is_absence: false,
        reciprocal_params: &[],
    },
];

/// Fill-time multipliers the `fill_delay` candidate searches.
const FILL_GRID: [f64; 10] = [0.6, 0.8, 1.0, 1.25, 1.5, 1.75, 2.0, 2.5, 3.0, 4.0];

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
    } else if pair("open_clutch_drag", "rolling_resistance")
        || pair("open_clutch_drag", "aero_drag")
    {
        "coast down in neutral and in a gear from the same speed: the open clutches' slips differ, the road load does not"
    } else if pair("aero_drag", "rolling_resistance") || pair("aero_drag", "grade") {
        "add steady driving above 100 km/h: drag grows with the square of speed"
    } else {
        "add driving where only one of them acts (see the residual signatures in the README)"
    }
}

/// The model's physical terms that act in an operating region of the residual signature
/// (`dimension` and `bin` as [`super::residual::Region`] names them): where an engineer looks
/// when the error lives there, whether or not a candidate covers the term.
pub fn region_terms(dimension: &str, bin: &str) -> Vec<&'static str> {
    match (dimension, bin) {
        ("pedal", "closed") => vec![
            "engine drag (motoring torque)",
            "converter coast capacity",
            "converter clutch state",
            "driveline losses",
            "open-clutch drag (spin loss)",
            "rolling resistance",
            "aerodynamic drag",
            "grade",
        ],
        ("pedal", _) => vec![
            "engine torque (ECM torque bias)",
            "converter capacity (K-factor)",
            "driveline losses",
            "mass",
            "tire slip",
        ],
        ("braking", "on") => vec!["brake level", "mass", "grade"],
        ("braking", _) => vec!["rolling resistance", "aerodynamic drag", "grade", "mass"],
        ("converter", "open_low_sr") => vec![
            "converter capacity at stall (K-factor)",
            "converter torque ratio",
            "engine torque",
        ],
        ("converter", "open_high_sr") => vec![
            "converter capacity near coupling",
            "converter clutch state (lock-up schedule)",
        ],
        ("converter", "locked") => vec![
            "converter clutch state (lock-up schedule)",
            "driveline losses",
            "engine torque",
        ],
        ("converter", _) => vec![
            "converter coast capacity",
            "engine drag (motoring torque)",
            "converter clutch state",
        ],
        ("gear", _) => vec![
            "the gear's ratio",
            "driveline losses in that gear",
            "shift calibration (fill, pressure)",
        ],
        ("phase", "upshift") | ("phase", "downshift") => vec![
            "shift calibration (fill, pressure, torque-phase overlap)",
            "rotating inertia of the turbine and gear-train members",
            "engine torque during the shift (ECM torque reduction)",
        ],
        ("phase", _) => vec!["rolling resistance", "driveline losses", "mass"],
        ("speed_band", "0-20") => vec![
            "converter at stall (creep, launch)",
            "tire slip",
            "brake level",
        ],
        ("speed_band", "80-120") | ("speed_band", "120+") => {
            vec![
                "aerodynamic drag",
                "rolling resistance",
                "driveline losses",
                "open-clutch drag (spin loss)",
            ]
        }
        _ => vec!["rolling resistance", "driveline losses", "mass"],
    }
}
