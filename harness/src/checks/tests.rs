//! The checks on synthetic traces whose answers are known by construction: an ideal 2->3
//! upshift at constant output speed, then the same with a flare bump or a tie-up dip.

use crate::case::model::{Phase, ShiftSel};
use crate::checks::phases::{agreement_pairs, plant_phases};
use crate::checks::shifts::find_shifts;
use crate::checks::{quality, shift_checks, state_checks, Gearbox};
use crate::signals::*;
use crate::trace::Trace;

const RATIOS: [f64; 6] = [4.212, 2.637, 1.800, 1.386, 1.000, 0.772];
const GB: Gearbox = Gearbox {
    ratios: RATIOS,
    reverse_ratio: 3.385,
};
const SEL: ShiftSel = ShiftSel {
    from: 2,
    to: 3,
    occurrence: 1,
};

fn ramp(t: f64, t0: f64, t1: f64) -> f64 {
    ((t - t0) / (t1 - t0)).clamp(0.0, 1.0)
}

/// 3 s at 1 ms: command at 1.0 s, on-coming (3-5-R) takes torque 1.1-1.2 s while the 2-6
/// brake lets go, turbine moves to the 3rd-gear line 1.2-1.6 s, pressure ramps to full by
/// 1.7 s. The TCM publishes exactly these instants. `tweak` edits each row.
fn upshift(tweak: impl Fn(f64, &mut [f64; SIGNAL_COUNT])) -> Trace {
    let mut tr = Trace::with_capacity(0.001, 3000);
    for i in 0..3000 {
        let t = i as f64 * 0.001;
        let mut r = [0.0; SIGNAL_COUNT];
        r[TIME_S] = t;
        r[PRNDL] = 3.0;
        r[GEAR_CMD] = if t >= 1.0 { 3.0 } else { 2.0 };
        r[GEAR] = if t >= 1.7 { 3.0 } else { 2.0 };
        r[TCM_PHASE] = match t {
            t if t < 1.0 => 0.0,
            t if t < 1.1 => 1.0,
            t if t < 1.2 => 2.0,
            t if t < 1.6 => 3.0,
            t if t < 1.7 => 4.0,
            _ => 0.0,
        };
        r[SHIFT_BEGIN] = f64::from(u8::from((1.2..1.7).contains(&t)));
        r[SYR] = f64::from(u8::from((1.6..1.7).contains(&t)));
        r[TOSS_RPM] = 1000.0;
        let p = ramp(t, 1.2, 1.6);
        r[TISS_RPM] = 1000.0 * (2.637 + (1.8 - 2.637) * p);
        r[TURBINE_TORQUE_NM] = 100.0;
        r[C35R_TORQUE_NM] = 100.0 * ramp(t, 1.1, 1.2);
        r[B26_TORQUE_NM] = 100.0 * (1.0 - ramp(t, 1.1, 1.2));
        r[C35R_PRESSURE_KPA] = 100.0 + 900.0 * ramp(t, 1.1, 1.7);
        r[OUTPUT_TORQUE_NM] = 263.7 - 83.7 * ramp(t, 1.1, 1.2);
        tweak(t, &mut r);
        tr.push(&r);
    }
    tr
}

fn at(tr: &Trace, row: usize) -> f64 {
    tr.time()[row]
}

#[test]
fn ideal_upshift_phases_are_found_where_they_were_made() {
    let tr = upshift(|_, _| {});
    let shifts = find_shifts(&tr, &RATIOS, 3.385);
    assert_eq!(shifts.len(), 1, "one command: 2->3");
    let ev = &shifts[0];
    assert_eq!((ev.from, ev.to), (2, 3));
    let spans = plant_phases(ev).unwrap();
    let order: Vec<Phase> = spans.iter().map(|s| s.phase).collect();
    assert_eq!(
        order,
        [Phase::Fill, Phase::Torque, Phase::Inertia, Phase::End]
    );
    // Torque onset: 30 % of the 100 N m the on-coming holds afterwards, at 1.13 s.
    assert!((at(&tr, spans[1].start) - 1.13).abs() < 0.002);
    // Inertia start: the turbine 39.6 rpm (1.5 % of the line) below 2637 rpm, just after 1.2 s.
    assert!(
        (at(&tr, spans[2].start) - 1.219).abs() < 0.002,
        "{}",
        at(&tr, spans[2].start)
    );
    // Sync: within 30 rpm of 1800 rpm, just before 1.6 s.
    assert!(
        (at(&tr, spans[3].start) - 1.586).abs() < 0.002,
        "{}",
        at(&tr, spans[3].start)
    );
    let pairs = agreement_pairs(ev).unwrap();
    assert!(pairs.iter().all(|p| p.tcm.is_some()));
    let ok = shift_checks::agreement(&shifts, &tr, &SEL, 0.040);
    assert!(ok.passed, "{ok:?}");
    let strict = shift_checks::agreement(&shifts, &tr, &SEL, 0.005);
    assert!(
        !strict.passed && strict.detail.contains("off the plant"),
        "{strict:?}"
    );
    let time = shift_checks::shift_time(&shifts, &tr, &SEL, 0.6);
    assert!(time.passed && time.measured.starts_with("0.58"), "{time:?}");
    assert!(!shift_checks::shift_time(&shifts, &tr, &SEL, 0.5).passed);
    assert!(quality::flare(&shifts, &tr, None, 10.0).passed);
    assert!(quality::tie_up(&shifts, &tr, None, 1.0).passed);
    assert!(state_checks::speed_ratio(&tr, &GB, None, 1e-9, 20.0).passed);
}

