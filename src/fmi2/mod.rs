//! The FMI 2.0 Co-Simulation layer.
#![allow(missing_docs)]
pub mod variables;
