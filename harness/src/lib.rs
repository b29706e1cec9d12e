//! A safe in-process FMI host over the library's exported C functions: what an importer does,
//! including the bad calls it may make (NULL arrays, wrong lengths, foreign states), without
//! any `unsafe` in the tests that use it. Each method mirrors one C function.
#![deny(unsafe_code)]

mod fmu_states;
mod host;
mod host3;
pub mod model_exchange;
pub mod model_exchange_checks;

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

/// The text of a `reference.table` that samples the ramp `vd0 + vd1·t`, `wd0 + wd1·t` of
/// `params` every `spacing` seconds over `[0, stop]`, with the slope columns when `slopes`.
pub fn ramp_table(
    params: &wmr_tracking::model::Params,
    stop: f64,
    spacing: f64,
    slopes: bool,
) -> String {
    let r = &params.reference;
    let mut text = String::from(if slopes {
        "t,vd,wd,vd_dot,wd_dot\n"
    } else {
        "t,vd,wd\n"
    });
    let rows = (stop / spacing).ceil() as usize;
    for j in 0..=rows {
        let t = j as f64 * spacing;
        let (vd, wd) = (r.vd0 + r.vd1 * t, r.wd0 + r.wd1 * t);
        text.push_str(&if slopes {
            format!("{t},{vd},{wd},{},{}\n", r.vd1, r.wd1)
        } else {
            format!("{t},{vd},{wd}\n")
        });
    }
    text
}
