//! Diagnosis on recordings the bench's plant did not make: the second car of
//! `tests/other_car.rs` (quasi-static driveline with mesh losses, its own converter without
//! lock-up, its own engine, shift schedule and measurement), against the vehicle file a user
//! would write from its data sheet (`cases/vehicles/other-car.toml`). The model's
//! structure does not match this car, so the honest answer on its clean drive is not "no
//! deficiency": the verdict must say the model misses it and where (in its shifts).

use std::sync::OnceLock;

use harness::diagnose::change::Baseline;
use harness::diagnose::report::DiagnoseReport;
use harness::diagnose::{diagnose, diagnose_change};
use harness::measured::csv_reader::parse_csv;
use harness::measured::Recording;
use harness::replay::playback::Sources;
use shiftbench_tests::other_car::{
    recording_csv, recording_csv_on_flat_track, Effect, Nominal, Route,
};

fn vehicle_path() -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../cases/vehicles/other-car.toml")
}

fn base() -> toml::Table {
    std::fs::read_to_string(vehicle_path())
        .unwrap()
        .parse()
        .unwrap()
}

fn recording(effect: Effect, seed: u64) -> Recording {
    parse_csv("other-car.csv", &recording_csv(effect, 120.0, seed)).unwrap()
}

fn diagnosed(effect: Effect, seed: u64) -> DiagnoseReport {
    diagnose(
        &recording(effect, seed),
        "other-car.toml",
        base(),
        Sources::default(),
    )
    .unwrap()
}

#[test]
fn the_vehicle_file_of_the_other_car_is_valid() {
    harness::vehicle_file::load_vehicle(&vehicle_path()).unwrap();
}

#[test]
fn its_clean_drive_is_a_deficiency_the_candidates_do_not_explain_and_it_is_located() {
    let r = diagnosed(Effect::Clean, 41);
    assert_eq!(r.verdict, "unexplained", "{}", r.render());
    assert!(!r.residual.consistent_with_noise);
    let speed = r
        .residual
        .noise
        .iter()
        .find(|n| n.signal == "vehicle_speed_kph")
        .unwrap();
    assert!(speed.z > 5.0, "{speed:?}");
    // Where: the car shifts without a torque phase or an inertia phase that costs it speed
    // (its ratio moves in 0.45 s with nothing in the way), the model's clutches hand over
    // with both: its vehicle speed falls behind in the upshifts and stays behind after them.
    // The error is made in the upshifts, a tenth of the samples.
    let upshifts = r
        .residual
        .signature
        .iter()
        .find(|g| g.signal == "vehicle_speed_kph" && g.dimension == "phase" && g.bin == "upshift")
        .unwrap_or_else(|| panic!("no upshift region\n{}", r.render()));
    assert!(
        upshifts.mean_error < 0.0 && upshifts.sign.starts_with("model slower"),
        "{upshifts:?}"
    );
    assert!(
        upshifts
            .terms
            .iter()
            .any(|t| t.starts_with("shift calibration")),
        "{upshifts:?}"
    );
    assert!(
        upshifts.growth_share > 3.0 * upshifts.sample_share,
        "{upshifts:?}"
    );
    let json: serde_json::Value = serde_json::from_str(&r.to_json()).unwrap();
    assert_eq!(json["verdict"], "unexplained");
    assert!(json["residual"]["signature"]
        .as_array()
        .is_some_and(|s| !s.is_empty()));
    assert!(json["cause"].is_null() && json["extension"].is_null());
}

#[test]
fn play_back_follows_a_car_without_lock_up() {
    use harness::measured::resample::resample;
    use harness::replay::converter_state::{lock_mask, recorded_lock};
    use harness::replay::playback::{play_back, ConverterSource};
    let rec = resample(&recording(Effect::Clean, 42), 0.001);
    // The car has no lock-up clutch; engine and turbine meet only near the coupling point.
    let recorded_s = recorded_lock(&rec).iter().filter(|&&l| l).count() as f64 * 0.001;
    let vehicle = harness::vehicle_file::load_vehicle(&vehicle_path()).unwrap();
    let locked_s = |converter| {
        let run = play_back(
            &rec,
            &vehicle,
            0.001,
            &Sources {
                converter,
                ..Default::default()
            },
        );
        let n = run.engine_rad_s.len();
        let m = lock_mask(&rec.time_s[..n], &run.engine_rad_s, &run.tiss_rad_s);
        m.iter().filter(|&&l| l).count() as f64 * 0.001
    };
    let (followed, scheduled) = (
        locked_s(ConverterSource::Recorded),
        locked_s(ConverterSource::Schedule),
    );
    assert!(
        scheduled > recorded_s + 10.0,
        "the reference TCM would lock up: {scheduled} s"
    );
    // Following the car: where its engine and turbine meet near coupling (coasting) the
    // model's turn together for a moment too, but it does not lock at the schedule's cruise
    // lock-ups.
    assert!(
        followed + 10.0 < scheduled && followed < 0.2 * scheduled,
        "following the car: {followed} s (the car {recorded_s} s, the schedule {scheduled} s)"
    );
}

