//! A gear request (play-back of a recorded commanded gear) overrides the shift schedule.

use tcm::schedule::vehicle_kph;
use tcm::{Calibration, Lever, Tcm, TcmInputs, Variant};

/// Inputs of a car at `kph` in `gear` with the converter locked.
fn cruising(cal: &Calibration, gear: i8, kph: f64, throttle_frac: f64) -> TcmInputs {
    // vehicle_kph is linear in TOSS: scale one probe.
    let toss_rad_s = kph / vehicle_kph(cal, 1.0);
    let tiss_rad_s = toss_rad_s * cal.ratio(gear);
    TcmInputs {
        tiss_rad_s,
        toss_rad_s,
        throttle_frac,
        lever: Lever::Drive,
        tft_c: 80.0,
        engine_rad_s: tiss_rad_s,
        engine_torque_nm: 60.0,
        ..TcmInputs::default()
    }
}

/// One task with ideal wiring: the current feedback reads what the TCM last commanded.
fn step(tcm: &mut Tcm, inp: &TcmInputs) -> tcm::TcmOutputs {
    let wired = TcmInputs {
        solenoid_sense_a: tcm.outputs_now().solenoid_current_a,
        ..*inp
    };
    tcm.step(&wired)
}

#[test]
fn a_requested_gear_holds_where_the_schedule_would_shift() {
    let cal = Calibration::default();
    // 15 km/h in 4th at light throttle: the schedule walks down.
    let inp = cruising(&cal, 4, 15.0, 0.2);
    let mut free = Tcm::new(cal.clone(), Variant::Reference, Lever::Drive, 4);
    let mut held = Tcm::new(cal.clone(), Variant::Reference, Lever::Drive, 4);
    held.request_gear(Some(4));
    let mut free_cmds = Vec::new();
    for _ in 0..100 {
        free_cmds.push(step(&mut free, &inp).gear_cmd);
        assert_eq!(step(&mut held, &inp).gear_cmd, 4, "the request holds 4th");
    }
    assert!(
        free_cmds.iter().any(|&g| g < 4),
        "without a request the schedule downshifts: {free_cmds:?}"
    );
}

#[test]
fn a_requested_gear_starts_a_shift_at_once() {
    let cal = Calibration::default();
    // 45 km/h in 3rd at light throttle: the schedule alone would not downshift.
    let inp = cruising(&cal, 3, 45.0, 0.3);
    let mut tcm = Tcm::new(cal.clone(), Variant::Reference, Lever::Drive, 3);
    tcm.request_gear(Some(2));
    let out = step(&mut tcm, &inp);
    assert_eq!(
        out.gear_cmd, 2,
        "the downshift to the requested gear begins"
    );
}
