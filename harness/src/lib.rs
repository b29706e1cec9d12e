//! A safe in-process FMI host over the library's exported C functions: what an importer does,
//! including the bad calls it may make (NULL arrays, wrong lengths, foreign states), without
//! any `unsafe` in the tests that use it. Each method mirrors one C function.
#![deny(unsafe_code)]

mod host;
mod host3;

pub use host::{
    null_component_statuses, Harness, Instance, Record, Reentry, State, CO_SIMULATION,
    MODEL_EXCHANGE,
};
/// The FMI 3.0 host.
pub mod fmi3 {
    pub use crate::host3::{
        absent_types, never_allowed, null_instance_statuses, unsupported_capabilities, version,
        Harness3, Instance3, Instantiation, State3, StepReport,
    };
}
pub use wmr_tracking::fmi2::status::Status;
pub use wmr_tracking::fmi2::variables::{Var, VARIABLES};

/// The value reference of `var`.
pub fn vr(var: Var) -> u32 {
    var as u32
}

/// The value references of `vars`, in order.
pub fn vrs(vars: &[Var]) -> Vec<u32> {
    vars.iter().map(|v| vr(*v)).collect()
}

/// The value reference of the variable named `name`.
pub fn vr_of(name: &str) -> u32 {
    VARIABLES
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variable named {name}"))
        .value_reference()
}
