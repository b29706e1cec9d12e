//! `wmr-study`: reproduces the paper's study — Tables 1–3 beside the paper's values, Figures
//! 2–10, the global methods' comparison and a report — through the packaged WmrTracking FMU.
//!
//! Tuning and simulation are the `wmr-tuner` library's, exactly as users run it on their own
//! robots; this crate holds only what belongs to the paper: its reported values, the schemes
//! it compares, and the pages.
#![forbid(unsafe_code)]

pub mod cli;
pub mod integrator;
pub mod own_paths;
pub mod page;
pub mod paper;
pub mod report;
pub mod reproduce;
pub mod robustness;
pub mod runs;
pub mod table;
