//! The tractor's plant under scripted currents (a TCU's sequence written out): the engine's
//! RPM control alone, the seed's launch (1st pre-selected, odd clutch on, FWD engaged at
//! 10 s in range M), an odd-to-even handover with the next gear pre-selected, and a
//! synchronizer pressed against a gear a closed clutch drives (a blocked shift).

use std::f64::consts::PI;

use plant::dct::{SyncState, TractorInputs, TractorParams, TractorPlant, TractorSignals};

mod common;

use common::tractor::{FINAL_DRIVE, MAIN, RANGES, TIRE_RADIUS_M};

const DT: f64 = 0.001;
const MIDDLE: f64 = RANGES[2].1;
const FULL_CLUTCH_MA: f64 = 1400.0;
const SYNC_ON_MA: f64 = 900.0;

fn rpm(rad_s: f64) -> f64 {
    rad_s * 30.0 / PI
}

fn plant() -> TractorPlant {
    TractorPlant::new(common::tractor::tractor(), TractorParams::tractor()).unwrap()
}

/// The seed's drive up to `until_s`: engine target 900 rpm, 2000 rpm from 2 s; 1st
/// pre-selected and the odd clutch on from the start; range M; FWD ramped on over 0.8 s from
/// 10 s. `extra` may change the inputs at a time.
fn seed_drive(
    until_s: f64,
    extra: impl Fn(f64, &mut TractorInputs),
) -> (TractorPlant, Vec<(f64, TractorSignals)>) {
    let mut p = plant();
    let mut out = Vec::new();
    let steps = (until_s / DT).round() as usize;
    for k in 0..steps {
        let t = k as f64 * DT;
        let mut inp = TractorInputs {
            engine_target_rad_s: if t < 2.0 { 900.0 } else { 2000.0 } * PI / 30.0,
            range: Some(2),
            ..TractorInputs::default()
        };
        inp.sync_ma[0] = [SYNC_ON_MA, 0.0];
        inp.clutch_ma[2] = FULL_CLUTCH_MA;
        inp.clutch_ma[0] = FULL_CLUTCH_MA * ((t - 10.0) / 0.8).clamp(0.0, 1.0);
        extra(t, &mut inp);
        let s = p.step(&inp, DT).unwrap();
        out.push((t + DT, s));
    }
    (p, out)
}

/// Asserts the engine turns the axle at `ratio` (to 1e-6) and returns the engine's speed.
fn assert_ratio(p: &TractorPlant, ratio: f64) -> f64 {
    let engine = p.body_rad_s("engine").unwrap();
    let axle = p.body_rad_s("axle").unwrap();
    assert!(
        (engine / axle - ratio).abs() < 1e-6 * ratio,
        "{}",
        engine / axle
    );
    engine
}

fn at(trace: &[(f64, TractorSignals)], t: f64) -> &TractorSignals {
    &trace[((t / DT).round() as usize).min(trace.len()) - 1].1
}

#[test]
fn the_engine_follows_its_target_speed_unloaded() {
    let (_, trace) = seed_drive(9.9, |_, _| {});
    assert!((rpm(at(&trace, 1.9).engine_rad_s) - 900.0).abs() < 9.0);
    let settled = rpm(at(&trace, 4.0).engine_rad_s);
    assert!((settled - 2000.0).abs() < 20.0, "{settled}");
    // Standing: 1st pre-selected and the odd clutch on, but FWD open.
    assert!(at(&trace, 9.9).vehicle_mps.abs() < 1e-9);
    assert_eq!(at(&trace, 9.9).sync_states[0][0], SyncState::Engaged);
    assert_eq!(at(&trace, 9.9).range_engaged, Some(2));
}

#[test]
fn the_launch_in_middle_first_runs_at_the_designed_speed_and_the_engine_recovers() {
    let (p, trace) = seed_drive(14.0, |_, _| {});
    // The engine dips as FWD takes the tractor, and is back within 2 % of 2000 rpm within
    // 1 s (the seed: "within 1 s").
    let dip = trace
        .iter()
        .filter(|(t, _)| *t > 10.0)
        .map(|(_, s)| rpm(s.engine_rad_s))
        .fold(f64::INFINITY, f64::min);
    assert!(dip < 1990.0, "no dip: {dip}");
    // From the start of FWD's engagement to the engine within 2 % of its target for good.
    let back = trace
        .iter()
        .filter(|(t, s)| *t > 10.0 && (rpm(s.engine_rad_s) - 2000.0).abs() > 40.0)
        .map(|(t, _)| *t)
        .fold(10.0, f64::max);
    assert!(
        back - 10.0 <= 1.0,
        "engine back at target {:.2} s after FWD",
        back - 10.0
    );
    assert!(back > 10.0, "the engine never left its target");
    // In gear: the axle turns at the engine's speed over 1st x M x final drive.
    let ratio = MAIN[0] * MIDDLE * FINAL_DRIVE;
    assert_ratio(&p, ratio);
    let kph = at(&trace, 14.0).vehicle_mps * 3.6;
    let expected = 2000.0 * PI / 30.0 / ratio * TIRE_RADIUS_M * 3.6;
    assert!(
        (kph - expected).abs() < 0.02 * expected,
        "{kph} against {expected}"
    );
}

