//! The controller FMU (`WmrController.fmu`) co-simulated with any FMI 2.0 Co-Simulation plant
//! FMU, as a [`ClosedLoop`] the optimiser tunes like the monolithic FMU.
//!
//! The plant is checked against the config's `[plant_fmu]` mapping when it is loaded, before
//! any run: FMI 2.0 with a Co-Simulation interface, each input (`tau1`, `tau2`) a Real with
//! causality input, each output (`x`, `y`, `theta`, `v`, `w`) a Real with causality output,
//! each mapped parameter a settable parameter. A config parameter goes to the controller if
//! it has it (`robot.*`, its model of the robot, stays there), else to the plant under its
//! mapped name (`initial.*`, the plant's own); one mapped explicitly goes to the plant too.
//! Our WmrPlant gets [`WMR_PLANT_PARAMETERS`] built in, so the monolithic FMU's `plant.*` and
//! `step_size` reach it.
//!
//! The master, at communication step = the controller's `step_size` (Gauss–Seidel, the
//! controller's direct feedthrough respected, no delay): plant initialised → its outputs to
//! the controller's inputs → controller initialised (its settling bands come from that initial
//! state); then at every step, plant outputs → controller inputs, controller torques → plant
//! inputs, both step. With our WmrPlant this reproduces WmrTracking bit for bit, so the tuning
//! is the monolithic one.

use std::path::{Path, PathBuf};

use fmi::fmi2::instance::{Common, InstanceCS};
use fmi::fmi2::schema::{Causality, ScalarVariable, ScalarVariableElement, Variability};
use fmi::fmi2::{binding::Fmi2Binding, import::Fmi2Import};
use fmi::traits::FmiImport;
use thiserror::Error;

use super::values::Values;
use super::{
    call, communication_grid, messages, step, Base, Controller, Experiment, Fmu, FmuError, Plant,
    RunError,
};
use crate::closed_loop::ClosedLoop;
use crate::config::{Config, Setting};
use crate::metrics::Metrics;
use crate::optimizer::Vector;
use crate::plant_map::{PlantMap, PLANT_INPUTS, PLANT_OUTPUTS};

