//! The packaged FMU, FMI 2.0 or FMI 3.0, driven through the `fmi` crate like any importer
//! would.
//!
//! [`Fmu::load`] extracts the archive once, reads its modelDescription.xml (its `fmiVersion` picks
//! the version, in `import`; the rest of the tuner sees one [`Fmu`] either way) and resolves every
//! variable the tuner uses by name (never by a hard-coded value reference). The FMU is the
//! authority on its parameters: [`Fmu::experiment`] takes every default from its start values and
//! lets it check a config's values at initialisation. Each run then instantiates a fresh
//! Co-Simulation instance, sets only what the config and the optimiser choose, runs to the stop
//! time, reads the outputs and frees the instance, so runs are independent and can go in parallel.

mod archive;
pub mod cosim;
pub mod description;
mod description3;
mod import;
mod instance;
pub mod library;
mod locate;
pub mod messages;
mod native_binary;
mod parameters;
mod values;

use std::collections::BTreeMap;
use std::ffi::CString;
use std::path::{Path, PathBuf};

use thiserror::Error;

pub(crate) use archive::io_text;
pub use locate::{locate, locate_in, DEFAULT_RELATIVE, ENV_VAR};
pub use parameters::{
    Controller, CONTROLLER_VARIABLE, GAIN_VARIABLES, TORQUE_LIMIT_VARIABLES,
    VELOCITY_LIMIT_VARIABLES,
};

use crate::config::Config;
use crate::metrics::{Metrics, BOOL_METRICS, INT_METRICS, REAL_METRICS};
use crate::optimizer::Vector;
use crate::reference::TABLE_VARIABLE;
use crate::series::Sample;
use crate::uncertainty::{PlantSample, Uncertainty};
use description::{Base, Causality, Variable, Version};
use import::{Import, OpenError};
use instance::Instance;
use values::Values;

/// The internal step, read back to sample a time series on the FMU's own grid.
const STEP_SIZE: &str = "step_size";

/// Loading the FMU or preparing an experiment failed.
#[derive(Debug, Error)]
pub enum FmuError {
    // One line, as every error: the places tried, then what to do.
    #[error(
        "no FMU found ({origin}): tried {}; build it with `cargo xtask bundle` in the \
         workspace, or pass --fmu PATH or set {ENV_VAR}",
        .tried.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", ")
    )]
    NotFound { origin: String, tried: Vec<PathBuf> },
    #[error("cannot import FMU {path}: {problem}")]
    Archive { path: PathBuf, problem: String },
    // `cause`, not `source`: the message includes it, so it is no separate cause to print.
    #[error("cannot import FMU {path}: {cause}")]
    Import { path: PathBuf, cause: fmi::Error },
    #[error("cannot load FMU {path}: {failure}")]
    Library {
        path: PathBuf,
        failure: library::LoadFailure,
    },
    #[error(
        "cannot import FMU {path}: it is FMI {version}; the tuner imports FMI 2.0 and FMI 3.0"
    )]
    Version { path: PathBuf, version: String },
    #[error("FMU {path} has no Co-Simulation interface")]
    NotCoSimulation { path: PathBuf },
    #[error("FMU {path} has no variable `{name}`")]
    MissingVariable { path: PathBuf, name: String },
    #[error("FMU {path}: variable `{name}` is {found}, expected {expected}")]
    WrongType {
        path: PathBuf,
        name: String,
        found: &'static str,
        expected: &'static str,
    },
    #[error("FMU {path}: variable `{name}` has no start value")]
    NoStart { path: PathBuf, name: String },
    #[error("FMU {path} has no DefaultExperiment stopTime: set simulation.stop_time")]
    NoStopTime { path: PathBuf },
    #[error("{origin}: unknown field `{name}`: the FMU {path} has no parameter of that name")]
    UnknownParameter {
        origin: String,
        name: String,
        path: PathBuf,
    },
    #[error("{origin}: `{name}` is what the tuner chooses, so it cannot be uncertain")]
    Tuned { origin: String, name: String },
    #[error("{origin}: `{name}` is chosen by the command (--controller), not by a config")]
    ChosenByCommand { origin: String, name: String },
    #[error("{origin}: {name} = {value} does not fit the FMU's {expected} variable")]
    BadSetting {
        origin: String,
        name: String,
        value: String,
        expected: &'static str,
    },
    /// The FMU refused the values; `message` is its own, e.g.
    /// `limits.v_cm2 = 1.6 must be below limits.v_cm1 = 1.5`.
    #[error("{origin}: {message}")]
    Rejected { origin: String, message: String },
}

