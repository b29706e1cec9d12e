//! The call-sequence rules of FMI 2.0 and FMI 3.0, Co-Simulation and Model Exchange, as
//! data: for every function, the set of instance states in which each standard allows it
//! (after Reference-FMUs' `MASK_fmi2*` and `MASK_fmi3*`), and the interface it belongs to.
//! One set of states serves both versions and both interfaces: FMI 3.0's Step Mode is FMI
//! 2.0's StepComplete, a step FMI 3.0 discards leaves the instance in StepFailed, as FMI
//! 2.0's fmi2Discard does, and only Model Exchange enters Event Mode (in FMI 2.0) and
//! Continuous-Time Mode, so the masks can hold the states of both interfaces.
#![forbid(unsafe_code)]

use serde::{Deserialize, Serialize};

use super::{FmiVersion, Interface};

/// The states of a Co-Simulation instance (FMI 2.0 §4.2.4, FMI 3.0 §4.2). New states go at
/// the end: the serialised-state format stores the variant's position.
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
    /// FMI 3.0 Configuration Mode: never entered (no structural parameters).
    ConfigurationMode = 1 << 9,
    /// FMI 3.0 Reconfiguration Mode: never entered (no structural parameters).
    ReconfigurationMode = 1 << 10,
    /// Event Mode: Model Exchange's, of both versions (Co-Simulation never enters it:
    /// hasEventMode = false).
    EventMode = 1 << 11,
    /// FMI 3.0 Intermediate Update Mode: never entered (providesIntermediateUpdate = false).
    IntermediateUpdateMode = 1 << 12,
    /// Model Exchange's Continuous-Time Mode, where the importer integrates the states.
    ContinuousTimeMode = 1 << 13,
}

impl MachineState {
    /// The name used in log messages of `version`'s instances.
    pub fn name_in(self, version: FmiVersion) -> &'static str {
        match (self, version) {
            (Self::StepComplete, FmiVersion::Fmi3) => "StepMode",
            (Self::StepFailed, FmiVersion::Fmi3) => "StepMode after a discarded step",
            _ => self.name(),
        }
    }

    /// The name used in log messages (FMI 2.0's).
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
            Self::ConfigurationMode => "ConfigurationMode",
            Self::ReconfigurationMode => "ReconfigurationMode",
            Self::EventMode => "EventMode",
            Self::IntermediateUpdateMode => "IntermediateUpdateMode",
            Self::ContinuousTimeMode => "ContinuousTimeMode",
        }
    }
}

