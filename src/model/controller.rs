//! What every controller sees and what it returns, and the dispatch over the three of them.
#![forbid(unsafe_code)]

use super::model_based::ModelBased;
use super::params::{BacksteppingGains, ControllerKind, Params, SlidingModeGains};
use super::reference::ReferenceVelocity;
use super::tracking_error::TrackingError;
use super::{backstepping, sliding_mode};

/// The controller's inputs at one sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControlInput {
    /// Robot speed.
    pub v: f64,
    /// Robot turn rate.
    pub w: f64,
    /// Tracking errors (6).
    pub error: TrackingError,
    /// Reference velocities and their derivatives.
    pub reference: ReferenceVelocity,
}

/// An acceleration command, before the inverse dynamics (32).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Acceleration {
    /// Commanded v̇.
    pub v_dot: f64,
    /// Commanded ω̇.
    pub w_dot: f64,
    /// Whether the discrete-time velocity guard limited this command.
    pub guarded: bool,
}

/// The selected controller with its per-run constants, built once per run of steps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Law {
    /// The paper's law.
    ModelBased(ModelBased),
    /// Kanayama backstepping and its servo over one step `dt`.
    Backstepping {
        /// The law's gains.
        gains: BacksteppingGains,
        /// The servo's step.
        dt: f64,
    },
    /// Fast terminal sliding mode and its servo over one step `dt`.
    SlidingMode {
        /// The law's gains.
        gains: SlidingModeGains,
        /// The servo's step.
        dt: f64,
    },
}

impl Law {
    /// The controller `params` select.
    pub fn new(params: &Params) -> Self {
        match params.controller {
            ControllerKind::ModelBased => Self::ModelBased(ModelBased::new(params)),
            ControllerKind::Backstepping => Self::Backstepping {
                gains: params.backstepping,
                dt: params.step_size,
            },
            ControllerKind::SlidingMode => Self::SlidingMode {
                gains: params.sliding_mode,
                dt: params.step_size,
            },
        }
    }

    /// Runs the controller.
    // Inlined: the loop's step is then one function, like the floor (BENCHMARKS.md).
    #[inline(always)]
    pub fn acceleration(&self, input: &ControlInput) -> Acceleration {
        match self {
            Self::ModelBased(law) => law.acceleration(input),
            Self::Backstepping { gains, dt } => {
                let (v_c, w_c) = backstepping::velocity_command(gains, input);
                deadbeat_servo(input, v_c, w_c, *dt)
            }
            Self::SlidingMode { gains, dt } => {
                let (v_c, w_c) = sliding_mode::velocity_command(gains, input);
                deadbeat_servo(input, v_c, w_c, *dt)
            }
        }
    }
}

/// The baselines' one-step velocity servo (MODEL.md §5): reach the command in one step.
fn deadbeat_servo(input: &ControlInput, v_c: f64, w_c: f64, dt: f64) -> Acceleration {
    Acceleration {
        v_dot: (v_c - input.v) / dt,
        w_dot: (w_c - input.w) / dt,
        guarded: false,
    }
}
