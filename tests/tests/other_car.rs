//! Diagnosis on recordings the bench's plant did not make: the second car of
//! `tests/other_car.rs` (quasi-static driveline with mesh losses, its own converter without
//! lock-up, its own engine, shift schedule and measurement), against the vehicle file a user
//! would write from its data sheet (`tests/fixtures/other-car/other-car.toml`). The model's
//! structure does not match this car, so the honest answer on its clean drive is not "no
//! deficiency": the verdict must say the model misses it and where.

use harness::diagnose::diagnose;
use harness::diagnose::report::DiagnoseReport;
use harness::measured::csv_reader::parse_csv;
use harness::measured::Recording;
use harness::replay::playback::Sources;
use shiftbench_tests::other_car::{recording_csv, Effect};

fn vehicle_path() -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("fixtures/other-car/other-car.toml")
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
    // Where: under heavy pedal the model is faster than the car, with the terms that act
    // there (the car has mesh losses, the model none).
    let heavy = r
        .residual
        .signature
        .iter()
        .find(|g| g.signal == "vehicle_speed_kph" && g.dimension == "pedal" && g.bin == "heavy")
        .unwrap_or_else(|| panic!("no heavy-pedal region\n{}", r.render()));
    assert!(
        heavy.mean_error > 0.0 && heavy.sign.starts_with("model faster"),
        "{heavy:?}"
    );
    assert!(heavy.terms.contains(&"driveline losses"), "{heavy:?}");
    assert!(heavy.error_share > 2.0 * heavy.sample_share, "{heavy:?}");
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
    // Following the car: where its engine and turbine meet near coupling the model may
    // apply the clutch too, but not at the schedule's cruise lock-ups.
    assert!(
        followed + 10.0 < scheduled && followed < 2.0 * recorded_s,
        "following the car: {followed} s (the car {recorded_s} s, the schedule {scheduled} s)"
    );
}
