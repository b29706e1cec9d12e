//! Parameter values to set on an instance, by base type, resolved to value references: what
//! an experiment sets on the monolithic or controller FMU and what a co-simulation sets on a
//! plant.

use super::description::{Base, Variable};
use super::instance::Instance;
use super::RunError;
use crate::config::Setting;

/// The values, one list per setter.
#[derive(Clone, Debug, Default)]
pub(crate) struct Values {
    reals: (Vec<u32>, Vec<f64>),
    integers: (Vec<u32>, Vec<i32>),
    enumerations: (Vec<u32>, Vec<i32>),
    booleans: (Vec<u32>, Vec<bool>),
}

impl Values {
    /// Adds `setting` for `variable`; on a mismatch, the type it needed.
    pub(crate) fn push(
        &mut self,
        variable: &Variable,
        setting: Setting,
    ) -> Result<(), &'static str> {
        let vr = variable.value_reference;
        match (variable.base, setting) {
            (Some(Base::Real), setting) => {
                let value = setting.real().ok_or("Real")?;
                self.reals.0.push(vr);
                self.reals.1.push(value);
            }
            (Some(base @ (Base::Integer | Base::Enumeration)), Setting::Integer(i)) => {
                let value = i32::try_from(i).map_err(|_| "Integer")?;
                let list = if base == Base::Integer {
                    &mut self.integers
                } else {
                    &mut self.enumerations
                };
                list.0.push(vr);
                list.1.push(value);
            }
            (Some(Base::Boolean), Setting::Boolean(b)) => {
                self.booleans.0.push(vr);
                self.booleans.1.push(b);
            }
            (Some(Base::Boolean), _) => return Err("Boolean"),
            (Some(_), _) => return Err("Integer or Enumeration"),
            (None, _) => return Err(variable.type_name),
        }
        Ok(())
    }

    /// Sets every value on `instance`.
    pub(crate) fn set_on(&self, instance: &mut Instance) -> Result<(), RunError> {
        let (vrs, values) = &self.reals;
        if !vrs.is_empty() {
            instance.set_real(vrs, values)?;
        }
        let (vrs, values) = &self.integers;
        if !vrs.is_empty() {
            instance.set_integer(vrs, values)?;
        }
        let (vrs, values) = &self.enumerations;
        if !vrs.is_empty() {
            instance.set_enumeration(vrs, values)?;
        }
        let (vrs, values) = &self.booleans;
        if !vrs.is_empty() {
            instance.set_boolean(vrs, values)?;
        }
        Ok(())
    }
}
