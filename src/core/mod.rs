//! The instance core both FMI versions share (after Reference-FMUs' one `ModelInstance` under
//! `fmi2Functions.c` and `fmi3Functions.c`): the access to the declared variables, the
//! call-sequence table over both versions' states and functions, a safe instance, the
//! serialised-state format, the logging and the status codes. `fmi2` and `fmi3` hold only
//! their `extern "C"` shims and what differs.

pub mod access;
pub mod boundary;
pub mod instance;
pub mod logging;
pub mod run;
pub mod snapshot;
pub mod state_machine;
pub mod status;

/// The FMI version an instance was made through: it picks the call-sequence rules, the C
/// names in messages and the instantiation token.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FmiVersion {
    /// FMI 2.0 Co-Simulation.
    Fmi2,
    /// FMI 3.0 Co-Simulation.
    Fmi3,
}
