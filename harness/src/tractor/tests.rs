//! Unit tests of the tractor case language (every refusal located and saying what was
//! expected) and of the checks on made-up traces (each able to fail).

use std::path::Path;

use super::case::{Mode, TractorCase, TractorCheck, TractorCheckKind, TractorInput};
use super::case_load::{is_tractor_case, load_source};
use super::checks::evaluate;
use super::design::TractorDesign;
use super::signals::{self as sig, TRACTOR_SIGNAL_COUNT};
use super::trace::TractorTrace;
use crate::toml_source::SourceText;

fn powertrain_path() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../cases/vehicles/dct-tractor-powertrain.toml")
}

/// A case file in `cases/tractor/` (so that its powertrain path resolves) with `body` after
/// the header.
fn source(body: &str) -> SourceText {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../cases/tractor/made-up.toml");
    SourceText::new(
        &file,
        format!(
            "[case]\nname = \"made-up\"\npowertrain = \"../vehicles/dct-tractor-powertrain.toml\"\n\
             duration_s = 10.0\n{body}"
        ),
    )
}

const CHECK: &str = "[[check]]\nname = \"c\"\nkind = \"final_gear\"\ngear = 1\n";

fn errors(body: &str) -> Vec<String> {
    let loaded = load_source(&source(body));
    assert!(loaded.case.is_none() || loaded.errors.is_empty());
    loaded.errors.iter().map(|e| e.to_string()).collect()
}

#[test]
fn a_case_loads_with_its_repetitions_expanded_in_time_order() {
    let body = format!(
        "[initial]\nshuttle = \"F\"\nrange = \"H\"\n\
         [[timeline]]\nat_s = 5.0\nset = \"shuttle\"\nvalue = \"R\"\n\
         [[timeline]]\nat_s = 1.0\nset = \"shift\"\nvalue = \"up\"\nevery_s = 2.0\ncount = 3\n{CHECK}"
    );
    let loaded = load_source(&source(&body));
    assert!(loaded.errors.is_empty(), "{:?}", loaded.errors);
    let case: TractorCase = loaded.case.unwrap();
    assert_eq!(case.initial.range, Some(3));
    let times: Vec<f64> = case.timeline.iter().map(|e| e.at_s).collect();
    assert_eq!(times, [1.0, 3.0, 5.0, 5.0]);
    assert_eq!(case.timeline[0].input, TractorInput::Shift { up: true });
    assert_eq!(case.step_s, 0.001);
    assert!(is_tractor_case(source("").text()));
    assert!(!is_tractor_case("[case]\nvehicle = \"x.toml\"\n"));
}