/// `drive` calibrated, with every candidate fitted on top.
fn fitted_baseline(drive: &Recording) -> Baseline {
    fitted_baseline_with(drive, Sources::default())
}

/// [`fitted_baseline`] with play-back's `sources`.
fn fitted_baseline_with(drive: &Recording, sources: Sources) -> Baseline {
    fitted_baseline_of(drive, sources, &harness::diagnose::candidates::builtin())
}

/// [`fitted_baseline`] with play-back's `sources` and these `candidates`.
fn fitted_baseline_of(
    drive: &Recording,
    sources: Sources,
    candidates: &[harness::diagnose::candidates::Candidate],
) -> Baseline {
    Baseline::fit(drive, "other-car.toml", &base(), sources, candidates, None).unwrap()
}

/// `drive` diagnosed against `baseline`.
fn against(baseline: &Baseline, drive: &Recording) -> DiagnoseReport {
    diagnose_change(baseline, drive, "other-car.toml", Sources::default(), None).unwrap()
}

/// The clean drive (seed 41) calibrated, with every candidate fitted on top: the baseline
/// of every before-and-after test on the town route, fitted once.
fn baseline() -> &'static Baseline {
    static FITTED: OnceLock<Baseline> = OnceLock::new();
    FITTED.get_or_init(|| fitted_baseline(&recording(Effect::Clean, 41)))
}

/// A later drive (another seed: another take of the route, other noise, jitter and logger
/// timing) with `effect`, diagnosed against the baseline.
fn after(effect: Effect) -> DiagnoseReport {
    against(baseline(), &recording(effect, 43))
}

/// `cause`'s value at `key` on the baseline drive and on the later one, asserting it stands
/// for a change.
fn changed_values(r: &DiagnoseReport, cause: &str, key: &str) -> (f64, f64) {
    let c = r
        .changes
        .iter()
        .find(|c| c.cause == cause)
        .unwrap_or_else(|| panic!("no {cause}\n{}", r.render()));
    assert!(c.changed, "{c:?}\n{}", r.render());
    let value = |ps: &[harness::diagnose::report::ParamEstimate]| {
        ps.iter().find(|p| p.name == key).unwrap().value
    };
    (value(&c.before), value(&c.after))
}

/// [`changed_values`] of the first cause of `r`, asserting it is `cause`.
fn named_values(r: &DiagnoseReport, cause: &str, key: &str) -> (f64, f64) {
    assert_eq!(
        r.causes.first().map(String::as_str),
        Some(cause),
        "{}",
        r.render()
    );
    changed_values(r, cause, key)
}

/// The first cause of `r`, and the ratio of its value at `key` after to before.
fn named_with_ratio(r: &DiagnoseReport, cause: &str, key: &str) -> f64 {
    let (before, after) = named_values(r, cause, key);
    after / before
}

#[test]
fn a_second_drive_of_the_unchanged_car_is_no_change() {
    // Another take of the route by the driver (pedal and brake levels a few percent off,
    // up to 0.4 s earlier or later), other noise and logger timing.
    let r = after(Effect::Clean);
    assert_eq!(r.verdict, "no_deficiency", "{}", r.render());
    assert!(r.changes.iter().all(|c| !c.changed), "{}", r.render());
    // No fitted candidate's values moved far between the drives: half the bar of a change
    // (3) at most. Of 16 candidates' shifts, each near a standard normal for an unchanged
    // car, the largest is above 1 more often than not (a grid search has no interval).
    assert!(
        r.changes
            .iter()
            .all(|c| !c.shift_z.is_finite() || c.shift_z < 1.5),
        "{}",
        r.render()
    );
    // The shifts, where the calibrated model misses this car, are left out of both drives.
    assert_eq!(r.left_out, vec!["upshift".to_string()], "{}", r.render());
    // The structural gap is still there (the calibration cannot remove it): not noise.
    assert!(
        !r.baseline
            .as_ref()
            .unwrap()
            .calibrated
            .consistent_with_noise
    );
}

