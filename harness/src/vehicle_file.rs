//! Loading vehicle files (`cases/vehicles/*.toml`) into the plant's parameters, with errors
//! that name file, line and column: syntax and type errors where the parser stopped, and
//! every unphysical value at its key.

use std::path::Path;

use plant::VehicleParams;
use toml::de::{DeTable, DeValue};

/// Reads, parses and validates a vehicle file; every error as `file:line:col: message`.
pub fn load_vehicle(path: &Path) -> Result<VehicleParams, Vec<String>> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| vec![format!("{}: cannot read vehicle file: {e}", path.display())])?;
    parse_vehicle(&text, path)
}

/// Parses and validates vehicle file text; `path` is used in messages.
pub fn parse_vehicle(text: &str, path: &Path) -> Result<VehicleParams, Vec<String>> {
    let params: VehicleParams = toml::from_str(text).map_err(|e| {
        let (line, col) = e.span().map_or((1, 1), |s| line_col(text, s.start));
        vec![format!(
            "{}:{line}:{col}: {}",
            path.display(),
            e.message().trim()
        )]
    })?;
    params.validate().map_err(|problems| {
        problems
            .iter()
            .map(|m| {
                let key = m.split([' ', ':']).next().unwrap_or_default();
                let (line, col) = key_offset(text, key).map_or((1, 1), |o| line_col(text, o));
                format!("{}:{line}:{col}: invalid vehicle: {m}", path.display())
            })
            .collect::<Vec<String>>()
    })?;
    Ok(params)
}

/// Byte offset of the value at dotted `key` (`body.mass_kg`, `elements.ud.clutch_gain`), or
/// of the deepest table on the way that exists.
fn key_offset(text: &str, key: &str) -> Option<usize> {
    let doc = DeTable::parse(text).ok()?;
    let mut table = doc.get_ref();
    let mut found = None;
    for part in key.split('.') {
        let (_, value) = table.iter().find(|(k, _)| k.get_ref().as_ref() == part)?;
        found = Some(value.span().start);
        match value.get_ref() {
            DeValue::Table(t) => table = t,
            _ => break,
        }
    }
    found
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
        let err = parse_vehicle(&bad, Path::new("v.toml")).unwrap_err();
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
        let err = parse_vehicle(&bad, Path::new("v.toml")).unwrap_err();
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
