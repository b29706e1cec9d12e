//! The FMI 3.0 part of packaging: `target/fmu/fmi3/<modelIdentifier>.fmu` with the FMI 3.0
//! description and the FMI 2.0 FMU's binaries under FMI 3.0's platform tuples, and the check
//! that each exports every function of `fmi3Functions.h`.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use wmr_tracking::variables::Fmu;

use object::Object;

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

/// An FMU's binaries: (path in the archive, bytes).
pub type Binaries = Vec<(String, Vec<u8>)>;

/// Where the FMI 3.0 FMUs go: a `fmi3` directory beside the FMI 2.0 ones.
pub fn directory(fmi2_tracking: &Path) -> PathBuf {
    fmi2_tracking.with_file_name("fmi3")
}

/// Writes the FMI 3.0 version of each FMU into `dir`, carrying the binaries its FMI 2.0 version
/// carries (`binaries/<FMI 2.0 folder>/<file>`, already checked) under FMI 3.0's platform
/// tuples; returns their paths.
pub fn bundle(fmus: &[(Fmu, Binaries)], dir: &Path) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let mut written = Vec::new();
    for (fmu, fmi2_binaries) in fmus {
        let binaries = fmi3_binaries(fmi2_binaries)?;
        for (name, binary) in &binaries {
            let missing = missing_exports(binary, FMI3_FUNCTIONS)?;
            if !missing.is_empty() {
                bail!("{name} does not export {}", missing.join(", "));
            }
        }
        let path = dir.join(format!("{}.fmu", fmu.model_identifier()));
        package(*fmu, &binaries, &path).with_context(|| format!("packaging {}", path.display()))?;
        written.push(path);
    }
    Ok(written)
}

/// The FMI 2.0 binaries under FMI 3.0's platform tuples. FMI 3.0 has one folder per
/// architecture, so a universal macOS binary is split into its slices.
fn fmi3_binaries(fmi2: &[(String, Vec<u8>)]) -> Result<Binaries> {
    let mut binaries = Vec::new();
    for (name, bytes) in fmi2 {
        let mut parts = name.split('/');
        let (Some("binaries"), Some(folder), Some(file), None) =
            (parts.next(), parts.next(), parts.next(), parts.next())
        else {
            bail!("{name} is not binaries/<folder>/<file>");
        };
        let tuple = match folder {
            "linux64" => "x86_64-linux",
            "aarch64-linux" => "aarch64-linux",
            "win64" => "x86_64-windows",
            "darwin64" => {
                for slice in crate::binary_checks::slices(bytes)? {
                    let tuple = match object::File::parse(slice)?.architecture() {
                        object::Architecture::X86_64 => "x86_64-darwin",
                        object::Architecture::Aarch64 => "aarch64-darwin",
                        other => bail!("{name} has a slice for {other:?}, which no tuple names"),
                    };
                    binaries.push((format!("binaries/{tuple}/{file}"), slice.to_vec()));
                }
                continue;
            }
            other => bail!("{name}: no FMI 3.0 platform tuple for the folder {other}"),
        };
        binaries.push((format!("binaries/{tuple}/{file}"), bytes.clone()));
    }
    Ok(binaries)
}

fn package(fmu: Fmu, binaries: &[(String, Vec<u8>)], path: &Path) -> Result<()> {
    let identifier = fmu.model_identifier();
    let description = wmr_tracking::model_description3(fmu);
    if !description.contains(&format!("modelIdentifier=\"{identifier}\"")) {
        bail!("the FMI 3.0 description of {identifier} names another modelIdentifier");
    }
    crate::write_archive(fmu, description, binaries, path)
}

/// The committed copy of `fmu`'s FMI 3.0 description, relative to the workspace root.
pub fn committed_description(fmu: Fmu) -> PathBuf {
    Path::new("modelDescription")
        .join("fmi3")
        .join(format!("{}.modelDescription.xml", fmu.model_identifier()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fmi2_folders_map_to_fmi3_tuples() {
        let fmi2 = vec![
            ("binaries/linux64/M.so".to_owned(), vec![1]),
            ("binaries/aarch64-linux/M.so".to_owned(), vec![2]),
            ("binaries/win64/M.dll".to_owned(), vec![3]),
        ];
        let names: Vec<String> = fmi3_binaries(&fmi2)
            .unwrap()
            .into_iter()
            .map(|(n, _)| n)
            .collect();
        assert_eq!(
            names,
            [
                "binaries/x86_64-linux/M.so",
                "binaries/aarch64-linux/M.so",
                "binaries/x86_64-windows/M.dll"
            ]
        );
        let unknown = vec![("binaries/linux32/M.so".to_owned(), vec![])];
        let error = fmi3_binaries(&unknown).unwrap_err().to_string();
        assert!(
            error.contains("no FMI 3.0 platform tuple for the folder linux32"),
            "{error}"
        );
    }
}
