//! `wmr-tuner`: drives the packaged WmrTracking FMU (FMI 2.0 Co-Simulation) like any FMI tool
//! would, to tune the paper's model-based tracking controller for the shortest settling time
//! under torque limits (Algorithm 1, `docs/OPTIMIZER.md`), on the paper's scenarios or a
//! user's own robot. The paper's study (its tables and figures) is the `wmr-study` crate, built
//! on this library.
//!
//! The crate talks to the model only through the FMU file: it never links the model crate.
#![forbid(unsafe_code)]

pub mod bounds;
pub mod cases;
pub mod cli;
pub mod closed_loop;
pub mod commands;
pub mod config;
pub mod evaluator;
pub mod fmu;
pub mod global;
pub mod global_tuning;
pub mod grid;
pub mod iteration_log;
pub mod metrics;
pub mod optimizer;
pub mod paths;
pub mod plant_map;
pub mod presets;
pub mod progress;
pub mod reference;
pub mod requirements;
pub mod run_set;
pub mod series;
pub mod tuning;
pub mod uncertainty;
