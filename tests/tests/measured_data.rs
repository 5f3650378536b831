//! Replay of synthetic recordings: a clean recording fits; each effect hidden in the measured
//! car (and not in the model) shows up in the signals and regimes its physics predicts.

use harness::measured::csv_reader::parse_csv;
use harness::replay::report::ReplayReport;
use harness::replay::{replay, ReplayOptions};
use shiftbench_tests::cases_dir;
use shiftbench_tests::recording_gen::{recording_csv, Hidden};

fn model() -> plant::VehicleParams {
    harness::vehicle_file::load_vehicle(&cases_dir().join("vehicles/seed-6at.toml")).unwrap()
}

fn replayed(hidden: Hidden) -> ReplayReport {
    let csv = recording_csv(&model(), hidden, 120.0, 7);
    let rec = parse_csv("synthetic.csv", &csv).expect("the generator writes the schema");
    replay(&rec, &model(), &ReplayOptions::default()).report
}

fn fit(r: &ReplayReport, signal: &str) -> f64 {
    r.signals
        .iter()
        .find(|s| s.name == signal)
        .and_then(|s| s.overall)
        .map(|o| o.fit_pct)
        .unwrap()
}

fn regime_rmse(r: &ReplayReport, signal: &str, regime: &str) -> f64 {
    r.signals.iter().find(|s| s.name == signal).unwrap().regimes[regime].rmse
}

#[test]
fn a_clean_recording_fits() {
    let r = replayed(Hidden::Clean);
    assert!(r.error.is_none());
    assert!((r.duration_s - 119.9).abs() < 0.1);
    for s in ["tiss_rpm", "toss_rpm", "vehicle_speed_kph"] {
        assert!(fit(&r, s) > 97.0, "{s}: fit {:.1} %", fit(&r, s));
    }
}

#[test]
fn a_heavier_car_shows_where_the_car_decelerates() {
    let (clean, heavy) = (
        replayed(Hidden::Clean),
        replayed(Hidden::Mass { factor: 1.15 }),
    );
    assert!(fit(&heavy, "vehicle_speed_kph") < fit(&clean, "vehicle_speed_kph") - 3.0);
    // Mass acts through acceleration: braking is off, steady driving much less.
    let braking = regime_rmse(&heavy, "vehicle_speed_kph", "braking");
    assert!(braking > 5.0 * regime_rmse(&clean, "vehicle_speed_kph", "braking"));
}

#[test]
fn stronger_brakes_than_recorded_show_while_braking() {
    let (clean, strong) = (
        replayed(Hidden::Clean),
        replayed(Hidden::BrakeLevel { factor: 1.2 }),
    );
    let b = regime_rmse(&strong, "vehicle_speed_kph", "braking");
    assert!(
        b > 10.0 * regime_rmse(&clean, "vehicle_speed_kph", "braking"),
        "{b}"
    );
}

#[test]
fn a_wrong_tooth_count_scales_the_shaft_speeds_but_not_the_vehicle_speed() {
    let (clean, teeth) = (
        replayed(Hidden::Clean),
        replayed(Hidden::ToothCount { true_teeth: 36 }),
    );
    for s in ["tiss_rpm", "toss_rpm"] {
        assert!(fit(&teeth, s) < fit(&clean, s) - 10.0, "{s}");
        // In every locked gear, not only in transients.
        assert!(
            regime_rmse(&teeth, s, "steady_gear") > 20.0 * regime_rmse(&clean, s, "steady_gear")
        );
    }
    // The vehicle speed barely moves: the car's TCM reads the wheel off too and controls its
    // shifts a little differently, but the speed itself is measured at the wheels.
    let (t, c) = (
        fit(&teeth, "vehicle_speed_kph"),
        fit(&clean, "vehicle_speed_kph"),
    );
    assert!((t - c).abs() < 1.5, "{t} against {c}");
}

#[test]
fn an_uphill_stretch_slows_the_car_the_model_does_not_know_about() {
    let r = replayed(Hidden::GradeOnRoute {
        from_m: 300.0,
        to_m: 900.0,
        grade_frac: 0.04,
    });
    assert!(fit(&r, "vehicle_speed_kph") < 90.0);
}

fn fitted(hidden: Hidden, params: &[&str]) -> harness::fit::report::FitReport {
    let csv = recording_csv(&model(), hidden, 120.0, 11);
    let rec = parse_csv("synthetic.csv", &csv).unwrap();
    let path = cases_dir().join("vehicles/seed-6at.toml");
    let base: toml::Table = std::fs::read_to_string(&path).unwrap().parse().unwrap();
    let specs = params
        .iter()
        .map(|p| harness::estimation::parameters::ParamSpec::parse(p, &base).unwrap())
        .collect();
    harness::fit::fit(
        &rec,
        "seed-6at.toml",
        base,
        specs,
        harness::replay::playback::Sources::default(),
    )
    .unwrap()
}

