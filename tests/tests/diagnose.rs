//! `diagnose` on recordings with an effect hidden in the measured car: it must name the
//! cause (or the honest ambiguity), recover its parameter within a stated tolerance and show a
//! gain on held-out windows, and say "no significant deficiency" on a clean recording. It
//! gets only the vehicle file and the data; the hidden effects are not in the form the
//! candidates fit (a hill with smooth transitions against a section with linear ramps; a sensor wheel
//! with other teeth measured by edge timing against a scale).

use harness::diagnose::diagnose;
use harness::diagnose::report::DiagnoseReport;
use harness::measured::csv_reader::parse_csv;
use harness::replay::playback::Sources;
use shiftbench_tests::cases_dir;
use shiftbench_tests::recording_gen::{recording_csv, Hidden};

fn diagnosed(hidden: Hidden, seed: u64) -> DiagnoseReport {
    let path = cases_dir().join("vehicles/seed-6at.toml");
    let model = harness::vehicle_file::load_vehicle(&path).unwrap();
    let csv = recording_csv(&model, hidden, 120.0, seed);
    let rec = parse_csv("synthetic.csv", &csv).unwrap();
    let base: toml::Table = std::fs::read_to_string(&path).unwrap().parse().unwrap();
    diagnose(&rec, "seed-6at.toml", base, Sources::default()).unwrap()
}

/// The best candidate's first parameter.
fn value(r: &DiagnoseReport) -> f64 {
    r.candidates[0].parameters[0].value
}

/// The held-out RMSE of a signal falls to at most `share` of the nominal model's.
fn assert_gain(r: &DiagnoseReport, signal: &str, share: f64) {
    let g = r.gain.iter().find(|g| g.signal == signal).unwrap();
    assert!(
        g.after_rmse <= share * g.before_rmse,
        "{signal}: {} -> {}",
        g.before_rmse,
        g.after_rmse
    );
}

#[test]
fn a_clean_recording_has_no_significant_deficiency() {
    let r = diagnosed(Hidden::Clean, 21);
    assert_eq!(r.verdict, "no_deficiency", "{}", r.render());
    assert!(r.cause.is_none() && r.extension.is_none());
}

#[test]
fn a_heavier_car_is_named_mass_within_3_percent() {
    let r = diagnosed(Hidden::Mass { factor: 1.12 }, 22);
    assert_eq!(r.cause.as_deref(), Some("mass"), "{}", r.render());
    let truth = 2786.0 * 1.12;
    assert!((value(&r) - truth).abs() / truth < 0.03, "{}", value(&r));
    assert_gain(&r, "vehicle_speed_kph", 0.3);
    let ext = r.extension.as_deref().unwrap();
    assert!(ext.starts_with("[body]\nmass_kg = "), "{ext}");
}

#[test]
fn weaker_brakes_are_named_brake_level_within_5_percent() {
    let r = diagnosed(Hidden::BrakeLevel { factor: 0.85 }, 23);
    assert_eq!(r.cause.as_deref(), Some("brake_level"), "{}", r.render());
    assert!((value(&r) - 0.85).abs() < 0.0425, "{}", value(&r));
    assert_gain(&r, "vehicle_speed_kph", 0.3);
}

#[test]
fn a_wrong_tooth_count_is_named_speed_sensor_scale_within_1_percent() {
    let r = diagnosed(Hidden::ToothCount { true_teeth: 36 }, 24);
    assert_eq!(
        r.cause.as_deref(),
        Some("speed_sensor_scale"),
        "{}",
        r.render()
    );
    assert!((value(&r) - 0.9).abs() < 0.009, "{}", value(&r));
    assert_gain(&r, "tiss_rpm", 0.3);
    assert_gain(&r, "toss_rpm", 0.3);
}

#[test]
fn more_drag_is_named_aero_drag_within_25_percent() {
    let r = diagnosed(Hidden::AeroDrag { factor: 1.4 }, 25);
    assert_eq!(r.cause.as_deref(), Some("aero_drag"), "{}", r.render());
    let truth = 0.64 * 1.4;
    assert!((value(&r) - truth).abs() / truth < 0.25, "{}", value(&r));
    assert_gain(&r, "vehicle_speed_kph", 0.8);
}

#[test]
fn a_soft_driveline_is_named_driveline_compliance() {
    let r = diagnosed(
        Hidden::Shuffle {
            stiffness_factor: 0.3,
            damping_factor: 0.2,
        },
        26,
    );
    assert_eq!(
        r.cause.as_deref(),
        Some("driveline_compliance"),
        "{}",
        r.render()
    );
    let truth = 12000.0 * 0.3;
    assert!((value(&r) - truth).abs() / truth < 0.3, "{}", value(&r));
    assert_gain(&r, "tiss_rpm", 0.6);
}