/// One run failed.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum RunError {
    #[error("{call} returned {status}{}", detail(.messages))]
    Call {
        call: String,
        status: String,
        messages: Vec<String>,
    },
    /// A run of a robust evaluation failed or broke a velocity limit on one sampled plant.
    #[error("on sampled plant {index} ({plant}): {reason}")]
    OnPlant {
        index: usize,
        plant: String,
        reason: String,
    },
    /// A run of one case of several failed (or broke a velocity limit).
    #[error("in case {case}: {reason}")]
    InCase { case: String, reason: String },
    #[error("the run diverged{} ({v}DoStep returned {v}Discard){}",
        .time.map(|t| format!(" after t = {t} s")).unwrap_or_default(), detail(.messages),
        v = .version.prefix())]
    Diverged {
        version: Version,
        time: Option<f64>,
        messages: Vec<String>,
    },
}

fn detail(messages: &[String]) -> String {
    if messages.is_empty() {
        String::new()
    } else {
        format!("; the FMU said: {}", messages.join(" | "))
    }
}

/// Everything an experiment sets, resolved to value references once: only the config's
/// settings, the controller and the gains; every other parameter keeps its start value.
#[derive(Clone, Debug)]
pub struct Experiment {
    /// Stop time `T`: the config's, else the FMU's DefaultExperiment stopTime.
    pub stop_time: f64,
    /// The controller selected.
    pub controller: Controller,
    /// The start gains: the config's, else the FMU's start values.
    pub start_gains: Vector,
    /// `limits.tau1_max` and `limits.tau2_max` as the runs see them (the optimiser's
    /// constraint).
    pub torque_limits: [f64; 2],
    controller_vr: u32,
    values: Values,
    gain_vrs: [u32; 5],
    /// The sampled plants of a robust experiment, the nominal one first; empty for a
    /// nominal experiment.
    pub plants: Vec<Plant>,
    /// `limits.v_cm1` and `limits.w_cm1` as the runs see them (robust feasibility).
    pub velocity_limits: [f64; 2],
    /// The String values: `reference.table`'s text, for a tabulated reference.
    strings: (Vec<u32>, Vec<CString>),
}

/// One sampled plant of a robust experiment, resolved to value references.
#[derive(Clone, Debug)]
pub struct Plant {
    /// The parameter values, by name.
    pub sample: PlantSample,
    vrs: Vec<u32>,
    values: Vec<f64>,
}

/// Value references of the outputs, resolved at load.
#[derive(Clone, Debug)]
struct Outputs {
    real_metrics: [u32; 9],
    bool_metrics: [u32; 2],
    int_metrics: [u32; 1],
    signals: [u32; 13],
    step_size: u32,
}

/// The extracted FMU.
pub struct Fmu {
    path: PathBuf,
    import: Import,
    outputs: Outputs,
}

impl std::fmt::Debug for Fmu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Fmu")
            .field("path", &self.path)
            .field("model_name", &self.model_name())
            .field("guid", &self.guid())
            .finish_non_exhaustive()
    }
}

impl Fmu {
    /// Extracts and inspects the FMU at `path`.
    pub fn load(path: &Path) -> Result<Self, FmuError> {
        let import = Import::open(path).map_err(|e| {
            let path = path.to_path_buf();
            match e {
                OpenError::Archive(problem) => FmuError::Archive { path, problem },
                OpenError::Import(cause) => FmuError::Import { path, cause },
                OpenError::Version(version) => FmuError::Version { path, version },
                OpenError::NotCoSimulation { .. } => FmuError::NotCoSimulation { path },
                OpenError::Library(failure) => FmuError::Library { path, failure },
            }
        })?;
        let mut fmu = Self {
            path: path.to_path_buf(),
            import,
            outputs: Outputs {
                real_metrics: [0; 9],
                bool_metrics: [0; 2],
                int_metrics: [0; 1],
                signals: [0; 13],
                step_size: 0,
            },
        };
        fmu.outputs = Outputs {
            real_metrics: fmu.resolve_all(&REAL_METRICS, Base::Real)?,
            bool_metrics: fmu.resolve_all(&BOOL_METRICS, Base::Boolean)?,
            int_metrics: fmu.resolve_all(&INT_METRICS, Base::Integer)?,
            signals: fmu.resolve_all(&Sample::OUTPUTS, Base::Real)?,
            step_size: fmu.resolve(STEP_SIZE, Base::Real)?,
        };
        Ok(fmu)
    }

