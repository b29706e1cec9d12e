//! The FMI 2.0 Co-Simulation layer: the thin `extern "C"` boundary over the shared
//! [`crate::core`], and the library's packaged name. The core's modules are re-exported under
//! their old paths, so importers of `fmi2::instance` and the like keep working.

pub mod ffi;
#[cfg(any(windows, target_os = "macos"))]
mod own_file;
pub mod packaging;

pub use crate::core::{access, instance, logging, run, snapshot, state_machine, status};
/// The declarations, as the FMI layer has always named them.
pub use crate::variables;
