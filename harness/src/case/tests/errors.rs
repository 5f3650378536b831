//! One test per error class: each asserts the line, column and message (the file is checked
//! by `only_error`).

use super::{load_err, only_error, render, HEADER};

fn src(body: &str) -> String {
    format!("{HEADER}{body}")
}

const SHIFT_TIME: &str = "[[check]]\nname = \"t\"\nkind = \"shift_time\"\nfrom = 1\nto = 2\n";

#[test]
fn unknown_key_at_top_level() {
    assert_eq!(
        only_error(&src("[[chek]]\nname = \"x\"\n")),
        (
            5,
            3,
            "unknown key `chek` at top level; expected one of: case, initial, timeline, \
             fault, check, matrix, tolerances; did you mean `check`?"
                .into()
        )
    );
}

#[test]
fn unknown_key_in_initial() {
    assert_eq!(
        only_error(&src("[initial]\ngera = 2\n")),
        (
            6,
            1,
            "unknown key `gera` in [initial]; expected one of: speed_kph, gear, prndl, tft_c, \
             grade_pct, throttle_pct; did you mean `gear`?"
                .into()
        )
    );
}

#[test]
fn unknown_key_in_timeline() {
    let body = "[[timeline]]\nat_s = 1\nset = \"throttle_pct\"\n  vaule = 3\n";
    assert_eq!(
        only_error(&src(body)),
        (
            8,
            3,
            "unknown key `vaule` in [[timeline]] #1; expected one of: at_s, when, delay_s, \
             set, ramp, lever, engine, uds, value, to, over_s, profile, points; did you mean \
             `value`?"
                .into()
        )
    );
}

#[test]
fn unknown_key_in_check_lists_the_kinds_keys() {
    let body = "[[check]]\nname = \"flare 3-4\"\nkind = \"flare\"\nmax_rpm = 100\n\
                windw_s = [0, 1]\n";
    assert_eq!(
        only_error(&src(body)),
        (
            9,
            1,
            "unknown key `windw_s` in [[check]] \"flare 3-4\"; expected one of: name, kind, \
             from, to, occurrence, max_rpm"
                .into()
        )
    );
}

#[test]
fn wrong_type() {
    assert_eq!(
        only_error(&src("[initial]\ngear = true\n")),
        (
            6,
            8,
            "wrong type for `gear` in [initial]: expected a number or a \"$variable\", found \
             boolean `true`"
                .into()
        )
    );
    let text =
        "[case]\nname = \"t\"\nvehicle = \"vehicles/seed-6at.toml\"\nduration_s = \"forty\"\n";
    assert_eq!(
        only_error(text),
        (
            4,
            14,
            "invalid value for `duration_s` in [case]: expected a number or a \"$variable\", \
             found string \"forty\""
                .into()
        )
    );
}

#[test]
fn toml_syntax_error_is_one_line() {
    let (line, col, message) = only_error(&src("[initial]\ngear = \n"));
    assert_eq!((line, col), (6, 8));
    assert!(message.starts_with("TOML syntax error: "), "{message}");
    assert!(!message.contains('\n'));
}

#[test]
fn missing_required_key_is_reported_at_the_table() {
    assert_eq!(
        only_error(&src(SHIFT_TIME)),
        (
            5,
            1,
            "[[check]] \"t\" is missing required key `max_s` (for kind `shift_time`)".into()
        )
    );
    assert_eq!(
        only_error("[case]\nname = \"t\"\nduration_s = 1\n"),
        (1, 1, "[case] is missing required key `vehicle`".into())
    );
}

#[test]
fn unknown_kind() {
    let body = "[[check]]\nname = \"f\"\nkind = \"flair\"\n";
    assert_eq!(
        only_error(&src(body)),
        (
            7,
            8,
            "unknown check kind `flair`; expected one of: shift_occurs, shift_time, phases, \
             phase_agreement, speed_ratio, flare, tie_up, peak_jerk, peak_accel, final_gear, \
             signal, dtc, shift_speed, ratio_progress, torque_excursion; did you mean `flare`?"
                .into()
        )
    );
}

