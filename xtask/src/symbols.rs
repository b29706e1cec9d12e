//! Checks that the shared library exports every function of the FMI 2.0 C API, so that any
//! importer can bind (a missing symbol is the defect users report most).

use anyhow::{bail, Result};
use object::Object;

/// Every function of fmi2Functions.h: common, Co-Simulation and Model Exchange.
pub const FMI2_FUNCTIONS: &[&str] = &[
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
    "fmi2EnterEventMode",
    "fmi2NewDiscreteStates",
    "fmi2EnterContinuousTimeMode",
    "fmi2CompletedIntegratorStep",
    "fmi2SetTime",
    "fmi2SetContinuousStates",
    "fmi2GetDerivatives",
    "fmi2GetEventIndicators",
    "fmi2GetContinuousStates",
    "fmi2GetNominalsOfContinuousStates",
];

/// Every function the library exports: FMI 2.0's and FMI 3.0's (one library serves both).
pub fn exported_functions() -> impl Iterator<Item = &'static str> {
    FMI2_FUNCTIONS
        .iter()
        .chain(crate::fmi3::FMI3_FUNCTIONS)
        .copied()
}

/// Fails, naming them, if any FMI 2.0 function is not a defined dynamic symbol.
pub fn check_exports(binary: &[u8]) -> Result<()> {
    let missing = missing_exports(binary, FMI2_FUNCTIONS)?;
    if !missing.is_empty() {
        bail!("the library does not export {}", missing.join(", "));
    }
    Ok(())
}

/// The functions of `expected` that `binary` (ELF, PE or a single-architecture Mach-O) does not
/// export.
pub fn missing_exports<'a>(binary: &[u8], expected: &[&'a str]) -> Result<Vec<&'a str>> {
    let file = object::File::parse(binary)?;
    let mach_o = matches!(file.format(), object::BinaryFormat::MachO);
    let exports = file.exports()?;
    let exported: std::collections::HashSet<&[u8]> = exports
        .iter()
        .map(|e| e.name())
        // Mach-O prefixes C names with an underscore.
        .map(|name| {
            if mach_o {
                name.strip_prefix(b"_").unwrap_or(name)
            } else {
                name
            }
        })
        .collect();
    Ok(expected
        .iter()
        .copied()
        .filter(|f| !exported.contains(f.as_bytes()))
        .collect())
}