/// Every exported function that takes an instance, of either version. The shared variants
/// are the same operation in both (`GetReal` is fmi2GetReal and fmi3GetFloat64).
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
    /// Model Exchange: fmi2EnterEventMode, fmi3EnterEventMode.
    EnterEventMode,
    /// Model Exchange: fmi2NewDiscreteStates, fmi3UpdateDiscreteStates.
    NewDiscreteStates,
    /// Model Exchange: fmi3EvaluateDiscreteStates (nothing to evaluate: no discrete states).
    EvaluateDiscreteStates,
    /// Model Exchange: fmi2EnterContinuousTimeMode, fmi3EnterContinuousTimeMode.
    EnterContinuousTimeMode,
    /// Model Exchange: fmi2CompletedIntegratorStep, fmi3CompletedIntegratorStep.
    CompletedIntegratorStep,
    /// Model Exchange: fmi2SetTime, fmi3SetTime.
    SetTime,
    /// Model Exchange: fmi2SetContinuousStates, fmi3SetContinuousStates.
    SetContinuousStates,
    /// Model Exchange: fmi2GetDerivatives, fmi3GetContinuousStateDerivatives.
    GetDerivatives,
    /// Model Exchange: fmi2GetEventIndicators, fmi3GetEventIndicators.
    GetEventIndicators,
    /// Model Exchange: fmi2GetContinuousStates, fmi3GetContinuousStates.
    GetContinuousStates,
    /// Model Exchange: fmi2GetNominalsOfContinuousStates, fmi3GetNominalsOfContinuousStates.
    GetNominalsOfContinuousStates,
    /// Model Exchange: fmi3GetNumberOfContinuousStates, fmi3GetNumberOfEventIndicators.
    NumberOf(&'static str),
    /// FMI 3.0: a getter of a type this FMU has no variable of (Float32, Int8 … UInt64,
    /// Binary): allowed where getters are, and then refused for the value reference.
    GetOther(&'static str),
    /// FMI 3.0: a setter of a type this FMU has no variable of.
    SetOther(&'static str),
    /// fmi3GetAdjointDerivative.
    GetAdjointDerivative,
    /// fmi3GetInt64: the Enumerations.
    GetInt64,
    /// fmi3SetInt64: the Enumerations.
    SetInt64,
    /// fmi3GetNumberOfVariableDependencies and fmi3GetVariableDependencies.
    VariableDependencies(&'static str),
    /// fmi3EnterConfigurationMode, fmi3ExitConfigurationMode: never allowed (no structural
    /// parameters).
    Configuration(&'static str),
    /// fmi3EnterStepMode: never allowed (Co-Simulation's hasEventMode = false).
    EventMode(&'static str),
    /// The clock functions: never allowed (no clocks).
    Clock(&'static str),
    /// fmi3ActivateModelPartition: never allowed (Scheduled Execution is not supported).
    ScheduledExecution(&'static str),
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
    S::ConfigurationMode,
    S::ReconfigurationMode,
    S::EventMode,
    S::IntermediateUpdateMode,
    S::ContinuousTimeMode,
]);
const NOT_FATAL: u16 = ANY & !(S::Fatal as u16);
const GETTERS: u16 = mask(&[
    S::InitializationMode,
    S::EventMode,
    S::ContinuousTimeMode,
    S::StepComplete,
    S::StepFailed,
    S::StepCanceled,
    S::Terminated,
    S::Error,
]);
const SETTERS: u16 = mask(&[
    S::Instantiated,
    S::InitializationMode,
    S::EventMode,
    S::ContinuousTimeMode,
    S::StepComplete,
]);
// FMI 2.0 Model Exchange sets Integers, Booleans and Strings only at events.
const DISCRETE_SETTERS: u16 = SETTERS & !(S::ContinuousTimeMode as u16);
// FMI 2.0 Model Exchange (§3.2.3).
const ME_EVALUATION: u16 = mask(&[
    S::InitializationMode,
    S::EventMode,
    S::ContinuousTimeMode,
    S::Terminated,
    S::Error,
]);
// FMI 3.0 Model Exchange (§3.2): no getter after an error.
const ME_EVALUATION3: u16 = mask(&[
    S::InitializationMode,
    S::EventMode,
    S::ContinuousTimeMode,
    S::Terminated,
]);
// FMI 3.0 (§4.2, the Co-Simulation state machine): no getter after an error; setters also in
// the modes this FMU never enters, for the table's completeness.
const GETTERS3: u16 = mask(&[
    S::InitializationMode,
    S::EventMode,
    S::ContinuousTimeMode,
    S::StepComplete,
    S::StepFailed,
    S::IntermediateUpdateMode,
    S::Terminated,
]);
const SETTERS3: u16 = mask(&[
    S::Instantiated,
    S::ConfigurationMode,
    S::InitializationMode,
    S::EventMode,
    S::ContinuousTimeMode,
    S::StepComplete,
    S::IntermediateUpdateMode,
    S::ReconfigurationMode,
]);
const STATUS: u16 = mask(&[
    S::StepComplete,
    S::StepInProgress,
    S::StepFailed,
    S::Terminated,
]);

impl Function {
    /// The exported C name in `version`, for messages.
    pub fn name_in(self, version: FmiVersion) -> &'static str {
        if version == FmiVersion::Fmi2 {
            return self.name();
        }
        match self {
            Self::SetDebugLogging => "fmi3SetDebugLogging",
            Self::FreeInstance => "fmi3FreeInstance",
            Self::EnterInitializationMode => "fmi3EnterInitializationMode",
            Self::ExitInitializationMode => "fmi3ExitInitializationMode",
            Self::Terminate => "fmi3Terminate",
            Self::Reset => "fmi3Reset",
            Self::GetReal => "fmi3GetFloat64",
            Self::GetInteger => "fmi3GetInt32",
            Self::GetBoolean => "fmi3GetBoolean",
            Self::GetString => "fmi3GetString",
            Self::SetReal => "fmi3SetFloat64",
            Self::SetInteger => "fmi3SetInt32",
            Self::SetBoolean => "fmi3SetBoolean",
            Self::SetString => "fmi3SetString",
            Self::GetFmuState => "fmi3GetFMUState",
            Self::SetFmuState => "fmi3SetFMUState",
            Self::FreeFmuState => "fmi3FreeFMUState",
            Self::SerializedFmuStateSize => "fmi3SerializedFMUStateSize",
            Self::SerializeFmuState => "fmi3SerializeFMUState",
            Self::DeSerializeFmuState => "fmi3DeserializeFMUState",
            Self::GetDirectionalDerivative => "fmi3GetDirectionalDerivative",
            Self::GetRealOutputDerivatives => "fmi3GetOutputDerivatives",
            Self::DoStep => "fmi3DoStep",
            Self::EnterEventMode => "fmi3EnterEventMode",
            Self::NewDiscreteStates => "fmi3UpdateDiscreteStates",
            Self::EnterContinuousTimeMode => "fmi3EnterContinuousTimeMode",
            Self::CompletedIntegratorStep => "fmi3CompletedIntegratorStep",
            Self::SetTime => "fmi3SetTime",
            Self::SetContinuousStates => "fmi3SetContinuousStates",
            Self::GetDerivatives => "fmi3GetContinuousStateDerivatives",
            Self::GetEventIndicators => "fmi3GetEventIndicators",
            Self::GetContinuousStates => "fmi3GetContinuousStates",
            Self::GetNominalsOfContinuousStates => "fmi3GetNominalsOfContinuousStates",
            other => other.name(),
        }
    }

    /// The exported C name (FMI 2.0's, or the FMI 3.0-only function's), for messages.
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
            Self::EnterEventMode => "fmi2EnterEventMode",
            Self::NewDiscreteStates => "fmi2NewDiscreteStates",
            Self::EvaluateDiscreteStates => "fmi3EvaluateDiscreteStates",
            Self::EnterContinuousTimeMode => "fmi2EnterContinuousTimeMode",
            Self::CompletedIntegratorStep => "fmi2CompletedIntegratorStep",
            Self::SetTime => "fmi2SetTime",
            Self::SetContinuousStates => "fmi2SetContinuousStates",
            Self::GetDerivatives => "fmi2GetDerivatives",
            Self::GetEventIndicators => "fmi2GetEventIndicators",
            Self::GetContinuousStates => "fmi2GetContinuousStates",
            Self::GetNominalsOfContinuousStates => "fmi2GetNominalsOfContinuousStates",
            Self::NumberOf(name)
            | Self::GetOther(name)
            | Self::SetOther(name)
            | Self::VariableDependencies(name)
            | Self::Configuration(name)
            | Self::EventMode(name)
            | Self::Clock(name)
            | Self::ScheduledExecution(name) => name,
            Self::GetAdjointDerivative => "fmi3GetAdjointDerivative",
            Self::GetInt64 => "fmi3GetInt64",
            Self::SetInt64 => "fmi3SetInt64",
        }
    }

    /// The states in which `version`'s standard allows this function, as a bit set; 0 for a
    /// function of an interface this FMU does not implement.
    pub fn allowed_states_in(self, version: FmiVersion) -> u16 {
        if version == FmiVersion::Fmi2 {
            return self.allowed_states();
        }
        match self {
            Self::GetReal
            | Self::GetInteger
            | Self::GetBoolean
            | Self::GetString
            | Self::GetOther(_)
            | Self::GetInt64
            | Self::GetDirectionalDerivative
            | Self::GetAdjointDerivative => GETTERS3,
            Self::SetReal
            | Self::SetInteger
            | Self::SetBoolean
            | Self::SetString
            | Self::SetOther(_)
            | Self::SetInt64 => SETTERS3,
            Self::GetRealOutputDerivatives => {
                mask(&[S::StepComplete, S::StepFailed, S::Terminated])
            }
            Self::Terminate => mask(&[
                S::EventMode,
                S::ContinuousTimeMode,
                S::StepComplete,
                S::StepFailed,
            ]),
            Self::VariableDependencies(_) => NOT_FATAL,
            Self::EnterEventMode => mask(&[S::ContinuousTimeMode]),
            Self::GetDerivatives
            | Self::GetEventIndicators
            | Self::GetContinuousStates
            | Self::GetNominalsOfContinuousStates => ME_EVALUATION3,
            // FMI 2.0 only: never reached through an FMI 3.0 instance.
            Self::SetupExperiment
            | Self::SetRealInputDerivatives
            | Self::CancelStep
            | Self::GetStatus
            | Self::GetRealStatus
            | Self::GetIntegerStatus
            | Self::GetBooleanStatus
            | Self::GetStringStatus => 0,
            other => other.allowed_states(),
        }
    }

    /// The states in which FMI 2.0 allows this function, as a bit set (FMI 3.0-only
    /// functions: their FMI 3.0 rules).
    pub fn allowed_states(self) -> u16 {
        match self {
            // Freeing is always allowed so that a host can never be forced to leak.
            Self::FreeInstance => ANY,
            Self::SetDebugLogging | Self::Reset => NOT_FATAL,
            Self::SetupExperiment | Self::EnterInitializationMode => mask(&[S::Instantiated]),
            Self::ExitInitializationMode => mask(&[S::InitializationMode]),
            Self::Terminate => mask(&[
                S::EventMode,
                S::ContinuousTimeMode,
                S::StepComplete,
                S::StepFailed,
            ]),
            Self::GetReal | Self::GetInteger | Self::GetBoolean | Self::GetString => GETTERS,
            Self::GetDirectionalDerivative => GETTERS,
            Self::SetReal => SETTERS,
            Self::SetInteger | Self::SetBoolean | Self::SetString => DISCRETE_SETTERS,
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
            Self::EnterEventMode => mask(&[S::EventMode, S::ContinuousTimeMode]),
            Self::NewDiscreteStates | Self::EnterContinuousTimeMode => mask(&[S::EventMode]),
            Self::EvaluateDiscreteStates => mask(&[S::EventMode, S::ContinuousTimeMode]),
            Self::CompletedIntegratorStep | Self::SetContinuousStates => {
                mask(&[S::ContinuousTimeMode])
            }
            Self::SetTime => mask(&[S::EventMode, S::ContinuousTimeMode]),
            Self::GetEventIndicators | Self::GetContinuousStates => ME_EVALUATION,
            Self::GetDerivatives => ME_EVALUATION & !(S::InitializationMode as u16),
            Self::GetNominalsOfContinuousStates => {
                (ME_EVALUATION & !(S::InitializationMode as u16)) | S::Instantiated as u16
            }
            Self::NumberOf(_) => NOT_FATAL,
            Self::Configuration(_)
            | Self::EventMode(_)
            | Self::Clock(_)
            | Self::ScheduledExecution(_) => 0,
            Self::GetOther(_) | Self::GetAdjointDerivative | Self::GetInt64 => GETTERS3,
            Self::SetOther(_) | Self::SetInt64 => SETTERS3,
            Self::VariableDependencies(_) => NOT_FATAL,
        }
    }

    /// The interface the function belongs to; `None` for those both share.
    pub fn interface(self) -> Option<Interface> {
        match self {
            Self::EnterEventMode
            | Self::NewDiscreteStates
            | Self::EvaluateDiscreteStates
            | Self::EnterContinuousTimeMode
            | Self::CompletedIntegratorStep
            | Self::SetTime
            | Self::SetContinuousStates
            | Self::GetDerivatives
            | Self::GetEventIndicators
            | Self::GetContinuousStates
            | Self::GetNominalsOfContinuousStates
            | Self::NumberOf(_) => Some(Interface::ModelExchange),
            Self::DoStep
            | Self::CancelStep
            | Self::GetStatus
            | Self::GetRealStatus
            | Self::GetIntegerStatus
            | Self::GetBooleanStatus
            | Self::GetStringStatus
            | Self::SetRealInputDerivatives
            | Self::GetRealOutputDerivatives
            | Self::EventMode(_) => Some(Interface::CoSimulation),
            _ => None,
        }
    }

    /// Whether FMI 2.0 allows the function in `state`.
    pub fn allowed_in(self, state: MachineState) -> bool {
        self.allowed_states() & state as u16 != 0
    }

    /// Whether `version` allows the function in `state`.
    pub fn allowed_in_version(self, version: FmiVersion, state: MachineState) -> bool {
        self.allowed_states_in(version) & state as u16 != 0
    }

    /// Why a function no state allows is refused: the interface or capability it belongs to.
    pub fn never_allowed_because(self) -> &'static str {
        match self {
            Self::Configuration(_) => {
                "this FMU has no structural parameters, so no Configuration Mode"
            }
            Self::EventMode(_) => {
                "this FMU has no Event Mode (hasEventMode = false); it steps with fmi3DoStep only"
            }
            Self::Clock(_) => "this FMU declares no clocks",
            Self::ScheduledExecution(_) => {
                "this FMU does not support Scheduled Execution; it is Co-Simulation only"
            }
            _ => "this FMU does not implement it",
        }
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
        assert!(!Function::SetTime.allowed_in(S::StepComplete));
        assert!(Function::SetTime.allowed_in(S::ContinuousTimeMode));
        assert!(!Function::SetInteger.allowed_in(S::ContinuousTimeMode));
        assert_eq!(
            Function::SetTime.interface(),
            Some(Interface::ModelExchange)
        );
        assert_eq!(Function::DoStep.interface(), Some(Interface::CoSimulation));
        assert_eq!(Function::GetReal.interface(), None);
    }

    #[test]
    fn the_versions_differ_where_the_standards_do() {
        use FmiVersion::{Fmi2, Fmi3};
        // FMI 2.0 lets a host read values after an error, FMI 3.0 does not.
        assert!(Function::GetReal.allowed_in_version(Fmi2, S::Error));
        assert!(!Function::GetReal.allowed_in_version(Fmi3, S::Error));
        assert!(Function::DoStep.allowed_in_version(Fmi3, S::StepComplete));
        assert!(!Function::DoStep.allowed_in_version(Fmi3, S::StepFailed));
        assert!(Function::Terminate.allowed_in_version(Fmi3, S::StepFailed));
        assert!(!Function::SetupExperiment.allowed_in_version(Fmi3, S::Instantiated));
        assert_eq!(Function::GetReal.name_in(Fmi3), "fmi3GetFloat64");
        assert_eq!(Function::GetReal.name_in(Fmi2), "fmi2GetReal");
        assert_eq!(S::StepComplete.name_in(Fmi3), "StepMode");
        for never in [
            Function::EventMode("fmi3EnterStepMode"),
            Function::Clock("fmi3GetClock"),
            Function::Configuration("fmi3EnterConfigurationMode"),
        ] {
            assert_eq!(never.allowed_states_in(Fmi3), 0, "{}", never.name());
        }
    }
}
