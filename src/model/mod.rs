//! The model: plant, reference, errors, the three controllers, metrics and the fixed-step
//! loop. Pure safe Rust with no FMI inside, testable on its own.
#![forbid(unsafe_code)]

pub mod backstepping;
pub mod controller;
pub mod controller_run;
pub mod maths;
pub mod metrics;
pub mod model_based;
pub mod params;
pub mod plant;
pub mod plant_run;
pub mod reference;
pub mod rules;
pub mod sampled_tracking;
pub mod sensors;
pub mod settling;
pub mod simulation;
pub mod sliding_mode;
pub mod slots;
pub mod table;
pub mod tracking_error;

pub use controller_run::ControllerRun;
pub use metrics::Summary;
pub use params::{ControllerKind, ParamError, Params, ReferenceSource, Scenario};
pub use plant_run::PlantRun;
pub use simulation::{Divergence, Simulation};