#[test]
fn key_not_applying_to_the_kind() {
    let body = format!("{SHIFT_TIME}max_s = 1\nmax_rpm = 10\n");
    assert_eq!(
        only_error(&src(&body)),
        (
            11,
            1,
            "key `max_rpm` does not apply to a check of kind `shift_time`; it takes: from, to, \
             occurrence, max_s"
                .into()
        )
    );
}

fn when(condition: &str) -> String {
    src(&format!(
        "[[timeline]]\nwhen = \"{condition}\"\nset = \"throttle_pct\"\nvalue = 0\n"
    ))
}

#[test]
fn unknown_signal_in_when_points_at_the_identifier() {
    // `when = "` is 8 characters; the identifier starts 13 characters into the condition.
    assert_eq!(
        only_error(&when("gear == 3 && vehicle_sped_kph > 50")),
        (
            6,
            22,
            "unknown signal `vehicle_sped_kph`; did you mean `vehicle_speed_kph`?".into()
        )
    );
}

#[test]
fn unknown_signal_in_signal_check() {
    let body = "[[check]]\nname = \"s\"\nkind = \"signal\"\nsignal = \"engine_rp\"\nmax = 1\n\
                mode = \"never\"\n";
    assert_eq!(
        only_error(&src(body)),
        (
            8,
            10,
            "unknown signal `engine_rp`; did you mean `engine_rpm`?".into()
        )
    );
}

#[test]
fn expression_syntax_error() {
    assert_eq!(
        only_error(&when("gear = 3")),
        (6, 14, "unexpected `=`; compare with `==`".into())
    );
}

#[test]
fn non_boolean_condition() {
    assert_eq!(
        only_error(&when("gear + 1")),
        (6, 9, "expected a condition such as `gear == 3`".into())
    );
    assert_eq!(
        only_error(&when("gear && 3")),
        (
            6,
            9,
            "`&&` needs a condition on each side, found a number".into()
        )
    );
}

fn window(w: &str) -> String {
    src(&format!(
        "[[check]]\nname = \"w\"\nkind = \"peak_jerk\"\nmax_mps3 = 5\nwindow_s = {w}\n"
    ))
}

#[test]
fn impossible_window_end_after_duration() {
    assert_eq!(
        only_error(&window("[5, 50]")),
        (
            9,
            12,
            "impossible window `window_s` = [5, 50]: the end is after duration_s = 40 \
             (needs 0 <= start < end <= duration_s)"
                .into()
        )
    );
}

#[test]
fn impossible_window_start_not_before_end() {
    assert_eq!(
        only_error(&window("[5, 5]")),
        (
            9,
            12,
            "impossible window `window_s` = [5, 5]: the start must be before the end \
             (needs 0 <= start < end <= duration_s)"
                .into()
        )
    );
}

#[test]
fn out_of_range_input_value() {
    let body = "[[timeline]]\nat_s = 1\nset = \"throttle_pct\"\nvalue = 120\n";
    assert_eq!(
        only_error(&src(body)),
        (
            8,
            9,
            "`value` = 120 for `throttle_pct` is out of range 0..=100".into()
        )
    );
}

#[test]
fn brake_switch_cannot_be_ramped() {
    let body = "[[timeline]]\nat_s = 1\nramp = \"brake_switch\"\nto = 1\nover_s = 1\n";
    assert_eq!(
        only_error(&src(body)),
        (
            7,
            8,
            "`brake_switch` is a switch: it can be `set` to 0 or 1, not ramped".into()
        )
    );
}

#[test]
fn duplicate_check_name() {
    let check = "[[check]]\nname = \"j\"\nkind = \"peak_jerk\"\nmax_mps3 = 5\n";
    assert_eq!(
        only_error(&src(&format!("{check}{check}"))),
        (
            10,
            8,
            "duplicate check name `j`; the first is at line 6, column 8".into()
        )
    );
}

#[test]
fn missing_vehicle_file() {
    let text = "[case]\nname = \"t\"\nvehicle = \"vehicles/nope.toml\"\nduration_s = 1\n";
    let (line, col, message) = only_error(text);
    assert_eq!((line, col), (3, 11));
    assert!(
        message.starts_with("vehicle file `vehicles/nope.toml` not found (looked for "),
        "{message}"
    );
}