#[test]
fn refusals_are_located_and_say_what_was_expected() {
    let cases: &[(&str, &str, &str)] = &[
        ("[initial]\nshuttle = \"D\"\n", "made-up.toml:6:", "expected one of F, N, R"),
        ("[initial]\nrange = \"X\"\n", "made-up.toml:6:", "C, L, M, H"),
        (
            "[[timeline]]\nat_s = 1.0\nset = \"shutle\"\nvalue = \"F\"\n",
            "made-up.toml:7:",
            "did you mean `shuttle`",
        ),
        (
            "[[timeline]]\nat_s = 11.0\nset = \"shift\"\nvalue = \"up\"\n",
            "made-up.toml:6:",
            "before the case's end",
        ),
        (
            "[[timeline]]\nat_s = 9.0\nset = \"shift\"\nvalue = \"up\"\nevery_s = 1.0\ncount = 3\n",
            "made-up.toml:6:",
            "past the case's end",
        ),
        (
            "[[timeline]]\nat_s = 1.0\nset = \"shift\"\nvalue = \"sideways\"\n",
            "made-up.toml:8:",
            "\"up\" or \"down\"",
        ),
        (
            "[[check]]\nname = \"x\"\nkind = \"ratio_in_gears\"\ntolerance_pct = 1\n",
            "made-up.toml:7:",
            "did you mean `ratio_in_gear`",
        ),
        (
            "[[check]]\nname = \"x\"\nkind = \"synchronization_time\"\n",
            "made-up.toml:5:",
            "max_s",
        ),
        (
            "[[check]]\nname = \"x\"\nkind = \"signal\"\nsignal = \"engine_rmp\"\nmin = 1\n",
            "made-up.toml:8:",
            "did you mean `engine_rpm`",
        ),
        (
            "[[fault]]\npin = \"odd_valv\"\nkind = \"open\"\nfrom_s = 1.0\n",
            "made-up.toml:6:",
            "did you mean `odd_valve`",
        ),
        (
            "[[fault]]\npin = \"odd_valve\"\nkind = \"pin_to_pin\"\nto = \"odd_pressure\"\nfrom_s = 1.0\n",
            "made-up.toml:5:",
            "different kinds of circuit",
        ),
        ("[case2]\n", "made-up.toml:5:", "unknown field `case2`"),
        (
            "[[check]]\nname = \"x\"\nkind = \"signal\"\nsignal = \"engine_rpm\"\nmin = nan\n",
            "made-up.toml:9:",
            "finite",
        ),
        (
            "[[check]]\nname = \"x\"\nkind = \"peak_accel\"\nmax_mps2 = 1\nwindow_s = [2, 11]\n",
            "made-up.toml:9:",
            "the case's duration",
        ),
        (
            "[[fault]]\npin = \"odd_valve\"\nkind = \"open\"\nto = \"even_valv\"\nfrom_s = 1.0\n",
            "made-up.toml:8:",
            "only applies to",
        ),
        (
            "[[timeline]]\nat_s = 1.0\nset = \"shift\"\nvalue = \"up\"\nevery_s = 0.005\ncount = 3\n",
            "made-up.toml:9:",
            "10 ms task",
        ),
    ];
    for (body, at, says) in cases {
        let found = errors(&format!("{body}{CHECK}"));
        assert!(
            found.iter().any(|e| e.contains(at) && e.contains(says)),
            "{body:?}: want {at} ... {says}, got {found:?}"
        );
    }
    let none = errors("");
    assert!(none.iter().any(|e| e.contains("no [[check]]")), "{none:?}");
    let src = SourceText::new(
        source("").path(),
        format!(
            "[case]\nname = \"s\"\npowertrain = \"../vehicles/dct-tractor-powertrain.toml\"\n\
             duration_s = 10.0\nstep_ms = 0.3\n{CHECK}"
        ),
    );
    let e = load_source(&src).errors;
    assert!(
        e.iter()
            .any(|e| e.to_string().contains(":5:") && e.to_string().contains("divides")),
        "{e:?}"
    );
    let long = load_source(&SourceText::new(
        source("").path(),
        format!(
            "[case]\nname = \"s\"\npowertrain = \"../vehicles/dct-tractor-powertrain.toml\"\n\
             duration_s = 3600.0\nstep_ms = 0.05\n{CHECK}"
        ),
    ))
    .errors;
    assert!(
        long.iter()
            .any(|e| e.to_string().contains(":4:") && e.to_string().contains("plant steps")),
        "{long:?}"
    );
    let missing = load_source(&SourceText::new(
        source("").path(),
        format!("[case]\nname = \"s\"\npowertrain = \"nowhere.toml\"\nduration_s = 10.0\n{CHECK}"),
    ))
    .errors;
    assert!(
        missing
            .iter()
            .any(|e| e.to_string().contains(":3:") && e.to_string().contains("no such file")),
        "{missing:?}"
    );
}

/// A made-up trace of `secs` at 10 ms: 1st gear, FWD from 1 s, the engine at `engine(t)`.
fn trace(secs: f64, engine: impl Fn(f64) -> f64) -> TractorTrace {
    let mut t = TractorTrace::default();
    for k in 0..(secs / 0.01) as usize {
        let time = k as f64 * 0.01;
        let mut row = [0.0; TRACTOR_SIGNAL_COUNT];
        row[sig::TIME_S] = time;
        row[sig::SHUTTLE] = if time >= 1.0 { 1.0 } else { 0.0 };
        row[sig::GEAR] = 1.0;
        row[sig::TARGET_GEAR] = 1.0;
        row[sig::RANGE_ENGAGED] = 2.0;
        row[sig::ENGINE_TARGET_RPM] = 2000.0;
        row[sig::ENGINE_RPM] = engine(time);
        t.push(&row);
    }
    t
}

