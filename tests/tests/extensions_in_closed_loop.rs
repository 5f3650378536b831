//! Every vehicle-file term a diagnosis can propose acts in the closed loop of `shiftbench
//! run` as it acts in replay: a case run with the term changed gives another trace, in the
//! signal the term drives. (A review once found `[sensors] speed_scale` used by replay and
//! ignored by `run`.)

use harness::estimation::parameters::{table_with, vehicle_with};
use harness::run::case_run::simulate;
use harness::run::tcm_spec::TcmSpec;
use harness::signals::{ENGINE_RPM, GEAR, TCM_TISS_RPM, TISS_RPM, VEHICLE_SPEED_KPH};
use shiftbench_tests::cases_dir;

/// Launch, upshifts, lock-up, a coast and braking to a stop.
const BRAKE_DOWNSHIFTS: &str = "seed/brake-downshifts-6-1.toml";
/// Upshifts under part throttle (engine torque above zero throughout).
const UPSHIFTS: &str = "seed/upshift-1-6-light.toml";

fn case(file: &str) -> harness::case::model::Case {
    harness::case::load_paths(&[cases_dir().join(file)])
        .unwrap()
        .remove(0)
}

fn table() -> toml::Table {
    std::fs::read_to_string(cases_dir().join("vehicles/seed-6at.toml"))
        .unwrap()
        .parse()
        .unwrap()
}

/// The trace of the case with `key` set to `value` (the file's vehicle otherwise).
fn trace_with(key: &str, value: f64) -> harness::trace::Trace {
    trace_of(BRAKE_DOWNSHIFTS, key, value)
}

/// The trace of the case in `file` with `key` set to `value`.
fn trace_of(file: &str, key: &str, value: f64) -> harness::trace::Trace {
    let t = table_with(&table(), &[key.to_string()], &[value]).unwrap();
    let vehicle = vehicle_with(&t, &[], &[]).unwrap();
    let (trace, error) = simulate(
        &case(file),
        &vehicle,
        &TcmSpec::Reference(tcm::Variant::Reference),
    );
    assert!(error.is_none(), "{key} = {value}: {error:?}");
    trace
}

/// Largest difference of a column between two traces.
fn max_diff(a: &harness::trace::Trace, b: &harness::trace::Trace, id: usize) -> f64 {
    a.column(id)
        .iter()
        .zip(b.column(id))
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn the_speed_sensor_scale_reaches_the_tcm_in_run() {
    let nominal = trace_with("sensors.speed_scale", 1.0);
    let scaled = trace_with("sensors.speed_scale", 0.8);
    // What the TCM's pins read is 0.8 of the shaft speed, at every task.
    let (pins, shaft) = (scaled.column(TCM_TISS_RPM), scaled.column(TISS_RPM));
    let k = scaled.len() / 3;
    assert!(
        (pins[k] / shaft[k] - 0.8).abs() < 0.02,
        "{} / {}",
        pins[k],
        shaft[k]
    );
    // And the TCM acts on it: its schedule reads the speed low, the shifts move.
    assert!(max_diff(&nominal, &scaled, GEAR) > 0.0);
}

#[test]
fn every_proposed_term_changes_the_closed_loop() {
    let nominal = trace_with("body.mass_kg", 2786.0);
    // (key, value, the signal it drives, the least change there).
    for (key, value, signal, least) in [
        ("body.mass_kg", 3300.0, VEHICLE_SPEED_KPH, 1.0),
        ("body.f0_n", 900.0, VEHICLE_SPEED_KPH, 1.0),
        ("body.f2_n_per_mps2", 1.5, VEHICLE_SPEED_KPH, 1.0),
        ("brakes.torque_scale", 0.7, VEHICLE_SPEED_KPH, 1.0),
        ("tire.slip_stiffness_per_load", 4.0, VEHICLE_SPEED_KPH, 0.2),
        ("driveline.axle_stiffness_nm_per_rad", 3000.0, TISS_RPM, 1.0),
        ("converter.capacity_scale", 0.7, ENGINE_RPM, 1.0),
        ("hydraulics.lag_scale", 3.0, TISS_RPM, 1.0),
        ("road.grade_pct", 4.0, VEHICLE_SPEED_KPH, 1.0),
        ("sensors.speed_scale", 0.9, TCM_TISS_RPM, 1.0),
        ("elements.b26.fill_time_s", 0.3, TISS_RPM, 1.0),
        ("gearbox.mesh_efficiency", 0.9, VEHICLE_SPEED_KPH, 0.2),
        ("converter.coast_capacity_scale", 0.4, ENGINE_RPM, 1.0),
        ("engine.drag_scale", 2.5, ENGINE_RPM, 1.0),
        ("driveline.inertia_scale", 2.5, TISS_RPM, 1.0),
        ("tire.rolling_radius_m", 0.30, VEHICLE_SPEED_KPH, 1.0),
    ] {
        let changed = trace_with(key, value);
        let d = max_diff(&nominal, &changed, signal);
        assert!(
            d > least,
            "{key} = {value} moves {} by {d} only",
            harness::signals::signal_name(signal)
        );
    }
    // The engine's torque above zero acts where the pedal asks for it.
    let nominal = trace_of(UPSHIFTS, "engine.torque_scale", 1.0);
    let weaker = trace_of(UPSHIFTS, "engine.torque_scale", 0.8);
    let d = max_diff(&nominal, &weaker, VEHICLE_SPEED_KPH);
    assert!(
        d > 1.0,
        "engine.torque_scale = 0.8 moves the speed by {d} only"
    );
}
