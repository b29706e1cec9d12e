//! The parameters by declaration: each declared parameter's field as a [`Slot`], generated
//! from the `place` column of `crate::variables`, so get, set and the defaults need no list.
#![forbid(unsafe_code)]

use super::params::Params;
use crate::variables::{declarations, Slot, Var};

/// `Some(&field)` for a `params.…` place, `None` for any other.
macro_rules! parameter {
    ($params:ident, params $(. $field:ident)+) => {
        Some(&$params $(. $field)+ as &dyn Slot)
    };
    ($params:ident, $other:ident $(. $field:ident)+) => {
        None
    };
}

/// `Some(&mut field)` for a `params.…` place, `None` for any other.
macro_rules! parameter_mut {
    ($params:ident, params $(. $field:ident)+) => {
        Some(&mut $params $(. $field)+ as &mut dyn Slot)
    };
    ($params:ident, $other:ident $(. $field:ident)+) => {
        None
    };
}

macro_rules! parameter_slots {
    ($( $var:ident = $vr:literal, $name:literal, [$($role:tt)*], $kind:expr,
        [$($rule:expr),*], $src:ident $(. $field:ident)+, $description:literal; )*) => {
        impl Params {
            /// The field behind the parameter `var`, if it is one.
            pub fn slot(&self, var: Var) -> Option<&dyn Slot> {
                let params = self;
                match var {
                    $( Var::$var => parameter!(params, $src $(. $field)+), )*
                }
            }

            /// The field behind the parameter `var`, writable, if it is one.
            pub fn slot_mut(&mut self, var: Var) -> Option<&mut dyn Slot> {
                let params = self;
                match var {
                    $( Var::$var => parameter_mut!(params, $src $(. $field)+), )*
                }
            }

            /// The Real parameter `var`, if it is one.
            pub fn real(&self, var: Var) -> Option<f64> {
                match self.slot(var)?.get() {
                    crate::variables::Value::Real(x) => Some(x),
                    _ => None,
                }
            }
        }
    };
}

declarations!(parameter_slots);