#[test]
fn a_hill_on_part_of_the_route_is_named_grade_with_where_it_is() {
    // 4 % from 300 to 900 m, reached and left by half-cosine transitions over 60 m; the
    // candidate fits one section with 20 m linear ramps, so the equivalent section (same
    // climb) is 320 to 880 m.
    let r = diagnosed(
        Hidden::GradeOnRoute {
            from_m: 300.0,
            to_m: 900.0,
            grade_frac: 0.04,
        },
        27,
    );
    assert_eq!(r.cause.as_deref(), Some("grade"), "{}", r.render());
    let p = &r.candidates[0].parameters;
    assert_eq!(p[0].name, "road.section_grade_pct");
    assert!((p[0].value - 4.0).abs() < 0.3, "{}", p[0].value);
    assert!((p[1].value - 320.0).abs() < 40.0, "start {}", p[1].value);
    assert!((p[2].value - 880.0).abs() < 40.0, "end {}", p[2].value);
    assert!(p.iter().all(|p| p.identified), "{}", r.render());
    assert_gain(&r, "vehicle_speed_kph", 0.2);
    let ext = r.extension.as_deref().unwrap();
    assert!(ext.starts_with("[road]\nsection_grade_pct = "), "{ext}");
}

#[test]
fn a_descent_is_named_grade_with_where_it_is() {
    // -5 % from 500 to 1100 m: on this route the car brakes on it, where the nominal model
    // (no descent) stops far too soon; equivalent section 520 to 1080 m.
    let r = diagnosed(
        Hidden::GradeOnRoute {
            from_m: 500.0,
            to_m: 1100.0,
            grade_frac: -0.05,
        },
        9,
    );
    assert_eq!(r.cause.as_deref(), Some("grade"), "{}", r.render());
    let p = &r.candidates[0].parameters;
    assert!((p[0].value + 5.0).abs() < 0.3, "{}", p[0].value);
    assert!((p[1].value - 520.0).abs() < 40.0, "start {}", p[1].value);
    assert!((p[2].value - 1080.0).abs() < 40.0, "end {}", p[2].value);
    assert_gain(&r, "vehicle_speed_kph", 0.2);
}

#[test]
fn a_grade_along_the_whole_one_way_route_is_ambiguous_with_rolling_resistance() {
    let r = diagnosed(
        Hidden::GradeOnRoute {
            from_m: -100.0,
            to_m: 1e6,
            grade_frac: 0.03,
        },
        32,
    );
    // One-way driving cannot separate a constant grade from rolling resistance: the honest
    // answer, with the driving that would.
    assert_eq!(r.verdict, "ambiguous", "{}", r.render());
    assert!(r.ambiguous_between.iter().any(|c| c == "grade"));
    assert!(r
        .ambiguous_between
        .iter()
        .any(|c| c == "rolling_resistance"));
    assert!(r
        .separating_drive
        .as_deref()
        .unwrap()
        .contains("out and back"));
    // The grade is determined; where a section along the whole route starts and ends is
    // not (the data never crosses its ends).
    let grade = r.candidates.iter().find(|c| c.name == "grade").unwrap();
    assert!((grade.parameters[0].value - 3.0).abs() < 0.3);
    assert!(grade.parameters[0].identified);
    assert!(!grade.parameters[1].identified && !grade.parameters[2].identified);
    assert_gain(&r, "vehicle_speed_kph", 0.8);
}

#[test]
fn a_late_apply_of_one_element_is_named_fill_delay_of_that_element() {
    // The 2-6 brake applies 60 ms late at 80 °C and 1.5 ms more per degree colder (the route
    // warms from 45 to 85 °C); the candidate fits a constant fill time per element.
    let r = diagnosed(
        Hidden::LateValve {
            element: "b26",
            delay_s: 0.060,
            per_c_s: 0.0015,
        },
        28,
    );
    assert_eq!(r.cause.as_deref(), Some("fill_delay"), "{}", r.render());
    let p = &r.candidates[0].parameters[0];
    assert_eq!(p.name, "elements.b26.fill_time_s");
    // The vehicle file's 0.12 s at least doubles: the late apply is a longer fill.
    assert!(p.value >= 0.24, "{}", p.value);
    assert_gain(&r, "tiss_rpm", 0.6);
}

