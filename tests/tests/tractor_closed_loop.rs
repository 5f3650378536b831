//! The reference tractor TCU closed-loop with the tractor plant on the seed's drive: engine
//! 900 rpm, 2000 rpm from 2 s; range M; FWD from 10 s; the main gears 1->8 and back 8->1 one
//! step at a time between 10 and 45 s (the seed's figure 26), the TCU every 10 ms against the
//! plant at 1 ms. The seed's observations are the checks (every gear at its designed ratio,
//! the engine back at its target within 1 s of FWD's engagement), with one the issue adds
//! (the next gear pre-selected before its clutch takes over); each faulty variant is caught
//! by one of them.

use std::f64::consts::PI;

use plant::dct::{TractorInputs, TractorParams, TractorPlant, TractorSignals};
use tcm::tractor::{
    shaft_of, sleeve_of, Shuttle, TcuInputs, TcuOutputs, TractorTcu, TractorVariant,
};

const DT: f64 = 0.001;
const TASK_STEPS: usize = 10;
const MAIN: [f64; 8] = [2.872, 2.414, 2.028, 1.705, 1.432, 1.204, 1.011, 0.850];
const MIDDLE: f64 = 3.1;
const FINAL_DRIVE: f64 = 21.2;
const FIRST_SHIFT_S: f64 = 12.5;
const SHIFT_EVERY_S: f64 = 2.3;

fn rpm(rad_s: f64) -> f64 {
    rad_s * 30.0 / PI
}

/// One 10 ms task of a drive: its time, the TCU's outputs, the engine's speed, the
/// engine-to-axle ratio, the vehicle's acceleration and the sleeves' positions.
struct Task {
    t: f64,
    out: TcuOutputs,
    engine_rad_s: f64,
    ratio: f64,
    accel_mps2: f64,
    sleeve_mm: [f64; 4],
}

struct Drive {
    tasks: Vec<Task>,
}

impl Drive {
    /// The record at the task just before `t`.
    fn before(&self, t: f64) -> &Task {
        let i = self
            .tasks
            .iter()
            .position(|r| r.t >= t)
            .unwrap_or(self.tasks.len());
        &self.tasks[i.saturating_sub(1)]
    }
}

fn drive(variant: TractorVariant) -> Drive {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../cases/vehicles/dct-tractor-powertrain.toml");
    let pt = harness::vehicle_file::load_powertrain(&path).unwrap();
    let mut plant = TractorPlant::new(pt, TractorParams::tractor()).unwrap();
    let mut tcu = TractorTcu::new(variant, DT * TASK_STEPS as f64);
    let presses: Vec<f64> = (0..14)
        .map(|k| FIRST_SHIFT_S + SHIFT_EVERY_S * k as f64)
        .collect();
    let mut signals: Option<TractorSignals> = None;
    let mut out = TcuOutputs::default();
    let mut tasks = Vec::new();
    let steps = (45.0 / DT).round() as usize;
    for k in 0..steps {
        let t = k as f64 * DT;
        if k % TASK_STEPS == 0 {
            let speed = |b: &str| plant.body_rad_s(b).unwrap();
            let press = presses.iter().position(|&p| (t - p).abs() < 0.5 * DT);
            let s = signals.as_ref();
            let inp = TcuInputs {
                upshift: press.is_some_and(|i| i < 7),
                downshift: press.is_some_and(|i| i >= 7),
                range_lever: Some(2),
                shuttle: if t >= 10.0 {
                    Shuttle::Forward
                } else {
                    Shuttle::Neutral
                },
                target_engine_rad_s: if t < 2.0 { 900.0 } else { 2000.0 } * PI / 30.0,
                engine_rad_s: speed("engine"),
                odd_shaft_rad_s: speed("odd_shaft"),
                even_shaft_rad_s: speed("even_shaft"),
                range_shaft_rad_s: speed("range_shaft"),
                rear_shaft_rad_s: speed("rear_shaft"),
                sleeve_mm: s.map_or([0.0; 4], |s| s.sleeve_mm),
                clutch_kpa: s.map_or([0.0; 4], |s| s.clutch_kpa),
            };
            out = tcu.step(&inp);
            let axle = speed("axle");
            tasks.push(Task {
                t,
                out,
                engine_rad_s: speed("engine"),
                ratio: if axle.abs() > 1e-3 {
                    speed("engine") / axle
                } else {
                    f64::NAN
                },
                accel_mps2: s.map_or(0.0, |s| s.accel_mps2),
                sleeve_mm: inp.sleeve_mm,
            });
        }
        let inp = TractorInputs {
            clutch_ma: out.clutch_ma,
            sync_ma: out.sync_ma,
            range: out.range,
            engine_target_rad_s: out.engine_target_rad_s,
            ..TractorInputs::default()
        };
        signals = Some(plant.step(&inp, DT).unwrap());
    }
    Drive { tasks }
}

/// The main gear the seed's scenario is in just before the `k`-th press (0: before the
/// first), 1..8 and back.
fn scenario_gear(k: usize) -> u8 {
    if k <= 7 {
        k as u8 + 1
    } else {
        15 - k as u8
    }
}

/// Every gear of the scenario with its engine-to-axle ratio and that ratio's error, measured
/// just before the next press.
fn ratio_errors(d: &Drive) -> Vec<(u8, f64, f64)> {
    (1..=14)
        .map(|k| {
            let t = if k < 14 {
                FIRST_SHIFT_S + SHIFT_EVERY_S * k as f64
            } else {
                45.0
            };
            let gear = scenario_gear(k);
            let expected = MAIN[gear as usize - 1] * MIDDLE * FINAL_DRIVE;
            let r = d.before(t);
            (gear, r.ratio, (r.ratio - expected).abs() / expected)
        })
        .collect()
}

