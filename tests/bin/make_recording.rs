//! Writes a synthetic recording of the test route with a hidden effect (the generator the
//! measured-data tests use), e.g. for the sample under cases/recordings:
//!
//! `cargo run --release -p shiftbench-tests --bin make-recording -- VEHICLE EFFECT OUT.csv [SECONDS] [SEED]`
//!
//! With `other-car` as VEHICLE, the second car of `tests/other_car.rs` (a simulator that
//! shares nothing with the plant) is driven instead; its EFFECT is `clean`, `mass:F`,
//! `aero:F`, `rolling:F`, `brakes:F`, `converter:K_FACTOR_F`, `teeth:N`,
//! `grade:FROM_M:TO_M:PCT`, `compliance:F`, `mass+brakes:F:F`, `converter+brakes:K_F:F`,
//! `radius:F`, `ecm-torque:F` (the engine delivers F times the torque its ECM reports) or
//! `engine-drag:F` (its motoring torque F times the ECM's model of it); with
//! `other-car-track`, the same car on its road-load drive (to about 140 km/h, a long
//! closed-throttle coast-down) on a flat test track whose grade is logged (`grade_pct` 0);
//! with `other-car-coastdown`, its coast-down in neutral from about 135 km/h on that track;
//! with `other-car-driveability`, the build with a lock-up clutch on that track: tip-ins and
//! tip-outs locked up in 2nd and 3rd at 25-45 km/h.
//!
//! EFFECT: `clean`, `mass:F`, `aero:F`, `brakes:F`, `grade:FROM_M:TO_M:PCT`,
//! `valve:ELEMENT:DELAY_MS:MS_PER_C`, `converter:K_FACTOR_AT_STALL`, `valves:COLD_F:WARM_F`,
//! `tires:SLIP_STIFFNESS_F`, `shuffle:STIFFNESS_F:DAMPING_F`, `teeth:N`.

use shiftbench_tests::other_car::{self, Effect};
use shiftbench_tests::recording_gen::{recording_csv, Hidden};

/// The `i`-th `:`-separated number of `effect`.
fn number(effect: &str, parts: &[&str], i: usize) -> Result<f64, String> {
    parts
        .get(i)
        .ok_or(format!("`{effect}`: missing a number"))?
        .parse()
        .map_err(|_| format!("`{effect}`: not a number"))
}

/// An effect of the second car (`tests/other_car.rs`).
fn parse_other(effect: &str) -> Result<Effect, String> {
    let parts: Vec<&str> = effect.split(':').collect();
    let num = |i: usize| number(effect, &parts, i);
    Ok(match parts[0] {
        "clean" => Effect::Clean,
        "mass" => Effect::Mass(num(1)?),
        "aero" => Effect::AeroDrag(num(1)?),
        "rolling" => Effect::RollingResistance(num(1)?),
        "brakes" => Effect::BrakeLevel(num(1)?),
        "converter" => Effect::ConverterK(num(1)?),
        "teeth" => Effect::Teeth(num(1)? as u32),
        "compliance" => Effect::Compliance(num(1)?),
        "mass+brakes" => Effect::MassAndBrakes(num(1)?, num(2)?),
        "converter+brakes" => Effect::ConverterAndBrakes(num(1)?, num(2)?),
        "radius" => Effect::RollingRadius(num(1)?),
        "ecm-torque" => Effect::EcmTorqueBias(num(1)?),
        "engine-drag" => Effect::EngineDrag(num(1)?),
        "grade" => Effect::Grade {
            from_m: num(1)?,
            to_m: num(2)?,
            frac: num(3)? / 100.0,
        },
        other => return Err(format!("unknown effect `{other}` of the other car")),
    })
}

fn parse(effect: &str) -> Result<Hidden, String> {
    let parts: Vec<&str> = effect.split(':').collect();
    let num = |i: usize| number(effect, &parts, i);
    Ok(match parts[0] {
        "clean" => Hidden::Clean,
        "mass" => Hidden::Mass { factor: num(1)? },
        "aero" => Hidden::AeroDrag { factor: num(1)? },
        "brakes" => Hidden::BrakeLevel { factor: num(1)? },
        "grade" => Hidden::GradeOnRoute {
            from_m: num(1)?,
            to_m: num(2)?,
            grade_frac: num(3)? / 100.0,
        },
        "valve" => Hidden::LateValve {
            element: match parts.get(1).copied() {
                Some("ud") => "ud",
                Some("od") => "od",
                Some("b26") => "b26",
                Some("c35r") => "c35r",
                Some("lr") => "lr",
                _ => return Err(format!("`{effect}`: element ud, od, b26, c35r or lr")),
            },
            delay_s: num(2)? / 1000.0,
            per_c_s: num(3)? / 1000.0,
        },
        "shuffle" => Hidden::Shuffle {
            stiffness_factor: num(1)?,
            damping_factor: num(2)?,
        },
        "converter" => Hidden::ConverterK {
            low_sr_factor: num(1)?,
        },
        "valves" => Hidden::SlowValves {
            cold_factor: num(1)?,
            warm_factor: num(2)?,
        },
        "tires" => Hidden::TireSlip { factor: num(1)? },
        "mass+brakes" => Hidden::MassAndBrakes {
            mass_factor: num(1)?,
            brake_factor: num(2)?,
        },
        "teeth" => Hidden::ToothCount {
            true_teeth: num(1)? as u32,
        },
        other => return Err(format!("unknown effect `{other}`")),
    })
}

fn main() -> std::process::ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() < 3 {
        eprintln!("usage: make-recording VEHICLE EFFECT OUT.csv [SECONDS] [SEED]");
        return std::process::ExitCode::from(2);
    }
    let seconds = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(120.0);
    let seed = args.get(4).and_then(|s| s.parse().ok()).unwrap_or(1);
    if [
        "other-car",
        "other-car-track",
        "other-car-coastdown",
        "other-car-driveability",
    ]
    .contains(&args[0].as_str())
    {
        let csv = match parse_other(&args[1]) {
            Ok(e) if args[0] == "other-car" => other_car::recording_csv(e, seconds, seed),
            Ok(other_car::Effect::Grade { .. }) => {
                eprintln!("error: the test track is flat (no grade effect on it)");
                return std::process::ExitCode::from(2);
            }
            Ok(e) => {
                let route = match args[0].as_str() {
                    "other-car-track" => other_car::Route::Highway,
                    "other-car-coastdown" => other_car::Route::CoastDown,
                    _ => other_car::Route::Driveability,
                };
                other_car::recording_csv_on_flat_track(route, e, seconds, seed)
            }
            Err(e) => {
                eprintln!("error: {e}");
                return std::process::ExitCode::from(2);
            }
        };
        return write(&args[2], &csv);
    }
    let vehicle = match harness::vehicle_file::load_vehicle(std::path::Path::new(&args[0])) {
        Ok(v) => v,
        Err(e) => {
            eprintln!("error: {}", e.lines().join("\nerror: "));
            return std::process::ExitCode::from(2);
        }
    };
    let hidden = match parse(&args[1]) {
        Ok(h) => h,
        Err(e) => {
            eprintln!("error: {e}");
            return std::process::ExitCode::from(2);
        }
    };
    write(&args[2], &recording_csv(&vehicle, hidden, seconds, seed))
}

fn write(path: &str, csv: &str) -> std::process::ExitCode {
    if let Err(e) = harness::report::write_atomic(std::path::Path::new(path), csv.as_bytes()) {
        eprintln!("error: cannot write {path}: {e}");
        return std::process::ExitCode::from(2);
    }
    std::process::ExitCode::SUCCESS
}
