//! Fuzzing that stays ([`shiftbench_tests::fuzz`]): the case loader and the expression
//! parser, vehicle files and a plant built and stepped from what they accept, CSV
//! recordings, socketcand, the DBC and signal map, candidate files, powertrain descriptions (the MDF4 reader's target
//! is in `tests/tests/mdf.rs`, which has asammdf for its seed). A longer run:
//! `SHIFTBENCH_FUZZ_ITERS=200000 SHIFTBENCH_FUZZ_SEED=7 cargo test --release -p shiftbench-tests --test fuzz --test mdf`.
//! An input that panics is saved under `target/fuzz-crashes/`; it then becomes a regression
//! test of its reader.

use std::path::{Path, PathBuf};

use shiftbench_tests::fuzz::{corpus, files, fuzz, text};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

#[test]
fn the_case_loader_and_the_expression_parser() {
    let corpus = corpus(&files(&root().join("cases"), ".toml"), 64 * 1024);
    let file = root().join("cases/seed/fuzz.toml");
    fuzz("case", &corpus, |b| {
        let _ = harness::case::load_str(&text(b), &file);
    });
}

#[test]
fn the_vehicle_loader_and_a_plant_built_from_what_it_accepts() {
    let corpus = corpus(&files(&root().join("cases/vehicles"), ".toml"), 64 * 1024);
    fuzz("vehicle", &corpus, |b| {
        if let Ok(v) = harness::vehicle_file::parse_vehicle(&text(b), Path::new("v.toml")) {
            // What validation accepts, the plant must run without a panic (diverging is an
            // answer: an error naming the state).
            let ic = plant::InitialConditions {
                speed_mps: 10.0,
                gear: 3,
                throttle_frac: 0.3,
            };
            if let Ok(mut p) = plant::Plant::new(v, 0.001, ic) {
                let inp = plant::PlantInputs {
                    throttle_frac: 0.3,
                    ..Default::default()
                };
                for _ in 0..200 {
                    if p.step(&inp).is_err() {
                        break;
                    }
                }
            }
        }
    });
}

#[test]
fn the_csv_recording_reader() {
    let corpus = corpus(&files(&root().join("cases/recordings"), ".csv"), 16 * 1024);
    fuzz("csv", &corpus, |b| {
        if let Ok(r) = harness::measured::csv_reader::parse_csv("r.csv", &text(b)) {
            let _ = harness::measured::resample::resample(&r, 0.001);
        }
    });
}

#[test]
fn the_socketcand_parser() {
    let corpus: Vec<Vec<u8>> = [
        "< hi >< open vcan0 >< rawmode >",
        "< send 123 3 1 a ff >< send 1FFFFFFF 8 0 1 2 3 4 5 6 7 >",
        "< frame 123 1700000000.000100 010AFF >< echo >",
        "< error something went wrong >< ok >",
    ]
    .iter()
    .map(|s| s.as_bytes().to_vec())
    .collect();
    fuzz("socketcand", &corpus, |b| {
        let mut s = can_protocol::socketcand::Splitter::new(256);
        for piece in s.push(b) {
            if let can_protocol::socketcand::Piece::Element(t) = piece {
                let _ = can_protocol::socketcand::parse(&t);
            }
        }
    });
}

#[test]
fn the_dbc_loader_and_the_signal_map() {
    let dbc = corpus(&[root().join("harness/data/can/bench.dbc")], 1 << 20);
    fuzz("dbc", &dbc, |b| {
        let _ = can_protocol::database::Database::parse(&text(b));
    });
    let map = corpus(
        &[root().join("harness/data/can/bench-signals.toml")],
        1 << 20,
    );
    fuzz("signal-map", &map, |b| {
        let _ = harness::can_bench::signal_map::SignalMap::parse(&text(b), Path::new("m.toml"));
    });
}

#[test]
fn the_candidate_file() {
    let corpus = vec![br#"[[candidate]]
name = "pump_drag"
description = "the open clutches and the pump drag more than the file says"

[[candidate.parameter]]
key = "gearbox.spin_loss_nms_per_rad"
min = 0.0
max = 0.05
start = 0.01
"#
    .to_vec()];
    let vehicle: toml::Table = std::fs::read_to_string(root().join("cases/vehicles/seed-6at.toml"))
        .unwrap()
        .parse()
        .unwrap();
    fuzz("candidates", &corpus, |b| {
        let src = harness::toml_source::SourceText::new(Path::new("c.toml"), text(b));
        let _ = harness::diagnose::user_candidates::parse(&src, &vehicle);
    });
}

#[test]
fn the_powertrain_builder_and_the_gears_it_locks() {
    let path = root().join("cases/vehicles/dct-tractor-powertrain.toml");
    let corpus = corpus(&[path], 64 * 1024);
    fuzz("powertrain", &corpus, |b| {
        let Ok(file) = text(b).parse::<toml::Table>() else {
            return;
        };
        let Some(Ok(desc)) = file.get("powertrain").map(|p| {
            p.clone()
                .try_into::<plant::powertrain::PowertrainDescription>()
        }) else {
            return;
        };
        if let Ok(pt) = plant::powertrain::Powertrain::build(&desc) {
            // Whatever it accepts can be engaged, element by element, without a panic.
            let names: Vec<&str> = pt.elements().iter().map(|e| e.name.as_str()).collect();
            for k in 0..=names.len().min(5) {
                if let Ok(l) = pt.locked(&names[..k]) {
                    let coords = pt.coordinates();
                    let _ = l.ratio(coords[0], coords[coords.len() - 1]);
                }
            }
            let _ = pt.mass_matrix();
        }
    });
}