    /// Where it was loaded from.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The modelDescription's `modelName`.
    pub fn model_name(&self) -> &str {
        &self.import.description().model_name
    }

    /// The modelDescription's `guid` (FMI 2.0) or `instantiationToken` (FMI 3.0).
    pub fn guid(&self) -> &str {
        &self.import.description().token
    }

    /// The FMI version of the modelDescription.
    pub fn version(&self) -> Version {
        self.import.description().version
    }

    /// The start value of the Real parameter `name`, from the modelDescription.
    pub fn start_value(&self, name: &str) -> Result<f64, FmuError> {
        let variable = self.variable(name)?;
        match variable.base {
            Some(Base::Real) => variable.real_start.ok_or_else(|| FmuError::NoStart {
                path: self.path.clone(),
                name: name.to_owned(),
            }),
            _ => Err(self.wrong_type(name, "not Real", Base::Real)),
        }
    }

    /// Resolves a config for runs with `controller`: its settings to value references, the
    /// rest from the FMU's start values; then lets the FMU check the values (one instance
    /// initialised, no step), so a bad value fails here with the FMU's own message and the
    /// config's origin.
    pub fn experiment(
        &self,
        config: &Config,
        controller: Controller,
    ) -> Result<Experiment, FmuError> {
        let origin = || config.origin.clone();
        let mut start_gains = [0.0; 5];
        for (gain, name) in start_gains.iter_mut().zip(GAIN_VARIABLES) {
            *gain = match config.real(name) {
                Some(value) => value,
                None => self.start_value(name)?,
            };
        }
        let mut torque_limits = [0.0; 2];
        for (limit, name) in torque_limits.iter_mut().zip(TORQUE_LIMIT_VARIABLES) {
            *limit = match config.real(name) {
                Some(value) => value,
                None => self.start_value(name)?,
            };
        }
        let mut velocity_limits = [0.0; 2];
        for (limit, name) in velocity_limits.iter_mut().zip(VELOCITY_LIMIT_VARIABLES) {
            *limit = match config.real(name) {
                Some(value) => value,
                None => self.start_value(name)?,
            };
        }
        let stop_time = match config.stop_time.or_else(|| config.table_end()) {
            Some(stop) => stop,
            None => self
                .import
                .description()
                .stop_time
                .ok_or_else(|| FmuError::NoStopTime {
                    path: self.path.clone(),
                })?,
        };
        let mut experiment = Experiment {
            stop_time,
            controller,
            start_gains,
            torque_limits,
            controller_vr: self.resolve(CONTROLLER_VARIABLE, Base::Enumeration)?,
            values: Values::default(),
            gain_vrs: self.resolve_all(&GAIN_VARIABLES, Base::Real)?,
            plants: Vec::new(),
            velocity_limits,
            strings: Default::default(),
        };
        if let Some(table) = &config.reference_table {
            let variable = self.variable(TABLE_VARIABLE)?;
            if variable.type_name != "String" || variable.causality != Causality::Parameter {
                return Err(FmuError::WrongType {
                    path: self.path.clone(),
                    name: TABLE_VARIABLE.to_owned(),
                    found: variable.type_name,
                    expected: "a String parameter",
                });
            }
            let text = CString::new(table.text.as_str())
                .expect("Table::read refuses a text with a NUL character");
            experiment.strings.0.push(variable.value_reference);
            experiment.strings.1.push(text);
        }
        for (name, setting) in &config.parameters {
            let variable = self
                .variable(name)
                .ok()
                .filter(|v| v.causality == Causality::Parameter)
                .ok_or_else(|| FmuError::UnknownParameter {
                    origin: origin(),
                    name: name.clone(),
                    path: self.path.clone(),
                })?;
            if name == CONTROLLER_VARIABLE {
                return Err(FmuError::ChosenByCommand {
                    origin: origin(),
                    name: name.clone(),
                });
            }
            if GAIN_VARIABLES.contains(&name.as_str()) {
                continue; // the start gains, set on every run
            }
            experiment
                .values
                .push(variable, *setting)
                .map_err(|expected| FmuError::BadSetting {
                    origin: origin(),
                    name: name.clone(),
                    value: setting.to_string(),
                    expected,
                })?;
        }
        self.check(&experiment, None, &config.origin)
            .map_err(|error| match (error, &config.reference_table) {
                // A rejected table is named by its file (the FMU names the line and the rule).
                (FmuError::Rejected { message, .. }, Some(table))
                    if message.starts_with(TABLE_VARIABLE) =>
                {
                    FmuError::Rejected {
                        origin: format!("table {}", table.path.display()),
                        message,
                    }
                }
                (error, _) => error,
            })?;
        if let Some(uncertainty) = config.robust_set() {
            experiment.plants = self.plants(config, &uncertainty)?;
            for plant in &experiment.plants {
                let origin = format!(
                    "{} [uncertainty], sampled plant {}",
                    config.origin,
                    plant.sample.label()
                );
                self.check(&experiment, Some(plant), &origin)?;
            }
        }
        Ok(experiment)
    }