fn case_with(checks: Vec<TractorCheckKind>) -> TractorCase {
    let loaded = load_source(&source(CHECK));
    let mut case = loaded.case.unwrap();
    case.duration_s = 6.0;
    case.checks = checks
        .into_iter()
        .enumerate()
        .map(|(i, kind)| TractorCheck {
            name: format!("check {i}"),
            kind,
        })
        .collect();
    case
}

#[test]
fn checks_fail_on_what_they_are_about() {
    let pt = crate::vehicle_file::load_powertrain(&powertrain_path()).unwrap();
    let design = TractorDesign::of(&pt).unwrap();
    let case = case_with(vec![
        TractorCheckKind::EngineRecovery {
            within_s: 1.0,
            band_pct: 2.0,
        },
        TractorCheckKind::Signal {
            signal: sig::ENGINE_RPM,
            min: Some(1500.0),
            max: None,
            mode: Mode::Always,
            window_s: None,
        },
        TractorCheckKind::Signal {
            signal: sig::ENGINE_RPM,
            min: None,
            max: Some(1000.0),
            mode: Mode::Ever,
            window_s: Some((2.0, 6.0)),
        },
        TractorCheckKind::FinalGear { gear: 2 },
        TractorCheckKind::GearReached { gear: 1 },
        TractorCheckKind::PreselectBeforeHandover,
        TractorCheckKind::RatioInGear { tolerance_pct: 1.0 },
        TractorCheckKind::ShiftTime { max_s: 1.0 },
    ]);
    // The engine dragged down at the engagement and back only 1.5 s later.
    let slow = trace(6.0, |t| {
        if (1.0..2.5).contains(&t) {
            1200.0
        } else {
            2000.0
        }
    });
    let r = evaluate(&case, &slow, &design);
    assert!(!r[0].passed && r[0].measured == "1.49 s", "{:?}", r[0]);
    assert!(r[0].detail.contains("until 2.49 s"), "{}", r[0].detail);
    assert!(!r[1].passed && r[1].detail.contains("1200"), "{:?}", r[1]);
    assert!(!r[2].passed, "never as low as 1000 in [2, 6] s: {:?}", r[2]);
    assert!(!r[3].passed && r[4].passed);
    assert!(!r[5].passed && r[5].measured == "no handover");
    // Standing still: no steady gear to hold a ratio to.
    assert!(
        !r[6].passed && r[6].measured == "no steady gear",
        "{:?}",
        r[6]
    );
    assert!(!r[7].passed && r[7].measured == "no shift", "{:?}", r[7]);
    // In F from the first row: that is the engagement (the TCU starts in neutral).
    let from_start = {
        let t = trace(6.0, |t| if t < 1.2 { 1200.0 } else { 2000.0 });
        let mut f = TractorTrace::default();
        for i in 0..t.len() {
            let mut row = [0.0; TRACTOR_SIGNAL_COUNT];
            for (c, v) in row.iter_mut().enumerate() {
                *v = t.column(c)[i];
            }
            row[sig::SHUTTLE] = 1.0;
            f.push(&row);
        }
        f
    };
    let r = evaluate(&case, &from_start, &design);
    assert!(!r[0].passed && r[0].measured == "1.19 s", "{:?}", r[0]);
    // Back within 0.5 s: the recovery passes.
    let quick = trace(6.0, |t| {
        if (1.0..1.5).contains(&t) {
            1200.0
        } else {
            2000.0
        }
    });
    let r = evaluate(&case, &quick, &design);
    assert!(r[0].passed, "{:?}", r[0]);
    assert!(!r[2].passed && !r[1].passed);
}

