//! What the tuner sets on the FMU: a config's values under the FMU's variable names, the gain
//! names in the optimiser's order, and the controller enumeration.

use clap::ValueEnum;
use serde::{Deserialize, Serialize};

use crate::config::Config;

/// The FMU variables of `ζ = [k1, k2, k3, ρ1, ρ2]`, in the optimiser's order.
pub const GAIN_VARIABLES: [&str; 5] = [
    "gains.k1",
    "gains.k2",
    "gains.k3",
    "gains.rho1",
    "gains.rho2",
];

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
    /// The enumeration value, set with `fmi2SetInteger`.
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

/// Every real-valued scenario parameter of a config, under its FMU variable name.
pub fn scenario_parameters(config: &Config) -> Vec<(&'static str, f64)> {
    let (r, l, re, i) = (
        &config.robot,
        &config.limits,
        &config.reference,
        &config.initial,
    );
    vec![
        ("robot.m", r.m),
        ("robot.J", r.j),
        ("robot.l", r.l),
        ("robot.r", r.r),
        ("limits.v_cm1", l.v_cm1),
        ("limits.v_cm2", l.v_cm2),
        ("limits.w_cm1", l.w_cm1),
        ("limits.w_cm2", l.w_cm2),
        ("limits.tau1_max", l.tau1_max),
        ("limits.tau2_max", l.tau2_max),
        ("reference.vd0", re.vd0),
        ("reference.vd1", re.vd1),
        ("reference.wd0", re.wd0),
        ("reference.wd1", re.wd1),
        ("reference.xd0", re.xd0),
        ("reference.yd0", re.yd0),
        ("reference.thetad0", re.thetad0),
        ("initial.x0", i.x0),
        ("initial.y0", i.y0),
        ("initial.theta0", i.theta0),
        ("initial.v0", i.v0),
        ("initial.w0", i.w0),
        ("settling_band", config.simulation.settling_band),
    ]
}