/// The ratio of `cause`'s value at `key` after to before, asserting it stands for a change.
fn changed_with_ratio(r: &DiagnoseReport, cause: &str, key: &str) -> f64 {
    let (before, after) = changed_values(r, cause, key);
    after / before
}

#[test]
fn a_payload_is_mass_or_brake_level_on_this_drive_and_mass_has_its_factor() {
    // The town drive brakes hard and often, and with the engine speed played back the
    // converter holds the accelerations to the recorded engine: a heavier car and weaker
    // brakes look alike here, and the verdict says so (with the drive that separates them).
    let r = after(Effect::Mass(1.15));
    assert_eq!(r.verdict, "ambiguous", "{}", r.render());
    assert!(
        r.ambiguous_between.iter().any(|c| c == "mass"),
        "{}",
        r.render()
    );
    assert!(r.separating_drive.as_deref().unwrap().contains("coasting"));
    let ratio = changed_with_ratio(&r, "mass", "body.mass_kg");
    assert!((ratio - 1.15).abs() < 0.03, "mass x{ratio}\n{}", r.render());
    let json: serde_json::Value = serde_json::from_str(&r.to_json()).unwrap();
    assert!(json["changes"].as_array().is_some_and(|c| !c.is_empty()));
    assert_eq!(json["left_out"], serde_json::json!(["upshift"]));
}

#[test]
fn new_tone_wheels_are_named_speed_sensor_scale_within_1_percent() {
    let r = after(Effect::Teeth(44));
    let ratio = named_with_ratio(&r, "speed_sensor_scale", "sensors.speed_scale");
    assert!(
        (ratio - 44.0 / 48.0).abs() < 0.01 * 44.0 / 48.0,
        "x{ratio}\n{}",
        r.render()
    );
}

#[test]
fn weaker_brakes_are_named_brake_level_first_within_3_percent() {
    let r = after(Effect::BrakeLevel(0.8));
    let ratio = named_with_ratio(&r, "brake_level", "brakes.torque_scale");
    assert!((ratio - 0.8).abs() < 0.024, "x{ratio}\n{}", r.render());
}

#[test]
fn a_payload_and_weaker_brakes_at_once_both_stand_for_a_change() {
    let r = after(Effect::MassAndBrakes(1.15, 0.8));
    for (cause, key) in [
        ("brake_level", "brakes.torque_scale"),
        ("mass", "body.mass_kg"),
    ] {
        changed_with_ratio(&r, cause, key);
        assert!(
            r.causes
                .iter()
                .chain(&r.ambiguous_between)
                .any(|c| c == cause),
            "{cause}\n{}",
            r.render()
        );
    }
}

#[test]
fn a_hill_on_part_of_the_route_is_named_grade_with_where_it_is() {
    let r = after(Effect::Grade {
        from_m: 300.0,
        to_m: 900.0,
        frac: 0.04,
    });
    assert_eq!(
        r.causes.first().map(String::as_str),
        Some("grade"),
        "{}",
        r.render()
    );
    let c = r.changes.iter().find(|c| c.cause == "grade").unwrap();
    let value = |key: &str| c.after.iter().find(|p| p.name == key).unwrap().value;
    let (pct, start, end) = (
        value("road.section_grade_pct"),
        value("road.section_start_m"),
        value("road.section_end_m"),
    );
    assert!((pct - 4.0).abs() < 0.3, "{pct} %\n{}", r.render());
    assert!(
        (start - 300.0).abs() < 100.0 && (end - 900.0).abs() < 150.0,
        "{start}-{end} m\n{}",
        r.render()
    );
}

#[test]
fn a_converter_of_another_capacity_is_named_converter_capacity_within_5_percent() {
    // K-factor 1.15x: the torque at given speeds 1/1.15^2.
    let r = after(Effect::ConverterK(1.15));
    let ratio = named_with_ratio(&r, "converter_capacity", "converter.capacity_scale");
    let truth = 1.0 / (1.15 * 1.15);
    assert!(
        (ratio - truth).abs() < 0.05 * truth,
        "x{ratio}\n{}",
        r.render()
    );
}

#[test]
fn the_two_drive_sample_is_what_the_generator_makes() {
    let dir =
        std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../cases/recordings/two-drives");
    let file = |name: &str| std::fs::read_to_string(dir.join(name)).unwrap();
    assert!(file("before.csv") == recording_csv(Effect::Clean, 120.0, 41));
    assert!(file("after.csv") == recording_csv(Effect::Mass(1.15), 120.0, 43));
}

