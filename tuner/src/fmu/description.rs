//! What the tuner reads of a modelDescription.xml, the same for FMI 2.0 and FMI 3.0: the
//! header, the Co-Simulation interface, the default stop time and each scalar variable with
//! its base type, causality, variability and (Real) start value.
//!
//! FMI 2.0 comes from the `fmi` crate's schema. FMI 3.0 is read here (`description3`): the
//! crate's 0.8 FMI 3.0 schema refuses attributes the standard allows (`unit` on Float64 is an
//! unknown field to it) and drops `<Enumeration>` variables, so it cannot read our FMUs nor
//! most others.

use std::collections::HashMap;
use std::fmt;

use fmi::fmi2::schema::{self as fmi2, ScalarVariableElement};

/// The FMI major version of an FMU.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Version {
    Fmi2,
    Fmi3,
}

impl Version {
    /// The prefix of the standard's function names, e.g. `fmi3` of `fmi3DoStep`.
    pub fn prefix(self) -> &'static str {
        match self {
            Version::Fmi2 => "fmi2",
            Version::Fmi3 => "fmi3",
        }
    }
}

/// The base type a variable is set and read with, as far as the tuner drives it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Base {
    /// FMI 2.0 Real, FMI 3.0 Float64.
    Real,
    /// FMI 2.0 Integer, FMI 3.0 Int32.
    Integer,
    Boolean,
    /// FMI 2.0 sets it as an Integer, FMI 3.0 as an Int64.
    Enumeration,
}

impl Base {
    pub fn name(self) -> &'static str {
        match self {
            Base::Real => "Real",
            Base::Integer => "Integer",
            Base::Boolean => "Boolean",
            Base::Enumeration => "Enumeration",
        }
    }
}

/// A variable's causality (the names are both standards').
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    StructuralParameter,
    Input,
    Output,
    Local,
    Independent,
}

impl fmt::Display for Causality {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculatedParameter",
            Causality::StructuralParameter => "structuralParameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
            Causality::Independent => "independent",
        })
    }
}

/// A variable's variability.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

impl fmt::Display for Variability {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Variability::Constant => "constant",
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        })
    }
}

/// One scalar variable.
#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    pub name: String,
    pub value_reference: u32,
    /// `None` for a type the tuner does not drive (String, Float32, an array, ...).
    pub base: Option<Base>,
    /// The type's name as the description spells it, for messages.
    pub type_name: &'static str,
    pub causality: Causality,
    pub variability: Variability,
    /// The start value of a Real.
    pub real_start: Option<f64>,
}

/// The Co-Simulation interface.
#[derive(Clone, Debug, PartialEq)]
pub struct CoSimulationInterface {
    pub model_identifier: String,
    /// `canBeInstantiatedOnlyOncePerProcess`.
    pub single_instance: bool,
}

/// The description, either version.
#[derive(Clone, Debug)]
pub struct Description {
    pub version: Version,
    pub model_name: String,
    /// FMI 2.0's `guid`, FMI 3.0's `instantiationToken`.
    pub token: String,
    pub co_simulation: Option<CoSimulationInterface>,
    pub model_exchange: bool,
    pub stop_time: Option<f64>,
    variables: Vec<Variable>,
    by_name: HashMap<String, usize>,
}

impl Description {
    pub(crate) fn new(
        version: Version,
        model_name: String,
        token: String,
        co_simulation: Option<CoSimulationInterface>,
        model_exchange: bool,
        stop_time: Option<f64>,
        variables: Vec<Variable>,
    ) -> Self {
        let by_name = variables
            .iter()
            .enumerate()
            .map(|(i, v)| (v.name.clone(), i))
            .collect();
        Self {
            version,
            model_name,
            token,
            co_simulation,
            model_exchange,
            stop_time,
            variables,
            by_name,
        }
    }

    /// The variable named `name`.
    pub fn variable(&self, name: &str) -> Option<&Variable> {
        self.by_name.get(name).map(|&i| &self.variables[i])
    }

    /// An FMI 2.0 description, from the `fmi` crate's schema.
    pub fn from_fmi2(md: &fmi2::Fmi2ModelDescription) -> Self {
        let variables = md
            .model_variables
            .variables
            .iter()
            .map(|v| {
                let (base, type_name, real_start) = match &v.elem {
                    ScalarVariableElement::Real(real) => (Some(Base::Real), "Real", real.start),
                    ScalarVariableElement::Integer(_) => (Some(Base::Integer), "Integer", None),
                    ScalarVariableElement::Boolean(_) => (Some(Base::Boolean), "Boolean", None),
                    ScalarVariableElement::Enumeration => {
                        (Some(Base::Enumeration), "Enumeration", None)
                    }
                    ScalarVariableElement::String => (None, "String", None),
                };
                Variable {
                    name: v.name.clone(),
                    value_reference: v.value_reference,
                    base,
                    type_name,
                    causality: match v.causality {
                        fmi2::Causality::Parameter => Causality::Parameter,
                        fmi2::Causality::CalculatedParameter => Causality::CalculatedParameter,
                        fmi2::Causality::Input => Causality::Input,
                        fmi2::Causality::Output => Causality::Output,
                        fmi2::Causality::Local => Causality::Local,
                        fmi2::Causality::Independent => Causality::Independent,
                    },
                    variability: match v.variability.unwrap_or_default() {
                        fmi2::Variability::Constant => Variability::Constant,
                        fmi2::Variability::Fixed => Variability::Fixed,
                        fmi2::Variability::Tunable => Variability::Tunable,
                        fmi2::Variability::Discrete => Variability::Discrete,
                        fmi2::Variability::Continuous => Variability::Continuous,
                    },
                    real_start,
                }
            })
            .collect();
        Self::new(
            Version::Fmi2,
            md.model_name.clone(),
            md.guid.clone(),
            md.co_simulation.as_ref().map(|cs| CoSimulationInterface {
                model_identifier: cs.model_identifier.clone(),
                single_instance: cs.can_be_instantiated_only_once_per_process == Some(true),
            }),
            md.model_exchange.is_some(),
            md.default_experiment.as_ref().and_then(|e| e.stop_time),
            variables,
        )
    }
}
