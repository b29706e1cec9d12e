//! The FMI 2.0 Co-Simulation call-sequence rules as data: for every function, the set of
//! instance states in which the standard allows it (after Reference-FMUs' `MASK_fmi2*`).
#![forbid(unsafe_code)]

use serde::{Deserialize, Serialize};

/// The states of a Co-Simulation instance (FMI 2.0 §4.2.4).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[repr(u16)]
pub enum MachineState {
    /// After fmi2Instantiate or fmi2Reset.
    Instantiated = 1 << 0,
    /// Between fmi2EnterInitializationMode and fmi2ExitInitializationMode.
    InitializationMode = 1 << 1,
    /// Ready for fmi2DoStep.
    StepComplete = 1 << 2,
    /// Never entered: this FMU steps synchronously.
    StepInProgress = 1 << 3,
    /// After fmi2DoStep returned fmi2Discard (divergence).
    StepFailed = 1 << 4,
    /// Never entered: there is no asynchronous step to cancel.
    StepCanceled = 1 << 5,
    /// After fmi2Terminate.
    Terminated = 1 << 6,
    /// After a function returned fmi2Error.
    Error = 1 << 7,
    /// After a function returned fmi2Fatal.
    Fatal = 1 << 8,
}

impl MachineState {
    /// The name used in log messages.
    pub fn name(self) -> &'static str {
        match self {
            Self::Instantiated => "Instantiated",
            Self::InitializationMode => "InitializationMode",
            Self::StepComplete => "StepComplete",
            Self::StepInProgress => "StepInProgress",
            Self::StepFailed => "StepFailed",
            Self::StepCanceled => "StepCanceled",
            Self::Terminated => "Terminated",
            Self::Error => "Error",
            Self::Fatal => "Fatal",
        }
    }
}

/// Every exported function that takes an instance.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[allow(missing_docs)]
pub enum Function {
    SetDebugLogging,
    FreeInstance,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetReal,
    GetInteger,
    GetBoolean,
    GetString,
    SetReal,
    SetInteger,
    SetBoolean,
    SetString,
    GetFmuState,
    SetFmuState,
    FreeFmuState,
    SerializedFmuStateSize,
    SerializeFmuState,
    DeSerializeFmuState,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
    /// Any Model Exchange function: exported so every importer can bind, never allowed.
    ModelExchange(&'static str),
}

use MachineState as S;

const fn mask(states: &[MachineState]) -> u16 {
    let mut bits = 0;
    let mut i = 0;
    while i < states.len() {
        bits |= states[i] as u16;
        i += 1;
    }
    bits
}

const ANY: u16 = mask(&[
    S::Instantiated,
    S::InitializationMode,
    S::StepComplete,
    S::StepInProgress,
    S::StepFailed,
    S::StepCanceled,
    S::Terminated,
    S::Error,
    S::Fatal,
]);
const NOT_FATAL: u16 = ANY & !(S::Fatal as u16);
const GETTERS: u16 = mask(&[
    S::InitializationMode,
    S::StepComplete,
    S::StepFailed,
    S::StepCanceled,
    S::Terminated,
    S::Error,
]);
const SETTERS: u16 = mask(&[S::Instantiated, S::InitializationMode, S::StepComplete]);
const STATUS: u16 = mask(&[
    S::StepComplete,
    S::StepInProgress,
    S::StepFailed,
    S::Terminated,
]);

impl Function {
    /// The exported C name, for messages.
    pub fn name(self) -> &'static str {
        match self {
            Self::SetDebugLogging => "fmi2SetDebugLogging",
            Self::FreeInstance => "fmi2FreeInstance",
            Self::SetupExperiment => "fmi2SetupExperiment",
            Self::EnterInitializationMode => "fmi2EnterInitializationMode",
            Self::ExitInitializationMode => "fmi2ExitInitializationMode",
            Self::Terminate => "fmi2Terminate",
            Self::Reset => "fmi2Reset",
            Self::GetReal => "fmi2GetReal",
            Self::GetInteger => "fmi2GetInteger",
            Self::GetBoolean => "fmi2GetBoolean",
            Self::GetString => "fmi2GetString",
            Self::SetReal => "fmi2SetReal",
            Self::SetInteger => "fmi2SetInteger",
            Self::SetBoolean => "fmi2SetBoolean",
            Self::SetString => "fmi2SetString",
            Self::GetFmuState => "fmi2GetFMUstate",
            Self::SetFmuState => "fmi2SetFMUstate",
            Self::FreeFmuState => "fmi2FreeFMUstate",
            Self::SerializedFmuStateSize => "fmi2SerializedFMUstateSize",
            Self::SerializeFmuState => "fmi2SerializeFMUstate",
            Self::DeSerializeFmuState => "fmi2DeSerializeFMUstate",
            Self::GetDirectionalDerivative => "fmi2GetDirectionalDerivative",
            Self::SetRealInputDerivatives => "fmi2SetRealInputDerivatives",
            Self::GetRealOutputDerivatives => "fmi2GetRealOutputDerivatives",
            Self::DoStep => "fmi2DoStep",
            Self::CancelStep => "fmi2CancelStep",
            Self::GetStatus => "fmi2GetStatus",
            Self::GetRealStatus => "fmi2GetRealStatus",
            Self::GetIntegerStatus => "fmi2GetIntegerStatus",
            Self::GetBooleanStatus => "fmi2GetBooleanStatus",
            Self::GetStringStatus => "fmi2GetStringStatus",
            Self::ModelExchange(name) => name,
        }
    }