    /// The plants of `uncertainty` about the config's values (else the start values), each
    /// parameter checked to be a Real parameter of this FMU.
    fn plants(&self, config: &Config, uncertainty: &Uncertainty) -> Result<Vec<Plant>, FmuError> {
        let mut nominal = BTreeMap::new();
        let mut vrs = Vec::new();
        for name in uncertainty.ranges.keys() {
            let variable = self
                .variable(name)
                .ok()
                .filter(|v| v.causality == Causality::Parameter)
                .ok_or_else(|| FmuError::UnknownParameter {
                    origin: format!("{} [uncertainty]", config.origin),
                    name: name.clone(),
                    path: self.path.clone(),
                })?;
            if GAIN_VARIABLES.contains(&name.as_str()) || name == CONTROLLER_VARIABLE {
                return Err(FmuError::Tuned {
                    origin: format!("{} [uncertainty]", config.origin),
                    name: name.clone(),
                });
            }
            let value = match config.real(name) {
                Some(value) => value,
                None => self.start_value(name)?,
            };
            nominal.insert(name.clone(), value);
            vrs.push(variable.value_reference);
        }
        Ok(uncertainty
            .samples(&nominal)
            .into_iter()
            .map(|sample| Plant {
                values: sample.values.iter().map(|(_, v)| *v).collect(),
                vrs: vrs.clone(),
                sample,
            })
            .collect())
    }

    /// Initialises one instance with the experiment's values: the FMU's own validation.
    fn check(
        &self,
        experiment: &Experiment,
        plant: Option<&Plant>,
        origin: &str,
    ) -> Result<(), FmuError> {
        messages::clear();
        let rejected = |error: RunError| FmuError::Rejected {
            origin: origin.to_owned(),
            message: messages::rule(&error),
        };
        let mut instance = self
            .start(experiment, &experiment.start_gains, plant)
            .map_err(rejected)?;
        instance.terminate().map_err(rejected)?;
        Ok(())
    }

    /// One whole run as the optimiser sees it: a single `DoStep(0, T)`, then the metrics.
    pub fn run(&self, experiment: &Experiment, gains: &Vector) -> Result<Metrics, RunError> {
        self.run_on(experiment, gains, None)
    }

    /// [`Fmu::run`] on a sampled plant of a robust experiment (`None`: the experiment as
    /// configured).
    pub fn run_on(
        &self,
        experiment: &Experiment,
        gains: &Vector,
        plant: Option<&Plant>,
    ) -> Result<Metrics, RunError> {
        messages::clear();
        let mut instance = self.start(experiment, gains, plant)?;
        instance.do_step(0.0, experiment.stop_time)?;
        let metrics = self.read_metrics(&mut instance)?;
        instance.terminate()?;
        Ok(metrics)
    }

    /// One run sampled at every internal step (`t_j = j·Δt`, the FMU's own grid), then the
    /// metrics. The first sample is the state after initialisation.
    pub fn run_series(
        &self,
        experiment: &Experiment,
        gains: &Vector,
    ) -> Result<(Vec<Sample>, Metrics), RunError> {
        messages::clear();
        let mut instance = self.start(experiment, gains, None)?;
        let mut dt = [0.0];
        instance.get_real(&[self.outputs.step_size], &mut dt)?;
        let grid = communication_grid(experiment.stop_time, dt[0]);
        let mut samples = Vec::with_capacity(grid.len() + 1);
        samples.push(self.read_sample(&mut instance, 0.0)?);
        for (t, next) in grid {
            instance.do_step(t, next - t)?;
            samples.push(self.read_sample(&mut instance, next)?);
        }
        let metrics = self.read_metrics(&mut instance)?;
        instance.terminate()?;
        Ok((samples, metrics))
    }