#[test]
fn a_preselected_second_takes_over_from_first_on_the_even_clutch() {
    // From 14 s: 2nd pre-selected on the idle even shaft (its cone synchronizes it), from
    // 15 s the even clutch ramps on as the odd one ramps off over 0.4 s.
    let (p, trace) = seed_drive(18.0, |t, inp| {
        if t >= 14.0 {
            inp.sync_ma[1] = [SYNC_ON_MA, 0.0];
        }
        if t >= 15.0 {
            let x = ((t - 15.0) / 0.4).clamp(0.0, 1.0);
            inp.clutch_ma[3] = FULL_CLUTCH_MA * x;
            inp.clutch_ma[2] = FULL_CLUTCH_MA * (1.0 - x);
        }
    });
    let pre = at(&trace, 14.9);
    assert_eq!(
        pre.sync_states[1][0],
        SyncState::Engaged,
        "2nd not pre-selected"
    );
    assert!((pre.sleeve_mm[1] + 10.0).abs() < 1e-9);
    let ratio = MAIN[1] * MIDDLE * FINAL_DRIVE;
    let engine = assert_ratio(&p, ratio);
    assert!(rpm(engine) > 1900.0, "{}", rpm(engine));
    // The odd clutch slips now: 1st's gear still engaged but nothing through it.
    assert!(p.slip_rad_s("odd").unwrap().abs() > 10.0);
}

#[test]
fn a_synchronizer_pressed_against_a_driven_gear_stays_blocked() {
    // Pre-selecting 2nd with the even clutch closed: the engine drives the even shaft at its
    // own speed, 2nd's gear cannot reach the range shaft's and the sleeve waits at the ring.
    let (_, trace) = seed_drive(16.0, |t, inp| {
        if t >= 13.0 {
            inp.clutch_ma[3] = FULL_CLUTCH_MA;
        }
        if t >= 14.0 {
            inp.sync_ma[1] = [SYNC_ON_MA, 0.0];
        }
    });
    for (t, s) in trace.iter().filter(|(t, _)| *t > 14.3) {
        assert!(
            matches!(s.sync_states[1][0], SyncState::Synchronizing { .. }),
            "at {t}: {:?}",
            s.sync_states[1][0]
        );
        assert!(
            (s.sleeve_mm[1] + 4.0).abs() < 1e-6,
            "at {t}: {}",
            s.sleeve_mm[1]
        );
    }
}

#[test]
fn the_same_inputs_give_bit_identical_signals() {
    let (_, a) = seed_drive(12.0, |_, _| {});
    let (_, b) = seed_drive(12.0, |_, _| {});
    assert!(a
        .iter()
        .zip(&b)
        .all(|(x, y)| x.1 == y.1 && x.1.engine_rad_s.to_bits() == y.1.engine_rad_s.to_bits()));
}

/// Integrates `J w' = min(stall, P / w) - (a tanh w + b w)` by fourth-order Runge-Kutta at a
/// step far finer than the plant's, from standstill to `w_end`: the independent reference
/// for the start motor's crank.
fn crank_time_s(j: f64, power_w: f64, stall_nm: f64, a: f64, b: f64, w_end: f64) -> f64 {
    let f = |w: f64| {
        let starter = if w * stall_nm < power_w {
            stall_nm
        } else {
            power_w / w
        };
        (starter - (a * w.tanh() + b * w)) / j
    };
    let (h, mut w, mut t) = (1e-5, 0.0_f64, 0.0);
    while w < w_end {
        let k1 = f(w);
        let k2 = f(w + 0.5 * h * k1);
        let k3 = f(w + 0.5 * h * k2);
        let k4 = f(w + h * k3);
        w += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        t += h;
    }
    t
}

#[test]
fn the_start_motor_cranks_a_stopped_engine_to_firing_and_it_runs_to_idle() {
    let params = TractorParams::tractor();
    let e = params.engine.clone();
    let mut p = plant().with_engine_stopped();
    let key = TractorInputs {
        starter: true,
        engine_target_rad_s: 900.0 * PI / 30.0,
        ..TractorInputs::default()
    };
    let mut fired_s = None;
    let mut last = None;
    for k in 0..3000 {
        let s = p.step(&key, 0.001).unwrap();
        if s.engine_running && fired_s.is_none() {
            fired_s = Some((k + 1) as f64 * 0.001);
        }
        last = Some(s);
    }
    let fired_s = fired_s.expect("the engine fires");
    // The engine's coordinate carries the engine and the reverse idler it drives (the
    // description: 1.6 kg m^2 and 0.01 kg m^2 at 0.909).
    let j = 1.6 + 0.01 * 0.909 * 0.909;
    let expected = crank_time_s(
        j,
        e.starter_power_w,
        e.starter_stall_nm,
        e.friction_nm,
        e.friction_nms_per_rad,
        e.firing_rpm * PI / 30.0,
    );
    assert!(
        (fired_s - expected).abs() <= 0.002,
        "fired after {fired_s} s, the crank's ODE says {expected} s"
    );
    // Running, it settles at idle under its own control.
    let s = last.unwrap();
    assert!(s.engine_running);
    assert!(
        (rpm(s.engine_rad_s) - 900.0).abs() < 20.0,
        "{}",
        rpm(s.engine_rad_s)
    );
    // Without the key a stopped engine stays stopped; a running one pulled below its stall
    // speed dies and stays dead.
    let mut q = plant().with_engine_stopped();
    for _ in 0..500 {
        let s = q.step(&TractorInputs::default(), 0.001).unwrap();
        assert!(!s.engine_running && s.engine_rad_s.abs() < 1e-9);
    }
    let mut engine = plant::dct::TractorEngine::new(e);
    assert!(engine.running());
    let torque = engine.step(200.0 * PI / 30.0, 900.0 * PI / 30.0, false, 0.001);
    assert!(
        !engine.running() && torque < 0.0,
        "dead: friction only, {torque}"
    );
}