    /// The states in which the standard allows this function, as a bit set.
    pub fn allowed_states(self) -> u16 {
        match self {
            // Freeing is always allowed so that a host can never be forced to leak.
            Self::FreeInstance => ANY,
            Self::SetDebugLogging | Self::Reset => NOT_FATAL,
            Self::SetupExperiment | Self::EnterInitializationMode => mask(&[S::Instantiated]),
            Self::ExitInitializationMode => mask(&[S::InitializationMode]),
            Self::Terminate => mask(&[S::StepComplete, S::StepFailed]),
            Self::GetReal | Self::GetInteger | Self::GetBoolean | Self::GetString => GETTERS,
            Self::GetDirectionalDerivative => GETTERS,
            Self::SetReal | Self::SetInteger | Self::SetBoolean | Self::SetString => SETTERS,
            Self::SetRealInputDerivatives => SETTERS,
            Self::GetFmuState
            | Self::SetFmuState
            | Self::FreeFmuState
            | Self::SerializedFmuStateSize
            | Self::SerializeFmuState
            | Self::DeSerializeFmuState => NOT_FATAL,
            Self::GetRealOutputDerivatives => mask(&[
                S::StepComplete,
                S::StepFailed,
                S::StepCanceled,
                S::Terminated,
                S::Error,
            ]),
            Self::DoStep => mask(&[S::StepComplete]),
            Self::CancelStep => mask(&[S::StepInProgress]),
            Self::GetStatus
            | Self::GetRealStatus
            | Self::GetIntegerStatus
            | Self::GetBooleanStatus
            | Self::GetStringStatus => STATUS,
            Self::ModelExchange(_) => 0,
        }
    }

    /// Whether the function may be called in `state`.
    pub fn allowed_in(self, state: MachineState) -> bool {
        self.allowed_states() & state as u16 != 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_few_rules_of_the_standard() {
        assert!(Function::DoStep.allowed_in(S::StepComplete));
        assert!(!Function::DoStep.allowed_in(S::InitializationMode));
        assert!(!Function::SetupExperiment.allowed_in(S::StepComplete));
        assert!(Function::GetReal.allowed_in(S::StepFailed));
        assert!(!Function::GetReal.allowed_in(S::Instantiated));
        assert!(Function::FreeInstance.allowed_in(S::Fatal));
        assert!(!Function::Reset.allowed_in(S::Fatal));
        assert!(!Function::ModelExchange("fmi2SetTime").allowed_in(S::StepComplete));
    }
}
