//! Recursive-descent parser and type checker: tokens to a typed [`Cond`] tree.
//!
//! Precedence, loosest first: `||`, `&&`, comparisons (non-chaining), `+ -`, `* /`, unary
//! `! -`. Every node is typed (condition or number) as it is built, so type errors are
//! reported at parse time at the offending operand.

use super::lex::{tokenize, Tok, Token};
use super::tree::{ArithOp, CmpOp, Cond, Num};
use super::ExprError;
use crate::case::suggest;
use crate::signals::{signal_by_name, PRNDL_CONSTANTS, SIGNALS};

/// Nesting limit for parentheses and unary operators, so hostile input cannot overflow the
/// stack.
const MAX_DEPTH: usize = 64;

/// Length limit, in tokens: a long `||`, `&&` or `+` chain builds a tree as deep as it is
/// long, and evaluating (or dropping) a tree recurses, so hostile input must not be able to
/// make one deep enough to overflow the stack.
pub const MAX_TOKENS: usize = 1000;

/// The top-level error for a well-formed but number-valued expression.
pub(super) const NOT_A_CONDITION: &str = "expected a condition such as `gear == 3`";

/// Parses and type-checks a condition.
pub(super) fn parse(src: &str) -> Result<Cond, ExprError> {
    let tokens = tokenize(src)?;
    // The last token is `End`.
    if tokens.len() > MAX_TOKENS + 1 {
        return Err(ExprError::new(
            tokens[MAX_TOKENS].start,
            format!(
                "condition too long: more than {MAX_TOKENS} operands and operators (split it \
                 into several checks or phases)"
            ),
        ));
    }
    if tokens.len() == 1 {
        return Err(ExprError::new(
            0,
            format!("empty condition; {NOT_A_CONDITION}"),
        ));
    }
    let mut parser = Parser {
        src,
        tokens,
        pos: 0,
        depth: 0,
    };
    let top = parser.or()?;
    let next = parser.peek();
    if next.tok != Tok::End {
        return Err(ExprError::new(
            next.start,
            format!(
                "expected an operator or the end of the condition, found `{}`",
                parser.text(next)
            ),
        ));
    }
    match top.node {
        Node::Cond(c) => Ok(c),
        Node::Num(_) => Err(ExprError::new(top.start, NOT_A_CONDITION)),
    }
}

enum Node {
    Num(Num),
    Cond(Cond),
}

/// A parsed sub-expression and the offset where it starts.
struct Typed {
    node: Node,
    start: usize,
}

impl Typed {
    fn cond(node: Cond, start: usize) -> Typed {
        Typed {
            node: Node::Cond(node),
            start,
        }
    }

    fn num(node: Num, start: usize) -> Typed {
        Typed {
            node: Node::Num(node),
            start,
        }
    }

    fn into_cond(self, op: &str) -> Result<Cond, ExprError> {
        match self.node {
            Node::Cond(c) => Ok(c),
            Node::Num(_) => Err(ExprError::new(
                self.start,
                format!("`{op}` needs a condition on each side, found a number"),
            )),
        }
    }

    fn into_num(self, op: &str) -> Result<Num, ExprError> {
        match self.node {
            Node::Num(n) => Ok(n),
            Node::Cond(_) => Err(ExprError::new(
                self.start,
                format!("`{op}` needs a number on each side, found a condition"),
            )),
        }
    }
}

struct Parser<'s> {
    src: &'s str,
    tokens: Vec<Token<'s>>,
    pos: usize,
    depth: usize,
}

