//! Placeholder.
#[derive(Debug, Clone)]
pub struct Expr;
