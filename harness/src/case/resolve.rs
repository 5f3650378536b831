//! Numbers at one matrix point: [`Ctx`] resolves `"$variable"`s, records which variables
//! are used, and checks ranges, integers, windows and gears with uniform messages that name
//! the point whenever a value came from a variable.

use toml::Spanned;

use crate::case::error::{Diag, Span};
use crate::case::matrix::{Matrix, Point};
use crate::case::model::Window;
use crate::case::raw::{SNum, SNumList};
use crate::case::suggest;
use crate::case::value::{GearValue, Num};

/// A resolved number: its value, where it was written, and whether it came from a variable.
#[derive(Debug, Clone)]
pub(crate) struct Val {
    pub v: f64,
    pub span: Span,
    pub var: bool,
}

/// Validation context for one matrix point of one file.
pub(crate) struct Ctx<'a, 's> {
    pub diag: &'a mut Diag<'s>,
    matrix: &'a Matrix,
    point: &'a Point,
    label: String,
}

impl<'a, 's> Ctx<'a, 's> {
    pub(crate) fn new(diag: &'a mut Diag<'s>, matrix: &'a Matrix, point: &'a Point) -> Ctx<'a, 's> {
        let label = matrix.label(point);
        Ctx {
            diag,
            matrix,
            point,
            label,
        }
    }

    /// The point's case-name suffix, e.g. `[tft_c=-20]` (empty without a matrix).
    pub(crate) fn point_label(&self) -> &str {
        &self.label
    }

    /// The point as (variable, value) pairs.
    pub(crate) fn point_values(&self) -> Vec<(String, f64)> {
        self.matrix.point_values(self.point)
    }

    pub(crate) fn err(&mut self, span: &Span, message: impl Into<String>) {
        self.diag.at(span, message);
    }

    /// An error about values; names the matrix point when any of them is a variable.
    pub(crate) fn err_vals(&mut self, span: &Span, vals: &[&Val], message: String) {
        if vals.iter().any(|v| v.var) && !self.label.is_empty() {
            let message = format!("{message} (at matrix point {})", self.label);
            self.diag.at(span, message);
        } else {
            self.diag.at(span, message);
        }
    }

    /// Resolves a number; `None` (after reporting) for an undeclared variable.
    pub(crate) fn num(&mut self, n: &SNum) -> Option<Val> {
        let span = n.span();
        let name = match n.get_ref() {
            Num::Lit(v) => {
                return Some(Val {
                    v: *v,
                    span,
                    var: false,
                })
            }
            Num::Var(name) => name,
        };
        let Some(index) = self.matrix.index_of(name) else {
            let message = if self.matrix.present {
                let names: Vec<&str> = self.matrix.vars.iter().map(|v| v.name.as_str()).collect();
                format!(
                    "undeclared matrix variable `${name}`; [matrix] declares: {}{}",
                    names.join(", "),
                    suggest::did_you_mean(name, names.iter().copied())
                )
            } else {
                format!("undeclared matrix variable `${name}`: this file has no [matrix] table")
            };
            self.err(&span, message);
            return None;
        };
        // `None` only in a probe point of a matrix already in error.
        let v = self.point.values.get(index).copied().flatten()?;
        Some(Val { v, span, var: true })
    }

    /// A number in `lo..=hi`.
    pub(crate) fn range(&mut self, key: &str, n: &SNum, lo: f64, hi: f64) -> Option<f64> {
        let val = self.num(n)?;
        if (lo..=hi).contains(&val.v) {
            return Some(val.v);
        }
        let message = format!("`{key}` = {} is out of range {lo}..={hi}", val.v);
        self.err_vals(&val.span, &[&val], message);
        None
    }

    /// A number > 0.
    pub(crate) fn positive(&mut self, key: &str, n: &SNum) -> Option<f64> {
        let val = self.num(n)?;
        if val.v > 0.0 {
            return Some(val.v);
        }
        let message = format!("`{key}` = {} must be greater than 0", val.v);
        self.err_vals(&val.span, &[&val], message);
        None
    }