#[test]
fn new_tires_are_named_rolling_radius_within_1_percent() {
    // Tires 5 % larger: TOSS and vehicle speed drift apart, the tractive force falls.
    let r = after(Effect::RollingRadius(1.05));
    let ratio = named_with_ratio(&r, "rolling_radius", "tire.rolling_radius_m");
    assert!((ratio - 1.05).abs() < 0.0105, "x{ratio}\n{}", r.render());
}

/// A drive of `route` on a flat test track whose grade is logged, with `effect`: the
/// road-load drive (`Highway`: to about 140 km/h, a long closed-throttle coast-down) 120 s,
/// the coast-down in N (`CoastDown`: to about 135 km/h, 135 s in N down to about 26 km/h,
/// braking, a start) 180 s.
fn on_the_track_of(route: Route, effect: Effect, seed: u64) -> Recording {
    let seconds = if route == Route::CoastDown {
        180.0
    } else {
        120.0
    };
    let csv = recording_csv_on_flat_track(route, effect, seconds, seed);
    parse_csv("other-car-track.csv", &csv).unwrap()
}

/// The clean drive (seed 41) of the track's `route`, calibrated, with every candidate fitted
/// on top (once per route).
fn track_baseline_of(route: Route) -> &'static Baseline {
    static HIGHWAY: OnceLock<Baseline> = OnceLock::new();
    static COAST_DOWN: OnceLock<Baseline> = OnceLock::new();
    let cell = if route == Route::CoastDown {
        &COAST_DOWN
    } else {
        &HIGHWAY
    };
    cell.get_or_init(|| fitted_baseline(&on_the_track_of(route, Effect::Clean, 41)))
}

fn track_baseline() -> &'static Baseline {
    track_baseline_of(Route::Highway)
}

/// A later drive (seed 43) of the track's `route` with `effect`, against its baseline.
fn after_on_the_track_of(route: Route, effect: Effect) -> DiagnoseReport {
    against(
        track_baseline_of(route),
        &on_the_track_of(route, effect, 43),
    )
}

fn after_on_the_track(effect: Effect) -> DiagnoseReport {
    after_on_the_track_of(Route::Highway, effect)
}

#[test]
fn a_logged_grade_is_not_hypothesised() {
    // The track's grade is in the recording: the road is measured, not a candidate.
    assert!(track_baseline().fits.iter().all(|f| f.cause != "grade"));
    assert!(baseline().fits.iter().any(|f| f.cause == "grade"));
}

/// `r` says nothing changed: `no_deficiency`, no candidate stands for a change.
fn assert_no_change(r: &DiagnoseReport) {
    assert_eq!(r.verdict, "no_deficiency", "{}", r.render());
    assert!(r.changes.iter().all(|c| !c.changed), "{}", r.render());
}

#[test]
fn a_second_track_drive_of_the_unchanged_car_is_no_change() {
    assert_no_change(&after_on_the_track(Effect::Clean));
}

#[test]
fn more_drag_on_the_track_is_aero_drag_or_open_clutch_drag_with_the_drive_that_tells_them_apart() {
    // Coasting in 6th from 146 to 89 km/h, more air drag and more drag of the open clutches
    // (their slips grow with the speed too) slow the car alike: ambiguous, and the report
    // says which drive separates them (the coast-down in N, where the same drag is named).
    let r = after_on_the_track(Effect::AeroDrag(1.3));
    assert_eq!(r.verdict, "ambiguous", "{}", r.render());
    let mut between = r.ambiguous_between.clone();
    between.sort();
    assert_eq!(between, ["aero_drag", "open_clutch_drag"], "{}", r.render());
    assert!(r
        .separating_drive
        .as_deref()
        .is_some_and(|d| d.contains("neutral")));
    let aero = r.changes.iter().find(|c| c.cause == "aero_drag").unwrap();
    let ratio = aero.after[0].value / aero.before[0].value;
    assert!(
        aero.changed && (ratio - 1.3).abs() < 0.13,
        "x{ratio}\n{}",
        r.render()
    );
}

fn after_coasting_down(effect: Effect) -> DiagnoseReport {
    after_on_the_track_of(Route::CoastDown, effect)
}

/// The change of the named candidate's value at `key`, after minus before.
fn named_with_change(r: &DiagnoseReport, cause: &str, key: &str) -> f64 {
    let (before, after) = named_values(r, cause, key);
    after - before
}

