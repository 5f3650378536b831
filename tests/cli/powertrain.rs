//! `shiftbench powertrain`: the 6-speed of a car's vehicle file and the tractor's description
//! shown as the element solver sees them, the 6-speed's description printed as TOML that
//! builds the same rows again, and a wrong chart a located error with exit 2.

use super::*;

fn powertrain(args: &[&std::ffi::OsStr]) -> Output {
    let mut all: Vec<&std::ffi::OsStr> = vec!["powertrain".as_ref()];
    all.extend_from_slice(args);
    run(&all)
}

#[test]
fn the_seed_cars_gear_set_shows_every_ratio_of_its_chart() {
    let out = powertrain(&[case("vehicles/seed-6at.toml").as_os_str()]);
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{stdout}{}", text(&out.stderr));
    assert!(
        stdout.contains("4 independent speeds: engine, turbine, output, a6.internal"),
        "{stdout}"
    );
    // The ratios come back through the null space of the engaged elements, as the seed's
    // table gives them.
    for (gear, pair, ratio) in [
        ("1st", "ud + lr", "+4.2120"),
        ("3rd", "ud + c35r", "+1.8000"),
        ("5th", "od + c35r", "+1.0000"),
        ("6th", "od + b26", "+0.7720"),
        ("R", "c35r + lr", "-3.3850"),
    ] {
        assert!(
            stdout.lines().any(|l| l.trim_start().starts_with(gear)
                && l.contains(pair)
                && l.ends_with(ratio)),
            "{gear}: {stdout}"
        );
    }
    assert!(
        stdout.contains("tcc   +1.000000 engine -1.000000 turbine"),
        "{stdout}"
    );
}

#[test]
fn the_printed_description_builds_the_same_powertrain_and_a_broken_one_is_located() {
    let dir = scratch("powertrain");
    let out = powertrain(&[
        case("vehicles/seed-6at.toml").as_os_str(),
        "--toml".as_ref(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let toml = text(&out.stdout);
    assert!(toml.contains("[[powertrain.gear_set.gear]]"), "{toml}");
    let file = write(&dir, "a6.toml", &toml);
    let again = powertrain(&[file.as_os_str()]);
    let from_vehicle = powertrain(&[case("vehicles/seed-6at.toml").as_os_str()]);
    assert!(again.status.success(), "{}", text(&again.stderr));
    assert_eq!(text(&again.stdout), text(&from_vehicle.stdout));
    // An eighth gear the lever cannot make.
    let bad = format!(
        "{toml}\n[[powertrain.gear_set.gear]]\nname = \"extra\"\nengaged = [\"od\", \"lr\"]\nratio = 2.0\n"
    );
    let file = write(&dir, "bad.toml", &bad);
    let out = powertrain(&[file.as_os_str()]);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    let line = toml
        .lines()
        .position(|l| l == "name = \"a6\"")
        .expect("the set's name")
        + 1;
    assert!(
        stderr.contains(&format!("bad.toml:{line}:"))
            && stderr
                .contains("gear `extra` (od + lr) at ratio 2: the other gears leave `lr` slipping"),
        "{stderr}"
    );
}

#[test]
fn the_tractors_description_shows_its_shafts() {
    let out = powertrain(&[case("vehicles/dct-tractor-powertrain.toml").as_os_str()]);
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{stdout}{}", text(&out.stderr));
    assert!(
        stdout.contains("6 independent speeds: engine, clutch_shaft, odd_shaft, even_shaft"),
        "{stdout}"
    );
    assert!(!stdout.contains("gear set"), "{stdout}");
}
