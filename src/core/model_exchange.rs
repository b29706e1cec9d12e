//! Model Exchange's own functions over the instance core (FMI 2.0 §3.2, FMI 3.0 §3.2): the
//! importer integrates the continuous states (the variables the declarations give a
//! derivative of: the robot's x, y, theta, v, w) and the FMU evaluates their rates. There are
//! no event indicators; WmrTracking's controller is sampled at time events (one every
//! `step_size`), WmrPlant has none.
#![forbid(unsafe_code)]

use super::instance::Instance;
use super::state_machine::MachineState;
use super::status::{error, FmiResult};
use super::Interface;
use crate::model::simulation::diverged_quantity;
use crate::variables::{derivatives, row, Value, Var};

/// What fmi2NewDiscreteStates (`fmi2EventInfo`) and fmi3UpdateDiscreteStates report.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EventInfo {
    /// Another event iteration is needed (never: no discrete states).
    pub discrete_states_need_update: bool,
    /// The simulation cannot continue (the state diverged).
    pub terminate: bool,
    /// The nominals of the states changed (never: they are constant).
    pub nominals_changed: bool,
    /// The event changed the states' values (never).
    pub values_changed: bool,
    /// The next time event, if any (none).
    pub next_event_time: Option<f64>,
}

/// Whether an instance of `interface` can be in `state` (a serialised state carries no
/// interface; its machine state must fit the instance that restores it).
pub fn state_of_interface(state: MachineState, interface: Interface) -> bool {
    match state {
        MachineState::EventMode | MachineState::ContinuousTimeMode => {
            interface == Interface::ModelExchange
        }
        MachineState::StepComplete | MachineState::StepFailed => {
            interface == Interface::CoSimulation
        }
        _ => true,
    }
}

impl Instance {
    /// The continuous states, in the order of their derivatives in the declarations.
    fn states(&self) -> impl Iterator<Item = Var> {
        derivatives(self.fmu()).map(|(_, state)| state)
    }

    /// The number of continuous states (fmi3GetNumberOfContinuousStates).
    pub fn number_of_continuous_states(&self) -> usize {
        self.states().count()
    }

    /// Refuses an array that does not hold one value per continuous state.
    fn one_per_state(&self, given: usize, argument: &str) -> FmiResult {
        let names: Vec<&str> = self.states().map(|var| row(var).name).collect();
        if given == names.len() {
            return Ok(());
        }
        error(format!(
            "{argument} = {given}, but {} has {} continuous states ({})",
            self.fmu().model_identifier(),
            names.len(),
            names.join(", ")
        ))
    }

    /// fmi2EnterEventMode, fmi3EnterEventMode.
    pub fn enter_event_mode(&mut self) -> FmiResult {
        self.model.machine = MachineState::EventMode;
        Ok(())
    }

    /// fmi2NewDiscreteStates, fmi3UpdateDiscreteStates: the samples due now (WmrTracking's
    /// controller; WmrPlant has none), and the next one's time. The continuous states never
    /// change at an event, and one update always settles it.
    pub fn new_discrete_states(&mut self) -> FmiResult<EventInfo> {
        let time = self.model.communication_time;
        let next_event_time = match self.simulation()?.event(time) {
            Ok(next) => next,
            Err(divergence) => {
                self.model.terminated = true;
                self.log(
                    crate::core::status::Status::Ok,
                    "logEvents",
                    &format!("{divergence}; terminateSimulation"),
                );
                None
            }
        };
        Ok(EventInfo {
            discrete_states_need_update: false,
            terminate: self.terminated(),
            nominals_changed: false,
            values_changed: false,
            next_event_time: next_event_time.filter(|_| !self.terminated()),
        })
    }

    /// fmi2EnterContinuousTimeMode, fmi3EnterContinuousTimeMode.
    pub fn enter_continuous_time_mode(&mut self) -> FmiResult {
        self.model.machine = MachineState::ContinuousTimeMode;
        Ok(())
    }

