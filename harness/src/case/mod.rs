//! The case language (placeholder until the loader is written).
pub mod expr;
pub mod model;
