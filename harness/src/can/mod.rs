//! CAN: the pieces the bench needs to talk to a TCM over frames. For now the signal codec
//! (DBC bit packing); the database, signal map and transports build on it.

pub mod database;
pub mod signal_codec;