#[test]
fn the_design_gives_every_gear_its_ratio_and_shaft() {
    let pt = crate::vehicle_file::load_powertrain(&powertrain_path()).unwrap();
    let d = TractorDesign::of(&pt).unwrap();
    // The vehicle file's design: main 2.872 x range M 3.1 x final drive 21.2.
    let first_m = d.ratio(false, 1, 2).unwrap();
    assert!((first_m - 2.872 * 3.1 * 21.2).abs() < 1e-9, "{first_m}");
    assert!(
        d.ratio(true, 1, 2).unwrap() < 0.0,
        "reverse turns the axle backward"
    );
    assert_eq!(d.clutch_of(1), 2);
    assert_eq!(d.clutch_of(2), 3);
    let odd: Vec<u8> = d.gears_on(2).map(|(g, _, _)| g).collect();
    assert_eq!(odd, [1, 3, 5, 7]);
}

/// The reference tractor TCU in process, as if on its own clock: paced, and once (at task
/// `stall_at`) slow to answer by `stall`.
struct SlowPaced {
    inner: Box<dyn super::TractorLink>,
    tasks: usize,
    stall_at: usize,
    stall: std::time::Duration,
    polls: usize,
}

impl super::TractorLink for SlowPaced {
    fn task(
        &mut self,
        inputs: &contract::tractor::TcuInputs,
    ) -> Result<contract::tractor::TcuOutputs, crate::link::LinkError> {
        if self.tasks == self.stall_at {
            std::thread::sleep(self.stall);
        }
        self.tasks += 1;
        self.inner.task(inputs)
    }
    fn paced(&self) -> bool {
        true
    }
    fn poll(&mut self) -> Result<Option<contract::tractor::TcuOutputs>, crate::link::LinkError> {
        self.polls += 1;
        Ok(None)
    }
}

#[test]
fn a_paced_run_keeps_the_wall_clock_and_too_many_overruns_make_it_invalid() {
    let pt = crate::vehicle_file::load_powertrain(&powertrain_path()).unwrap();
    let mut text = source(CHECK).text().to_string();
    text = text.replace("duration_s = 10.0", "duration_s = 0.5");
    let loaded = load_source(&SourceText::new(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("../cases/tractor/made-up.toml"),
        text,
    ));
    let case = loaded.case.unwrap_or_else(|| panic!("{:?}", loaded.errors));
    let reference = || {
        crate::run::tcm_spec::TcmSpec::parse("reference")
            .unwrap()
            .tractor_link()
            .unwrap()
    };
    let link = |stall_ms| SlowPaced {
        inner: reference(),
        tasks: 0,
        stall_at: 10,
        stall: std::time::Duration::from_millis(stall_ms),
        polls: 0,
    };
    let limits = crate::run::interrupt::Limits::default();
    // A stall of 30 ms at 0.1 s: the steps after it are late by whole periods.
    let mut slow = link(30);
    let started = std::time::Instant::now();
    let run = super::run::run_tractor_case_stoppable(&case, &pt, &mut slow, "t", &limits, 0);
    // Paced: step 499 is due 499 ms after the clock starts.
    assert!(started.elapsed() >= std::time::Duration::from_millis(499));
    let rt = run.result.real_time.clone().expect("paced");
    assert_eq!(rt.steps, 500);
    assert!(rt.overruns >= 20, "{rt:?}");
    assert!(
        // The stall makes the step after 0.1 s late for sure (the shared machine may make
        // one late sooner).
        rt.first_overrun_s.is_some_and(|t| t <= 0.11),
        "{rt:?}"
    );
    let e = run.result.error.clone().unwrap_or_default();
    assert!(e.starts_with("invalid bench run: "), "{e}");
    // The commands between tasks are asked for at every step that is not a task.
    assert_eq!(slow.polls, 500 - 50);
    // The same run with room for its overruns is valid, and its checks judge it.
    let mut slow = link(30);
    let run = super::run::run_tractor_case_stoppable(&case, &pt, &mut slow, "t", &limits, 10_000);
    assert!(run.result.error.is_none(), "{:?}", run.result.error);
    assert!(run.result.checks.iter().all(|c| c.passed));
    // In process and unpaced: no real-time figures at all.
    let run = super::run_tractor_case(&case, &pt, reference().as_mut(), "t");
    assert!(run.result.real_time.is_none());
}