#[test]
fn fitting_the_mass_recovers_the_hidden_mass_and_helps_on_held_out_windows() {
    let r = fitted(Hidden::Mass { factor: 1.15 }, &["body.mass_kg"]);
    let truth = 2786.0 * 1.15;
    let m = &r.parameters[0];
    assert!(
        (m.fitted - truth).abs() / truth < 0.03,
        "{} vs {truth}",
        m.fitted
    );
    assert!(m.ci95[0] < m.fitted && m.fitted < m.ci95[1]);
    assert!(r.iterations.len() >= 2 && r.iterations.windows(2).all(|w| w[1].cost < w[0].cost));
    let (before, after) = (r.held_out.before, r.held_out.after);
    assert!(
        after.vehicle_speed_kph < before.vehicle_speed_kph / 5.0,
        "{before:?} -> {after:?}"
    );
    assert!(r.held_out_windows >= 3);
}

#[test]
fn fitting_brake_level_and_mass_together_separates_them_on_this_route() {
    let r = fitted(
        Hidden::BrakeLevel { factor: 1.2 },
        &["brakes.torque_scale", "body.mass_kg"],
    );
    let (scale, mass) = (&r.parameters[0], &r.parameters[1]);
    assert!(
        (scale.fitted - 1.2).abs() < 0.036,
        "brake scale {}",
        scale.fitted
    );
    assert!(
        (mass.fitted - 2786.0).abs() / 2786.0 < 0.03,
        "mass {}",
        mass.fitted
    );
    assert!(r.collinearity_index < 20.0);
    assert!(r.correlations[0][1].abs() < 0.95);
}

#[test]
fn on_clean_data_a_fit_leaves_the_model_where_it_was() {
    let r = fitted(Hidden::Clean, &["body.mass_kg"]);
    let m = &r.parameters[0];
    assert!((m.fitted - 2786.0).abs() / 2786.0 < 0.02, "{}", m.fitted);
}

#[test]
fn with_the_engine_as_a_torque_source_engine_speed_is_compared_too() {
    let csv = recording_csv(&model(), Hidden::Clean, 120.0, 7);
    let rec = parse_csv("synthetic.csv", &csv).unwrap();
    let opts = ReplayOptions {
        sources: harness::replay::playback::Sources {
            engine: harness::replay::playback::EngineSource::Torque,
            ..Default::default()
        },
        ..ReplayOptions::default()
    };
    let r = replay(&rec, &model(), &opts).report;
    assert_eq!(r.engine_source, "torque");
    // The engine speed now comes out of the model, driven by the recorded ECM torque.
    assert!(fit(&r, "engine_rpm") > 97.0, "{}", fit(&r, "engine_rpm"));
    assert!(fit(&r, "tiss_rpm") > 97.0);
    // A wrong engine inertia shows in engine speed, which a speed source would hide.
    let mut heavy = model();
    heavy.engine.inertia_kgm2 *= 4.0;
    let wrong = replay(&rec, &heavy, &opts).report;
    assert!(fit(&wrong, "engine_rpm") < fit(&r, "engine_rpm") - 0.5);
}

/// The clean recording with the converter clutch never applied: wherever it locked, the
/// recorded engine runs 150 rpm above the turbine (as a car without lock-up would). Returns
/// the recording and where it had locked.
fn without_lock_up() -> (harness::measured::Recording, Vec<bool>) {
    use harness::replay::converter_state::recorded_lock;
    let csv = recording_csv(&model(), Hidden::Clean, 120.0, 7);
    let mut rec = parse_csv("synthetic.csv", &csv).unwrap();
    let locked = recorded_lock(&rec);
    assert!(
        locked.iter().any(|&l| l),
        "the clean route locks up somewhere"
    );
    for (e, l) in rec.engine_rad_s.iter_mut().zip(&locked) {
        if *l {
            *e += plant::units::rpm_to_rad_s(150.0);
        }
    }
    assert!(!recorded_lock(&rec).iter().any(|&l| l));
    (rec, locked)
}

#[test]
fn play_back_follows_the_recorded_converter_clutch_not_the_schedule() {
    use harness::measured::resample::resample;
    use harness::replay::converter_state::lock_mask;
    use harness::replay::playback::{play_back, ConverterSource, Sources};
    let (rec, _) = without_lock_up();
    let rec = resample(&rec, 0.001);
    let was_locked = harness::replay::converter_state::recorded_lock(&resample(
        &parse_csv("c.csv", &recording_csv(&model(), Hidden::Clean, 120.0, 7)).unwrap(),
        0.001,
    ));
    // Seconds the model's converter is locked where the original recording locked up.
    let model_locked_s = |converter| {
        let sources = Sources {
            converter,
            ..Sources::default()
        };
        let run = play_back(&rec, &model(), 0.001, &sources);
        let n = run.engine_rad_s.len();
        let m = lock_mask(&rec.time_s[..n], &run.engine_rad_s, &run.tiss_rad_s);
        m.iter()
            .zip(&was_locked)
            .filter(|(m, w)| **m && **w)
            .count() as f64
            * 0.001
    };
    let (followed, scheduled) = (
        model_locked_s(ConverterSource::Recorded),
        model_locked_s(ConverterSource::Schedule),
    );
    assert!(scheduled > 40.0, "the schedule locks up: {scheduled} s");
    assert!(
        followed < 0.5,
        "following the recording it does not: {followed} s"
    );
    let report = replay(&rec, &model(), &ReplayOptions::default()).report;
    assert_eq!(report.converter_source, "recorded");
}