/// The plant FMU does not fit, or the config does not fit the pair of FMUs.
#[derive(Debug, Error)]
pub enum PlantError {
    #[error("cannot import plant FMU {path}: {source}")]
    Import { path: PathBuf, source: fmi::Error },
    #[error("plant FMU {path} is FMI {version}, must be FMI 2.0")]
    Version { path: PathBuf, version: String },
    #[error(
        "plant FMU {path} has no Co-Simulation interface{}: the tuner co-simulates it, so it \
         must be FMI 2.0 Co-Simulation",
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
    #[error("the controller FMU: {0}")]
    Controller(#[from] FmuError),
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
    import: Fmi2Import,
    /// Keeps the library mapped between instances (as [`Fmu`] does).
    _library: Fmi2Binding,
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
        messages::install();
        let import_error = |source| PlantError::Import {
            path: path.to_path_buf(),
            source,
        };
        let peek = fmi::import::peek_descr_path(path).map_err(import_error)?;
        if peek.fmi_version.trim() != "2.0" {
            return Err(PlantError::Version {
                path: path.to_path_buf(),
                version: peek.fmi_version.clone(),
            });
        }
        let import: Fmi2Import = fmi::import::from_path(path).map_err(import_error)?;
        let description = import.model_description();
        let Some(cs) = description.co_simulation.as_ref() else {
            return Err(PlantError::NotCoSimulation {
                path: path.to_path_buf(),
                model_exchange: description.model_exchange.is_some(),
            });
        };
        let identifier = cs.model_identifier.clone();
        let single_instance = cs.can_be_instantiated_only_once_per_process == Some(true);
        let mut map = map.clone();
        if description.model_name == WMR_PLANT {
            for (ours, theirs) in WMR_PLANT_PARAMETERS {
                map.or_insert(ours, theirs);
            }
        }
        super::native_binary::prefer_native(&import, &identifier)
            .map_err(|e| import_error(fmi::Error::Io(e)))?;
        let library = import.binding(&identifier).map_err(import_error)?;
        let mut plant = Self {
            path: path.to_path_buf(),
            import,
            _library: library,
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
    fn variable(&self, ours: &str) -> Option<&ScalarVariable> {
        self.import
            .model_description()
            .model_variable_by_name(self.map.plant_name(ours))
            .ok()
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
        if !matches!(variable.elem, ScalarVariableElement::Real(_)) {
            return Err(PlantError::NotReal {
                path: self.path.clone(),
                name,
                ours: ours.to_owned(),
                found: type_name(&variable.elem),
            });
        }
        Ok(variable.value_reference)
    }

    /// A settable parameter of the plant, by our name.
    fn parameter(&self, ours: &str) -> Result<&ScalarVariable, PlantError> {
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
        let variability = variable.variability.unwrap_or_default();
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
            .push(variable.value_reference, &variable.elem, setting)
            .map_err(|expected| PlantError::BadSetting {
                origin: origin.to_owned(),
                name: ours.to_owned(),
                plant_name: self.map.plant_name(ours).to_owned(),
                value: setting.to_string(),
                expected,
            })
    }

    /// Instantiates, sets up and parameterises a plant instance, and initialises it.
    fn start(&self, settings: &PlantSettings, stop: f64) -> Result<InstanceCS, RunError> {
        let mut instance = self
            .import
            .instantiate_cs("wmr-tuner-plant", false, false)
            .map_err(|e| RunError::Call {
                call: "fmi2Instantiate (plant)",
                status: e.to_string(),
                messages: messages::take(),
            })?;
        call(
            "fmi2SetupExperiment (plant)",
            Common::setup_experiment(&mut instance, None, 0.0, Some(stop)),
        )?;
        settings.set_on(
            &mut instance,
            [
                "fmi2SetReal (plant)",
                "fmi2SetInteger (plant)",
                "fmi2SetBoolean (plant)",
            ],
        )?;
        call(
            "fmi2EnterInitializationMode (plant)",
            Common::enter_initialization_mode(&mut instance),
        )?;
        call(
            "fmi2ExitInitializationMode (plant)",
            Common::exit_initialization_mode(&mut instance),
        )?;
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
        call("fmi2Terminate (plant)", Common::terminate(&mut instance)).map_err(|error| {
            PlantError::Rejected {
                origin: config.origin.clone(),
                path: plant.path().to_path_buf(),
                message: messages::rule(&error),
            }
        })?;
        Ok(loop_)
    }

    /// Plant outputs → controller inputs, controller torques → plant inputs.
    fn exchange(&self, c: &mut InstanceCS, p: &mut InstanceCS) -> Result<(), RunError> {
        let mut state = [0.0; 5];
        call(
            "fmi2GetReal (plant)",
            p.get_real(&self.plant.outputs, &mut state),
        )?;
        call("fmi2SetReal", c.set_real(&self.state_vrs, &state))?;
        let mut torques = [0.0; 2];
        call("fmi2GetReal", c.get_real(&self.torque_vrs, &mut torques))?;
        call(
            "fmi2SetReal (plant)",
            p.set_real(&self.plant.inputs, &torques),
        )?;
        Ok(())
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
                call: "a co-simulated run on a sampled plant",
                status: "not supported".to_owned(),
                messages: Vec::new(),
            });
        }
        messages::clear();
        let stop = self.experiment.stop_time;
        let mut c = self.controller.enter(&self.experiment, gains, None)?;
        let mut p = self.plant.start(&self.plant_settings, stop)?;
        // The controller's settling bands come from the initial state: set before it leaves
        // initialisation.
        let mut state = [0.0; 5];
        call(
            "fmi2GetReal (plant)",
            p.get_real(&self.plant.outputs, &mut state),
        )?;
        call("fmi2SetReal", c.set_real(&self.state_vrs, &state))?;
        call(
            "fmi2ExitInitializationMode",
            Common::exit_initialization_mode(&mut c),
        )?;
        let mut dt = [0.0];
        call(
            "fmi2GetReal",
            c.get_real(&[self.controller.outputs.step_size], &mut dt),
        )?;
        self.exchange(&mut c, &mut p)?;
        for (t, next) in communication_grid(stop, dt[0]) {
            step(&mut c, t, next - t)?;
            step(&mut p, t, next - t)?;
            self.exchange(&mut c, &mut p)?;
        }
        let metrics = self.controller.read_metrics(&mut c)?;
        call("fmi2Terminate", Common::terminate(&mut c))?;
        call("fmi2Terminate (plant)", Common::terminate(&mut p))?;
        Ok(metrics)
    }
}

fn type_name(elem: &ScalarVariableElement) -> &'static str {
    match elem {
        ScalarVariableElement::Real(_) => "Real",
        ScalarVariableElement::Integer(_) => "Integer",
        ScalarVariableElement::Boolean(_) => "Boolean",
        ScalarVariableElement::String => "String",
        ScalarVariableElement::Enumeration => "Enumeration",
    }
}

/// The controller FMU next to the monolithic one: `WmrController.fmu` in the same folder.
pub fn controller_next_to(monolithic: &Path) -> PathBuf {
    monolithic.with_file_name(CONTROLLER_FILE)
}

/// The controller FMU's file name, as `cargo xtask bundle` writes it.
pub const CONTROLLER_FILE: &str = "WmrController.fmu";
