//! The controller FMU (`WmrController.fmu`) co-simulated with any FMI 2.0 or FMI 3.0
//! Co-Simulation plant FMU (the two may differ in version), as a [`ClosedLoop`] the optimiser
//! tunes like the monolithic FMU.
//!
//! The plant is checked against the config's `[plant_fmu]` mapping when it is loaded, before any
//! run: FMI 2.0 or 3.0 with a Co-Simulation interface, each input (`tau1`, `tau2`) a Real (FMI 3.0:
//! Float64) with causality input, each output (`x`, `y`, `theta`, `v`, `w`) a Real with causality
//! output, each mapped parameter a settable parameter. A config parameter goes to the controller if
//! it has it (`robot.*`, its model of the robot, stays there), else to the plant under its mapped
//! name (`initial.*`, the plant's own); one mapped explicitly goes to the plant too. Our WmrPlant
//! gets [`WMR_PLANT_PARAMETERS`] built in, so the monolithic FMU's `plant.*` and `step_size` reach
//! it.
//!
//! The master, at communication step = the controller's `step_size` (Gauss–Seidel, the
//! controller's direct feedthrough respected, no delay): plant initialised → its outputs to
//! the controller's inputs → controller initialised (its settling bands come from that initial
//! state); then at every step, plant outputs → controller inputs, controller torques → plant
//! inputs, both step. With our WmrPlant this reproduces WmrTracking bit for bit, so the tuning
//! is the monolithic one.

use std::path::{Path, PathBuf};

use thiserror::Error;

use super::description::{Base, Causality, Variability, Variable};
use super::import::{Import, OpenError};
use super::instance::Instance;
use super::values::Values;
use super::{
    communication_grid, library, messages, Controller, Experiment, Fmu, FmuError, Plant, RunError,
};
use crate::closed_loop::ClosedLoop;
use crate::config::{Config, Setting};
use crate::metrics::Metrics;
use crate::optimizer::Vector;
use crate::plant_map::{PlantMap, PLANT_INPUTS, PLANT_OUTPUTS};
use crate::series::Sample;

/// The plant FMU does not fit, or the config does not fit the pair of FMUs.
#[derive(Debug, Error)]
pub enum PlantError {
    #[error("cannot import plant FMU {path}: {problem}")]
    Archive { path: PathBuf, problem: String },
    // `cause`, not `source`: the message includes it, so it is no separate cause to print.
    #[error("cannot import plant FMU {path}: {cause}")]
    Import { path: PathBuf, cause: fmi::Error },
    #[error("cannot load plant FMU {path}: {failure}")]
    Library {
        path: PathBuf,
        failure: library::LoadFailure,
    },
    #[error("plant FMU {path} is FMI {version}, must be FMI 2.0 or 3.0")]
    Version { path: PathBuf, version: String },
    #[error(
        "plant FMU {path} has no Co-Simulation interface{}: the tuner co-simulates it, so it \
         must be Co-Simulation",
        if *.model_exchange { " (it is Model Exchange only)" } else { "" }
    )]
    NotCoSimulation { path: PathBuf, model_exchange: bool },
    #[error(
        "plant FMU {path}: no variable \"{name}\" (mapped from {ours}){}",
        if .name == .ours { format!("; map it in the config's [plant_fmu] table, e.g. {ours} = \"its_name\"") } else { String::new() }
    )]
    Missing {
        path: PathBuf,
        name: String,
        ours: String,
    },
    #[error(
        "plant FMU {path}: variable \"{name}\" (mapped from {ours}) has causality {found}, must \
         be {expected}"
    )]
    Causality {
        path: PathBuf,
        name: String,
        ours: String,
        found: String,
        expected: &'static str,
    },
    #[error("plant FMU {path}: variable \"{name}\" (mapped from {ours}) is {found}, must be Real")]
    NotReal {
        path: PathBuf,
        name: String,
        ours: String,
        found: &'static str,
    },
    #[error(
        "plant FMU {path}: parameter \"{name}\" (mapped from {ours}) has variability {found}, \
         must be fixed or tunable to be set"
    )]
    NotSettable {
        path: PathBuf,
        name: String,
        ours: String,
        found: String,
    },
    #[error(
        "{origin}: unknown field `{name}`: neither the controller FMU {controller} nor the plant \
         FMU {plant} has a parameter of that name{}",
        if .name == .plant_name { String::new() } else { format!(" (the plant's is mapped to \"{plant_name}\")") }
    )]
    UnknownParameter {
        origin: String,
        name: String,
        plant_name: String,
        controller: PathBuf,
        plant: PathBuf,
    },
    #[error("{origin}: {name} = {value} does not fit the plant FMU's {expected} variable \"{plant_name}\"")]
    BadSetting {
        origin: String,
        name: String,
        plant_name: String,
        value: String,
        expected: &'static str,
    },
    #[error("{origin}: the plant FMU {path} refused the values: {message}")]
    Rejected {
        origin: String,
        path: PathBuf,
        message: String,
    },
    #[error(
        "--robust is not available with --plant: its sampled plants are parameter sets of our \
         own plant model"
    )]
    Robust,
    /// Not `#[from]`, which would make the error its own cause: printed twice.
    #[error("the controller FMU: {0}")]
    Controller(FmuError),
}

