//! The FMI 2.0 Co-Simulation layer: the access to the declared variables, the call-sequence rules, a safe
//! instance, the serialised-state format, and the thin `extern "C"` boundary.

pub mod access;
pub mod ffi;
pub mod instance;
pub mod logging;
#[cfg(any(windows, target_os = "macos"))]
mod own_file;
pub mod packaging;
pub mod run;
pub mod snapshot;
pub mod state_machine;
pub mod status;
/// The declarations, as the FMI layer has always named them.
pub use crate::variables;
