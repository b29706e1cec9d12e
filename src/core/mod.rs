//! The instance core both FMI versions share (after Reference-FMUs' one `ModelInstance` under
//! `fmi2Functions.c` and `fmi3Functions.c`): the access to the declared variables, the
//! call-sequence table over both versions' states and functions, a safe instance, the
//! serialised-state format, the logging and the status codes. Model Exchange is one more
//! interface over the same instance. `fmi2` and `fmi3` hold only
//! their `extern "C"` shims and what differs.

pub mod access;
pub mod boundary;
pub mod derivatives;
pub mod instance;
pub mod logging;
pub mod model_exchange;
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

/// The FMI interface an instance was made for: Co-Simulation (the FMU integrates) or Model
/// Exchange (the importer integrates the continuous states).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Interface {
    /// fmi2CoSimulation, fmi3InstantiateCoSimulation.
    CoSimulation,
    /// fmi2ModelExchange, fmi3InstantiateModelExchange.
    ModelExchange,
}

impl Interface {
    /// The name in messages.
    pub fn name(self) -> &'static str {
        match self {
            Interface::CoSimulation => "Co-Simulation",
            Interface::ModelExchange => "Model Exchange",
        }
    }
}
