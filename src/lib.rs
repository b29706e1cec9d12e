//! Wheeled-mobile-robot trajectory tracking under velocity and torque limits (Luo et al.),
//! as a pure Rust model ([`model`]) and an FMI 2.0 Co-Simulation FMU ([`fmi2`]).
//!
//! `unsafe` is confined to the FMI boundary module `fmi2::ffi` and its sibling `fmi2::own_file`
//! (the library's own file name from the Windows and macOS loaders); every other module forbids it.
#![deny(unsafe_code)]
#![warn(missing_docs)]

pub mod fmi2;
pub mod model;
pub mod variables;

use variables::Fmu;

/// The generated modelDescription.xml of WmrTracking (build.rs writes it from [`variables`]).
pub const MODEL_DESCRIPTION: &str = model_description(Fmu::Tracking);

/// WmrTracking's GUID: a UUID v5 of the model description without it, so it is deterministic.
pub const GUID: &str = guid(Fmu::Tracking);

/// The FMI model identifier of WmrTracking, also the shared library's file name.
pub const MODEL_IDENTIFIER: &str = Fmu::Tracking.model_identifier();

/// The generated modelDescription.xml of `fmu`.
pub const fn model_description(fmu: Fmu) -> &'static str {
    match fmu {
        Fmu::Tracking => include_str!(concat!(
            env!("OUT_DIR"),
            "/WmrTracking.modelDescription.xml"
        )),
        Fmu::Controller => include_str!(concat!(
            env!("OUT_DIR"),
            "/WmrController.modelDescription.xml"
        )),
        Fmu::Plant => include_str!(concat!(env!("OUT_DIR"), "/WmrPlant.modelDescription.xml")),
    }
}

/// The GUID of `fmu` (each FMU's own: one library serves all three and tells them apart
/// by it at fmi2Instantiate).
pub const fn guid(fmu: Fmu) -> &'static str {
    match fmu {
        Fmu::Tracking => env!("WMR_GUID_WMRTRACKING"),
        Fmu::Controller => env!("WMR_GUID_WMRCONTROLLER"),
        Fmu::Plant => env!("WMR_GUID_WMRPLANT"),
    }
}

/// The FMU whose GUID is `guid`, if any.
pub fn fmu_of_guid(guid: &str) -> Option<Fmu> {
    Fmu::ALL.into_iter().find(|fmu| self::guid(*fmu) == guid)
}
