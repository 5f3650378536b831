//! The TCM's inputs and outputs are the bench contract's ([`contract::io`]): the reference
//! TCM implements the contract every TCM on the bench is judged by.

pub use contract::io::*;
