//! The FMI 3.0 Co-Simulation layer: the thin `extern "C"` boundary over the shared
//! [`crate::core`]. What differs from FMI 2.0 lives here: the C types and signatures, the
//! instantiation arguments (event mode and early return), fmi3DoStep's out-parameters, the
//! Int64 access to Enumerations, and the functions of interfaces this FMU does not implement.

pub mod ffi;