#[test]
fn a_converter_of_another_design_is_named_converter_capacity() {
    // K is 12 % higher at stall and 4.8 % higher near coupling: capacity (1/K^2) is 0.80 to
    // 0.91 of the model's; the candidate fits one scale.
    let r = diagnosed(
        Hidden::ConverterK {
            low_sr_factor: 1.12,
        },
        29,
    );
    assert_eq!(
        r.cause.as_deref(),
        Some("converter_capacity"),
        "{}",
        r.render()
    );
    assert!((0.78..=0.93).contains(&value(&r)), "{}", value(&r));
    assert_gain(&r, "tiss_rpm", 0.6);
}

#[test]
fn slower_valves_are_named_hydraulic_lag() {
    // Valve time constants 2.7x the model's at the route's coldest (45 °C) and 2x at 85 °C;
    // the candidate fits one scale, which lands above that range (3.12 measured, 3.25 once
    // the reference TCM's schedule read a filtered TOSS and shifted 0.12 s later): the
    // band is what this candidate can claim of a temperature-dependent lag.
    let r = diagnosed(
        Hidden::SlowValves {
            cold_factor: 4.0,
            warm_factor: 2.0,
        },
        30,
    );
    assert_eq!(r.cause.as_deref(), Some("hydraulic_lag"), "{}", r.render());
    assert!((1.6..=3.4).contains(&value(&r)), "{}", value(&r));
    assert_gain(&r, "tiss_rpm", 0.9);
}

#[test]
fn slippier_tires_are_named_tire_slip_within_10_percent() {
    let r = diagnosed(Hidden::TireSlip { factor: 0.3 }, 31);
    assert_eq!(r.cause.as_deref(), Some("tire_slip"), "{}", r.render());
    let truth = 15.0 * 0.3;
    assert!((value(&r) - truth).abs() / truth < 0.1, "{}", value(&r));
    assert_gain(&r, "tiss_rpm", 0.5);
}

#[test]
fn two_effects_at_once_are_both_named_in_the_chain() {
    let r = diagnosed(
        Hidden::MassAndBrakes {
            mass_factor: 1.15,
            brake_factor: 0.8,
        },
        31,
    );
    assert_eq!(r.verdict, "cause", "{}", r.render());
    let names: Vec<&str> = r.causes.iter().map(String::as_str).collect();
    assert!(
        names.contains(&"mass") && names.contains(&"brake_level"),
        "{names:?}\n{}",
        r.render()
    );
    // The last step refits every key of the chain together (a brake level that made up for
    // the mass is set right when the mass joins).
    let last = r.chain.last().unwrap();
    let value = |key: &str| {
        last.parameters
            .iter()
            .find(|p| p.name == key)
            .unwrap()
            .value
    };
    let mass = value("body.mass_kg");
    assert!((mass / 2786.0 / 1.15 - 1.0).abs() < 0.03, "mass {mass}");
    let brakes = value("brakes.torque_scale");
    assert!((brakes / 0.8 - 1.0).abs() < 0.05, "brakes {brakes}");
    let ext = r.extension.as_deref().unwrap();
    assert!(
        ext.contains("mass_kg") && ext.contains("torque_scale"),
        "{ext}"
    );
    // Each step adds held-out gain.
    assert!(r.chain[1].gain > r.chain[0].gain + 0.05, "{}", r.render());
    assert!(r.chain[1].gain > 0.9, "{}", r.render());
}

#[test]
fn a_clean_recording_passes_the_noise_test_and_says_so() {
    let r = diagnosed(Hidden::Clean, 21);
    assert!(r.residual_nominal.consistent_with_noise);
    for n in &r.residual_nominal.noise {
        assert!(n.z <= 2.0 && n.window_bias <= 1.0 && n.sigma > 0.0, "{n:?}");
    }
    let json: serde_json::Value = serde_json::from_str(&r.to_json()).unwrap();
    assert_eq!(json["verdict"], "no_deficiency");
    assert_eq!(json["residual"]["consistent_with_noise"], true);
}

#[test]
fn a_lossy_gear_train_is_named_driveline_losses() {
    let r = diagnosed(Hidden::MeshLoss { efficiency: 0.95 }, 32);
    assert_eq!(
        r.cause.as_deref(),
        Some("driveline_losses"),
        "{}",
        r.render()
    );
    let eta = r.chain[0].parameters[0].value;
    assert!((eta - 0.95).abs() < 0.01, "{eta}");
    assert_gain(&r, "vehicle_speed_kph", 0.5);
}
