//! The valves against the seed's step tests, the actuator against the seed's equations and
//! the behaviour it describes, and a synchronization against its closed form.

use super::*;

/// Time for a valve at rest to reach 90 % of a step to full current, stepped at `dt_s`.
fn rise_90_s(params: PcvParams, dt_s: f64) -> f64 {
    let mut v = Pcv::new(params);
    let mut steps = 1;
    while v.step(params.max_current_ma, dt_s) < 0.9 * params.max_pressure_kpa * (1.0 - 1e-12) {
        steps += 1;
        assert!(steps < 5000);
    }
    steps as f64 * dt_s
}

#[test]
fn the_valves_rise_in_the_seeds_step_test_times() {
    // Seed: clutch PCV 90 % in 0.25 s, synchronizer PCV in 0.11 s (the model's error was
    // under 0.01 s, the HCU's 100 Hz cycle).
    for (p, t90) in [(PcvParams::CLUTCH, 0.25), (PcvParams::SYNCHRONIZER, 0.11)] {
        let t = rise_90_s(p, 0.001);
        assert!((t - t90).abs() <= 0.001, "{t} against {t90}");
    }
}

#[test]
fn the_static_characteristics_are_linear_over_their_valid_range() {
    let c = PcvParams::CLUTCH;
    assert_eq!(c.static_kpa(700.0), 1000.0);
    assert_eq!(c.static_kpa(1400.0), 2000.0);
    assert_eq!(c.static_kpa(2000.0), 2000.0);
    let s = PcvParams::SYNCHRONIZER;
    assert_eq!(s.static_kpa(700.0), 1000.0);
    assert_eq!(s.static_kpa(300.0), 0.0);
    assert!(s.valid(500.0) && s.valid(900.0) && !s.valid(300.0) && !s.valid(1100.0));
    assert_eq!(s.static_kpa(f64::NAN), 0.0);
}

#[test]
fn the_sleeve_force_follows_the_seeds_equations() {
    let p = SleeveParams::TRACTOR;
    // x > 0: F = p_B A1 - p_A A3; x <= 0: F = p_B A1 - p_A A2 (N from kPa mm^2 / 1000).
    assert_eq!(p.pressure_force_n(1000.0, 0.0, 0.002), -1000.0);
    assert_eq!(p.pressure_force_n(1000.0, 0.0, -0.002), -500.0);
    assert_eq!(p.pressure_force_n(0.0, 1000.0, 0.002), 750.0);
    assert_eq!(p.pressure_force_n(0.0, 1000.0, -0.002), 750.0);
    // Equal pressures push toward neutral from either side.
    assert!(p.pressure_force_n(1000.0, 1000.0, 0.002) < 0.0);
    assert!(p.pressure_force_n(1000.0, 1000.0, -0.002) > 0.0);
}

/// The sleeve after `seconds` under constant pressures, with its largest excursion.
fn sleeve_after(sleeve: &mut Sleeve, p_a: f64, p_b: f64, seconds: f64) -> f64 {
    let dt = 1e-4;
    let mut extreme: f64 = 0.0;
    for _ in 0..(seconds / dt) as usize {
        sleeve.step(p_a, p_b, -1.0, 1.0, dt);
        extreme = extreme.max(sleeve.position_m().abs());
    }
    extreme
}

#[test]
fn one_valve_drives_the_sleeve_to_its_side_and_both_bring_it_back_to_neutral() {
    let mut s = Sleeve::new(SleeveParams::TRACTOR);
    // A valve alone: to -10 mm (1st, 2nd, 5th, 6th), never beyond the stop.
    let extreme = sleeve_after(&mut s, 1500.0, 0.0, 0.3);
    assert!((s.position_m() + 0.010).abs() < 1e-12, "{}", s.position_m());
    assert!(extreme <= 0.010 + 1e-12);
    // Both valves: back to neutral, held by the detent once the pressures are gone.
    sleeve_after(&mut s, 1500.0, 1500.0, 0.5);
    sleeve_after(&mut s, 0.0, 0.0, 0.5);
    assert!(s.position_m().abs() < 3e-4, "{}", s.position_m());
    // B valve alone: to +10 mm.
    sleeve_after(&mut s, 0.0, 1500.0, 0.3);
    assert!((s.position_m() - 0.010).abs() < 1e-12);
}

