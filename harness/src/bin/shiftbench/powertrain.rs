//! `shiftbench powertrain FILE`: the powertrain a vehicle file or a powertrain description
//! stands for, as the plant's element solver sees it: its independent speeds, every element's
//! slip over them, the ratio of every gear a gear set's chart names (through the engaged
//! elements' null space, not the chart's own derivation); or, with `--toml`, the description
//! itself as a vehicle file's `[powertrain]` states it.

use std::path::PathBuf;
use std::process::ExitCode;

use harness::vehicle_file::load_any_powertrain;
use plant::powertrain::PowertrainDescription;

use crate::common::invalid;

/// Show the powertrain of a vehicle file (a car's 6-speed, described from its `[gearbox]`) or
/// of a powertrain description (the tractor's): its independent speeds, every element's slip
/// row and every chart gear's ratio; with `--toml` the description as TOML. Exit 0, or 2 on
/// bad input.
#[derive(clap::Args)]
pub struct Args {
    /// A vehicle file (`cases/vehicles/seed-6at.toml`) or a powertrain description
    /// (`cases/vehicles/dct-tractor-powertrain.toml`).
    file: PathBuf,
    /// Print the description as a `[powertrain]` section instead.
    #[arg(long)]
    toml: bool,
}

pub fn main(a: Args) -> ExitCode {
    let (desc, pt) = match load_any_powertrain(&a.file) {
        Ok(x) => x,
        Err(e) => return invalid(e.lines()),
    };
    if a.toml {
        #[derive(serde::Serialize)]
        struct File<'a> {
            powertrain: &'a PowertrainDescription,
        }
        match toml::to_string(&File { powertrain: &desc }) {
            Ok(text) => print!("{text}"),
            Err(e) => return invalid([format!("the description does not print as TOML: {e}")]),
        }
        return ExitCode::SUCCESS;
    }
    let coordinates = pt.coordinates();
    println!(
        "{} bodies, {} elements, {} independent speeds: {}",
        desc.bodies.len(),
        pt.elements().len(),
        pt.dof(),
        coordinates.join(", ")
    );
    println!("\nslip of each element (a - b) over those speeds:");
    let width = pt
        .elements()
        .iter()
        .map(|e| e.name.len())
        .max()
        .unwrap_or(0);
    for (i, e) in pt.elements().iter().enumerate() {
        let terms: Vec<String> = pt
            .slip_row_at(i)
            .iter()
            .zip(&coordinates)
            .filter(|(c, _)| **c != 0.0)
            .map(|(c, name)| format!("{c:+.6} {name}"))
            .collect();
        println!("  {:width$}  {}", e.name, terms.join(" "));
    }
    for set in &desc.gear_sets {
        println!(
            "\ngear set `{}`: {} / {} in each gear of its chart",
            set.name, set.input, set.output
        );
        for gear in &set.gears {
            let engaged = [gear.engaged[0].as_str(), gear.engaged[1].as_str()];
            let ratio = pt
                .locked(&engaged)
                .ok()
                .and_then(|l| l.ratio(&set.input, &set.output));
            match ratio {
                Some(r) => println!("  {:4} {:>12}  {r:+.4}", gear.name, engaged.join(" + ")),
                None => println!(
                    "  {:4} {:>12}  no fixed ratio",
                    gear.name,
                    engaged.join(" + ")
                ),
            }
        }
    }
    ExitCode::SUCCESS
}
