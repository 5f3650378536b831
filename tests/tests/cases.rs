//! Every case under cases/ as its own test (filterable by name), run closed-loop against the
//! reference TCM; plus the deliberately faulty TCM variants on chosen cases, which must fail
//! the checks that name their fault.

use harness::case::{load_paths, model::Case};
use harness::result::{CaseResult, Verdict};
use harness::run::case_run::run_case;
use harness::run::suite::load_vehicles;
use harness::run::tcm_spec::TcmSpec;
use libtest_mimic::{Arguments, Failed, Trial};
use tcm::Variant;

fn describe(r: &CaseResult) -> String {
    let mut s = String::new();
    if let Some(e) = &r.error {
        s.push_str(&format!("error: {e}\n"));
    }
    for c in r.checks.iter().filter(|c| !c.passed) {
        s.push_str(&format!(
            "{}: measured {}, limit {} — {}\n",
            c.name, c.measured, c.limit, c.detail
        ));
    }
    s
}

/// A faulty variant must fail a check of `kind` whose detail names `effect`.
fn variant_trial(
    case: &Case,
    vehicles: &std::collections::BTreeMap<std::path::PathBuf, plant::VehicleParams>,
    variant: Variant,
    name: &'static str,
    kind: &'static str,
    effect: &'static str,
) -> Trial {
    let case = case.clone();
    let vehicle = vehicles[&case.vehicle].clone();
    Trial::test(format!("variants::{name}::{}", case.name), move || {
        let spec = TcmSpec::Reference(variant);
        let run = run_case(&case, &vehicle, &spec, name);
        let r = run.result;
        let hit = r
            .checks
            .iter()
            .any(|c| !c.passed && c.kind == kind && c.detail.contains(effect));
        if r.verdict() == Verdict::Fail && hit {
            Ok(())
        } else {
            Err(Failed::from(format!(
                "{name} should fail a {kind} check naming {effect}; got {:?}:\n{}",
                r.verdict(),
                describe(&r)
            )))
        }
    })
}