    /// fmi2CompletedIntegratorStep: `(enterEventMode, terminateSimulation)`; a state beyond
    /// the divergence bound asks the importer to stop.
    pub fn completed_integrator_step(&mut self) -> FmiResult<(bool, bool)> {
        let time = self.model.communication_time;
        let (state, _) = self.continuous()?;
        if let Some((quantity, value)) = diverged_quantity(state.quantities()) {
            self.model.terminated = true;
            self.log(
                crate::core::status::Status::Ok,
                "logEvents",
                &format!(
                    "{quantity} = {value} at t = {time} is beyond the divergence bound: \
                     terminateSimulation"
                ),
            );
        }
        Ok((false, self.terminated()))
    }

    /// fmi2SetTime, fmi3SetTime.
    pub fn set_time(&mut self, time: f64) -> FmiResult {
        if !time.is_finite() {
            return error(format!("time = {time} must be finite"));
        }
        self.model.communication_time = time;
        self.model.last_successful_time = time;
        Ok(())
    }

    /// The run's continuous state and its rates.
    fn continuous(
        &mut self,
    ) -> FmiResult<(
        &mut crate::model::plant::RobotState,
        crate::model::plant::RobotState,
    )> {
        let fmu = self.fmu();
        match self.simulation()?.continuous() {
            Some(continuous) => Ok(continuous),
            None => error(format!(
                "{} has no continuous states",
                fmu.model_identifier()
            )),
        }
    }

    /// fmi2SetContinuousStates: all checked (count, finite) before any is stored.
    pub fn set_continuous_states(&mut self, values: &[f64]) -> FmiResult {
        self.one_per_state(values.len(), "nx")?;
        let states: Vec<Var> = self.states().collect();
        if let Some((var, value)) = states.iter().zip(values).find(|(_, x)| !x.is_finite()) {
            return error(format!(
                "the continuous state {} = {value} is not finite",
                row(*var).name
            ));
        }
        let (state, _) = self.continuous()?;
        for (var, value) in states.iter().zip(values) {
            let slot = crate::core::access::state_slot(state, *var);
            let stored = slot.is_some_and(|slot| slot.set(Value::Real(*value)));
            debug_assert!(
                stored,
                "every continuous state has a place in the robot's state"
            );
        }
        Ok(())
    }

    /// fmi2GetContinuousStates.
    pub fn get_continuous_states(&mut self, values: &mut [f64]) -> FmiResult {
        self.one_per_state(values.len(), "nx")?;
        let states: Vec<Var> = self.states().collect();
        let (state, _) = self.continuous()?;
        for (var, value) in states.iter().zip(values) {
            *value = real(crate::core::access::state_output(state, *var));
        }
        Ok(())
    }

    /// fmi2GetDerivatives: the rates of the states under the current inputs.
    pub fn get_derivatives(&mut self, values: &mut [f64]) -> FmiResult {
        self.one_per_state(values.len(), "nx")?;
        let rates: Vec<Var> = derivatives(self.fmu()).map(|(v, _)| v.var).collect();
        let (_, rate) = self.continuous()?;
        for (var, value) in rates.iter().zip(values) {
            *value = real(crate::core::access::rate_output(&rate, *var));
        }
        Ok(())
    }

    /// fmi2GetNominalsOfContinuousStates: 1 for each (the states are of order one in SI
    /// units).
    pub fn get_nominals(&mut self, values: &mut [f64]) -> FmiResult {
        self.one_per_state(values.len(), "nx")?;
        values.fill(1.0);
        Ok(())
    }

    /// fmi2GetEventIndicators: there are none, so only an empty array is right.
    pub fn get_event_indicators(&mut self, given: usize) -> FmiResult {
        if given == 0 {
            return Ok(());
        }
        error(format!(
            "ni = {given}, but {} has no event indicators (numberOfEventIndicators = 0)",
            self.fmu().model_identifier()
        ))
    }
}

/// The Real a state or rate place holds.
fn real(value: Option<Value>) -> f64 {
    match value {
        Some(Value::Real(x)) => x,
        _ => unreachable!("a continuous state and its derivative are Reals with a place"),
    }
}