#[test]
fn a_second_coast_down_of_the_unchanged_car_is_no_change() {
    assert_no_change(&after_coasting_down(Effect::Clean));
}

#[test]
fn more_rolling_resistance_on_a_neutral_coast_down_is_named_with_its_force_within_10_percent() {
    // In N nothing but the road, the air and the open clutches slows the car, down to
    // 26 km/h where the air no longer counts: a constant force of its own. (On the town
    // route and the track, coasting in gear, this change is ambiguous or below the bar.)
    let r = after_coasting_down(Effect::RollingResistance(1.4));
    let added_n = named_with_change(&r, "rolling_resistance", "body.f0_n");
    let truth_n = 0.4 * shiftbench_tests::other_car::Nominal::F0_N;
    assert!(
        (added_n - truth_n).abs() < 0.1 * truth_n,
        "{added_n} N\n{}",
        r.render()
    );
}

#[test]
fn a_heavier_car_on_a_neutral_coast_down_is_named_mass_within_2_percent() {
    // In N the car's own inertia against the road load sets the deceleration, with no
    // brakes (on the town route a heavier car and weaker brakes look alike) and no engine.
    let r = after_coasting_down(Effect::Mass(1.15));
    let ratio = named_with_ratio(&r, "mass", "body.mass_kg");
    assert!((ratio - 1.15).abs() < 0.023, "x{ratio}\n{}", r.render());
}

#[test]
fn more_air_drag_on_a_neutral_coast_down_is_named_aero_drag_with_its_coefficient_within_10_percent()
{
    // From 135 km/h down in N the air's share falls with the speed squared; the calibration
    // on the clean coast-down put part of the air's drag in the open clutches' (the file's
    // f2 fitted 0.28 for the car's 0.45), so the added coefficient, not the ratio, is the
    // car's.
    let r = after_coasting_down(Effect::AeroDrag(1.3));
    let added = named_with_change(&r, "aero_drag", "body.f2_n_per_mps2");
    let truth = 0.3 * shiftbench_tests::other_car::Nominal::F2_N_PER_MPS2;
    assert!(
        (added - truth).abs() < 0.1 * truth,
        "+{added} N/(m/s)^2\n{}",
        r.render()
    );
}

/// Play-back with the ECM's torque driving the model's engine (`--engine torque`).
fn torque_driven() -> Sources {
    Sources {
        engine: harness::replay::playback::EngineSource::Torque,
        ..Default::default()
    }
}

/// A driveability drive (tip-ins and tip-outs locked up in 2nd and 3rd, 150 s: the route
/// twice) of the build with the lock-up clutch, on the flat track, with `effect`.
fn lock_up_drive(effect: Effect, seed: u64) -> Recording {
    let csv = recording_csv_on_flat_track(Route::Driveability, effect, 150.0, seed);
    parse_csv("other-car-driveability.csv", &csv).unwrap()
}

/// The clean driveability drive (seed 41) calibrated with the ECM's torque driving the
/// model's engine, with every candidate fitted on top.
fn lock_up_baseline() -> &'static Baseline {
    static FITTED: OnceLock<Baseline> = OnceLock::new();
    FITTED.get_or_init(|| fitted_baseline_with(&lock_up_drive(Effect::Clean, 41), torque_driven()))
}

/// A later driveability drive (seed 43) with `effect`, against its baseline.
fn after_the_lock_up_drive(effect: Effect) -> DiagnoseReport {
    diagnose_change(
        lock_up_baseline(),
        &lock_up_drive(effect, 43),
        "other-car.toml",
        torque_driven(),
        None,
    )
    .unwrap()
}

#[test]
fn play_back_follows_the_lock_up_of_the_car_that_has_one() {
    use harness::measured::resample::resample;
    use harness::replay::converter_state::{lock_mask, recorded_lock};
    use harness::replay::playback::play_back;
    let rec = resample(&lock_up_drive(Effect::Clean, 42), 0.001);
    let recorded = recorded_lock(&rec);
    let recorded_s = recorded.iter().filter(|&&l| l).count() as f64 * 0.001;
    assert!(recorded_s > 60.0, "the car locked up for {recorded_s} s");
    let vehicle = harness::vehicle_file::load_vehicle(&vehicle_path()).unwrap();
    let run = play_back(&rec, &vehicle, 0.001, &torque_driven());
    let n = run.engine_rad_s.len();
    let model = lock_mask(&rec.time_s[..n], &run.engine_rad_s, &run.tiss_rad_s);
    let both = (0..n).filter(|&k| recorded[k] && model[k]).count() as f64 * 0.001;
    assert!(
        both > 0.9 * recorded_s,
        "the model locked up with the car for {both} of {recorded_s} s"
    );
}

