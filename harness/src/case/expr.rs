//! Timeline conditions: a small typed expression language over the bench's signals.
//!
//! `gear == 3 && vehicle_speed_kph > 50`, `!(prndl == D) || throttle_pct * 2 >= 40`.
//! Operators (loosest first): `||`, `&&`, comparisons `== != < <= > >=` (non-chaining),
//! `+ -`, `* /`, unary `!` and `-`; parentheses; numbers (`3`, `0.5`, `2e-3`); `true` and
//! `false`; identifiers are signal names from [`crate::signals`] (values in their
//! user-facing unit) or the lever constants `P R N D L`. Conditions and numbers are
//! type-checked when parsed; `==`/`!=` compare two numbers (exactly) or two conditions.
//!
//! This module owns the public API; `lex` tokenizes, `parse` builds and type-checks the
//! `tree` that [`Expr::eval`] walks.

mod lex;
mod parse;
mod tree;

use std::fmt;

use crate::signals::SignalId;

/// A parse or type error, at a byte offset into the expression text.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ExprError {
    pub offset: usize,
    pub message: String,
}

impl ExprError {
    pub(crate) fn new(offset: usize, message: impl Into<String>) -> ExprError {
        ExprError {
            offset,
            message: message.into(),
        }
    }
}

impl fmt::Display for ExprError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "at offset {}: {}", self.offset, self.message)
    }
}

impl std::error::Error for ExprError {}

/// A compiled, boolean-valued condition.
#[derive(Debug, Clone)]
pub struct Expr {
    source: String,
    root: tree::Cond,
    signals: Vec<SignalId>,
}

impl Expr {
    /// Parses and type-checks a condition. A number-valued expression is an error.
    pub fn parse(src: &str) -> Result<Expr, ExprError> {
        let root = parse::parse(src)?;
        let mut signals = Vec::new();
        root.collect_signals(&mut signals);
        signals.sort_unstable();
        signals.dedup();
        Ok(Expr {
            source: src.to_string(),
            root,
            signals,
        })
    }

    /// Evaluates the condition; `values[id]` is the current value of signal `id`.
    ///
    /// # Panics
    /// If `values` is shorter than the largest referenced signal id (pass all
    /// [`crate::signals::SIGNAL_COUNT`] values).
    pub fn eval(&self, values: &[f64]) -> bool {
        self.root.eval(values)
    }

    /// The signals the condition reads, sorted, without duplicates.
    pub fn signals(&self) -> Vec<SignalId> {
        self.signals.clone()
    }

    /// The text the condition was parsed from.
    pub fn source(&self) -> &str {
        &self.source
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::signals::{GEAR, PRNDL, SIGNAL_COUNT, THROTTLE_PCT, VEHICLE_SPEED_KPH};

    fn values(set: &[(SignalId, f64)]) -> Vec<f64> {
        let mut v = vec![0.0; SIGNAL_COUNT];
        for &(id, x) in set {
            v[id] = x;
        }
        v
    }

    fn eval(src: &str, set: &[(SignalId, f64)]) -> bool {
        match Expr::parse(src) {
            Ok(e) => e.eval(&values(set)),
            Err(e) => panic!("{src}: {e}"),
        }
    }

    fn error(src: &str) -> (usize, String) {
        match Expr::parse(src) {
            Ok(_) => panic!("{src} parsed"),
            Err(e) => (e.offset, e.message),
        }
    }

    #[test]
    fn evaluates_comparisons_logic_and_arithmetic() {
        let s = [(GEAR, 3.0), (VEHICLE_SPEED_KPH, 60.0), (THROTTLE_PCT, 25.0)];
        assert!(eval("gear == 3 && vehicle_speed_kph > 50", &s));
        assert!(!eval("gear != 3 || vehicle_speed_kph < 50", &s));
        assert!(eval("throttle_pct * 2 + 10 == 60", &s));
        assert!(eval("-throttle_pct < -20 && 10 / 4 == 2.5", &s));
        assert!(eval("1 + 2 * 3 == 7 && (1 + 2) * 3 == 9", &s));
        assert!(eval("!(gear <= 2) && gear >= 3", &s));
        assert!(eval("true && !false", &s));
        assert!(eval("(gear == 3) == (throttle_pct > 20)", &s));
        assert!(eval("2.5e1 == throttle_pct", &s));
    }

    #[test]
    fn a_condition_too_long_to_evaluate_safely_is_refused_where_it_gets_too_long() {
        // 50,000 terms would build a tree 50,000 deep: refused at the token past the limit.
        let long = "gear == 1 || ".repeat(50_000) + "gear == 2";
        let (at, message) = error(&long);
        assert!(message.contains("condition too long"), "{message}");
        assert!(at > 0 && at < long.len(), "{at}");
        // 200 terms (800 tokens) are fine, and evaluate.
        let ok = "gear == 1 || ".repeat(199) + "gear == 2";
        assert!(eval(&ok, &[(GEAR, 2.0)]));
        assert!(!eval(&ok, &[(GEAR, 3.0)]));
    }

    #[test]
    fn prndl_constants() {
        assert!(eval("prndl == D", &[(PRNDL, 3.0)]));
        assert!(eval("prndl != R && prndl > N", &[(PRNDL, 4.0)]));
    }

    #[test]
    fn reports_signals_and_source() {
        let e = Expr::parse("gear == 3 && vehicle_speed_kph > gear").map_err(|e| e.message);
        let e = e.as_ref().map(|e| (e.signals(), e.source()));
        assert_eq!(
            e,
            Ok((
                vec![GEAR, VEHICLE_SPEED_KPH],
                "gear == 3 && vehicle_speed_kph > gear"
            ))
        );
    }

    #[test]
    fn unknown_identifier_suggests_nearest_signal() {
        assert_eq!(
            error("gear == 3 && vehicle_sped_kph > 5"),
            (
                13,
                "unknown signal `vehicle_sped_kph`; did you mean `vehicle_speed_kph`?".into()
            )
        );
        assert_eq!(
            error("zzzzzzzz > 1"),
            (0, "unknown signal `zzzzzzzz`".into())
        );
    }

    #[test]
    fn type_errors_at_parse_time() {
        assert_eq!(
            error("gear && 3"),
            (
                0,
                "`&&` needs a condition on each side, found a number".into()
            )
        );
        assert_eq!(error("gear + 1"), (0, parse::NOT_A_CONDITION.into()));
        assert_eq!(
            error("gear == 3 + true"),
            (
                12,
                "`+` needs a number on each side, found a condition".into()
            )
        );
        assert_eq!(
            error("gear == (gear > 2)"),
            (8, "cannot compare a number with a condition".into())
        );
        assert_eq!(error("true < false").0, 0);
        assert_eq!(error("!gear").0, 1);
        assert_eq!(error("-true").0, 1);
    }

    #[test]
    fn syntax_errors() {
        assert_eq!(
            error("1 < gear < 3"),
            (
                9,
                "comparisons cannot be chained; combine them with `&&`".into()
            )
        );
        assert_eq!(error("(gear == 3").0, 10);
        assert_eq!(error("gear == 3 )").0, 10);
        assert_eq!(error("gear ==").0, 7);
        assert_eq!(error("gear == * 3").0, 8);
        assert_eq!(error("   ").0, 0);
        assert_eq!(error(&"(".repeat(100)).0, 64);
    }
}