    /// Instantiates, sets up, sets the experiment's values and `gains`, and initialises an
    /// instance.
    fn start(
        &self,
        experiment: &Experiment,
        gains: &Vector,
        plant: Option<&Plant>,
    ) -> Result<Instance, RunError> {
        let mut instance = self.enter(experiment, gains, plant)?;
        instance.exit_initialization_mode()?;
        Ok(instance)
    }

    /// [`Fmu::start`] up to initialisation mode: a co-simulation master sets the inputs there.
    fn enter(
        &self,
        experiment: &Experiment,
        gains: &Vector,
        plant: Option<&Plant>,
    ) -> Result<Instance, RunError> {
        let mut instance = self.import.instantiate("wmr-tuner", "")?;
        instance.set_up(experiment.stop_time)?;
        instance.set_enumeration(
            &[experiment.controller_vr],
            &[experiment.controller.value()],
        )?;
        experiment.values.set_on(&mut instance)?;
        let (vrs, texts) = &experiment.strings;
        if !vrs.is_empty() {
            instance.set_string(vrs, texts)?;
        }
        if let Some(plant) = plant {
            instance.set_real(&plant.vrs, &plant.values)?;
        }
        instance.set_real(&experiment.gain_vrs, gains)?;
        instance.enter_initialization_mode()?;
        Ok(instance)
    }

    fn read_metrics(&self, instance: &mut Instance) -> Result<Metrics, RunError> {
        let mut real = [0.0; 9];
        instance.get_real(&self.outputs.real_metrics, &mut real)?;
        let mut boolean = [false; 2];
        instance.get_boolean(&self.outputs.bool_metrics, &mut boolean)?;
        let mut integer = [0; 1];
        instance.get_integer(&self.outputs.int_metrics, &mut integer)?;
        Ok(Metrics::from_outputs(real, boolean, integer))
    }

    fn read_sample(&self, instance: &mut Instance, t: f64) -> Result<Sample, RunError> {
        let mut values = [0.0; 13];
        instance.get_real(&self.outputs.signals, &mut values)?;
        Ok(Sample::from_outputs(t, &values))
    }

    fn resolve_all<const N: usize>(
        &self,
        names: &[&str; N],
        base: Base,
    ) -> Result<[u32; N], FmuError> {
        let mut vrs = [0; N];
        for (vr, name) in vrs.iter_mut().zip(names) {
            *vr = self.resolve(name, base)?;
        }
        Ok(vrs)
    }

    /// The variable `name` of the modelDescription.
    fn variable(&self, name: &str) -> Result<&Variable, FmuError> {
        self.import
            .description()
            .variable(name)
            .ok_or_else(|| FmuError::MissingVariable {
                path: self.path.clone(),
                name: name.to_owned(),
            })
    }

    /// The value reference of `name`, checked to have the expected base type.
    fn resolve(&self, name: &str, base: Base) -> Result<u32, FmuError> {
        let variable = self.variable(name)?;
        let Some(found) = variable.base else {
            return Err(self.wrong_type(name, variable.type_name, base));
        };
        // In FMI 2.0 an Integer is set with the same function as an Enumeration, so accept
        // either; FMI 3.0 sets them with different functions (Int32, Int64).
        let compatible = found == base
            || (self.version() == Version::Fmi2
                && matches!((found, base), (Base::Integer, Base::Enumeration)));
        if compatible {
            Ok(variable.value_reference)
        } else {
            Err(self.wrong_type(name, found.name(), base))
        }
    }

    fn wrong_type(&self, name: &str, found: &'static str, expected: Base) -> FmuError {
        FmuError::WrongType {
            path: self.path.clone(),
            name: name.to_owned(),
            found,
            expected: expected.name(),
        }
    }
}

/// The communication steps `(t, next)` on the FMU's own grid `j·dt` up to `stop`; the last
/// point is the stop time exactly, never a rounding past it.
fn communication_grid(stop: f64, dt: f64) -> impl ExactSizeIterator<Item = (f64, f64)> {
    let steps = (stop / dt).round() as usize;
    (0..steps).map(move |j| {
        let next = if j + 1 == steps {
            stop
        } else {
            (j + 1) as f64 * dt
        };
        (j as f64 * dt, next)
    })
}
