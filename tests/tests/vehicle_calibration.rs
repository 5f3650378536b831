//! The reference TCM is flashed with the vehicle's driveline data: with another final drive
//! it still shifts at its calibrated vehicle speeds, and its ratio-based phase detection
//! follows the vehicle's ratios.

use harness::case::load_paths;
use harness::run::case_run::simulate;
use harness::run::suite::load_vehicles;
use harness::run::tcm_spec::TcmSpec;
use harness::signals::{GEAR_CMD, VEHICLE_SPEED_KPH};
use tcm::Variant;

fn first_upshift_kph(trace: &harness::trace::Trace) -> f64 {
    let cmd = trace.column(GEAR_CMD);
    let i = (1..trace.len())
        .find(|&i| cmd[i] != cmd[i - 1])
        .expect("an upshift");
    trace.column(VEHICLE_SPEED_KPH)[i]
}

#[test]
fn shift_points_follow_the_vehicle_not_a_hard_coded_driveline() {
    let dir = shiftbench_tests::cases_dir();
    let cases = load_paths(&[dir.join("drive/launch-light.toml")]).expect("case loads");
    let vehicles = load_vehicles(&cases).expect("vehicle loads");
    let seed = vehicles[&cases[0].vehicle].clone();
    let mut short = seed.clone();
    short.gearbox.final_drive = 3.9;
    let spec = TcmSpec::Reference(Variant::Reference);
    let (a, ea) = simulate(&cases[0], &seed, &spec);
    let (b, eb) = simulate(&cases[0], &short, &spec);
    assert!(ea.is_none() && eb.is_none());
    let (ka, kb) = (first_upshift_kph(&a), first_upshift_kph(&b));
    // The 1-2 line at 20 % pedal is 16.8 km/h whatever the axle ratio.
    assert!(
        (ka - 16.8).abs() < 0.5 && (kb - 16.8).abs() < 0.5,
        "{ka} vs {kb} km/h"
    );
}