/// A shift onto the B side of a synchronizer whose gear slips `slip0` rad/s against its shaft
/// (inertia `j` on the gear's side, the shaft's speed held), the B valve at 1500 kPa: the
/// time the cone takes to synchronize, whether the sleeve stayed at the blocker meanwhile,
/// and the state and sleeve position after `seconds`. `driven`: the gear's speed is held
/// too (the other clutch still drives it), so nothing can synchronize it.
fn shift(slip0: f64, j: f64, driven: bool, seconds: f64) -> (Option<f64>, bool, SyncState, f64) {
    let dt = 1e-4;
    let mut sleeve = Sleeve::new(SleeveParams::TRACTOR);
    let mut side = Synchronizer::new(SyncParams::TRACTOR);
    let (mut slip, mut t) = (slip0, 0.0);
    let (mut started, mut synced, mut held) = (None, None, true);
    for _ in 0..(seconds / dt) as usize {
        let x = sleeve.position_m();
        let force = sleeve.force_n(0.0, 1500.0);
        let state = side.update(x, force, slip);
        if let SyncState::Synchronizing { capacity_nm } = state {
            started.get_or_insert(t);
            held &= x <= 0.004 + 1e-9;
            if !driven {
                let dw = dt * capacity_nm / j;
                slip = if slip.abs() <= dw {
                    0.0
                } else {
                    slip - dw * slip.signum()
                };
            }
        } else if started.is_some() && synced.is_none() {
            synced = Some(t);
        }
        sleeve.step(0.0, 1500.0, -1.0, side.travel_limit_m(0.010), dt);
        t += dt;
    }
    let sync_time = started.zip(synced).map(|(a, b)| b - a);
    (sync_time, held, side.state(), sleeve.position_m())
}

#[test]
fn the_cone_synchronizes_in_its_closed_form_time_then_the_dogs_engage() {
    let (j, slip0) = (0.05, 80.0);
    let (time, held, state, x) = shift(slip0, j, false, 1.0);
    // At the blocker (4 mm, beyond the detent) the force is p_B A1 = 1500 kPa x 750 mm^2 =
    // 1125 N; the cone carries mu F R / sin(alpha); the gear's inertia loses its slip in
    // J slip / T (less the index band it need not cross).
    let torque = SyncParams::TRACTOR.cone_torque_nm(1125.0);
    assert!((torque - 0.1 * 1125.0 * 0.055 / 6.5_f64.to_radians().sin()).abs() < 1e-12);
    let expected = j * (slip0 - SyncParams::TRACTOR.index_band_rad_s) / torque;
    let time = time.expect("synchronized");
    assert!(
        (time - expected).abs() < 0.01 * expected + 2e-4,
        "{time} against {expected}"
    );
    assert!(
        held,
        "the sleeve passed the blocker while the speeds differed"
    );
    assert_eq!(state, SyncState::Engaged);
    assert!((x - 0.010).abs() < 1e-12);
}

#[test]
fn a_gear_that_cannot_be_synchronized_is_a_blocked_shift() {
    // The gear still driven: the sleeve waits at the blocker for as long as it is pressed.
    let (time, held, state, x) = shift(80.0, 0.05, true, 2.0);
    assert_eq!(time, None);
    assert!(held);
    assert!(
        matches!(state, SyncState::Synchronizing { .. }),
        "{state:?}"
    );
    assert!((x - 0.004).abs() < 1e-9, "{x}");
}

#[test]
fn a_preselected_gear_at_the_shafts_speed_engages_without_stopping() {
    let (time, _, state, _) = shift(0.1, 0.05, false, 0.3);
    assert_eq!(time, None, "no synchronization to do");
    assert_eq!(state, SyncState::Engaged);
}

#[test]
fn a_powertrain_whose_bodies_turn_with_two_speeds_is_refused() {
    // The 6-speed's gear set: its members turn with the turbine, the output and the set's
    // internal speed at once, which the tractor plant's per-speed inertias cannot carry.
    let g = crate::a6_powertrain::tests::gearbox(&[4.212, 2.637, 1.8, 1.386, 1.0, 0.772], 3.385);
    let desc = crate::a6_powertrain::a6_description(&g, 1.07, 0.34);
    let pt = crate::powertrain::Powertrain::build(&desc).unwrap();
    let err = TractorPlant::new(pt, TractorParams::tractor()).unwrap_err();
    assert_eq!(
        err,
        TractorError::CoupledSpeeds("ud_member".into()),
        "{err}"
    );
}
