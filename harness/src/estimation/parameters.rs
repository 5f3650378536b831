//! Fitted parameters: any number in the vehicle file, named by its dotted key
//! (`body.mass_kg`, `brakes.torque_scale`), with bounds. `--param body.mass_kg` takes bounds
//! of 0.2x to 5x the file's value; `--param body.mass_kg=2000:4000` states them and
//! `--param road.section_end_m=0:1500@1500` also where the fit starts (the file's value
//! otherwise).

use plant::VehicleParams;
use toml::{Table, Value};

use super::EstimationError;

/// One parameter to fit.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamSpec {
    pub name: String,
    pub initial: f64,
    pub lower: f64,
    pub upper: f64,
}

/// The number at a dotted key of a TOML table (integers read as numbers; tables missing on
/// the way and absent keys are `None`).
fn get(table: &Table, key: &str) -> Option<f64> {
    let (head, rest) = match key.split_once('.') {
        Some((h, r)) => (h, Some(r)),
        None => (key, None),
    };
    match (table.get(head)?, rest) {
        (Value::Table(t), Some(r)) => get(t, r),
        (Value::Float(f), None) => Some(*f),
        (Value::Integer(i), None) => Some(*i as f64),
        _ => None,
    }
}

/// Tables a vehicle file may leave out (the optional model extensions).
const OPTIONAL_TABLES: &[&str] = &["road", "sensors"];

/// Sets the number at a dotted key, creating the key (and an optional table) if absent.
fn set(table: &mut Table, key: &str, v: f64) -> Result<(), EstimationError> {
    match key.split_once('.') {
        Some((h, r)) => {
            if !table.contains_key(h) && OPTIONAL_TABLES.contains(&h) {
                table.insert(h.to_string(), Value::Table(Table::new()));
            }
            match table.get_mut(h) {
                Some(Value::Table(t)) => set(t, r, v),
                _ => Err(EstimationError::Parameter(format!(
                    "the vehicle file has no table `{h}`"
                ))),
            }
        }
        None => {
            table.insert(key.to_string(), Value::Float(v));
            Ok(())
        }
    }
}

/// Defaults for optional parameters the file may leave out (model extensions).
fn default_of(key: &str) -> Option<f64> {
    match key {
        "brakes.torque_scale"
        | "sensors.speed_scale"
        | "converter.capacity_scale"
        | "hydraulics.lag_scale"
        | "gearbox.mesh_efficiency"
        | "converter.coast_capacity_scale"
        | "engine.drag_scale"
        | "engine.torque_scale"
        | "driveline.inertia_scale" => Some(1.0),
        "road.grade_pct"
        | "road.section_grade_pct"
        | "road.section_start_m"
        | "road.section_end_m" => Some(0.0),
        _ => None,
    }
}

/// The vehicle-file key a parameter string names (`body.mass_kg` of
/// `body.mass_kg=2000:4000@2500`).
pub fn key_of(arg: &str) -> &str {
    arg.split_once('=').map_or(arg, |(name, _)| name).trim()
}

impl ParamSpec {
    /// Parses `NAME`, `NAME=LOWER:UPPER` or `NAME=LOWER:UPPER@START` against the vehicle
    /// file's table.
    pub fn parse(arg: &str, vehicle: &Table) -> Result<ParamSpec, EstimationError> {
        Self::parse_text(arg, vehicle).map_err(EstimationError::Parameter)
    }