#[test]
fn undeclared_matrix_variable() {
    let body = "[matrix]\nthrottle = [10]\n\n[initial]\nthrottle_pct = \"$throttle\"\n\
                tft_c = \"$throtle\"\n";
    assert_eq!(
        only_error(&src(body)),
        (
            10,
            9,
            "undeclared matrix variable `$throtle`; [matrix] declares: throttle; \
             did you mean `throttle`?"
                .into()
        )
    );
    assert_eq!(
        only_error(&src("[initial]\ntft_c = \"$t\"\n")),
        (
            6,
            9,
            "undeclared matrix variable `$t`: this file has no [matrix] table".into()
        )
    );
}

#[test]
fn unused_matrix_variable() {
    assert_eq!(
        only_error(&src("[matrix]\ntft = [1, 2]\n")),
        (
            6,
            1,
            "matrix variable `tft` is never used; use it as \"$tft\" or remove it".into()
        )
    );
}

#[test]
fn per_point_errors_name_the_point_once() {
    let body = "[matrix]\nthrottle = [50, 120]\n\n[[timeline]]\nat_s = 1\nset = \"throttle_pct\"\n\
                value = \"$throttle\"\n[[timeline]]\nat_s = 99\nlever = \"N\"\n";
    let errors = load_err(&src(body));
    let got: Vec<_> = errors
        .iter()
        .map(|e| (e.line, e.col, e.message.as_str()))
        .collect();
    assert_eq!(
        got,
        [
            (
                11,
                9,
                "`value` = 120 for `throttle_pct` is out of range 0..=100 \
                 (at matrix point [throttle=120])"
            ),
            (
                13,
                8,
                "`at_s` = 99 is not before the end of the case (duration_s = 40)"
            ),
        ],
        "{}",
        render(&errors)
    );
}

#[test]
fn too_many_matrix_points() {
    let values: Vec<String> = (0..40).map(|i| i.to_string()).collect();
    let list = values.join(", ");
    let body = format!(
        "[matrix]\na = [{list}]\nb = [{list}]\n[initial]\ntft_c = \"$a\"\nthrottle_pct = \"$b\"\n"
    );
    assert_eq!(
        only_error(&src(&body)),
        (
            5,
            1,
            "[matrix] expands to 1600 points; at most 1000 are allowed".into()
        )
    );
}

#[test]
fn both_at_s_and_when() {
    let body = "[[timeline]]\nat_s = 1\nwhen = \"gear == 2\"\nlever = \"N\"\n";
    assert_eq!(
        only_error(&src(body)),
        (
            7,
            1,
            "[[timeline]] #1 has both `at_s` and `when`; give exactly one trigger".into()
        )
    );
}

#[test]
fn many_errors_are_collected_in_order() {
    let body = "[initial]\ngear = 9\nprndl = \"X\"\n\n[[timeline]]\nset = \"throttle_pct\"\n\
                value = 10\n\n[[check]]\nname = \"g\"\nkind = \"final_gear\"\ngear = 0\n";
    let errors = load_err(&src(body));
    let got: Vec<_> = errors.iter().map(|e| (e.line, e.col)).collect();
    assert_eq!(
        got,
        [(6, 8), (7, 9), (9, 1), (16, 8)],
        "{}",
        render(&errors)
    );
}

#[test]
fn every_wrong_type_of_a_table_is_reported_and_the_rest_still_validates() {
    let text = "[case]\nname = \"t\"\nvehicle = \"vehicles/seed-6at.toml\"\nduration_s = 0\n\
                tags = \"x\"\ndescription = 3\n";
    let errors = load_err(text);
    let got: Vec<_> = errors.iter().map(|e| (e.line, e.col)).collect();
    assert_eq!(got, [(4, 14), (5, 8), (6, 15)], "{}", render(&errors));
    assert_eq!(
        errors[0].message,
        "`duration_s` = 0 is out of range: needs 0 < duration_s <= 3600"
    );
}

