//! The DCT tractor's powertrain description (`cases/vehicles/dct-tractor-powertrain.toml`)
//! against the seed's table 5 and the ratios the file says it was designed to: every one of
//! the 32 speeds, engaged as table 5 engages it, turns the axle at the product of its main,
//! range and final-drive ratios, and the shuttle, pre-selection and tie-up behave as a DCT's.

mod common;

use common::tractor::{tractor, FINAL_DRIVE, MAIN, RANGES, REVERSE, TIRE_RADIUS_M};

/// Table 5 of the seed: speed 1..=32 engages the odd clutch for odd main gears and the even
/// one for even, the synchronizer side of its main gear (1-3, 2-4, 5-7, 6-8), and the range
/// dog of its block of eight (creep 1-8, low 9-16, middle 17-24, high 25-32).
fn table_5(speed: usize) -> (usize, [&'static str; 3]) {
    let main = (speed - 1) % 8 + 1;
    let clutch = if main % 2 == 1 { "odd" } else { "even" };
    let sync = [
        "sync1", "sync2", "sync3", "sync4", "sync5", "sync6", "sync7", "sync8",
    ][main - 1];
    (main, [clutch, sync, RANGES[(speed - 1) / 8].0])
}

fn kph_at(engine_rpm: f64, ratio: f64) -> f64 {
    engine_rpm * std::f64::consts::PI / 30.0 / ratio * TIRE_RADIUS_M * 3.6
}

#[test]
fn the_description_has_six_independent_speeds() {
    let pt = tractor();
    assert_eq!(
        pt.coordinates(),
        [
            "engine",
            "clutch_shaft",
            "odd_shaft",
            "even_shaft",
            "range_shaft",
            "rear_shaft"
        ]
    );
    assert_eq!(pt.elements().len(), 16);
}

#[test]
fn every_speed_of_table_5_turns_the_axle_at_its_designed_ratio() {
    let pt = tractor();
    for speed in 1..=32 {
        let (main, [clutch, sync, range]) = table_5(speed);
        let locked = pt.locked(&["fwd", clutch, sync, range]).unwrap();
        let expected = MAIN[main - 1] * RANGES[(speed - 1) / 8].1 * FINAL_DRIVE;
        let ratio = locked
            .ratio("engine", "axle")
            .unwrap_or_else(|| panic!("speed {speed} ({clutch}, {sync}, {range}) makes no gear"));
        assert!(
            (ratio - expected).abs() < 1e-12 * expected,
            "speed {speed}: {ratio} against {expected}"
        );
        // Table 5 engages one synchronizer: the other shaft turns free.
        assert_eq!(locked.free_speeds(), 2, "speed {speed}");
    }
}

#[test]
fn the_ranges_span_creep_to_road_speed_at_rated_engine_speed() {
    let pt = tractor();
    let span = |range: &str| {
        let kph = |sync: &str, clutch: &str| {
            let r = pt
                .locked(&["fwd", clutch, sync, range])
                .unwrap()
                .ratio("engine", "axle")
                .unwrap();
            kph_at(2200.0, r)
        };
        (kph("sync1", "odd"), kph("sync8", "even"))
    };
    let within = |(lo, hi): (f64, f64), (want_lo, want_hi): (f64, f64)| {
        (lo - want_lo).abs() < 0.01 && (hi - want_hi).abs() < 0.01
    };
    // The header's figures, 2200 rpm, 0.87 m rolling radius.
    assert!(within(span("creep"), (0.40, 1.33)), "{:?}", span("creep"));
    assert!(within(span("low"), (1.23, 4.17)), "{:?}", span("low"));
    assert!(
        within(span("middle"), (3.82, 12.92)),
        "{:?}",
        span("middle")
    );
    assert!(within(span("high"), (11.85, 40.04)), "{:?}", span("high"));
    // Ranges meet: each range's top is above the next one's bottom.
    assert!(span("creep").1 > span("low").0 && span("low").1 > span("middle").0);
    assert!(span("middle").1 > span("high").0);
}

#[test]
fn reverse_turns_the_axle_backwards_ten_percent_faster() {
    let pt = tractor();
    let fwd = pt.locked(&["fwd", "odd", "sync1", "low"]).unwrap();
    let rev = pt.locked(&["rev", "odd", "sync1", "low"]).unwrap();
    let (f, r) = (
        fwd.ratio("engine", "axle").unwrap(),
        rev.ratio("engine", "axle").unwrap(),
    );
    assert!((r / f - REVERSE).abs() < 1e-12, "{r} / {f}");
    // Both shuttle clutches at once tie the engine to itself turning backwards: held.
    let both = pt.locked(&["fwd", "rev", "odd", "sync1", "low"]).unwrap();
    assert_eq!(both.held("engine"), Some(true));
}

#[test]
fn a_preselected_gear_ties_the_idle_shaft_and_both_clutches_tie_up() {
    let pt = tractor();
    // 1st on the odd clutch, 2nd pre-selected on the even shaft: everything turns as one,
    // the idle even shaft at 2nd's speed for this road speed.
    let pre = pt
        .locked(&["fwd", "odd", "sync1", "sync2", "middle"])
        .unwrap();
    assert_eq!(pre.free_speeds(), 1);
    let even_over_engine = pre.ratio("even_shaft", "engine").unwrap();
    assert!((even_over_engine - MAIN[1] / MAIN[0]).abs() < 1e-12);
    // Both clutches closed on two gears: the engine cannot turn (a tie-up).
    let tie = pt
        .locked(&["fwd", "odd", "even", "sync1", "sync2", "middle"])
        .unwrap();
    assert_eq!(tie.held("engine"), Some(true));
    // No synchronizer: neutral, the engine turns free of the axle.
    let neutral = pt.locked(&["fwd", "odd", "middle"]).unwrap();
    assert_eq!(neutral.ratio("engine", "axle"), None);
    // One range lever: two range dogs at once are refused.
    assert!(pt.locked(&["low", "high"]).is_err());
}

#[test]
fn the_mass_matrix_reflects_every_body_to_its_speed() {
    let pt = tractor();
    let m = pt.mass_matrix();
    // The odd shaft's speed carries the shaft and its four gears at 1/ratio of its speed.
    let odd = 0.03
        + 0.012 / (MAIN[0] * MAIN[0])
        + 0.010 / (MAIN[2] * MAIN[2])
        + 0.008 / (MAIN[4] * MAIN[4])
        + 0.006 / (MAIN[6] * MAIN[6]);
    assert!((m[(2, 2)] - odd).abs() < 1e-15, "{}", m[(2, 2)]);
    // The engine's speed carries the engine and the reverse gear (idler at 1/0.909).
    assert!((m[(0, 0)] - (1.6 + 0.01 / (REVERSE * REVERSE))).abs() < 1e-15);
    assert!((0..6).all(|i| (0..6).all(|j| i == j || m[(i, j)] == 0.0)));
}