fn main() {
    let args = Arguments::from_args();
    let cases = match load_paths(&[shiftbench_tests::cases_dir()]) {
        Ok(c) => c,
        Err(errors) => {
            for e in errors {
                eprintln!("{e}");
            }
            std::process::exit(2);
        }
    };
    let vehicles = load_vehicles(&cases).unwrap_or_else(|e| panic!("vehicle files: {e:?}"));
    let mut trials = Vec::new();
    for case in &cases {
        let case = case.clone();
        let vehicle = vehicles[&case.vehicle].clone();
        trials.push(Trial::test(format!("cases::{}", case.name), move || {
            let run = run_case(
                &case,
                &vehicle,
                &TcmSpec::Reference(Variant::Reference),
                "reference",
            );
            if run.result.verdict() != Verdict::Pass {
                return Err(Failed::from(describe(&run.result)));
            }
            // Without a fault on the break-out box the TCM must not set a DTC.
            let dtcs = run.trace.column(harness::signals::DTC_BITS);
            match dtcs.iter().position(|&b| b != 0.0) {
                Some(k) if case.faults.is_empty() => Err(Failed::from(format!(
                    "no fault on the box, yet the TCM set {:?} at {:.3} s",
                    tcm::diagnostics::codes(dtcs[k] as u32),
                    run.trace.column(harness::signals::TIME_S)[k]
                ))),
                _ => Ok(()),
            }
        }));
    }
    // The faulty TCMs: late release must show tie-up, early release and a short prefill flare,
    // each named in the failure text.
    let pick = |name: &str| {
        cases
            .iter()
            .find(|c| c.name == name)
            .unwrap_or_else(|| panic!("case {name} is bundled"))
    };
    for name in [
        "upshift-1-6-light",
        "hot-upshifts",
        "cold-upshifts",
        "upshift-1-6-heavy",
    ] {
        trials.push(variant_trial(
            pick(name),
            &vehicles,
            Variant::LateRelease,
            "late-release",
            "tie_up",
            "tie-up",
        ));
    }
    for name in [
        "upshift-1-6-light",
        "upshift-1-6-heavy",
        "launch-wot",
        "hot-upshifts",
        "cold-upshifts",
    ] {
        trials.push(variant_trial(
            pick(name),
            &vehicles,
            Variant::EarlyRelease,
            "early-release",
            "flare",
            "flare",
        ));
    }
    // The break-out box cases: a TCM without diagnostics sets no DTC where one is due; one
    // without debounce sets a DTC on a brief dropout a production TCM rides out.
    for case in cases.iter().filter(|c| !c.faults.is_empty()) {
        let expects_a_dtc = case.checks.iter().any(|c| {
            matches!(
                c.kind,
                harness::case::model::CheckKind::Dtc { set: true, .. }
            )
        });
        if expects_a_dtc {
            trials.push(variant_trial(
                case,
                &vehicles,
                Variant::NoDiagnostics,
                "no-diagnostics",
                "dtc",
                "the TCM set no DTC",
            ));
        }
    }
    trials.push(variant_trial(
        pick("tiss-brief-dropouts"),
        &vehicles,
        Variant::NoDebounce,
        "no-debounce",
        "dtc",
        "set at",
    ));
    // A clear over UDS that leaves the monitors latched: the code never goes.
    trials.push(variant_trial(
        pick("tiss-open-cleared-returns"),
        &vehicles,
        Variant::ClearKeepsDtcs,
        "clear-keeps-dtcs",
        "dtc",
        "set at 5.0",
    ));
    // A prefill cut short: the on-coming has not stroked when the off-going lets go. (In a
    // true power-off upshift nothing drives the turbine up, so neither this nor an early
    // release flares there: the power-on cases are the ones that show it.)
    for name in [
        "upshift-1-6-light",
        "hot-upshifts",
        "cold-upshifts",
        "launch-wot",
    ] {
        trials.push(variant_trial(
            pick(name),
            &vehicles,
            Variant::ShortPrefill,
            "short-prefill",
            "flare",
            "flare",
        ));
    }
    // Calibration regressions the calibrator's checks catch: a shift line 25 % high, a torque
    // ramp in half the time (the ratio steps back further), and the later shifts' swell.
    trials.push(variant_trial(
        pick("upshift-1-6-light"),
        &vehicles,
        Variant::HighShiftLines,
        "high-shift-lines",
        "shift_speed",
        "shift line",
    ));
    trials.push(variant_trial(
        pick("upshift-1-6-light"),
        &vehicles,
        Variant::ShortTorquePhase,
        "short-torque-phase",
        "ratio_progress",
        "ratio reversal",
    ));
    trials.push(variant_trial(
        pick("upshift-1-6-light"),
        &vehicles,
        Variant::HighShiftLines,
        "high-shift-lines-swell",
        "torque_excursion",
        "torque swell",
    ));
    // No engine torque reduction in the inertia phases: the inertia the turbine gives up
    // swells the output torque past the calibrated limit.
    trials.push(variant_trial(
        pick("upshift-1-6-light"),
        &vehicles,
        Variant::NoTorqueReduction,
        "no-torque-reduction",
        "torque_excursion",
        "torque swell",
    ));
    // Limp home entered by applying the limp gear at once: a shock the controlled walk and
    // the engagement do not give.
    for name in [
        "b26-solenoid-open-in-6th",
        "od-solenoid-short-to-battery-in-5th",
    ] {
        trials.push(variant_trial(
            pick(name),
            &vehicles,
            Variant::LimpDrop,
            "limp-drop",
            "signal",
            "accel_mps2",
        ));
    }
    // A kickdown that goes a gear too deep ends below the gear the schedule asks for (in
    // kickdown-6-3 it skips the 6->4 the case asks for instead).
    trials.push(variant_trial(
        pick("kickdown-5-3"),
        &vehicles,
        Variant::DeepKickdown,
        "deep-kickdown",
        "final_gear",
        "ended in gear",
    ));
    // Test the tester: every check of every fixture under tests/fixtures/failing must fail
    // against the reference TCM (limits set where the bench's real behaviour lies outside).
    let fixtures = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("fixtures/failing");
    let failing = load_paths(&[fixtures]).unwrap_or_else(|e| panic!("fixtures: {e:?}"));
    let fixture_vehicles =
        load_vehicles(&failing).unwrap_or_else(|e| panic!("fixture vehicles: {e:?}"));
    for case in failing {
        let vehicle = fixture_vehicles[&case.vehicle].clone();
        trials.push(Trial::test(format!("checks_fail::{}", case.name), move || {
            let r = run_case(&case, &vehicle, &TcmSpec::Reference(Variant::Reference), "reference").result;
            let passed: Vec<&str> = r.checks.iter().filter(|c| c.passed).map(|c| c.name.as_str()).collect();
            let silent: Vec<&str> = r.checks.iter().filter(|c| !c.passed && c.detail.is_empty()).map(|c| c.name.as_str()).collect();
            if r.error.is_some() || !passed.is_empty() || !silent.is_empty() || r.checks.is_empty() {
                return Err(Failed::from(format!("checks that should fail passed: {passed:?}; failed without a reason: {silent:?}; error: {:?}", r.error)));
            }
            Ok(())
        }));
    }
    // A plant that diverges must end its case in an error verdict naming time and state.
    let errors = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("fixtures/errors");
    let erroring = load_paths(&[errors]).unwrap_or_else(|e| panic!("fixtures: {e:?}"));
    let erroring_vehicles =
        load_vehicles(&erroring).unwrap_or_else(|e| panic!("fixture vehicles: {e:?}"));
    for case in erroring {
        let vehicle = erroring_vehicles[&case.vehicle].clone();
        trials.push(Trial::test(format!("errors::{}", case.name), move || {
            let r = run_case(
                &case,
                &vehicle,
                &TcmSpec::Reference(Variant::Reference),
                "reference",
            )
            .result;
            match (&r.error, r.verdict()) {
                (Some(e), Verdict::Error)
                    if e.contains("plant diverged at t = ") && e.contains("turbine") =>
                {
                    Ok(())
                }
                _ => Err(Failed::from(format!(
                    "expected a divergence error, got {:?}: {:?}",
                    r.verdict(),
                    r.error
                ))),
            }
        }));
    }
    tractor_trials(&mut trials);
    libtest_mimic::run(&args, trials).exit();
}