#[test]
fn a_case_shorter_than_one_step_is_rejected() {
    let src = "[case]\nname = \"t\"\nvehicle = \"vehicles/seed-6at.toml\"\nduration_s = 0.0005\n";
    assert_eq!(
        only_error(src),
        (
            4,
            14,
            "duration_s = 0.0005 is shorter than one plant step".into()
        )
    );
}

#[test]
fn a_case_too_long_for_an_in_memory_trace_is_rejected() {
    let src = "[case]\nname = \"t\"\nvehicle = \"vehicles/seed-6at.toml\"\nduration_s = 3600\n\
               step_ms = 0.5\n";
    let (line, col, message) = only_error(src);
    assert_eq!((line, col), (4, 14));
    assert!(message.contains("7200000 plant steps"), "{message}");
}

#[test]
fn a_vehicle_file_given_as_a_case_gets_one_clear_error() {
    let vehicle = include_str!("../../../../cases/vehicles/seed-6at.toml");
    let (line, col, message) = only_error(vehicle);
    assert_eq!((line, col), (1, 1));
    assert!(message.starts_with("this is a vehicle file"), "{message}");
}

#[test]
fn profile_times_must_increase_and_points_are_pairs() {
    let body = "[[timeline]]\nat_s = 1\nprofile = \"throttle_pct\"\npoints = [[0, 10], [0, 20]]\n";
    let (line, col, message) = only_error(&src(body));
    assert_eq!((line, col), (8, 20));
    assert_eq!(message, "profile times must increase; 0 s does not");
    let body = "[[timeline]]\nat_s = 1\nprofile = \"throttle_pct\"\npoints = [[0, 10], [1]]\n";
    let (_, _, message) = only_error(&src(body));
    assert_eq!(message, "each point is [time_s, value]: two numbers");
    let body = "[[timeline]]\nat_s = 1\nprofile = \"throttle_pct\"\npoints = [[0, 10], [1, 120]]\n";
    let (_, _, message) = only_error(&src(body));
    assert!(message.contains("out of range 0..=100"), "{message}");
    let body = "[[timeline]]\nat_s = 1\nprofile = \"brake_switch\"\npoints = [[0, 0], [1, 1]]\n";
    let (_, _, message) = only_error(&src(body));
    assert!(message.contains("is a switch"), "{message}");
}

#[test]
fn a_band_check_needs_one_of_its_limits_and_an_ordered_band() {
    let none = "[[check]]\nname = \"s\"\nkind = \"shift_speed\"\nfrom = 1\nto = 2\n";
    assert_eq!(
        only_error(&src(none)),
        (
            5,
            1,
            "[[check]] \"s\" needs `min_kph`, `max_kph` or both".into()
        )
    );
    let reversed = format!("{none}min_kph = 30\nmax_kph = 20\n");
    assert_eq!(
        only_error(&src(&reversed)),
        (
            11,
            1,
            "`min_kph` = 30 is greater than `max_kph` = 20".into()
        )
    );
    let torque = "[[check]]\nname = \"t\"\nkind = \"torque_excursion\"\nmax_dip_pct = -5\n";
    let (line, _, message) = only_error(&src(torque));
    assert_eq!(line, 8);
    assert!(message.contains("must not be negative"), "{message}");
}

#[test]
fn an_unknown_metric_in_tolerances() {
    let (line, col, message) = only_error(&src("[tolerances.flair_rpm]\nabs = 5\n"));
    assert_eq!((line, col), (5, 13));
    assert!(
        message.starts_with("unknown metric `flair_rpm` in [tolerances]; expected one of: ")
            && message.ends_with("did you mean `flare_rpm`?"),
        "{message}"
    );
}

#[test]
fn a_negative_or_misspelt_band_in_tolerances() {
    assert_eq!(
        only_error(&src("[tolerances.flare_rpm]\nabs = -5.0\n")),
        (
            6,
            7,
            "[tolerances.flare_rpm] `abs` = -5: expected a finite number >= 0".into()
        )
    );
    let (line, col, message) = only_error(&src("[tolerances.flare_rpm]\nabz = 5.0\n"));
    assert_eq!((line, col), (6, 1));
    assert!(
        message
            .starts_with("unknown key `abz` in [tolerances.flare_rpm]; expected one of: abs, rel"),
        "{message}"
    );
}