#[test]
fn a_flare_bump_is_measured_and_fails() {
    let tr = upshift(|t, r| {
        if (1.15..1.25).contains(&t) {
            r[TISS_RPM] = 2637.0 + 120.0;
        }
    });
    let shifts = find_shifts(&tr, &RATIOS, 3.385);
    let f = quality::flare(
        &shifts,
        &tr,
        Some(&SEL),
        100.0 * std::f64::consts::PI / 30.0,
    );
    assert!(!f.passed);
    assert_eq!(f.measured, "120 rpm");
    assert!(f.detail.starts_with("flare"));
}

#[test]
fn a_tie_up_dip_while_the_offgoing_holds_fails_and_a_flare_hole_does_not_count() {
    // Dip to 120 N m at 1.15 s while the 2-6 brake still carries torque: 180 - 120 = 60 N m
    // below the level 263.7 N m carried to 3rd (263.7 * 1.8 / 2.637 = 180 N m).
    let tied = upshift(|t, r| {
        if (1.14..1.16).contains(&t) {
            r[OUTPUT_TORQUE_NM] = 120.0;
        }
    });
    let shifts = find_shifts(&tied, &RATIOS, 3.385);
    let tu = quality::tie_up(&shifts, &tied, None, 40.0);
    assert!(
        !tu.passed && tu.measured == "60 N m" && tu.detail.starts_with("tie-up"),
        "{tu:?}"
    );
    // The same dip with the turbine flaring above the old line is a torque hole, not tie-up.
    let hole = upshift(|t, r| {
        if (1.14..1.16).contains(&t) {
            r[OUTPUT_TORQUE_NM] = 120.0;
            r[TISS_RPM] = 2637.0 + 100.0;
        }
    });
    let shifts = find_shifts(&hole, &RATIOS, 3.385);
    assert!(quality::tie_up(&shifts, &hole, None, 40.0).passed);
}

#[test]
fn a_slipping_gear_fails_the_speed_relation_and_freewheeling_first_is_skipped() {
    let slipping = upshift(|t, r| {
        if t > 2.5 {
            r[TISS_RPM] = 1850.0;
        }
    });
    let s = state_checks::speed_ratio(&slipping, &GB, None, 0.01, 20.0);
    assert!(!s.passed && s.detail.contains("gear-3"), "{s:?}");
    // 1st in D with the turbine coasting: the one-way clutch overruns, nothing to check.
    let coasting = upshift(|_, r| {
        r[GEAR] = 1.0;
        r[GEAR_CMD] = 1.0;
        r[TCM_PHASE] = 0.0;
        r[TISS_RPM] = 700.0;
        r[TURBINE_TORQUE_NM] = -5.0;
    });
    let c = state_checks::speed_ratio(&coasting, &GB, None, 0.01, 20.0);
    assert_eq!(c.measured, "not found", "{c:?}");
    assert!(!c.passed, "no samples is not a pass");
}

#[test]
fn a_dtc_outside_the_vocabulary_is_judged_by_its_own_name_and_by_any() {
    // Read over UDS from 1.5 s: a DTC the bench's vocabulary lacks (its bit 31).
    let tr = upshift(|t, r| {
        if t >= 1.5 {
            r[DTC_BITS] = f64::from(1u32 << contract::dtc::UNLISTED_BIT);
        }
    });
    let unlisted = Some(contract::dtc::UNLISTED);
    let none = state_checks::dtc(&tr, unlisted, false, None);
    assert!(!none.passed, "{none:?}");
    assert!(
        none.measured == "a DTC outside the vocabulary set at 1.50 s",
        "{none:?}"
    );
    assert!(state_checks::dtc(&tr, unlisted, true, None).passed);
    assert!(!state_checks::dtc(&tr, None, false, None).passed);
    assert!(state_checks::dtc(&tr, Some("P0715"), false, None).passed);
    assert_eq!(
        state_checks::dtc_summary(&tr).as_deref(),
        Some("a DTC outside the vocabulary at 1.50 s")
    );
}