impl<'s> Parser<'s> {
    fn peek(&self) -> Token<'s> {
        // `tokenize` always ends with `End`, and `pos` never moves past it.
        self.tokens[self.pos.min(self.tokens.len() - 1)]
    }

    fn advance(&mut self) -> Token<'s> {
        let token = self.peek();
        if token.tok != Tok::End {
            self.pos += 1;
        }
        token
    }

    fn text(&self, token: Token<'_>) -> &'s str {
        &self.src[token.start..token.end]
    }

    fn enter(&mut self, offset: usize) -> Result<(), ExprError> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return Err(ExprError::new(offset, "condition is nested too deeply"));
        }
        Ok(())
    }

    fn or(&mut self) -> Result<Typed, ExprError> {
        let mut left = self.and()?;
        while self.peek().tok == Tok::Or {
            self.advance();
            let right = self.and()?;
            let start = left.start;
            let (a, b) = (left.into_cond("||")?, right.into_cond("||")?);
            left = Typed::cond(Cond::Or(Box::new(a), Box::new(b)), start);
        }
        Ok(left)
    }

    fn and(&mut self) -> Result<Typed, ExprError> {
        let mut left = self.comparison()?;
        while self.peek().tok == Tok::And {
            self.advance();
            let right = self.comparison()?;
            let start = left.start;
            let (a, b) = (left.into_cond("&&")?, right.into_cond("&&")?);
            left = Typed::cond(Cond::And(Box::new(a), Box::new(b)), start);
        }
        Ok(left)
    }

    fn comparison(&mut self) -> Result<Typed, ExprError> {
        let left = self.sum()?;
        let Some((op, symbol)) = comparison_op(self.peek().tok) else {
            return Ok(left);
        };
        self.advance();
        let right = self.sum()?;
        let next = self.peek();
        if comparison_op(next.tok).is_some() {
            return Err(ExprError::new(
                next.start,
                "comparisons cannot be chained; combine them with `&&`",
            ));
        }
        let start = left.start;
        let node = match (left.node, right.node) {
            (Node::Num(a), Node::Num(b)) => Cond::compare(op, a, b),
            (Node::Cond(a), Node::Cond(b)) if matches!(op, CmpOp::Eq | CmpOp::Ne) => {
                Cond::Same(op == CmpOp::Eq, Box::new(a), Box::new(b))
            }
            (Node::Cond(_), Node::Cond(_)) => {
                return Err(ExprError::new(
                    start,
                    format!("`{symbol}` compares numbers, found a condition"),
                ))
            }
            (Node::Num(_), Node::Cond(_)) => {
                return Err(ExprError::new(
                    right.start,
                    "cannot compare a number with a condition",
                ))
            }
            (Node::Cond(_), Node::Num(_)) => {
                return Err(ExprError::new(
                    right.start,
                    "cannot compare a condition with a number",
                ))
            }
        };
        Ok(Typed::cond(node, start))
    }

    fn sum(&mut self) -> Result<Typed, ExprError> {
        let mut left = self.product()?;
        loop {
            let (op, symbol) = match self.peek().tok {
                Tok::Plus => (ArithOp::Add, "+"),
                Tok::Minus => (ArithOp::Sub, "-"),
                _ => return Ok(left),
            };
            self.advance();
            let right = self.product()?;
            let start = left.start;
            let (a, b) = (left.into_num(symbol)?, right.into_num(symbol)?);
            left = Typed::num(Num::arith(op, a, b), start);
        }
    }

    fn product(&mut self) -> Result<Typed, ExprError> {
        let mut left = self.unary()?;
        loop {
            let (op, symbol) = match self.peek().tok {
                Tok::Star => (ArithOp::Mul, "*"),
                Tok::Slash => (ArithOp::Div, "/"),
                _ => return Ok(left),
            };
            self.advance();
            let right = self.unary()?;
            let start = left.start;
            let (a, b) = (left.into_num(symbol)?, right.into_num(symbol)?);
            left = Typed::num(Num::arith(op, a, b), start);
        }
    }

    fn unary(&mut self) -> Result<Typed, ExprError> {
        let token = self.peek();
        let node =
            match token.tok {
                Tok::Not => {
                    self.advance();
                    self.enter(token.start)?;
                    let operand = self.unary()?;
                    self.depth -= 1;
                    match operand.node {
                        Node::Cond(c) => Typed::cond(Cond::not(c), token.start),
                        Node::Num(_) => return Err(ExprError::new(
                            operand.start,
                            "`!` needs a condition, found a number (for \"not equal\" write `!=`)",
                        )),
                    }
                }
                Tok::Minus => {
                    self.advance();
                    self.enter(token.start)?;
                    let operand = self.unary()?;
                    self.depth -= 1;
                    let start = operand.start;
                    match operand.node {
                        Node::Num(n) => Typed::num(Num::neg(n), token.start),
                        Node::Cond(_) => {
                            return Err(ExprError::new(
                                start,
                                "unary `-` needs a number, found a condition",
                            ))
                        }
                    }
                }
                _ => self.primary()?,
            };
        Ok(node)
    }

    fn primary(&mut self) -> Result<Typed, ExprError> {
        let token = self.advance();
        match token.tok {
            Tok::Num(v) => Ok(Typed::num(Num::Const(v), token.start)),
            Tok::Ident(name) => identifier(name, token.start),
            Tok::LParen => {
                self.enter(token.start)?;
                let inner = self.or()?;
                self.depth -= 1;
                let close = self.advance();
                if close.tok != Tok::RParen {
                    let found = if close.tok == Tok::End {
                        "the end of the condition".to_string()
                    } else {
                        format!("`{}`", self.text(close))
                    };
                    return Err(ExprError::new(
                        close.start,
                        format!("expected `)` to close the `(`, found {found}"),
                    ));
                }
                Ok(Typed {
                    node: inner.node,
                    start: token.start,
                })
            }
            Tok::End => Err(ExprError::new(
                token.start,
                "unexpected end of condition; expected a number, a signal or `(`",
            )),
            _ => Err(ExprError::new(
                token.start,
                format!(
                    "expected a number, a signal or `(`, found `{}`",
                    self.text(token)
                ),
            )),
        }
    }
}

fn comparison_op(tok: Tok<'_>) -> Option<(CmpOp, &'static str)> {
    Some(match tok {
        Tok::Eq => (CmpOp::Eq, "=="),
        Tok::Ne => (CmpOp::Ne, "!="),
        Tok::Lt => (CmpOp::Lt, "<"),
        Tok::Le => (CmpOp::Le, "<="),
        Tok::Gt => (CmpOp::Gt, ">"),
        Tok::Ge => (CmpOp::Ge, ">="),
        _ => return None,
    })
}

/// `true`, `false`, a signal or a PRNDL constant.
fn identifier(name: &str, start: usize) -> Result<Typed, ExprError> {
    match name {
        "true" => return Ok(Typed::cond(Cond::Const(true), start)),
        "false" => return Ok(Typed::cond(Cond::Const(false), start)),
        _ => {}
    }
    if let Some(id) = signal_by_name(name) {
        return Ok(Typed::num(Num::Signal(id), start));
    }
    if let Some((_, code)) = PRNDL_CONSTANTS.iter().find(|(c, _)| *c == name) {
        return Ok(Typed::num(Num::Const(*code), start));
    }
    let known = SIGNALS
        .iter()
        .map(|s| s.name)
        .chain(PRNDL_CONSTANTS.iter().map(|(c, _)| *c));
    Err(ExprError::new(
        start,
        format!(
            "unknown signal `{name}`{}",
            suggest::did_you_mean(name, known)
        ),
    ))
}
