//! What every controller sees and what it returns, and the dispatch over the three of them.
#![forbid(unsafe_code)]

use super::params::{ControllerKind, Params};
use super::reference::ReferenceVelocity;
use super::tracking_error::TrackingError;
use super::{backstepping, model_based, sliding_mode};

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

/// Runs the selected controller.
// Inlined: the loop's step is then one function, like the floor (BENCHMARKS.md).
#[inline(always)]
pub fn acceleration(params: &Params, input: &ControlInput) -> Acceleration {
    match params.controller {
        ControllerKind::ModelBased => model_based::acceleration(params, input),
        ControllerKind::Backstepping => {
            let (v_c, w_c) = backstepping::velocity_command(&params.backstepping, input);
            deadbeat_servo(input, v_c, w_c, params.step_size)
        }
        ControllerKind::SlidingMode => {
            let (v_c, w_c) = sliding_mode::velocity_command(&params.sliding_mode, input);
            deadbeat_servo(input, v_c, w_c, params.step_size)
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
