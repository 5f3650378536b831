//! Loading vehicle files (`cases/vehicles/*.toml`) into the plant's parameters, with errors
//! that name file, line and column: syntax and type errors where the parser stopped, and
//! every unphysical value at its key.

use std::path::Path;

use plant::powertrain::{Powertrain, PowertrainDescription};
use plant::VehicleParams;

use crate::toml_source::{LoadErrors, Located, SourceText};

/// Reads, parses and validates a vehicle file; every error as `file:line:col: message`.
pub fn load_vehicle(path: &Path) -> Result<VehicleParams, LoadErrors> {
    let src = SourceText::read(path, "vehicle file")?;
    vehicle_from(&src)
}

/// Parses and validates vehicle file text; `path` is used in messages.
pub fn parse_vehicle(text: &str, path: &Path) -> Result<VehicleParams, LoadErrors> {
    vehicle_from(&SourceText::new(path, text))
}

/// Parses and validates a vehicle file's text.
pub fn vehicle_from(src: &SourceText) -> Result<VehicleParams, LoadErrors> {
    let params: VehicleParams = src.deserialize()?;
    params.validate().map_err(|problems| {
        LoadErrors(
            problems
                .iter()
                .map(|m| {
                    let key = m.split([' ', ':']).next().unwrap_or_default();
                    let offset = src.key_offset(key).unwrap_or(0);
                    src.at(offset, format!("invalid vehicle: {m}"))
                })
                .collect(),
        )
    })?;
    Ok(params)
}

/// A powertrain description file (`[powertrain]`, such as the DCT tractor's): syntax, type
/// and unknown-key errors at their line and column; what the powertrain's derivation refuses
/// (an unknown body, an inconsistent loop of meshes) with the file.
pub fn load_powertrain(path: &Path) -> Result<Powertrain, LoadErrors> {
    Ok(load_powertrain_description(path)?.1)
}

/// [`load_powertrain`] with the description it built the powertrain from.
pub fn load_powertrain_description(
    path: &Path,
) -> Result<(PowertrainDescription, Powertrain), LoadErrors> {
    powertrain_from(&SourceText::read(path, "powertrain description")?)
}

/// A powertrain description file's text, built (see [`load_powertrain`]).
fn powertrain_from(src: &SourceText) -> Result<(PowertrainDescription, Powertrain), LoadErrors> {
    #[derive(serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct File {
        powertrain: PowertrainDescription,
    }
    let path = src.path();
    let file: File = src.deserialize()?;
    let pt = Powertrain::build(&file.powertrain).map_err(|e| -> LoadErrors {
        use plant::powertrain::PowertrainError as E;
        // Placed at the name the error is about, where the file spells it.
        let name = match &e {
            E::UnknownBody { name, .. } | E::Duplicate { name, .. } => Some(name),
            E::InconsistentLoop { body, .. } | E::NoInertia { body } => Some(body),
            E::AlwaysLocked { element } | E::BrakeWithTwoSides { element, .. } => Some(element),
            E::GearSet { set, .. } => Some(set),
            _ => None,
        };
        let message = format!("invalid powertrain: {e}");
        match name.and_then(|n| src.quoted(n)) {
            Some(offset) => src.at(offset, message).into(),
            None => Located::whole_file(path, message).into(),
        }
    })?;
    Ok((file.powertrain, pt))
}

/// The powertrain a file describes, with its description: a powertrain description file's
/// `[powertrain]`, or a car's vehicle file's 6-speed (the A6's description for its
/// `[gearbox]`, with the inertias the plant uses: `driveline.inertia_scale` applied).
pub fn load_any_powertrain(path: &Path) -> Result<(PowertrainDescription, Powertrain), LoadErrors> {
    let src = SourceText::read(path, "vehicle file")?;
    let describes = src
        .text()
        .parse::<toml::Table>()
        .is_ok_and(|t| t.contains_key("powertrain"));
    if describes {
        return powertrain_from(&src);
    }
    let params = vehicle_from(&src)?.with_inertia_scale_applied();
    let desc = plant::a6_powertrain::a6_description_of(&params);
    let pt = Powertrain::build(&desc).map_err(|e| {
        LoadErrors::from(Located::whole_file(
            path,
            format!("invalid powertrain: {e}"),
        ))
    })?;
    Ok((desc, pt))
}

