//! Where each declared variable lives, generated from the `place` column of
//! `crate::variables`: a parameter field (`Params::slot`), an input field, or a value of the
//! current sample and metrics (Reference-FMUs' per-getter `switch`, without the list).
//!
//! A String parameter's place is a field of [`Texts`] (`texts.…`), which the instance holds
//! beside the parameters: the numeric parameters stay a `Copy` value the step loop reads.
//!
//! A signal one FMU outputs is an input of another (the controller measures `x`, the plant
//! takes `tau1`), so a `sample.…` place also names an input field in [`Inputs`].
#![forbid(unsafe_code)]

use serde::{Deserialize, Serialize};

use crate::model::metrics::Summary;
use crate::model::plant::{RobotState, Torques};
use crate::model::reference::ReferenceVelocity;
use crate::model::simulation::Sample;
use crate::variables::{declarations, table, Fmu, Slot, Value, Var, VARIABLES};

/// The String parameters' values.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Texts {
    /// `reference.table`: the reference samples' text (MODEL.md §2).
    pub reference_table: String,
}

impl Default for Texts {
    /// The declared start values.
    fn default() -> Self {
        let mut texts = Self {
            reference_table: String::new(),
        };
        for v in VARIABLES {
            if let (Some(slot), Some(start)) = (text_mut(&mut texts, v.var), v.start_text()) {
                start.clone_into(slot);
            }
        }
        texts
    }
}

/// Every input of every FMU; each FMU uses its own.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Inputs {
    /// `input.*`: the reference velocities (WmrTracking, WmrController).
    pub reference: ReferenceVelocity,
    /// `x`, `y`, `theta`, `v`, `w`: the measured robot state (WmrController).
    pub measurement: RobotState,
    /// `tau1`, `tau2`: the applied torques (WmrPlant).
    pub torques: Torques,
}

/// `Some(&mut field)` for a place that is an input of some FMU, `None` for any other.
macro_rules! input {
    ($inputs:ident, inputs . $field:ident) => {
        Some(&mut $inputs.reference.$field as &mut dyn Slot)
    };
    ($inputs:ident, sample . pose . $field:ident) => {
        Some(&mut $inputs.measurement.pose.$field as &mut dyn Slot)
    };
    ($inputs:ident, sample . v) => {
        Some(&mut $inputs.measurement.v as &mut dyn Slot)
    };
    ($inputs:ident, sample . w) => {
        Some(&mut $inputs.measurement.w as &mut dyn Slot)
    };
    ($inputs:ident, sample . torques . $field:ident) => {
        Some(&mut $inputs.torques.$field as &mut dyn Slot)
    };
    ($inputs:ident, $other:ident $(. $field:ident)+) => {
        None
    };
}

/// `Some(&field)` (`&mut` with `mut`) for a `texts.…` place, `None` for any other.
macro_rules! text {
    ($texts:ident, texts . $field:ident) => {
        Some(&$texts.$field)
    };
    (mut $texts:ident, texts . $field:ident) => {
        Some(&mut $texts.$field)
    };
    (mut $texts:ident, $other:ident $(. $field:ident)+) => {
        None
    };
    ($texts:ident, $other:ident $(. $field:ident)+) => {
        None
    };
}

/// The value of a `sample.…` place, `None` for any other.
macro_rules! sample_output {
    ($sample:ident, sample $(. $field:ident)+) => {
        Some($sample $(. $field)+.get())
    };
    ($sample:ident, $other:ident $(. $field:ident)+) => {
        None
    };
}

/// Whether the place is a `summary.…` one.
macro_rules! is_summary {
    (summary $(. $field:ident)+) => {
        true
    };
    ($other:ident $(. $field:ident)+) => {
        false
    };
}

/// The value of a `summary.…` place, `None` for any other.
macro_rules! summary_output {
    ($summary:ident, summary $(. $field:ident)+) => {
        Some($summary $(. $field)+.get())
    };
    ($summary:ident, $other:ident $(. $field:ident)+) => {
        None
    };
}

/// The value of a robot-state place (`sample.pose.…`, `sample.v`, `sample.w`), `None` for
/// any other.
macro_rules! state_output {
    ($state:ident, sample . pose . $field:ident) => {
        Some($state.pose.$field.get())
    };
    ($state:ident, sample . v) => {
        Some($state.v.get())
    };
    ($state:ident, sample . w) => {
        Some($state.w.get())
    };
    ($state:ident, $other:ident $(. $field:ident)+) => {
        None
    };
}

