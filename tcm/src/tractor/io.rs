//! The TCU's signals (seed tables 2-4), SI inside: the bench contract's
//! ([`contract::tractor`]), which a real tractor TCU on the bus is judged by too.

pub use contract::tractor::{Shuttle, TcuInputs, TcuOutputs, TractorPhase};
