//! `[matrix]`: validating the declared variables and expanding their cartesian product
//! into points (declaration order, first variable varying slowest), with the point names
//! used as case-name suffixes.

use crate::case::document::MatrixDecl;
use crate::case::error::{Diag, Span};
use crate::case::value::Num;

/// Most points one case file may expand to.
pub(crate) const MAX_POINTS: usize = 1000;

/// A declared variable.
#[derive(Debug)]
pub(crate) struct Var {
    pub name: String,
    /// The key's span, for "never used" errors.
    pub span: Span,
    /// Its usable values (may be empty when the declaration is in error).
    pub values: Vec<f64>,
}

/// The variables of a file (none without `[matrix]`).
#[derive(Debug, Default)]
pub(crate) struct Matrix {
    pub present: bool,
    pub span: Span,
    pub vars: Vec<Var>,
}

/// One point: a value per variable, `None` only for a variable with no usable values (the
/// file is then in error and the point is a probe that only collects errors).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Point {
    pub values: Vec<Option<f64>>,
}

/// Validates the declaration: plain names, non-empty lists of distinct literal numbers.
pub(crate) fn declare(decl: Option<&MatrixDecl>, diag: &mut Diag<'_>) -> Matrix {
    let Some(decl) = decl else {
        return Matrix::default();
    };
    let mut vars = Vec::new();
    for (name, list) in &decl.vars {
        let name_ok = name
            .get_ref()
            .chars()
            .next()
            .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
            && name
                .get_ref()
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_');
        if !name_ok {
            diag.at(
                &name.span(),
                format!(
                    "matrix variable name `{}` must be a plain name (letters, digits, `_`)",
                    name.get_ref()
                ),
            );
        }
        if list.get_ref().is_empty() {
            diag.at(
                &list.span(),
                format!(
                    "matrix variable `{}` needs at least one value",
                    name.get_ref()
                ),
            );
        }
        let mut values: Vec<f64> = Vec::new();
        for item in list.get_ref() {
            match item.get_ref() {
                Num::Var(_) => {
                    diag.at(&item.span(), "matrix values must be numbers, not variables")
                }
                Num::Lit(v) if values.contains(v) => diag.at(
                    &item.span(),
                    format!(
                        "duplicate value {v} in matrix variable `{}`",
                        name.get_ref()
                    ),
                ),
                Num::Lit(v) => values.push(*v),
            }
        }
        vars.push(Var {
            name: name.get_ref().clone(),
            span: name.span(),
            values,
        });
    }
    Matrix {
        present: true,
        span: decl.span.clone(),
        vars,
    }
}

impl Matrix {
    /// The points to instantiate. With an unusable matrix (an empty variable, too many
    /// points) a single probe point is returned so the rest of the file is still checked.
    pub(crate) fn points(&self, diag: &mut Diag<'_>) -> Vec<Point> {
        let probe = Point {
            values: self
                .vars
                .iter()
                .map(|v| v.values.first().copied())
                .collect(),
        };
        if self.vars.iter().any(|v| v.values.is_empty()) {
            return vec![probe];
        }
        let count = self
            .vars
            .iter()
            .fold(1usize, |n, v| n.saturating_mul(v.values.len()));
        if count > MAX_POINTS {
            diag.at(
                &self.span,
                format!("[matrix] expands to {count} points; at most {MAX_POINTS} are allowed"),
            );
            return vec![probe];
        }
        let mut points = vec![Point { values: Vec::new() }];
        for var in &self.vars {
            points = points
                .iter()
                .flat_map(|p| {
                    var.values.iter().map(move |v| {
                        let mut values = p.values.clone();
                        values.push(Some(*v));
                        Point { values }
                    })
                })
                .collect();
        }
        points
    }

    /// The index of a variable.
    pub(crate) fn index_of(&self, name: &str) -> Option<usize> {
        self.vars.iter().position(|v| v.name == name)
    }

    /// `[tft_c=-20,throttle_pct=15]`, or empty without a matrix.
    pub(crate) fn label(&self, point: &Point) -> String {
        if self.vars.is_empty() {
            return String::new();
        }
        let parts: Vec<String> = self
            .point_values(point)
            .into_iter()
            .map(|(name, v)| format!("{name}={v}"))
            .collect();
        format!("[{}]", parts.join(","))
    }

    /// The point as (variable, value) pairs in declaration order.
    pub(crate) fn point_values(&self, point: &Point) -> Vec<(String, f64)> {
        self.vars
            .iter()
            .zip(&point.values)
            .filter_map(|(var, v)| v.map(|v| (var.name.clone(), v)))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;
    use toml::Spanned;

    fn list(values: &[f64]) -> crate::case::raw::SNumList {
        Spanned::new(
            0..0,
            values
                .iter()
                .map(|v| Spanned::new(0..0, Num::Lit(*v)))
                .collect(),
        )
    }

    fn decl(vars: &[(&str, &[f64])]) -> MatrixDecl {
        MatrixDecl {
            span: 0..0,
            vars: vars
                .iter()
                .map(|(n, v)| (Spanned::new(0..0, n.to_string()), list(v)))
                .collect(),
        }
    }

    #[test]
    fn product_in_declaration_order_first_slowest() {
        let mut diag = Diag::new(Path::new("m.toml"), "");
        let m = declare(
            Some(&decl(&[("a", &[-20.0, 0.5]), ("b", &[1.0, 2.0, 3.0])])),
            &mut diag,
        );
        let labels: Vec<String> = m.points(&mut diag).iter().map(|p| m.label(p)).collect();
        assert_eq!(
            labels,
            [
                "[a=-20,b=1]",
                "[a=-20,b=2]",
                "[a=-20,b=3]",
                "[a=0.5,b=1]",
                "[a=0.5,b=2]",
                "[a=0.5,b=3]"
            ]
        );
        assert_eq!(diag.error_count(), 0);
    }

    #[test]
    fn too_many_points_and_empty_lists_are_errors() {
        let mut diag = Diag::new(Path::new("m.toml"), "");
        let big: Vec<f64> = (0..40).map(f64::from).collect();
        let m = declare(Some(&decl(&[("a", &big), ("b", &big)])), &mut diag);
        assert_eq!(m.points(&mut diag).len(), 1);
        let m = declare(Some(&decl(&[("a", &[])])), &mut diag);
        assert_eq!(m.points(&mut diag), [Point { values: vec![None] }]);
        let messages: Vec<String> = diag.finish().into_iter().map(|e| e.message).collect();
        assert_eq!(
            messages,
            [
                "[matrix] expands to 1600 points; at most 1000 are allowed",
                "matrix variable `a` needs at least one value"
            ]
        );
    }
}
