//! The tractor's bundled cases (cases/tractor/) through the bench's loader and runner: each
//! passes with the reference tractor TCU; each faulty variant fails the seed's drive on the
//! check about what it breaks, and the cases that exercise it; each fault case's checks see
//! its fault (without the fault they fail); the same case twice gives the same trace.

use std::path::{Path, PathBuf};

use harness::run::suite::{load_full_suite, FullSuite};
use harness::tractor::{run_against_reference as run_tractor_case, TractorCase};
use tcm::tractor::TractorVariant;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn suite() -> FullSuite {
    load_full_suite(&[root().join("cases/tractor")]).expect("the tractor's cases load")
}

fn case<'a>(s: &'a FullSuite, name: &str) -> &'a TractorCase {
    s.tractor
        .iter()
        .find(|c| c.name == name)
        .unwrap_or_else(|| panic!("no case {name}"))
}

/// The names of the checks `case` fails against `variant`.
fn failed(s: &FullSuite, case: &TractorCase, variant: TractorVariant) -> Vec<String> {
    let run = run_tractor_case(case, &s.powertrains[&case.powertrain], variant, "test");
    assert!(run.result.error.is_none(), "{:?}", run.result.error);
    run.result
        .checks
        .iter()
        .filter(|c| !c.passed)
        .map(|c| c.name.clone())
        .collect()
}

#[test]
fn every_bundled_tractor_case_passes_with_the_reference_tcu() {
    let s = suite();
    assert_eq!(s.tractor.len(), 9);
    assert!(s.cases.is_empty(), "no car's case in cases/tractor");
    for c in &s.tractor {
        assert_eq!(
            failed(&s, c, TractorVariant::Reference),
            Vec::<String>::new(),
            "{}",
            c.name
        );
    }
}

#[test]
fn each_faulty_variant_fails_the_seed_drive_on_what_it_breaks() {
    let s = suite();
    let seed = case(&s, "tractor-seed-drive-1-8-1");
    let late = failed(&s, seed, TractorVariant::LateRelease);
    assert!(late.contains(&"no stall".to_string()), "{late:?}");
    let skip = failed(&s, seed, TractorVariant::NoPreselect);
    for want in [
        "next gear pre-selected before each handover",
        "every gear at its designed ratio",
        "no blocked shift",
    ] {
        assert!(skip.contains(&want.to_string()), "{want}: {skip:?}");
    }
    let low = failed(&s, seed, TractorVariant::SyncCurrentLow);
    for want in ["reaches 8th", "synchronization time"] {
        assert!(low.contains(&want.to_string()), "{want}: {low:?}");
    }
    // And the other cases that shift up: each catches every variant.
    for name in ["tractor-draft-on-grade", "tractor-odd-shaft-speed-open"] {
        let c = case(&s, name);
        for v in [
            TractorVariant::LateRelease,
            TractorVariant::NoPreselect,
            TractorVariant::SyncCurrentLow,
        ] {
            assert!(!failed(&s, c, v).is_empty(), "{} with {v:?}", c.name);
        }
    }
}

#[test]
fn each_fault_case_sees_its_fault() {
    let s = suite();
    let faulted: Vec<&TractorCase> = s.tractor.iter().filter(|c| !c.faults.is_empty()).collect();
    assert_eq!(
        faulted.len(),
        4,
        "a speed sensor, a position sensor, two valves"
    );
    let mut families: Vec<_> = faulted
        .iter()
        .map(|c| format!("{:?}", c.faults[0].pin.class()))
        .collect();
    families.sort();
    families.dedup();
    assert_eq!(families, ["Analog", "Frequency", "Solenoid"]);
    for c in faulted {
        let pt = &s.powertrains[&c.powertrain];
        let with = run_tractor_case(c, pt, TractorVariant::Reference, "with").result;
        let mut healthy = c.clone();
        healthy.faults.clear();
        let without = run_tractor_case(&healthy, pt, TractorVariant::Reference, "without").result;
        // Without its fault a check fails, or one measures something else by far: the
        // case's checks see the fault.
        let sees = with.checks.iter().zip(&without.checks).any(|(a, b)| {
            b.passed != a.passed
                || match (a.value, b.value) {
                    (Some(x), Some(y)) => (x.value - y.value).abs() > 0.5 * y.value.abs().max(0.1),
                    _ => false,
                }
        });
        assert!(
            sees,
            "{}: its checks measure the same without its fault",
            c.name
        );
    }
}

#[test]
fn the_same_tractor_case_twice_gives_the_same_trace() {
    let s = suite();
    let c = case(&s, "tractor-draft-on-grade");
    let pt = &s.powertrains[&c.powertrain];
    let a = run_tractor_case(c, pt, TractorVariant::Reference, "a");
    let b = run_tractor_case(c, pt, TractorVariant::Reference, "b");
    assert!(!a.trace.is_empty());
    assert_eq!(a.trace, b.trace);
}

#[test]
fn a_tractor_case_named_like_a_cars_is_refused_with_both_places() {
    let dir = tempfile::tempdir().unwrap();
    let seed = std::fs::read_to_string(root().join("cases/tractor/shuttle-fwd-rev.toml")).unwrap();
    let tractor = seed
        .replace("tractor-shuttle-fwd-rev", "power-off-3-4")
        .replace(
            "../vehicles/",
            &format!("{}/cases/vehicles/", root().display()),
        );
    std::fs::write(dir.path().join("t.toml"), tractor).unwrap();
    let e = load_full_suite(&[
        root().join("cases/seed/power-off-3-4.toml"),
        dir.path().join("t.toml"),
    ])
    .unwrap_err()
    .to_string();
    assert!(e.contains("duplicate case name `power-off-3-4`"), "{e}");
    assert!(e.contains("t.toml:"), "{e}");
}

#[test]
fn a_key_released_before_the_engine_fires_leaves_it_stopped() {
    let s = suite();
    let mut c = case(&s, "tractor-engine-start").clone();
    // The key back at on 0.05 s after start: the crank to 300 rpm takes longer.
    let release = c
        .timeline
        .iter_mut()
        .find(|e| e.at_s == 2.5)
        .expect("the key's release");
    release.at_s = 1.05;
    let f = failed(&s, &c, TractorVariant::Reference);
    for want in [
        "fired within 0.5 s of the key",
        "at idle once the key is back",
    ] {
        assert!(f.contains(&want.to_string()), "{want}: {f:?}");
    }
}