#[test]
fn a_second_lock_up_drive_of_the_unchanged_car_is_no_change() {
    assert_no_change(&after_the_lock_up_drive(Effect::Clean));
}

#[test]
fn an_engine_that_drags_more_than_its_ecm_says_is_named_engine_drag_within_5_percent() {
    // Locked up and coasting, the engine's motoring torque brakes the car through the
    // gearbox; with the ECM's torque driving the model's engine, a drag 1.5 times the
    // ECM's model of it is the engine's. (On the town route, whose converter never locks,
    // it acts only through the converter's small coast capacity and is not named.)
    let r = after_the_lock_up_drive(Effect::EngineDrag(1.5));
    let ratio = named_with_ratio(&r, "engine_drag", "engine.drag_scale");
    assert!((ratio - 1.5).abs() < 0.075, "x{ratio}\n{}", r.render());
}

#[test]
fn an_engine_stronger_than_its_ecm_reports_is_named_ecm_torque_bias_within_2_percent() {
    // With the ECM's torque driving the model's engine, an engine that delivers 10 % more
    // than its ECM says pulls harder in every tip-in and acceleration.
    let r = after_the_lock_up_drive(Effect::EcmTorqueBias(1.1));
    let ratio = named_with_ratio(&r, "ecm_torque_bias", "engine.torque_scale");
    assert!((ratio - 1.1).abs() < 0.022, "x{ratio}\n{}", r.render());
}

#[test]
fn a_driveline_three_times_softer_is_named_driveline_compliance_within_30_percent() {
    // Locked up in 2nd and 3rd, each tip-in and tip-out rings the softer driveline (the
    // final drive's speed over the wheel's). The clean drive bounds the stiffness only from
    // below (a stiff spring barely shows), so the two drives are compared in compliance,
    // where the model is near linear: the stiffness the clean drive leaves open is a small,
    // well-bounded compliance there.
    let r = after_the_lock_up_drive(Effect::Compliance(0.3));
    let (before, after) = named_values(
        &r,
        "driveline_compliance",
        "driveline.axle_stiffness_nm_per_rad",
    );
    // What the later drive added to the compliance, against what the car's spring added
    // (the model's stiffness is an equivalent of the car's whole driveline, not its half
    // shafts: the clean drive's 31.6 kN m/rad for the car's 14).
    let added = 1.0 / after - 1.0 / before;
    let truth = 1.0 / (0.3 * Nominal::SPRING_NM_PER_RAD) - 1.0 / Nominal::SPRING_NM_PER_RAD;
    assert!(
        (added - truth).abs() < 0.3 * truth,
        "added compliance {added:e} rad/(N m) for the car's {truth:e}\n{}",
        r.render()
    );
}

#[test]
fn a_looser_converter_and_weaker_brakes_at_once_are_both_named_with_their_values() {
    // Forward selection starts from mass, which makes up for both (a heavier car brakes and
    // accelerates less), and grows a chain of four values on it; the pair of changes that
    // explains as much with two takes its place.
    let r = after(Effect::ConverterAndBrakes(1.15, 0.8));
    assert_eq!(r.verdict, "cause", "{}", r.render());
    assert_eq!(
        r.causes,
        ["brake_level", "converter_capacity"],
        "{}",
        r.render()
    );
    // The chain's joint values over the baseline drive's.
    let ratio = |cause: &str, key: &str| {
        let before = r.changes.iter().find(|c| c.cause == cause).unwrap().before[0].value;
        let last = r.chain.last().unwrap();
        last.parameters
            .iter()
            .find(|p| p.name == key)
            .unwrap()
            .value
            / before
    };
    let (brakes, converter) = (
        ratio("brake_level", "brakes.torque_scale"),
        ratio("converter_capacity", "converter.capacity_scale"),
    );
    let converter_truth = 1.0 / (1.15 * 1.15);
    assert!(
        (brakes - 0.8).abs() < 0.024,
        "brakes x{brakes}\n{}",
        r.render()
    );
    assert!(
        (converter - converter_truth).abs() < 0.05 * converter_truth,
        "converter x{converter}\n{}",
        r.render()
    );
}
