//! Release-to-release comparison: the bundled suite run against the reference TCM and against
//! the faulty variants that stand for calibration regressions, each kept as a results store
//! and compared with the reference's. The reference against itself is clean; every
//! regression is flagged and its metric named.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use harness::compare::{compare, Comparison, Finding, Severity, Tolerances};
use harness::run::interrupt::Interrupt;
use harness::run::suite::{load_suite, run_suite, SuiteOptions, TraceFormat};
use harness::run::tcm_spec::{TcmChoice, TcmSpec};
use harness::store::staging::RunMeta;
use harness::store::{load_store, Staging, Store};
use tcm::Variant;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The bundled suite against `variant`, kept as a store under the target directory.
fn run_store(variant: Variant) -> Store {
    let (cases, vehicles) = load_suite(&[root().join("cases")]).expect("bundled cases load");
    let name = if variant == Variant::Reference {
        "reference".to_string()
    } else {
        format!("reference:{}", variant.name())
    };
    let dir = std::env::temp_dir().join(format!(
        "shiftbench-compare-{}-{}",
        std::process::id(),
        if variant == Variant::Reference {
            "reference"
        } else {
            variant.name()
        }
    ));
    let staging = Staging::create(&dir).unwrap();
    let opts = SuiteOptions {
        tcm: TcmSpec::new(TcmChoice::Reference(variant), || unreachable!()),
        tcm_name: name.clone(),
        jobs: 2,
        trace_dirs: vec![staging.traces_dir()],
        trace_format: TraceFormat::None,
        progress: false,
        interrupt: Interrupt::default(),
        case_timeout: None,
        retries: 0,
    };
    let results = run_suite(&cases, &vehicles, &opts);
    let meta = RunMeta {
        tcm: name,
        tcm_identity: None,
        interrupted_by_signal: None,
    };
    staging.finish(&cases, &results, &meta).unwrap();
    let store = load_store(&dir).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    store
}

fn reference() -> &'static Store {
    static STORE: OnceLock<Store> = OnceLock::new();
    STORE.get_or_init(|| run_store(Variant::Reference))
}

fn against(variant: Variant) -> Comparison {
    compare(reference(), &run_store(variant), &Tolerances::default())
}

/// The comparison's regressions of `metric`.
fn regressions_of<'c>(c: &'c Comparison, metric: &str) -> Vec<&'c Finding> {
    c.regressions().filter(|f| f.metric == metric).collect()
}

/// The metrics the comparison's regressions name.
fn regressed_metrics(c: &Comparison) -> Vec<String> {
    let mut m: Vec<String> = c.regressions().map(|f| f.metric.clone()).collect();
    m.sort();
    m.dedup();
    m
}

#[test]
fn the_reference_against_itself_is_clean() {
    let c = compare(
        reference(),
        &run_store(Variant::Reference),
        &Tolerances::default(),
    );
    assert_eq!(c.cases.len(), 40);
    assert!(c.findings.is_empty(), "{:?}", c.findings);
}

#[test]
fn shift_lines_25_percent_higher_are_named_by_the_shift_speed() {
    let c = against(Variant::HighShiftLines);
    let speed = regressions_of(&c, "vehicle_speed_kph_at_command");
    assert!(speed.len() >= 10, "{:?}", regressed_metrics(&c));
    // The 1->2 of the light launch moves by the lines' 25 % (the speed at command follows).
    let light = speed
        .iter()
        .find(|f| f.case == "upshift-1-6-light" && f.subject == "shift 1->2 #1")
        .expect("the light 1->2 is flagged");
    let ratio = light.candidate.unwrap() / light.baseline.unwrap();
    assert!((ratio - 1.25).abs() < 0.06, "1->2 speed moved {ratio}x");
}

#[test]
fn a_2_6_pressure_gain_30_percent_high_is_named_on_the_shifts_it_applies_in() {
    let c = against(Variant::B26PressureHigh);
    let phase: Vec<_> = c
        .regressions()
        .filter(|f| f.metric.ends_with("_phase_s") || f.metric == "shift_time_s")
        .collect();
    assert!(!phase.is_empty(), "{:?}", regressed_metrics(&c));
    // The 2-6 brake comes on in 1->2, 5->6 and limp home's 4->6 (and off in 2->3, 6->5,
    // 6->4); the flagged shifts are those.
    for f in &phase {
        let on_b26 = [
            "1->2", "5->6", "4->6", "2->3", "6->5", "3->2", "2->1", "6->4", "4->2", "3->1",
        ]
        .iter()
        .any(|s| f.subject.contains(s));
        assert!(
            on_b26,
            "{} {} moved without the 2-6 brake in it",
            f.case, f.subject
        );
    }
}