/// The shifts whose on-coming clutch began to rise before the new gear's sleeve was at its
/// side (the check "pre-selection present before handover"), as (time, gear).
fn handovers_without_preselection(d: &Drive) -> Vec<(f64, u8)> {
    let mut bad = Vec::new();
    for w in d.tasks.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        let to = b.out.target_gear;
        if to == b.out.gear {
            continue;
        }
        let clutch = shaft_of(to).clutch();
        if a.out.clutch_ma[clutch] == 0.0 && b.out.clutch_ma[clutch] > 0.0 {
            let (s, side) = sleeve_of(to);
            let x = b.sleeve_mm[s];
            let at_side = if side == 0 { x <= -9.0 } else { x >= 9.0 };
            if !at_side {
                bad.push((b.t, to));
            }
        }
    }
    bad
}

/// The largest acceleration in each shift's 2.3 s, in the scenario's order.
fn shift_peaks(d: &Drive) -> Vec<f64> {
    (0..14)
        .map(|k| {
            let t0 = FIRST_SHIFT_S + SHIFT_EVERY_S * k as f64;
            d.tasks
                .iter()
                .filter(|r| r.t >= t0 && r.t < t0 + SHIFT_EVERY_S)
                .map(|r| r.accel_mps2.abs())
                .fold(0.0, f64::max)
        })
        .collect()
}

#[test]
fn the_seed_drive_goes_through_every_gear_at_its_designed_ratio() {
    let d = drive(TractorVariant::Reference);
    assert_eq!(d.tasks.iter().map(|r| r.out.gear).max().unwrap(), 8);
    assert_eq!(d.tasks.last().unwrap().out.gear, 1);
    for (gear, ratio, err) in ratio_errors(&d) {
        assert!(
            err < 0.005,
            "gear {gear}: ratio {ratio}, {:.2} % off",
            err * 100.0
        );
    }
    assert!(d
        .tasks
        .iter()
        .all(|r| !r.out.preselect_failed && !r.out.range_refused));
    assert!(handovers_without_preselection(&d).is_empty());
}

#[test]
fn the_engine_is_back_at_its_target_within_1_s_of_fwd() {
    let d = drive(TractorVariant::Reference);
    // Within 2 % of 2000 rpm for good, from FWD's engagement at 10 s to the first shift.
    let last_off = d
        .tasks
        .iter()
        .filter(|r| {
            r.t > 10.0 && r.t < FIRST_SHIFT_S && (rpm(r.engine_rad_s) - 2000.0).abs() > 40.0
        })
        .map(|r| r.t)
        .fold(10.0, f64::max);
    assert!(last_off > 10.0, "FWD never loaded the engine");
    assert!(
        last_off - 10.0 <= 1.0,
        "back after {:.2} s",
        last_off - 10.0
    );
}

#[test]
fn shift_shocks_grow_with_the_gear_as_the_seed_reports() {
    // The seed: up to 3.68 m/s^2, larger in higher gears and on downshifts. Here the upshifts'
    // peaks grow from 1st to 8th and so do the downshifts' from 1st back up; each stays under
    // the seed's largest. (That downshifts are larger than upshifts does not hold here: the
    // reference TCU hands over the same way both ways; see README.)
    let p = shift_peaks(&drive(TractorVariant::Reference));
    assert!(
        p[..7].windows(2).all(|w| w[1] > w[0]),
        "upshifts {:?}",
        &p[..7]
    );
    assert!(
        p[7..].windows(2).all(|w| w[1] < w[0]),
        "downshifts {:?}",
        &p[7..]
    );
    assert!(p.iter().all(|&a| a < 3.68), "{p:?}");
}

#[test]
fn each_faulty_variant_fails_a_check_the_reference_passes() {
    // A late release ties the two clutches up: the engine is pulled far below its target.
    let floor = |d: &Drive| {
        d.tasks
            .iter()
            .filter(|r| r.t > FIRST_SHIFT_S)
            .map(|r| rpm(r.engine_rad_s))
            .fold(f64::INFINITY, f64::min)
    };
    let reference = floor(&drive(TractorVariant::Reference));
    let late = floor(&drive(TractorVariant::LateRelease));
    assert!(reference > 1500.0, "reference floor {reference:.0} rpm");
    assert!(late < 0.8 * reference, "late release floor {late:.0} rpm");
    // Handing over without the next gear's sleeve: the on-coming rises with no gear on its
    // shaft in every shift but the 8->7, whose gear the 7->8 left selected on the odd shaft.
    let skipped = drive(TractorVariant::NoPreselect);
    let bad = handovers_without_preselection(&skipped);
    assert_eq!(bad.len(), 13, "{bad:?}");
    let down_to_7_s = FIRST_SHIFT_S + 7.0 * SHIFT_EVERY_S;
    assert!(
        !bad.iter().any(|&(t, _)| (t - down_to_7_s).abs() < 1.0),
        "{bad:?}"
    );
    // Synchronizer currents below the valves' valid range: no sleeve moves, no shift.
    let low = drive(TractorVariant::SyncCurrentLow);
    assert!(low.tasks.iter().any(|r| r.out.preselect_failed));
    assert!(low.tasks.iter().all(|r| r.out.gear == 1));
}