#[cfg(test)]
mod tests {
    use super::*;

    const SEED: &str = include_str!("../../cases/vehicles/seed-6at.toml");

    fn line_of(text: &str, starts: &str) -> usize {
        text.lines().position(|l| l.starts_with(starts)).unwrap() + 1
    }

    #[test]
    fn the_seed_vehicle_loads() {
        let v = parse_vehicle(SEED, Path::new("seed.toml")).unwrap();
        assert_eq!(v.body.mass_kg, 2786.0);
    }

    #[test]
    fn unknown_key_names_line_and_column() {
        let bad = SEED.replace("mass_kg = 2786.0", "mass_kgg = 2786.0");
        let err = parse_vehicle(&bad, Path::new("v.toml"))
            .unwrap_err()
            .lines();
        let line = line_of(SEED, "mass_kg");
        assert!(err[0].starts_with(&format!("v.toml:{line}:1: ")), "{err:?}");
        assert!(err[0].contains("mass_kgg"), "{err:?}");
    }

    #[test]
    fn every_unphysical_value_is_reported_at_its_key() {
        let bad = SEED
            .replace("mass_kg = 2786.0", "mass_kg = -5.0")
            .replace("reverse_ratio = 3.385", "reverse_ratio = nan")
            .replace(
                "y = [144, 149, 157, 172, 197, 227, 305]",
                "y = [0, 149, 157, 172, 197, 227, 305]",
            );
        let err = parse_vehicle(&bad, Path::new("v.toml"))
            .unwrap_err()
            .lines();
        let mass = line_of(SEED, "mass_kg");
        assert!(
            err.iter().any(|e| e.starts_with(&format!(
                "v.toml:{mass}:11: invalid vehicle: body.mass_kg must be a positive number"
            ))),
            "{err:?}"
        );
        assert!(
            err.iter()
                .any(|e| e.contains("gearbox.ratios: gear ratios must be positive")),
            "{err:?}"
        );
        let k = line_of(SEED, "k_factor");
        assert!(
            err.iter().any(|e| e.starts_with(&format!("v.toml:{k}:"))
                && e.contains("converter.k_factor values must all be positive")),
            "{err:?}"
        );
        assert_eq!(err.len(), 3, "{err:?}");
    }

    #[test]
    fn a_powertrain_description_loads_or_says_where_it_is_wrong() {
        let dir = std::env::temp_dir().join(format!("shiftbench-pt-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let tractor = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../cases/vehicles/dct-tractor-powertrain.toml");
        assert_eq!(load_powertrain(&tractor).unwrap().dof(), 6);
        let text = std::fs::read_to_string(&tractor).unwrap();
        let bad = dir.join("bad.toml");
        let typo = text.replacen("ratio = 2.872", "ratoi = 2.872", 1);
        std::fs::write(&bad, &typo).unwrap();
        let err = load_powertrain(&bad).unwrap_err().to_string();
        let line = line_of(&typo, "ratoi");
        assert!(
            err.contains(&format!("bad.toml:{line}:1")) && err.contains("unknown field `ratoi`"),
            "{err}"
        );
        let unknown = text.replacen("driven = \"gear1\"", "driven = \"gear9\"", 1);
        std::fs::write(&bad, unknown).unwrap();
        let err = load_powertrain(&bad).unwrap_err().to_string();
        let line = line_of(
            &std::fs::read_to_string(&bad).unwrap(),
            "driven = \"gear9\"",
        );
        assert!(
            err.contains(&format!("bad.toml:{line}:"))
                && err.contains(
                    "invalid powertrain: mesh 2 (odd_shaft -> gear9): no body is named `gear9`"
                ),
            "{err}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
