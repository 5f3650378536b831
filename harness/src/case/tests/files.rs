//! `load_paths`: walking, file-level errors, and rules spanning several files.

use std::path::PathBuf;

use super::{render, TempDir};
use crate::case::load_paths;

/// A minimal case whose vehicle is `vehicle` (relative to the case file).
fn case_with(name: &str, vehicle: &str) -> String {
    format!("[case]\nname = \"{name}\"\nvehicle = \"{vehicle}\"\nduration_s = 5\n")
}

/// A minimal case one directory below the `vehicles` directory.
fn case(name: &str) -> String {
    case_with(name, "../vehicles/v.toml")
}

#[test]
fn directories_are_walked_sorted_skipping_vehicles_and_other_files() {
    let dir = TempDir::new("walk");
    dir.write("vehicles/v.toml", "not a case");
    dir.write("b/two.toml", &case("two"));
    dir.write("a/one.toml", &case("one"));
    dir.write(
        "a/nested/three.toml",
        &case_with("three", "../../vehicles/v.toml"),
    );
    dir.write("a/vehicles/ignored.toml", "not a case either");
    dir.write("a/notes.txt", "ignored");
    let cases =
        load_paths(&[dir.path().to_path_buf()]).unwrap_or_else(|e| panic!("{}", render(&e)));
    let names: Vec<&str> = cases.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["three", "one", "two"]);
    // Resolved relative to the case file, `a/..` folded away.
    assert_eq!(cases[1].vehicle, dir.path().join("vehicles/v.toml"));
}

#[test]
fn explicit_files_and_repeats() {
    let dir = TempDir::new("explicit");
    dir.write("vehicles/v.toml", "");
    let file = dir.write("x/only.case", &case("only"));
    let cases = load_paths(&[file.clone(), file]).unwrap_or_else(|e| panic!("{}", render(&e)));
    assert_eq!(cases.len(), 1, "a file given twice loads once");
}

#[test]
fn nonexistent_path_is_an_error() {
    let missing = PathBuf::from("/nonexistent/shiftbench/cases");
    let errors = load_paths(std::slice::from_ref(&missing))
        .err()
        .unwrap_or_default();
    assert_eq!(errors.len(), 1);
    assert_eq!(
        errors[0].to_string(),
        "/nonexistent/shiftbench/cases:1:1: no such file or directory"
    );
}

#[test]
fn duplicate_case_name_across_files() {
    let dir = TempDir::new("dup");
    dir.write("vehicles/v.toml", "");
    let first = dir.write("cases/a.toml", &case("dup"));
    let second = dir.write("cases/b.toml", &format!("# second\n{}", case("dup")));
    let errors = load_paths(&[dir.path().join("cases")])
        .err()
        .unwrap_or_default();
    assert_eq!(errors.len(), 1, "{}", render(&errors));
    let e = &errors[0];
    assert_eq!((&e.file, e.line, e.col), (&second, 3, 8));
    assert_eq!(
        e.message,
        format!(
            "duplicate case name `dup`; first defined at {}:2:8",
            first.display()
        )
    );
}

#[test]
fn errors_of_every_file_are_collected() {
    let dir = TempDir::new("many");
    dir.write("vehicles/v.toml", "");
    let a = dir.write("c/a.toml", &format!("{}[initial]\ngear = 7\n", case("a")));
    let b = dir.write("c/b.toml", "[case\n");
    let errors = load_paths(&[dir.path().join("c")])
        .err()
        .unwrap_or_default();
    let files: Vec<&PathBuf> = errors.iter().map(|e| &e.file).collect();
    assert_eq!(files, [&a, &b], "{}", render(&errors));
    assert_eq!((errors[0].line, errors[0].col), (6, 8));
    assert!(errors[1].message.starts_with("TOML syntax error"));
}

#[cfg(unix)]
#[test]
fn links_back_up_the_tree_are_walked_once() {
    // Two links to `.`: the walk once looped without end, memory growing.
    let dir = TempDir::new("links");
    dir.write("vehicles/v.toml", "");
    dir.write("a/one.toml", &case("one"));
    std::os::unix::fs::symlink(".", dir.path().join("a/loop1")).unwrap();
    std::os::unix::fs::symlink(".", dir.path().join("a/loop2")).unwrap();
    std::os::unix::fs::symlink("..", dir.path().join("a/up")).unwrap();
    let cases =
        load_paths(&[dir.path().to_path_buf()]).unwrap_or_else(|e| panic!("{}", render(&e)));
    let names: Vec<&str> = cases.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["one"]);
}

#[test]
fn two_cases_that_would_write_one_trace_file_are_an_error() {
    // `.x` and `_x` both name the trace `_x.csv` (one trace was lost, both passed); `Up`
    // and `up` are one file where case is ignored.
    let dir = TempDir::new("clash");
    dir.write("vehicles/v.toml", "");
    dir.write("a/dot.toml", &case(".x"));
    dir.write("a/underscore.toml", &case("_x"));
    dir.write("b/lower.toml", &case("up"));
    dir.write("b/upper.toml", &case("Up"));
    let errors = load_paths(&[dir.path().to_path_buf()])
        .err()
        .unwrap_or_default();
    let text = render(&errors);
    assert_eq!(errors.len(), 2, "{text}");
    assert!(
        text.contains(
            "underscore.toml:2:8: case `_x` would write the same trace file `_x.csv` as case `.x`"
        ),
        "{text}"
    );
    assert!(
        text.contains(
            "upper.toml:2:8: case `Up` would write the same trace file `Up.csv` as case `up`"
        ),
        "{text}"
    );
}

#[test]
fn a_name_too_long_for_its_trace_file_is_an_error() {
    let dir = TempDir::new("long");
    dir.write("vehicles/v.toml", "");
    dir.write("a/long.toml", &case(&"x".repeat(240)));
    let errors = load_paths(&[dir.path().to_path_buf()])
        .err()
        .unwrap_or_default();
    assert!(
        render(&errors).contains("case name of 240 characters; at most 200"),
        "{}",
        render(&errors)
    );
}

#[test]
fn more_cases_than_a_run_may_hold_is_an_error() {
    // Eleven matrices of 1000 points: 11,000 cases.
    let dir = TempDir::new("many");
    dir.write("vehicles/v.toml", "");
    let points: Vec<String> = (0..1000)
        .map(|i| format!("{}", 10.0 + i as f64 * 0.01))
        .collect();
    for f in 0..11 {
        dir.write(
            &format!("a/m{f:02}.toml"),
            &format!(
                "[case]\nname = \"m{f}\"\nvehicle = \"../vehicles/v.toml\"\nduration_s = 5\n\n\
                 [matrix]\ntft_c = [{}]\n\n[initial]\ntft_c = \"$tft_c\"\n",
                points.join(", ")
            ),
        );
    }
    let errors = load_paths(&[dir.path().to_path_buf()])
        .err()
        .unwrap_or_default();
    assert!(
        render(&errors)
            .contains("the run has 11000 cases (matrices counted point by point); at most 10000"),
        "{}",
        render(&errors)
    );
}
