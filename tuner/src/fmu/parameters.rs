//! The FMU variables the tuner itself drives: the gains in the optimiser's order, the torque
//! limits of its constraint, and the controller enumeration.

use clap::ValueEnum;
use serde::{Deserialize, Serialize};

/// The FMU variables of `ζ = [k1, k2, k3, ρ1, ρ2]`, in the optimiser's order.
pub const GAIN_VARIABLES: [&str; 5] = [
    "gains.k1",
    "gains.k2",
    "gains.k3",
    "gains.rho1",
    "gains.rho2",
];

/// The FMU variables of the torque limits the optimiser keeps, wheel 1 then wheel 2.
pub const TORQUE_LIMIT_VARIABLES: [&str; 2] = ["limits.tau1_max", "limits.tau2_max"];

/// The velocity limits `v_cm1`, `ω_cm1`, which robust tuning checks on every sampled plant.
pub const VELOCITY_LIMIT_VARIABLES: [&str; 2] = ["limits.v_cm1", "limits.w_cm1"];

/// The FMU variable that selects the controller (enumeration `ControllerKind`).
pub const CONTROLLER_VARIABLE: &str = "controller";

/// The items of the FMU's `ControllerKind` enumeration.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, ValueEnum, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Controller {
    /// Kanayama backstepping with a deadbeat velocity servo.
    Backstepping,
    /// Fast terminal sliding mode with a deadbeat velocity servo.
    #[value(alias = "sliding_mode")]
    SlidingMode,
    /// The paper's model-based controller with velocity limits (the one being tuned).
    #[value(alias = "model_based")]
    ModelBased,
}

impl Controller {
    /// The enumeration value, set with `fmi2SetInteger` (FMI 3.0: `fmi3SetInt64`).
    pub fn value(self) -> i32 {
        match self {
            Controller::Backstepping => 1,
            Controller::SlidingMode => 2,
            Controller::ModelBased => 3,
        }
    }

    /// The item name in the modelDescription.
    pub fn name(self) -> &'static str {
        match self {
            Controller::Backstepping => "backstepping",
            Controller::SlidingMode => "sliding_mode",
            Controller::ModelBased => "model_based",
        }
    }
}
