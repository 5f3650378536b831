//! Reporters (placeholder until written).
