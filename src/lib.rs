//! Wheeled-mobile-robot trajectory tracking under velocity and torque limits (Luo et al.),
//! as a pure Rust model ([`model`]) and FMI 2.0 and FMI 3.0 Co-Simulation FMUs ([`fmi2`],
//! [`fmi3`]) over one instance core ([`core`]).
//!
//! `unsafe` is confined to the FMI boundary: `fmi2::ffi`, `fmi3::ffi`, the helpers they share
//! (`core::boundary`) and `fmi2::own_file` (the library's own file name from the Windows and
//! macOS loaders); every other module forbids it.
#![deny(unsafe_code)]
#![warn(missing_docs)]

pub mod core;
pub mod fmi2;
pub mod fmi3;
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

/// The generated FMI 3.0 modelDescription.xml of `fmu`.
pub const fn model_description3(fmu: Fmu) -> &'static str {
    match fmu {
        Fmu::Tracking => include_str!(concat!(
            env!("OUT_DIR"),
            "/fmi3/WmrTracking.modelDescription.xml"
        )),
        Fmu::Controller => include_str!(concat!(
            env!("OUT_DIR"),
            "/fmi3/WmrController.modelDescription.xml"
        )),
        Fmu::Plant => include_str!(concat!(
            env!("OUT_DIR"),
            "/fmi3/WmrPlant.modelDescription.xml"
        )),
    }
}

/// The FMI 3.0 instantiationToken of `fmu`: a UUID v5 of its FMI 3.0 description without it.
pub const fn instantiation_token(fmu: Fmu) -> &'static str {
    match fmu {
        Fmu::Tracking => env!("WMR_TOKEN3_WMRTRACKING"),
        Fmu::Controller => env!("WMR_TOKEN3_WMRCONTROLLER"),
        Fmu::Plant => env!("WMR_TOKEN3_WMRPLANT"),
    }
}

/// The token of `fmu`'s description in `version`: the GUID or the instantiationToken.
pub const fn token(fmu: Fmu, version: crate::core::FmiVersion) -> &'static str {
    match version {
        crate::core::FmiVersion::Fmi2 => guid(fmu),
        crate::core::FmiVersion::Fmi3 => instantiation_token(fmu),
    }
}

/// The FMU whose FMI 3.0 instantiationToken is `token`, if any.
pub fn fmu_of_token(token: &str) -> Option<Fmu> {
    Fmu::ALL
        .into_iter()
        .find(|fmu| instantiation_token(*fmu) == token)
}

/// The FMU whose GUID is `guid`, if any.
pub fn fmu_of_guid(guid: &str) -> Option<Fmu> {
    Fmu::ALL.into_iter().find(|fmu| self::guid(*fmu) == guid)
}
