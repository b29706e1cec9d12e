//! Parameter values to set on an instance, by base type, resolved to value references: what
//! an experiment sets on the monolithic or controller FMU and what a co-simulation sets on a
//! plant.

use fmi::fmi2::instance::{Common, InstanceCS};
use fmi::fmi2::schema::ScalarVariableElement;

use super::{call, RunError};
use crate::config::Setting;

/// The values, one list per FMI setter.
#[derive(Clone, Debug, Default)]
pub(crate) struct Values {
    reals: (Vec<u32>, Vec<f64>),
    integers: (Vec<u32>, Vec<i32>),
    booleans: (Vec<u32>, Vec<i32>),
}

/// The setters' names in messages, Real, Integer then Boolean.
pub(crate) type CallNames = [&'static str; 3];

impl Values {
    /// Adds `setting` for the variable `elem` at `vr`; on a mismatch, the type it needed.
    pub(crate) fn push(
        &mut self,
        vr: u32,
        elem: &ScalarVariableElement,
        setting: Setting,
    ) -> Result<(), &'static str> {
        match (elem, setting) {
            (ScalarVariableElement::Real(_), setting) => {
                let value = setting.real().ok_or("Real")?;
                self.reals.0.push(vr);
                self.reals.1.push(value);
            }
            (
                ScalarVariableElement::Integer(_) | ScalarVariableElement::Enumeration,
                Setting::Integer(i),
            ) => {
                let value = i32::try_from(i).map_err(|_| "Integer")?;
                self.integers.0.push(vr);
                self.integers.1.push(value);
            }
            (ScalarVariableElement::Boolean(_), Setting::Boolean(b)) => {
                self.booleans.0.push(vr);
                self.booleans.1.push(i32::from(b));
            }
            (ScalarVariableElement::Boolean(_), _) => return Err("Boolean"),
            (ScalarVariableElement::String, _) => return Err("String"),
            (_, _) => return Err("Integer or Enumeration"),
        }
        Ok(())
    }

    /// Sets every value on `instance`, naming a failed call by `names`.
    pub(crate) fn set_on(
        &self,
        instance: &mut InstanceCS,
        names: CallNames,
    ) -> Result<(), RunError> {
        let (vrs, values) = &self.reals;
        if !vrs.is_empty() {
            call(names[0], instance.set_real(vrs, values))?;
        }
        let (vrs, values) = &self.integers;
        if !vrs.is_empty() {
            call(names[1], instance.set_integer(vrs, values))?;
        }
        let (vrs, values) = &self.booleans;
        if !vrs.is_empty() {
            call(names[2], instance.set_boolean(vrs, values))?;
        }
        Ok(())
    }
}