#[test]
fn a_kickdown_to_the_wrong_gear_is_a_new_shift_and_a_failed_case() {
    let c = against(Variant::DeepKickdown);
    let kd: Vec<_> = c.of_case("kickdown-5-3").collect();
    assert!(
        kd.iter().any(|f| f.severity == Severity::Regression
            && f.subject.starts_with("shift ")
            && f.message.starts_with("new:")),
        "{kd:?}"
    );
}

#[test]
fn a_shorter_torque_phase_ramp_is_named_by_the_torque_phase() {
    let c = against(Variant::ShortTorquePhase);
    let torque = regressions_of(&c, "torque_phase_s");
    assert!(torque.len() >= 10, "{:?}", regressed_metrics(&c));
    // Shorter, not longer.
    assert!(torque
        .iter()
        .all(|f| f.candidate.unwrap() < f.baseline.unwrap()));
    // The absolute suite fails it in one case only (the light 1->6's ratio-progress check);
    // the comparison flags it in 26.
    let verdicts: Vec<&str> = c
        .findings
        .iter()
        .filter(|f| f.subject == "verdict")
        .map(|f| f.case.as_str())
        .collect();
    assert_eq!(verdicts, ["upshift-1-6-light"]);
    let cases_flagged = c
        .cases
        .iter()
        .filter(|(n, _)| c.of_case(n).any(|f| f.severity == Severity::Regression))
        .count();
    assert!(cases_flagged >= 20, "{cases_flagged}");
}

#[test]
fn no_engine_torque_reduction_is_named_by_the_output_torque_swell() {
    let c = against(Variant::NoTorqueReduction);
    let swell = regressions_of(&c, "output_torque_swell_nm");
    assert!(swell.len() >= 5, "{:?}", regressed_metrics(&c));
    // Larger, on upshifts only (the reduction acts in a power-on upshift's inertia phase).
    for f in &swell {
        assert!(f.candidate.unwrap() > f.baseline.unwrap(), "{f:?}");
        let (from, to) = f
            .subject
            .trim_start_matches("shift ")
            .split_once("->")
            .unwrap();
        let to = to.split_whitespace().next().unwrap();
        assert!(to > from, "{} {} is not an upshift", f.case, f.subject);
    }
}

#[test]
fn wider_bands_from_a_tolerance_file_hide_what_they_allow() {
    let c = against(Variant::ShortTorquePhase);
    let wide = harness::toml_source::SourceText::new(
        Path::new("wide.toml"),
        "[metrics.torque_phase_s]\nabs = 1.0\n",
    );
    let tol = Tolerances::parse(&wide).unwrap();
    let store = run_store(Variant::ShortTorquePhase);
    let relaxed = compare(reference(), &store, &tol);
    assert!(c.regressions().any(|f| f.metric == "torque_phase_s"));
    assert!(!relaxed.regressions().any(|f| f.metric == "torque_phase_s"));
}

#[test]
fn a_case_files_own_tolerances_widen_its_bands_only() {
    // `[tolerances.torque_phase_s] abs = 1.0` in upshift-1-6-light's case file: the record
    // of the run carries it (and reads back from the store's JSON), and the comparison
    // holds that case's torque phases to it while every other case keeps the default.
    let mut store = run_store(Variant::ShortTorquePhase);
    let case = "upshift-1-6-light";
    let record = store.cases.iter_mut().find(|r| r.name == case).unwrap();
    record.tolerances.insert(
        "torque_phase_s".into(),
        harness::compare::tolerance::Band { abs: 1.0, rel: 0.0 },
    );
    let json = serde_json::to_string(&*record).unwrap();
    let back: harness::store::record::CaseRecord = serde_json::from_str(&json).unwrap();
    assert_eq!(&back, &*record);
    let c = compare(reference(), &store, &Tolerances::default());
    let torque = |f: &&harness::compare::Finding| f.metric == "torque_phase_s";
    assert!(!c
        .of_case(case)
        .filter(|f| f.severity == Severity::Regression)
        .any(|f| torque(&f)));
    assert!(c.regressions().filter(torque).any(|f| f.case != case));
}
