//! Raw scalar values that may be written as a literal or as a `"$name"` matrix variable:
//! [`Num`] (any number; TOML integers are accepted) and [`GearValue`] (a gear number, `"N"`
//! or `"R"`).

use std::fmt;

use serde::de::{self, Deserializer, Unexpected, Visitor};
use serde::Deserialize;

/// A number or a reference to a matrix variable.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Num {
    Lit(f64),
    /// The variable's name, without the `$`.
    Var(String),
}

/// A gear as written in a check: a number (or variable), `"N"` or `"R"`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum GearValue {
    Num(Num),
    Neutral,
    Reverse,
}

const NUM_EXPECTED: &str = "a number or a \"$variable\"";
const GEAR_EXPECTED: &str = "a gear (1 to 6, \"N\" or \"R\") or a \"$variable\"";

/// `Some(name)` for a well-formed `$name`.
pub(crate) fn variable(s: &str) -> Option<&str> {
    let name = s.strip_prefix('$')?;
    let mut chars = name.chars();
    let first_ok = chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_');
    (first_ok && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')).then_some(name)
}

fn finite<E: de::Error>(v: f64, expected: &dyn de::Expected) -> Result<f64, E> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(E::invalid_value(Unexpected::Float(v), expected))
    }
}

struct NumVisitor;

impl Visitor<'_> for NumVisitor {
    type Value = Num;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(NUM_EXPECTED)
    }

    fn visit_i64<E: de::Error>(self, v: i64) -> Result<Num, E> {
        Ok(Num::Lit(v as f64))
    }

    fn visit_u64<E: de::Error>(self, v: u64) -> Result<Num, E> {
        Ok(Num::Lit(v as f64))
    }

    fn visit_f64<E: de::Error>(self, v: f64) -> Result<Num, E> {
        finite(v, &self).map(Num::Lit)
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<Num, E> {
        match variable(v) {
            Some(name) => Ok(Num::Var(name.to_string())),
            None => Err(E::invalid_value(Unexpected::Str(v), &self)),
        }
    }
}

impl<'de> Deserialize<'de> for Num {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Num, D::Error> {
        d.deserialize_any(NumVisitor)
    }
}

struct GearVisitor;

impl Visitor<'_> for GearVisitor {
    type Value = GearValue;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(GEAR_EXPECTED)
    }

    fn visit_i64<E: de::Error>(self, v: i64) -> Result<GearValue, E> {
        Ok(GearValue::Num(Num::Lit(v as f64)))
    }

    fn visit_u64<E: de::Error>(self, v: u64) -> Result<GearValue, E> {
        Ok(GearValue::Num(Num::Lit(v as f64)))
    }

    fn visit_f64<E: de::Error>(self, v: f64) -> Result<GearValue, E> {
        finite(v, &self).map(|v| GearValue::Num(Num::Lit(v)))
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<GearValue, E> {
        match (v, variable(v)) {
            ("N", _) => Ok(GearValue::Neutral),
            ("R", _) => Ok(GearValue::Reverse),
            (_, Some(name)) => Ok(GearValue::Num(Num::Var(name.to_string()))),
            _ => Err(E::invalid_value(Unexpected::Str(v), &self)),
        }
    }
}

impl<'de> Deserialize<'de> for GearValue {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<GearValue, D::Error> {
        d.deserialize_any(GearVisitor)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Deserialize)]
    struct Doc {
        n: Num,
        g: GearValue,
    }

    fn parse(src: &str) -> Result<(Num, GearValue), String> {
        toml::from_str::<Doc>(src)
            .map(|d| (d.n, d.g))
            .map_err(|e| e.message().to_string())
    }

    #[test]
    fn numbers_integers_and_variables() {
        assert_eq!(
            parse("n = 3\ng = 2"),
            Ok((Num::Lit(3.0), GearValue::Num(Num::Lit(2.0))))
        );
        assert_eq!(
            parse("n = -0.5\ng = \"N\""),
            Ok((Num::Lit(-0.5), GearValue::Neutral))
        );
        assert_eq!(
            parse("n = \"$tft_c\"\ng = \"R\""),
            Ok((Num::Var("tft_c".into()), GearValue::Reverse))
        );
        assert_eq!(
            parse("n = 1\ng = \"$g\""),
            Ok((Num::Lit(1.0), GearValue::Num(Num::Var("g".into()))))
        );
    }

    #[test]
    fn rejects_other_strings_and_non_finite() {
        assert_eq!(
            parse("n = \"abc\"\ng = 1"),
            Err("invalid value: string \"abc\", expected a number or a \"$variable\"".into())
        );
        assert!(parse("n = \"$\"\ng = 1").is_err());
        assert!(parse("n = nan\ng = 1").is_err());
        assert!(parse("n = 1\ng = \"D\"").is_err());
        assert!(parse("n = true\ng = 1").is_err());
    }
}
