//! Valid files produce the expected model values (units converted, defaults applied,
//! matrices expanded).

use std::f64::consts::PI;

use super::{fixtures, inline_file, load_ok, HEADER};
use crate::case::load_paths;
use crate::case::model::{
    Action, BoundMode, CheckKind, Input, Phase, PhaseWindow, Prndl, ShiftSel, Trigger, Window,
};
use crate::signals::ENGINE_RPM;

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-9
}

fn shift(from: i8, to: i8, occurrence: u32) -> ShiftSel {
    ShiftSel {
        from,
        to,
        occurrence,
    }
}

#[test]
fn complete_case_parses_to_the_model() {
    let dir = fixtures();
    let cases = load_paths(std::slice::from_ref(&dir)).expect("fixture loads");
    assert_eq!(cases.len(), 1, "the vehicles directory is skipped");
    let case = &cases[0];
    let file = dir.join("upshift-1-6-light.toml");
    assert_eq!(case.name, "upshift-1-6-light");
    assert_eq!(case.description, "1->6 at 25 % throttle");
    assert_eq!(case.source, file);
    assert_eq!(case.vehicle, dir.join("vehicles/seed-6at.toml"));
    assert_eq!(case.duration_s, 40.0);
    assert_eq!(case.step_s, Some(0.0005));
    assert_eq!(case.tags, ["seed", "upshift"]);
    assert!(case.matrix_point.is_empty());

    let i = &case.initial;
    assert!(close(i.speed_mps, 10.0));
    assert_eq!((i.gear, i.prndl, i.tft_c), (2, Prndl::Neutral, 40.0));
    assert!(close(i.grade_frac, 0.05) && close(i.throttle_frac, 0.1));

    let t = &case.timeline;
    assert_eq!(t.len(), 5);
    assert!(matches!(t[0].trigger, Trigger::At { time_s } if time_s == 1.0));
    assert_eq!(
        t[0].action,
        Action::Set {
            input: Input::Throttle,
            value: 0.25
        }
    );
    assert_eq!(t[0].location, format!("{}:18:1", file.display()));
    match &t[1].trigger {
        Trigger::When { condition, delay_s } => {
            assert_eq!(condition.source(), "gear == 3 && vehicle_speed_kph > 50");
            assert_eq!(*delay_s, 0.5);
        }
        other => panic!("{other:?}"),
    }
    match t[1].action {
        Action::Ramp {
            input: Input::EngineSpeed,
            to,
            duration_s,
        } => assert!(close(to, 100.0 * PI) && duration_s == 2.0),
        ref other => panic!("{other:?}"),
    }
    assert_eq!(t[2].action, Action::Lever(Prndl::Drive));
    assert_eq!(t[3].action, Action::EngineTorqueSource);
    assert_eq!(
        t[4].action,
        Action::Set {
            input: Input::BrakeSwitch,
            value: 1.0
        }
    );

    let c = &case.checks;
    assert_eq!(c.len(), 11);
    assert_eq!(c[0].name, "1-2 commanded");
    assert_eq!(c[0].location, format!("{}:43:1", file.display()));
    let window = |start_s, end_s| Window { start_s, end_s };
    match &c[0].kind {
        CheckKind::ShiftOccurs {
            shift: s,
            window: w,
        } => {
            assert_eq!((*s, *w), (shift(1, 2, 2), window(0.0, 10.5)))
        }
        other => panic!("{other:?}"),
    }
    match &c[1].kind {
        CheckKind::ShiftTime { shift: s, max_s } => {
            assert_eq!((*s, *max_s), (shift(1, 2, 1), 0.8))
        }
        other => panic!("{other:?}"),
    }
    match &c[2].kind {
        CheckKind::Phases {
            shift: s,
            order,
            windows,
        } => {
            assert_eq!(*s, shift(2, 3, 1));
            assert_eq!(*order, [Phase::Fill, Phase::Inertia, Phase::End]);
            let pw = |phase, min_s, max_s| PhaseWindow {
                phase,
                min_s,
                max_s,
            };
            assert_eq!(
                *windows,
                [pw(Phase::Fill, 0.0, 0.3), pw(Phase::Inertia, 0.1, 0.6)]
            );
        }
        other => panic!("{other:?}"),
    }
    match &c[3].kind {
        CheckKind::PhaseAgreement {
            shift: s,
            tolerance_s,
        } => {
            assert_eq!(*s, shift(2, 0, 1));
            assert!(close(*tolerance_s, 0.02));
        }
        other => panic!("{other:?}"),
    }
    match &c[4].kind {
        CheckKind::SpeedRatio {
            window: w,
            tolerance_frac,
            min_toss_rad_s,
        } => {
            assert_eq!(*w, Some(window(5.0, 40.0)));
            assert!(close(*tolerance_frac, 0.02));
            assert!(close(*min_toss_rad_s, 200.0 * PI / 30.0));
        }
        other => panic!("{other:?}"),
    }
    match &c[5].kind {
        CheckKind::Flare {
            shift: s,
            max_rad_s,
        } => {
            assert_eq!(*s, Some(shift(3, 4, 1)));
            assert!(close(*max_rad_s, 5.0 * PI));
        }
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        c[6].kind,
        CheckKind::TieUp { shift: None, max_nm } if max_nm == 80.0
    ));
    assert!(matches!(
        c[7].kind,
        CheckKind::PeakJerk { window: None, max_mps3 } if max_mps3 == 10.0
    ));
    assert!(matches!(
        c[8].kind,
        CheckKind::PeakAccel { window: Some(w), max_mps2 } if w == window(1.0, 2.0) && max_mps2 == 4.0
    ));
    assert!(matches!(c[9].kind, CheckKind::FinalGear { gear: -1 }));
    match &c[10].kind {
        CheckKind::Bounds {
            signal,
            min,
            max,
            mode,
            window,
        } => {
            assert_eq!(*signal, ENGINE_RPM);
            assert_eq!((*min, *max), (Some(500.0), Some(6500.0)));
            assert_eq!((*mode, *window), (BoundMode::Always, None));
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn defaults_apply_when_optional_tables_are_absent() {
    let cases = load_ok(HEADER);
    let case = &cases[0];
    assert_eq!(case.name, "t");
    assert_eq!(case.description, "");
    assert_eq!(case.step_s, None);
    assert!(case.timeline.is_empty() && case.checks.is_empty() && case.tags.is_empty());
    let i = &case.initial;
    assert_eq!(
        (
            i.speed_mps,
            i.gear,
            i.prndl,
            i.tft_c,
            i.grade_frac,
            i.throttle_frac
        ),
        (0.0, 1, Prndl::Drive, 80.0, 0.0, 0.0)
    );
}

#[test]
fn matrix_expands_to_named_points_with_values() {
    let src = format!(
        "{HEADER}\n[matrix]\ntft_c = [-20, 90]\nthrottle_pct = [15, 40.5]\n\n\
         [initial]\ntft_c = \"$tft_c\"\n\n\
         [[timeline]]\nat_s = 1\nset = \"throttle_pct\"\nvalue = \"$throttle_pct\"\n"
    );
    let cases = load_ok(&src);
    let names: Vec<&str> = cases.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "t[tft_c=-20,throttle_pct=15]",
            "t[tft_c=-20,throttle_pct=40.5]",
            "t[tft_c=90,throttle_pct=15]",
            "t[tft_c=90,throttle_pct=40.5]",
        ]
    );
    let last = &cases[3];
    assert_eq!(
        last.matrix_point,
        [
            ("tft_c".to_string(), 90.0),
            ("throttle_pct".to_string(), 40.5)
        ]
    );
    assert_eq!(last.initial.tft_c, 90.0);
    assert_eq!(
        last.timeline[0].action,
        Action::Set {
            input: Input::Throttle,
            value: 0.405
        }
    );
    assert!(cases.iter().all(|c| c.source == inline_file()));
}