impl From<FmuError> for PlantError {
    fn from(error: FmuError) -> Self {
        PlantError::Controller(error)
    }
}

/// Our WmrPlant's `modelName`: it gets [`WMR_PLANT_PARAMETERS`] on top of the config's mapping.
pub const WMR_PLANT: &str = "WmrPlant";

/// What WmrTracking's parameters are called in WmrPlant: the simulated robot `plant.*` is its
/// `robot.*`, and it steps at the same `step_size`; so a config means the same with
/// `--plant WmrPlant.fmu` as without.
pub const WMR_PLANT_PARAMETERS: [(&str, &str); 5] = [
    ("plant.m", "robot.m"),
    ("plant.J", "robot.J"),
    ("plant.l", "robot.l"),
    ("plant.r", "robot.r"),
    ("step_size", "step_size"),
];

/// A plant FMU, checked against a mapping: the value references of its signals.
pub struct PlantFmu {
    path: PathBuf,
    import: Import,
    map: PlantMap,
    inputs: [u32; 2],
    outputs: [u32; 5],
    /// `canBeInstantiatedOnlyOncePerProcess`: one instance at a time, so runs on one thread.
    single_instance: bool,
}

impl std::fmt::Debug for PlantFmu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PlantFmu")
            .field("path", &self.path)
            .field("map", &self.map)
            .finish_non_exhaustive()
    }
}

/// The plant's parameter settings, resolved to value references.
type PlantSettings = Values;

impl PlantFmu {
    /// Loads the plant FMU at `path` and checks it against `map`, naming the first variable
    /// that does not fit.
    pub fn load(path: &Path, map: &PlantMap) -> Result<Self, PlantError> {
        let import = Import::open(path).map_err(|e| {
            let path = path.to_path_buf();
            match e {
                OpenError::Archive(problem) => PlantError::Archive { path, problem },
                OpenError::Import(cause) => PlantError::Import { path, cause },
                OpenError::Version(version) => PlantError::Version { path, version },
                OpenError::NotCoSimulation { model_exchange } => PlantError::NotCoSimulation {
                    path,
                    model_exchange,
                },
                OpenError::Library(failure) => PlantError::Library { path, failure },
            }
        })?;
        let description = import.description();
        let single_instance = description
            .co_simulation
            .as_ref()
            .is_some_and(|cs| cs.single_instance);
        let mut map = map.clone();
        if description.model_name == WMR_PLANT {
            for (ours, theirs) in WMR_PLANT_PARAMETERS {
                map.or_insert(ours, theirs);
            }
        }
        let mut plant = Self {
            path: path.to_path_buf(),
            import,
            map,
            inputs: [0; 2],
            outputs: [0; 5],
            single_instance,
        };
        for (i, ours) in PLANT_INPUTS.iter().enumerate() {
            plant.inputs[i] = plant.signal(ours, Causality::Input, "input")?;
        }
        for (i, ours) in PLANT_OUTPUTS.iter().enumerate() {
            plant.outputs[i] = plant.signal(ours, Causality::Output, "output")?;
        }
        let mapped: Vec<String> = plant.map.parameters().map(|(a, _)| a.to_owned()).collect();
        for ours in &mapped {
            plant.parameter(ours)?;
        }
        Ok(plant)
    }

    /// Where it was loaded from.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Whether the plant allows one instance per process only
    /// (`canBeInstantiatedOnlyOncePerProcess`): its runs cannot go in parallel.
    pub fn single_instance(&self) -> bool {
        self.single_instance
    }

    /// The plant's variable for our name `ours`, if it has one.
    fn variable(&self, ours: &str) -> Option<&Variable> {
        self.import
            .description()
            .variable(self.map.plant_name(ours))
    }

    fn missing(&self, ours: &str) -> PlantError {
        PlantError::Missing {
            path: self.path.clone(),
            name: self.map.plant_name(ours).to_owned(),
            ours: ours.to_owned(),
        }
    }