/// The DCT tractor's cases (cases/tractor/), each its own test against the reference tractor
/// TCU; and the tractor TCU's faulty variants on the seed's drive, each failing the check
/// about what it breaks.
fn tractor_trials(trials: &mut Vec<Trial>) {
    use harness::tractor::run_against_reference;
    use tcm::tractor::TractorVariant;
    let suite = harness::run::suite::load_full_suite(&[shiftbench_tests::cases_dir()])
        .unwrap_or_else(|e| panic!("the bundled cases: {e}"));
    for case in suite.tractor.clone() {
        let pt = suite.powertrains[&case.powertrain].clone();
        trials.push(Trial::test(format!("cases::{}", case.name), move || {
            let run = run_against_reference(&case, &pt, TractorVariant::Reference, "reference");
            if run.result.verdict() == Verdict::Pass {
                Ok(())
            } else {
                Err(Failed::from(describe(&run.result)))
            }
        }));
    }
    let seed = suite
        .tractor
        .iter()
        .find(|c| c.name == "tractor-seed-drive-1-8-1")
        .expect("the tractor's seed drive is bundled")
        .clone();
    let pt = suite.powertrains[&seed.powertrain].clone();
    for (variant, name, check) in [
        (TractorVariant::LateRelease, "late-release", "no stall"),
        (
            TractorVariant::NoPreselect,
            "no-preselect",
            "next gear pre-selected before each handover",
        ),
        (
            TractorVariant::SyncCurrentLow,
            "sync-current-low",
            "reaches 8th",
        ),
    ] {
        let (seed, pt) = (seed.clone(), pt.clone());
        trials.push(Trial::test(
            format!("variants::{name}::{}", seed.name),
            move || {
                let r = run_against_reference(&seed, &pt, variant, name).result;
                if r.checks.iter().any(|c| !c.passed && c.name == check) {
                    Ok(())
                } else {
                    Err(Failed::from(format!(
                        "{name} should fail `{check}`; got {:?}:\n{}",
                        r.verdict(),
                        describe(&r)
                    )))
                }
            },
        ));
    }
}
