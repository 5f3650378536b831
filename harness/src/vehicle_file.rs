//! Loading vehicle files (`cases/vehicles/*.toml`) into the plant's parameters, with errors
//! that name file, line and column.

use std::path::Path;

use plant::VehicleParams;

/// Reads, parses and validates a vehicle file.
pub fn load_vehicle(path: &Path) -> Result<VehicleParams, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("{}: cannot read vehicle file: {e}", path.display()))?;
    parse_vehicle(&text, path)
}

/// Parses and validates vehicle file text; `path` is used in messages.
pub fn parse_vehicle(text: &str, path: &Path) -> Result<VehicleParams, String> {
    let params: VehicleParams = toml::from_str(text).map_err(|e| {
        let (line, col) = e.span().map_or((1, 1), |s| line_col(text, s.start));
        format!("{}:{line}:{col}: {}", path.display(), e.message().trim())
    })?;
    params
        .validate()
        .map_err(|m| format!("{}:1:1: invalid vehicle: {m}", path.display()))?;
    Ok(params)
}

/// 1-based line and column of a byte offset.
pub fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

#[cfg(test)]
mod tests {
    use super::*;

    const SEED: &str = include_str!("../../cases/vehicles/seed-6at.toml");

    #[test]
    fn the_seed_vehicle_loads() {
        let v = parse_vehicle(SEED, Path::new("seed.toml")).unwrap();
        assert_eq!(v.body.mass_kg, 2786.0);
    }

    #[test]
    fn unknown_key_names_line_and_column() {
        let bad = SEED.replace("mass_kg = 2786.0", "mass_kgg = 2786.0");
        let err = parse_vehicle(&bad, Path::new("v.toml")).unwrap_err();
        let line = SEED.lines().position(|l| l.starts_with("mass_kg")).unwrap() + 1;
        assert!(err.starts_with(&format!("v.toml:{line}:1: ")), "{err}");
        assert!(err.contains("mass_kgg"), "{err}");
    }

    #[test]
    fn unphysical_value_is_rejected() {
        let bad = SEED.replace("mass_kg = 2786.0", "mass_kg = -5.0");
        let err = parse_vehicle(&bad, Path::new("v.toml")).unwrap_err();
        assert!(
            err.contains("body.mass_kg must be a positive number"),
            "{err}"
        );
    }
}
