//! The compiled form of a condition: two small typed trees (conditions and numbers), so
//! evaluation needs no run-time type tags, plus folding of constant sub-expressions.

use crate::signals::SignalId;

/// A number-valued sub-expression.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum Num {
    Const(f64),
    Signal(SignalId),
    Neg(Box<Num>),
    Arith(ArithOp, Box<Num>, Box<Num>),
}

/// A boolean-valued (sub-)expression.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum Cond {
    Const(bool),
    Not(Box<Cond>),
    And(Box<Cond>, Box<Cond>),
    Or(Box<Cond>, Box<Cond>),
    /// Comparison of two numbers (equality is exact).
    Compare(CmpOp, Box<Num>, Box<Num>),
    /// `==` (true) or `!=` (false) between two conditions.
    Same(bool, Box<Cond>, Box<Cond>),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum ArithOp {
    Add,
    Sub,
    Mul,
    Div,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum CmpOp {
    Eq,
    Ne,
    Lt,
    Le,
    Gt,
    Ge,
}

impl ArithOp {
    fn apply(self, a: f64, b: f64) -> f64 {
        match self {
            ArithOp::Add => a + b,
            ArithOp::Sub => a - b,
            ArithOp::Mul => a * b,
            ArithOp::Div => a / b,
        }
    }
}

impl CmpOp {
    fn apply(self, a: f64, b: f64) -> bool {
        match self {
            CmpOp::Eq => a == b,
            CmpOp::Ne => a != b,
            CmpOp::Lt => a < b,
            CmpOp::Le => a <= b,
            CmpOp::Gt => a > b,
            CmpOp::Ge => a >= b,
        }
    }
}

impl Num {
    pub(super) fn eval(&self, values: &[f64]) -> f64 {
        match self {
            Num::Const(v) => *v,
            Num::Signal(id) => values[*id],
            Num::Neg(a) => -a.eval(values),
            Num::Arith(op, a, b) => op.apply(a.eval(values), b.eval(values)),
        }
    }

    /// `-a`, folded when `a` is constant.
    pub(super) fn neg(a: Num) -> Num {
        match a {
            Num::Const(v) => Num::Const(-v),
            a => Num::Neg(Box::new(a)),
        }
    }

    /// `a op b`, folded when both are constant.
    pub(super) fn arith(op: ArithOp, a: Num, b: Num) -> Num {
        match (a, b) {
            (Num::Const(x), Num::Const(y)) => Num::Const(op.apply(x, y)),
            (a, b) => Num::Arith(op, Box::new(a), Box::new(b)),
        }
    }

    pub(super) fn collect_signals(&self, out: &mut Vec<SignalId>) {
        match self {
            Num::Const(_) => {}
            Num::Signal(id) => out.push(*id),
            Num::Neg(a) => a.collect_signals(out),
            Num::Arith(_, a, b) => {
                a.collect_signals(out);
                b.collect_signals(out);
            }
        }
    }
}

impl Cond {
    pub(super) fn eval(&self, values: &[f64]) -> bool {
        match self {
            Cond::Const(v) => *v,
            Cond::Not(a) => !a.eval(values),
            Cond::And(a, b) => a.eval(values) && b.eval(values),
            Cond::Or(a, b) => a.eval(values) || b.eval(values),
            Cond::Compare(op, a, b) => op.apply(a.eval(values), b.eval(values)),
            Cond::Same(equal, a, b) => (a.eval(values) == b.eval(values)) == *equal,
        }
    }

    pub(super) fn not(a: Cond) -> Cond {
        match a {
            Cond::Const(v) => Cond::Const(!v),
            a => Cond::Not(Box::new(a)),
        }
    }

    pub(super) fn compare(op: CmpOp, a: Num, b: Num) -> Cond {
        match (a, b) {
            (Num::Const(x), Num::Const(y)) => Cond::Const(op.apply(x, y)),
            (a, b) => Cond::Compare(op, Box::new(a), Box::new(b)),
        }
    }

    pub(super) fn collect_signals(&self, out: &mut Vec<SignalId>) {
        match self {
            Cond::Const(_) => {}
            Cond::Not(a) => a.collect_signals(out),
            Cond::And(a, b) | Cond::Or(a, b) | Cond::Same(_, a, b) => {
                a.collect_signals(out);
                b.collect_signals(out);
            }
            Cond::Compare(_, a, b) => {
                a.collect_signals(out);
                b.collect_signals(out);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constants_fold() {
        assert_eq!(Num::neg(Num::Const(2.0)), Num::Const(-2.0));
        assert_eq!(
            Num::arith(ArithOp::Mul, Num::Const(2.0), Num::Const(3.0)),
            Num::Const(6.0)
        );
        assert_eq!(
            Cond::compare(CmpOp::Lt, Num::Const(1.0), Num::Const(2.0)),
            Cond::Const(true)
        );
        assert_eq!(Cond::not(Cond::Const(true)), Cond::Const(false));
    }

    #[test]
    fn evaluates_against_signal_values() {
        let sum = Num::arith(ArithOp::Add, Num::Signal(0), Num::Signal(1));
        let cond = Cond::compare(CmpOp::Eq, sum, Num::Const(5.0));
        assert!(cond.eval(&[2.0, 3.0]));
        assert!(!cond.eval(&[2.0, 3.5]));
    }
}