/// The value of a derivative's place (`rate.pose.…`, `rate.v`, `rate.w`) in the rates of the
/// robot's state, `None` for any other.
macro_rules! rate_output {
    ($rate:ident, rate . pose . $field:ident) => {
        Some($rate.pose.$field.get())
    };
    ($rate:ident, rate . $field:ident) => {
        Some($rate.$field.get())
    };
    ($rate:ident, $other:ident $(. $field:ident)+) => {
        None
    };
}

/// The robot-state field behind a state's place, writable, `None` for any other.
macro_rules! state_slot {
    ($state:ident, sample . pose . $field:ident) => {
        Some(&mut $state.pose.$field as &mut dyn Slot)
    };
    ($state:ident, sample . v) => {
        Some(&mut $state.v as &mut dyn Slot)
    };
    ($state:ident, sample . w) => {
        Some(&mut $state.w as &mut dyn Slot)
    };
    ($state:ident, $other:ident $(. $field:ident)+) => {
        None
    };
}

macro_rules! places {
    ($( $var:ident = $vr:literal, $name:literal, [$($role:tt)*], $kind:expr,
        [$($rule:expr),*], $src:ident $(. $field:ident)+, $description:literal; )*) => {
        /// The input field behind `var`, if it is an input of some FMU; the caller knows it
        /// is one of its own.
        pub fn input(inputs: &mut Inputs, var: Var) -> Option<&mut dyn Slot> {
            match var {
                $( Var::$var => input!(inputs, $src $(. $field)+), )*
            }
        }

        /// The String parameter `var`'s value, if it is one.
        pub fn text(texts: &Texts, var: Var) -> Option<&String> {
            match var {
                $( Var::$var => text!(texts, $src $(. $field)+), )*
            }
        }

        /// The String field behind `var`, writable, if it is a String parameter.
        pub fn text_mut(texts: &mut Texts, var: Var) -> Option<&mut String> {
            match var {
                $( Var::$var => text!(mut texts, $src $(. $field)+), )*
            }
        }

        /// The output `var` of the current sample, if it is one of its values.
        pub fn sample_output(sample: &Sample, var: Var) -> Option<Value> {
            match var {
                $( Var::$var => sample_output!(sample, $src $(. $field)+), )*
            }
        }

        /// Whether `var` is a figure of the metrics' summary (which costs a summary to read).
        pub fn is_summary(var: Var) -> bool {
            match var {
                $( Var::$var => is_summary!($src $(. $field)+), )*
            }
        }

        /// The output `var` of the metrics' summary, if it is one of its figures.
        pub fn summary_output(summary: &Summary, var: Var) -> Option<Value> {
            match var {
                $( Var::$var => summary_output!(summary, $src $(. $field)+), )*
            }
        }

        /// The derivative `var` in `rate`, the rates of the robot's state, if it is one.
        pub fn rate_output(rate: &RobotState, var: Var) -> Option<Value> {
            match var {
                $( Var::$var => rate_output!(rate, $src $(. $field)+), )*
            }
        }

        /// The field of the robot's state behind `var`, writable, if it is part of it (Model
        /// Exchange's continuous states).
        pub fn state_slot(state: &mut RobotState, var: Var) -> Option<&mut dyn Slot> {
            match var {
                $( Var::$var => state_slot!(state, $src $(. $field)+), )*
            }
        }

        /// The output `var` of the plant's state, if it is part of it.
        pub fn state_output(state: &RobotState, var: Var) -> Option<Value> {
            match var {
                $( Var::$var => state_output!(state, $src $(. $field)+), )*
            }
        }
    };
}

declarations!(places);

/// The output `var` of the current sample and metrics, if it is one of theirs.
pub fn output(sample: &Sample, summary: &Summary, var: Var) -> Option<Value> {
    sample_output(sample, var).or_else(|| summary_output(summary, var))
}

/// The inputs of `fmu` at their declared start values (the others at 0).
pub fn start_inputs(fmu: Fmu) -> Inputs {
    let state = RobotState {
        pose: crate::model::plant::Pose {
            x: 0.0,
            y: 0.0,
            theta: 0.0,
        },
        v: 0.0,
        w: 0.0,
    };
    let mut inputs = Inputs {
        reference: ReferenceVelocity::default(),
        measurement: state,
        torques: Torques::default(),
    };
    for v in table(fmu).filter(|v| v.causality == crate::variables::Causality::Input) {
        if let (Some(slot), Some(start)) = (input(&mut inputs, v.var), v.start()) {
            slot.set(start);
        }
    }
    inputs
}
