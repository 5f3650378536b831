//! The verdicts do not depend on the plant step: every bundled case also passes at 0.5 ms
//! and at 2 ms (the default is 1 ms). A model whose physics leaned on one step size (an
//! explicit stiff spring, a friction law tuned to the step) would fail here.

use harness::case::load_paths;
use harness::result::Verdict;
use harness::run::case_run::run_case;
use harness::run::suite::load_vehicles;
use harness::run::tcm_spec::TcmSpec;
use tcm::Variant;

#[test]
fn every_bundled_case_passes_at_half_and_double_the_step() {
    let cases = load_paths(&[shiftbench_tests::cases_dir()]).expect("cases load");
    let vehicles = load_vehicles(&cases).expect("vehicles load");
    let spec = TcmSpec::Reference(Variant::Reference);
    let mut failures = Vec::new();
    for step_s in [0.0005, 0.002] {
        for case in &cases {
            let mut case = case.clone();
            case.step_s = Some(step_s);
            let r = run_case(&case, &vehicles[&case.vehicle], &spec, "reference").result;
            if r.verdict() != Verdict::Pass {
                let failed: Vec<String> = r
                    .checks
                    .iter()
                    .filter(|c| !c.passed)
                    .map(|c| format!("{}: {} vs {}", c.name, c.measured, c.limit))
                    .collect();
                failures.push(format!(
                    "{} at {} ms: {:?} {:?}",
                    case.name,
                    step_s * 1e3,
                    r.error,
                    failed
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}