    fn parse_text(arg: &str, vehicle: &Table) -> Result<ParamSpec, String> {
        let name = key_of(arg);
        let bounds = arg.split_once('=').map(|(_, b)| b);
        let (bounds, start) = match bounds.map(|b| b.split_once('@')) {
            Some(Some((b, s))) => (Some(b), Some(s)),
            Some(None) => (bounds, None),
            None => (None, None),
        };
        let file_value = get(vehicle, name)
            .or_else(|| default_of(name))
            .ok_or_else(|| {
                format!("`{name}`: not a number in the vehicle file (expected a dotted key such as body.mass_kg)")
            })?;
        let initial = match start {
            Some(s) => s
                .trim()
                .parse::<f64>()
                .map_err(|_| format!("`{arg}`: start `{s}` is not a number"))?,
            None => file_value,
        };
        let (lower, upper) = match bounds {
            Some(b) => {
                let (lo, hi) = b
                    .split_once(':')
                    .ok_or_else(|| format!("`{arg}`: bounds are LOWER:UPPER"))?;
                let num = |s: &str| {
                    s.trim()
                        .parse::<f64>()
                        .map_err(|_| format!("`{arg}`: `{s}` is not a number"))
                };
                (num(lo)?, num(hi)?)
            }
            None if initial > 0.0 => (0.2 * initial, 5.0 * initial),
            None if initial < 0.0 => (5.0 * initial, 0.2 * initial),
            None => (-1.0, 1.0),
        };
        if !(lower.is_finite() && upper.is_finite())
            || lower >= upper
            || initial < lower
            || initial > upper
        {
            return Err(format!(
                "`{name}`: bounds {lower}..{upper} must be increasing and hold the {} value {initial}",
                if start.is_some() { "start" } else { "file's" }
            ));
        }
        Ok(ParamSpec {
            name: name.to_string(),
            initial,
            lower,
            upper,
        })
    }

    /// The scale of the fit's normalised coordinate: one unit is the initial value's size.
    pub fn scale(&self) -> f64 {
        if self.initial != 0.0 {
            self.initial.abs()
        } else {
            (self.upper - self.lower) / 4.0
        }
    }
}

/// The vehicle file's table with `values` set at the dotted `keys` (a calibrated or extended
/// vehicle file, before validation).
pub fn table_with(base: &Table, keys: &[String], values: &[f64]) -> Result<Table, EstimationError> {
    let mut t = base.clone();
    for (k, &v) in keys.iter().zip(values) {
        set(&mut t, k, v)?;
    }
    Ok(t)
}

/// The vehicle with `values` set at the parameters' keys; an invalid combination is an error.
pub fn vehicle_with(
    base: &Table,
    params: &[ParamSpec],
    values: &[f64],
) -> Result<VehicleParams, EstimationError> {
    let mut t = base.clone();
    for (p, &v) in params.iter().zip(values) {
        set(&mut t, &p.name, v)?;
    }
    let v: VehicleParams = Value::Table(t)
        .try_into()
        .map_err(|e: toml::de::Error| EstimationError::Vehicle(e.message().to_string()))?;
    v.validate()
        .map_err(|p| EstimationError::Vehicle(p.join("; ")))?;
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table() -> Table {
        "[body]\nmass_kg = 2000.0\nf0_n = 300\n[brakes]\nx = 1.0\n"
            .parse()
            .unwrap()
    }

    #[test]
    fn names_bounds_and_defaults() {
        let t = table();
        let p = ParamSpec::parse("body.mass_kg", &t).unwrap();
        assert_eq!((p.initial, p.lower, p.upper), (2000.0, 400.0, 10000.0));
        let p = ParamSpec::parse("body.f0_n=100:600", &t).unwrap();
        assert_eq!((p.initial, p.lower, p.upper), (300.0, 100.0, 600.0));
        let p = ParamSpec::parse("brakes.torque_scale", &t).unwrap();
        assert_eq!(p.initial, 1.0);
        assert!(ParamSpec::parse("body.mass", &t)
            .unwrap_err()
            .to_string()
            .contains("not a number in the vehicle file"));
        assert!(ParamSpec::parse("body.mass_kg=3000:4000", &t)
            .unwrap_err()
            .to_string()
            .contains("must be increasing and hold"));
        let p = ParamSpec::parse("road.section_end_m=0:1500@1500", &t).unwrap();
        assert_eq!((p.initial, p.lower, p.upper), (1500.0, 0.0, 1500.0));
        assert!(ParamSpec::parse("road.section_end_m=0:1500@x", &t)
            .unwrap_err()
            .to_string()
            .contains("start `x` is not a number"));
        assert!(ParamSpec::parse("road.section_end_m=0:1500@2000", &t)
            .unwrap_err()
            .to_string()
            .contains("hold the start value 2000"));
        let mut t2 = t.clone();
        set(&mut t2, "brakes.torque_scale", 1.2).unwrap();
        assert_eq!(get(&t2, "brakes.torque_scale"), Some(1.2));
        assert!(set(&mut t2, "nope.x", 1.0).is_err());
    }
}
