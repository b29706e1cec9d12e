//! The FMI 2.0 Co-Simulation layer: the variable table, the call-sequence rules, a safe
//! instance, the serialised-state format, and the thin `extern "C"` boundary.

pub mod access;
pub mod ffi;
pub mod instance;
pub mod logging;
pub mod snapshot;
pub mod state_machine;
pub mod status;
pub mod variables;
