//! Loading vehicle files (`cases/vehicles/*.toml`) into the plant's parameters, with errors
//! that name file, line and column: syntax and type errors where the parser stopped, and
//! every unphysical value at its key.

use std::path::Path;

use plant::VehicleParams;

use crate::toml_source::{LoadErrors, SourceText};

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
}