#[test]
fn integers_are_accepted_where_floats_are_expected() {
    let src = format!("{HEADER}[initial]\nspeed_kph = 0\ngrade_pct = -3\n");
    let cases = load_ok(&src);
    assert_eq!(cases[0].initial.grade_frac, -0.03);
}

#[test]
fn a_profile_converts_its_values_and_keeps_its_times() {
    let src = format!(
        "{HEADER}[[timeline]]\nat_s = 1\nprofile = \"engine_rpm\"\n\
         points = [[0, 700], [0.5, 1200], [2, 2000]]\n"
    );
    let cases = load_ok(&src);
    let Action::Profile { input, points } = &cases[0].timeline[0].action else {
        panic!("expected a profile");
    };
    assert_eq!(*input, Input::EngineSpeed);
    let rad = |rpm: f64| rpm * PI / 30.0;
    assert_eq!(points.len(), 3);
    assert!(close(points[1].0, 0.5) && close(points[1].1, rad(1200.0)));
    assert!(close(points[2].0, 2.0) && close(points[2].1, rad(2000.0)));
}

#[test]
fn the_calibrators_checks_parse_to_si() {
    use crate::case::model::CheckKind;
    let cases = load_ok(&format!(
        "{HEADER}[[check]]\nname = \"a\"\nkind = \"shift_speed\"\nfrom = 1\nto = 2\nmax_kph = 36\n\
         [[check]]\nname = \"b\"\nkind = \"ratio_progress\"\nmax_reversal_pct = 5\n\
         [[check]]\nname = \"c\"\nkind = \"torque_excursion\"\nfrom = 4\nto = 5\nmax_swell_pct = 50\n"
    ));
    let kinds: Vec<&CheckKind> = cases[0].checks.iter().map(|c| &c.kind).collect();
    assert!(matches!(
        kinds[0],
        CheckKind::ShiftSpeed { min_mps: None, max_mps: Some(v), .. } if (*v - 10.0).abs() < 1e-12
    ));
    assert!(matches!(
        kinds[1],
        CheckKind::RatioProgress { shift: None, max_reversal_frac } if (*max_reversal_frac - 0.05).abs() < 1e-12
    ));
    assert!(matches!(
        kinds[2],
        CheckKind::TorqueExcursion {
            shift: Some(_),
            max_swell_frac: Some(_),
            max_dip_frac: None
        }
    ));
}

#[test]
fn a_case_files_tolerances_are_its_own_bands_by_metric() {
    let cases = load_ok(&format!(
        "{HEADER}[tolerances.shift_time_s]\nabs = 0.08\n[tolerances.flare_rpm]\nrel = 0.3\nabs = 40\n"
    ));
    let t = &cases[0].tolerances;
    assert_eq!(t.len(), 2);
    assert!(close(t["shift_time_s"].abs, 0.08) && close(t["shift_time_s"].rel, 0.0));
    assert!(close(t["flare_rpm"].abs, 40.0) && close(t["flare_rpm"].rel, 0.3));
    assert!(load_ok(HEADER)[0].tolerances.is_empty());
}
