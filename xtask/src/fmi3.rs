//! The FMI 3.0 part of packaging: `target/fmu/fmi3/<modelIdentifier>.fmu` with the FMI 3.0
//! description and the same library under FMI 3.0's platform tuple, and the check that the
//! library exports every function of `fmi3Functions.h`.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use wmr_tracking::variables::Fmu;
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, ZipWriter};

use crate::symbols::missing_exports;

/// Every function of fmi3Functions.h (FMI 3.0.2): common, Co-Simulation, Model Exchange,
/// Scheduled Execution and the clock functions.
pub const FMI3_FUNCTIONS: &[&str] = &[
    "fmi3GetVersion",
    "fmi3SetDebugLogging",
    "fmi3InstantiateModelExchange",
    "fmi3InstantiateCoSimulation",
    "fmi3InstantiateScheduledExecution",
    "fmi3FreeInstance",
    "fmi3EnterInitializationMode",
    "fmi3ExitInitializationMode",
    "fmi3EnterEventMode",
    "fmi3Terminate",
    "fmi3Reset",
    "fmi3GetFloat32",
    "fmi3GetFloat64",
    "fmi3GetInt8",
    "fmi3GetUInt8",
    "fmi3GetInt16",
    "fmi3GetUInt16",
    "fmi3GetInt32",
    "fmi3GetUInt32",
    "fmi3GetInt64",
    "fmi3GetUInt64",
    "fmi3GetBoolean",
    "fmi3GetString",
    "fmi3GetBinary",
    "fmi3GetClock",
    "fmi3SetFloat32",
    "fmi3SetFloat64",
    "fmi3SetInt8",
    "fmi3SetUInt8",
    "fmi3SetInt16",
    "fmi3SetUInt16",
    "fmi3SetInt32",
    "fmi3SetUInt32",
    "fmi3SetInt64",
    "fmi3SetUInt64",
    "fmi3SetBoolean",
    "fmi3SetString",
    "fmi3SetBinary",
    "fmi3SetClock",
    "fmi3GetNumberOfVariableDependencies",
    "fmi3GetVariableDependencies",
    "fmi3GetFMUState",
    "fmi3SetFMUState",
    "fmi3FreeFMUState",
    "fmi3SerializedFMUStateSize",
    "fmi3SerializeFMUState",
    "fmi3DeserializeFMUState",
    "fmi3GetDirectionalDerivative",
    "fmi3GetAdjointDerivative",
    "fmi3EnterConfigurationMode",
    "fmi3ExitConfigurationMode",
    "fmi3GetIntervalDecimal",
    "fmi3GetIntervalFraction",
    "fmi3GetShiftDecimal",
    "fmi3GetShiftFraction",
    "fmi3SetIntervalDecimal",
    "fmi3SetIntervalFraction",
    "fmi3SetShiftDecimal",
    "fmi3SetShiftFraction",
    "fmi3EvaluateDiscreteStates",
    "fmi3UpdateDiscreteStates",
    "fmi3EnterContinuousTimeMode",
    "fmi3CompletedIntegratorStep",
    "fmi3SetTime",
    "fmi3SetContinuousStates",
    "fmi3GetContinuousStateDerivatives",
    "fmi3GetEventIndicators",
    "fmi3GetContinuousStates",
    "fmi3GetNominalsOfContinuousStates",
    "fmi3GetNumberOfEventIndicators",
    "fmi3GetNumberOfContinuousStates",
    "fmi3EnterStepMode",
    "fmi3GetOutputDerivatives",
    "fmi3DoStep",
    "fmi3ActivateModelPartition",
];

/// FMI 3.0's platform tuple of the one binary this build packages.
const PLATFORM: &str = "x86_64-linux";

/// Where the FMI 3.0 FMUs go: a `fmi3` directory beside the FMI 2.0 ones.
pub fn directory(fmi2_tracking: &Path) -> PathBuf {
    fmi2_tracking.with_file_name("fmi3")
}

/// Writes the three FMI 3.0 FMUs with `binary` into `dir`; returns their paths.
pub fn bundle(binary: &[u8], dir: &Path) -> Result<Vec<PathBuf>> {
    let missing = missing_exports(binary, FMI3_FUNCTIONS)?;
    if !missing.is_empty() {
        bail!("the library does not export {}", missing.join(", "));
    }
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let mut written = Vec::new();
    for fmu in Fmu::ALL {
        let path = dir.join(format!("{}.fmu", fmu.model_identifier()));
        package(fmu, binary, &path).with_context(|| format!("packaging {}", path.display()))?;
        written.push(path);
    }
    Ok(written)
}

fn package(fmu: Fmu, binary: &[u8], path: &Path) -> Result<()> {
    let identifier = fmu.model_identifier();
    let description = wmr_tracking::model_description3(fmu);
    if !description.contains(&format!("modelIdentifier=\"{identifier}\"")) {
        bail!("the FMI 3.0 description of {identifier} names another modelIdentifier");
    }
    let file = std::fs::File::create(path)?;
    let mut zip = ZipWriter::new(file);
    // A fixed timestamp keeps the archive reproducible.
    let options = SimpleFileOptions::default()
        .compression_method(CompressionMethod::Deflated)
        .last_modified_time(DateTime::default());
    let documentation = crate::documentation::index_html(fmu);
    let so_name = format!("binaries/{PLATFORM}/{identifier}.so");
    let entries: [(&str, &[u8], u32); 3] = [
        ("modelDescription.xml", description.as_bytes(), 0o644),
        (&so_name, binary, 0o755),
        ("documentation/index.html", documentation.as_bytes(), 0o644),
    ];
    for (name, bytes, mode) in entries {
        zip.start_file(name, options.unix_permissions(mode))?;
        zip.write_all(bytes)?;
    }
    zip.finish()?;
    Ok(())
}

/// The committed copy of `fmu`'s FMI 3.0 description, relative to the workspace root.
pub fn committed_description(fmu: Fmu) -> PathBuf {
    Path::new("modelDescription")
        .join("fmi3")
        .join(format!("{}.modelDescription.xml", fmu.model_identifier()))
}
