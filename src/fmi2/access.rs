//! Where each declared variable lives, generated from the `place` column of
//! `crate::variables`: a parameter field (`Params::slot`), an input field, or a value of the
//! current sample and metrics (Reference-FMUs' per-getter `switch`, without the list).
#![forbid(unsafe_code)]

use crate::model::metrics::Summary;
use crate::model::reference::ReferenceVelocity;
use crate::model::simulation::Sample;
use crate::variables::{declarations, Slot, Value, Var};

/// `Some(&mut field)` for an `inputs.…` place, `None` for any other.
macro_rules! input {
    ($inputs:ident, inputs $(. $field:ident)+) => {
        Some(&mut $inputs $(. $field)+ as &mut dyn Slot)
    };
    ($inputs:ident, $other:ident $(. $field:ident)+) => {
        None
    };
}

/// The value of a `sample.…` or `summary.…` place, `None` for any other.
macro_rules! output {
    ($sample:ident, $summary:ident, sample $(. $field:ident)+) => {
        Some($sample $(. $field)+.get())
    };
    ($sample:ident, $summary:ident, summary $(. $field:ident)+) => {
        Some($summary $(. $field)+.get())
    };
    ($sample:ident, $summary:ident, $other:ident $(. $field:ident)+) => {
        None
    };
}

macro_rules! places {
    ($( $var:ident = $vr:literal, $name:literal, [$($role:tt)*], $kind:expr,
        [$($rule:expr),*], $src:ident $(. $field:ident)+, $description:literal; )*) => {
        /// The input field behind `var`, if it is an input.
        pub fn input(inputs: &mut ReferenceVelocity, var: Var) -> Option<&mut dyn Slot> {
            match var {
                $( Var::$var => input!(inputs, $src $(. $field)+), )*
            }
        }

        /// The output `var` of the current sample and metrics, if it is an output.
        pub fn output(sample: &Sample, summary: &Summary, var: Var) -> Option<Value> {
            match var {
                $( Var::$var => output!(sample, summary, $src $(. $field)+), )*
            }
        }
    };
}

declarations!(places);

/// The inputs at their declared start values.
pub fn start_inputs() -> ReferenceVelocity {
    let mut inputs = ReferenceVelocity::default();
    for v in crate::variables::VARIABLES {
        if let (Some(slot), Some(start)) = (input(&mut inputs, v.var), v.start()) {
            slot.set(start);
        }
    }
    inputs
}