    /// The value reference of a signal: a Real of the given causality.
    fn signal(
        &self,
        ours: &str,
        causality: Causality,
        expected: &'static str,
    ) -> Result<u32, PlantError> {
        let variable = self.variable(ours).ok_or_else(|| self.missing(ours))?;
        let name = self.map.plant_name(ours).to_owned();
        if variable.causality != causality {
            return Err(PlantError::Causality {
                path: self.path.clone(),
                name,
                ours: ours.to_owned(),
                found: variable.causality.to_string(),
                expected,
            });
        }
        if variable.base != Some(Base::Real) {
            return Err(PlantError::NotReal {
                path: self.path.clone(),
                name,
                ours: ours.to_owned(),
                found: variable.type_name,
            });
        }
        Ok(variable.value_reference)
    }

    /// A settable parameter of the plant, by our name.
    fn parameter(&self, ours: &str) -> Result<&Variable, PlantError> {
        let variable = self.variable(ours).ok_or_else(|| self.missing(ours))?;
        let name = self.map.plant_name(ours).to_owned();
        if variable.causality != Causality::Parameter {
            return Err(PlantError::Causality {
                path: self.path.clone(),
                name,
                ours: ours.to_owned(),
                found: variable.causality.to_string(),
                expected: "parameter",
            });
        }
        let variability = variable.variability;
        if !matches!(variability, Variability::Fixed | Variability::Tunable) {
            return Err(PlantError::NotSettable {
                path: self.path.clone(),
                name,
                ours: ours.to_owned(),
                found: variability.to_string(),
            });
        }
        Ok(variable)
    }

    /// Whether the plant has a parameter for our name `ours`.
    fn has_parameter(&self, ours: &str) -> bool {
        self.variable(ours)
            .is_some_and(|v| v.causality == Causality::Parameter)
    }

    /// Resolves a setting of the parameter `ours` into `settings`.
    fn add_setting(
        &self,
        settings: &mut PlantSettings,
        ours: &str,
        setting: Setting,
        origin: &str,
    ) -> Result<(), PlantError> {
        let variable = self.parameter(ours)?;
        settings
            .push(variable, setting)
            .map_err(|expected| PlantError::BadSetting {
                origin: origin.to_owned(),
                name: ours.to_owned(),
                plant_name: self.map.plant_name(ours).to_owned(),
                value: setting.to_string(),
                expected,
            })
    }

    /// Instantiates, sets up and parameterises a plant instance, and initialises it.
    fn start(&self, settings: &PlantSettings, stop: f64) -> Result<Instance, RunError> {
        let mut instance = self.import.instantiate("wmr-tuner-plant", " (plant)")?;
        instance.set_up(stop)?;
        settings.set_on(&mut instance)?;
        instance.enter_initialization_mode()?;
        instance.exit_initialization_mode()?;
        Ok(instance)
    }
}

/// The controller FMU and a plant FMU bound to one experiment.
pub struct CoSimulation<'a> {
    controller: &'a Fmu,
    plant: &'a PlantFmu,
    experiment: Experiment,
    plant_settings: PlantSettings,
    /// The controller's value references: its state inputs and torque outputs.
    state_vrs: [u32; 5],
    torque_vrs: [u32; 2],
}

impl std::fmt::Debug for CoSimulation<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CoSimulation")
            .field("controller", &self.controller)
            .field("plant", &self.plant)
            .finish_non_exhaustive()
    }
}

impl<'a> CoSimulation<'a> {
    /// Splits `config` between the controller FMU and the plant and lets both check their
    /// values (each initialised once, no step), so a bad value fails here.
    pub fn new(
        controller: &'a Fmu,
        plant: &'a PlantFmu,
        config: &Config,
        kind: Controller,
    ) -> Result<Self, PlantError> {
        if config.robust {
            return Err(PlantError::Robust);
        }
        let mut controller_config = Config {
            parameters: Default::default(),
            ..config.clone()
        };
        let mut plant_settings = PlantSettings::default();
        for (name, setting) in &config.parameters {
            let in_controller = controller
                .variable(name)
                .is_ok_and(|v| v.causality == Causality::Parameter);
            // The controller's parameters stay its own (robot.* is its model) unless mapped.
            let in_plant =
                plant.map.is_mapped(name) || (!in_controller && plant.has_parameter(name));
            if in_controller {
                controller_config.set(name, *setting);
            }
            if in_plant {
                plant.add_setting(&mut plant_settings, name, *setting, &config.origin)?;
            }
            if !in_controller && !in_plant {
                return Err(PlantError::UnknownParameter {
                    origin: config.origin.clone(),
                    name: name.clone(),
                    plant_name: plant.map.plant_name(name).to_owned(),
                    controller: controller.path().to_path_buf(),
                    plant: plant.path().to_path_buf(),
                });
            }
        }
        let experiment = controller.experiment(&controller_config, kind)?;
        let resolve = |name: &str| controller.resolve(name, Base::Real);
        let mut state_vrs = [0; 5];
        for (vr, name) in state_vrs.iter_mut().zip(PLANT_OUTPUTS) {
            *vr = resolve(name)?;
        }
        let mut torque_vrs = [0; 2];
        for (vr, name) in torque_vrs.iter_mut().zip(PLANT_INPUTS) {
            *vr = resolve(name)?;
        }
        let loop_ = Self {
            controller,
            plant,
            experiment,
            plant_settings,
            state_vrs,
            torque_vrs,
        };
        messages::clear();
        let mut instance = plant
            .start(&loop_.plant_settings, loop_.experiment.stop_time)
            .map_err(|error| PlantError::Rejected {
                origin: config.origin.clone(),
                path: plant.path().to_path_buf(),
                message: messages::rule(&error),
            })?;
        // A plant that refuses to terminate is not worth a tuning either.
        instance.terminate().map_err(|error| PlantError::Rejected {
            origin: config.origin.clone(),
            path: plant.path().to_path_buf(),
            message: messages::rule(&error),
        })?;
        Ok(loop_)
    }

