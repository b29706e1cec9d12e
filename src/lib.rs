//! Wheeled-mobile-robot trajectory tracking under velocity and torque limits (Luo et al.),
//! as a pure Rust model ([`model`]) and an FMI 2.0 Co-Simulation FMU ([`fmi2`]).
//!
//! `unsafe` is confined to the FMI boundary module `fmi2::ffi`; every other module forbids it.
#![deny(unsafe_code)]
#![warn(missing_docs)]

pub mod fmi2;
pub mod model;
pub mod variables;

/// The generated modelDescription.xml (build.rs writes it from [`variables`]).
pub const MODEL_DESCRIPTION: &str = include_str!(concat!(env!("OUT_DIR"), "/modelDescription.xml"));

/// The FMU's GUID: a UUID v5 of the model description without it, so it is deterministic.
pub const GUID: &str = env!("WMR_GUID");

/// The FMI model identifier, also the shared library's file name.
pub const MODEL_IDENTIFIER: &str = "WmrTracking";