    /// A number with `lo < v <= hi`.
    pub(crate) fn above_up_to(&mut self, key: &str, n: &SNum, lo: f64, hi: f64) -> Option<f64> {
        let val = self.num(n)?;
        if val.v > lo && val.v <= hi {
            return Some(val.v);
        }
        let message = format!(
            "`{key}` = {} is out of range: needs {lo} < {key} <= {hi}",
            val.v
        );
        self.err_vals(&val.span, &[&val], message);
        None
    }

    /// A count: a whole number >= 1.
    pub(crate) fn count(&mut self, key: &str, n: &SNum) -> Option<u32> {
        let val = self.num(n)?;
        if val.v.fract() == 0.0 && val.v >= 1.0 && val.v <= f64::from(u32::MAX) {
            return Some(val.v as u32);
        }
        let message = format!("`{key}` = {} must be a whole number >= 1", val.v);
        self.err_vals(&val.span, &[&val], message);
        None
    }

    /// A number >= 0.
    pub(crate) fn non_negative(&mut self, key: &str, n: &SNum) -> Option<f64> {
        let val = self.num(n)?;
        if val.v >= 0.0 {
            return Some(val.v);
        }
        let message = format!("`{key}` = {} must not be negative", val.v);
        self.err_vals(&val.span, &[&val], message);
        None
    }

    /// An integer in `lo..=hi`.
    pub(crate) fn integer(&mut self, key: &str, n: &SNum, lo: i64, hi: i64) -> Option<i64> {
        let val = self.num(n)?;
        if val.v.fract() == 0.0 && val.v >= lo as f64 && val.v <= hi as f64 {
            return Some(val.v as i64);
        }
        let message = format!("`{key}` = {} must be an integer in {lo}..={hi}", val.v);
        self.err_vals(&val.span, &[&val], message);
        None
    }

    /// A two-number list `[a, b]`.
    pub(crate) fn pair(&mut self, key: &str, list: &SNumList) -> Option<(Val, Val)> {
        let items = list.get_ref();
        if items.len() != 2 {
            self.err(
                &list.span(),
                format!(
                    "`{key}` must be a pair `[start, end]`, found {} value{}",
                    items.len(),
                    if items.len() == 1 { "" } else { "s" }
                ),
            );
            return None;
        }
        let a = self.num(&items[0]);
        let b = self.num(&items[1]);
        Some((a?, b?))
    }

    /// A time window with `0 <= start < end <= duration_s` (upper bound skipped when the
    /// duration itself is invalid).
    pub(crate) fn window(
        &mut self,
        key: &str,
        list: &SNumList,
        duration_s: Option<f64>,
    ) -> Option<Window> {
        let (start, end) = self.pair(key, list)?;
        let problem = if start.v < 0.0 {
            Some("the start is negative".to_string())
        } else if start.v >= end.v {
            Some("the start must be before the end".to_string())
        } else {
            duration_s
                .filter(|d| end.v > *d)
                .map(|d| format!("the end is after duration_s = {d}"))
        };
        match problem {
            None => Some(Window {
                start_s: start.v,
                end_s: end.v,
            }),
            Some(problem) => {
                let message = format!(
                    "impossible window `{key}` = [{}, {}]: {problem} \
                     (needs 0 <= start < end <= duration_s)",
                    start.v, end.v
                );
                self.err_vals(&list.span(), &[&start, &end], message);
                None
            }
        }
    }

    /// A check gear: 1..=6, `"N"` (0) or `"R"` (-1).
    pub(crate) fn gear(&mut self, key: &str, gear: &Spanned<GearValue>) -> Option<i8> {
        match gear.get_ref() {
            GearValue::Neutral => Some(0),
            GearValue::Reverse => Some(-1),
            GearValue::Num(n) => {
                let n = Spanned::new(gear.span(), n.clone());
                let val = self.num(&n)?;
                if val.v.fract() == 0.0 && (1.0..=6.0).contains(&val.v) {
                    return Some(val.v as i8);
                }
                let message = format!(
                    "`{key}` = {} is not a gear; expected 1 to 6, \"N\" or \"R\"",
                    val.v
                );
                self.err_vals(&val.span, &[&val], message);
                None
            }
        }
    }
}