    /// Plant outputs → controller inputs, controller torques → plant inputs.
    fn exchange(&self, c: &mut Instance, p: &mut Instance) -> Result<(), RunError> {
        let mut state = [0.0; 5];
        p.get_real(&self.plant.outputs, &mut state)?;
        c.set_real(&self.state_vrs, &state)?;
        let mut torques = [0.0; 2];
        c.get_real(&self.torque_vrs, &mut torques)?;
        p.set_real(&self.plant.inputs, &torques)?;
        Ok(())
    }

    /// One run sampled at every communication point (the controller's outputs after each
    /// exchange, the first at t = 0), then the metrics: `simulate --plant`.
    pub fn run_series(&self, gains: &Vector) -> Result<(Vec<Sample>, Metrics), RunError> {
        let mut samples = Vec::new();
        let metrics = self.run_observed(gains, |c, t| {
            samples.push(self.controller.read_sample(c, t)?);
            Ok(())
        })?;
        Ok((samples, metrics))
    }

    /// The closed loop to the stop time; `observe` sees the controller after every exchange.
    fn run_observed(
        &self,
        gains: &Vector,
        mut observe: impl FnMut(&mut Instance, f64) -> Result<(), RunError>,
    ) -> Result<Metrics, RunError> {
        messages::clear();
        let stop = self.experiment.stop_time;
        let mut c = self.controller.enter(&self.experiment, gains, None)?;
        let mut p = self.plant.start(&self.plant_settings, stop)?;
        // The controller's settling bands come from the initial state: set before it leaves
        // initialisation.
        let mut state = [0.0; 5];
        p.get_real(&self.plant.outputs, &mut state)?;
        c.set_real(&self.state_vrs, &state)?;
        c.exit_initialization_mode()?;
        let mut dt = [0.0];
        c.get_real(&[self.controller.outputs.step_size], &mut dt)?;
        self.exchange(&mut c, &mut p)?;
        observe(&mut c, 0.0)?;
        for (t, next) in communication_grid(stop, dt[0]) {
            c.do_step(t, next - t)?;
            p.do_step(t, next - t)?;
            self.exchange(&mut c, &mut p)?;
            observe(&mut c, next)?;
        }
        let metrics = self.controller.read_metrics(&mut c)?;
        c.terminate()?;
        p.terminate()?;
        Ok(metrics)
    }
}

impl ClosedLoop for CoSimulation<'_> {
    fn experiment(&self) -> &Experiment {
        &self.experiment
    }

    /// The experiment has no sampled plants ([`CoSimulation::new`] refuses `--robust`), so
    /// `plant` is always `None`.
    fn run_on(&self, gains: &Vector, plant: Option<&Plant>) -> Result<Metrics, RunError> {
        if plant.is_some() {
            return Err(RunError::Call {
                call: "a co-simulated run on a sampled plant".to_owned(),
                status: "not supported".to_owned(),
                messages: Vec::new(),
            });
        }
        self.run_observed(gains, |_, _| Ok(()))
    }
}

/// The controller FMU next to the monolithic one: `WmrController.fmu` in the same folder.
pub fn controller_next_to(monolithic: &Path) -> PathBuf {
    monolithic.with_file_name(CONTROLLER_FILE)
}

/// The controller FMU's file name, as `cargo xtask bundle` writes it.
pub const CONTROLLER_FILE: &str = "WmrController.fmu";
