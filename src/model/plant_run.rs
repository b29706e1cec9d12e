//! The plant on its own (the WmrPlant FMU): torques in, the robot's state out, stepped with
//! the closed loop's [`RobotState::advanced`]. Its outputs depend on the state only (no
//! direct feedthrough).
#![forbid(unsafe_code)]

use serde::{Deserialize, Serialize};

use super::params::{ParamError, Params};
use super::plant::{RobotState, Torques};
use super::simulation::{diverged_quantity, initial_state, last_index, Divergence};
use crate::variables::Fmu;

/// A plant run in progress.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlantRun {
    params: Params,
    start_time: f64,
    index: u64,
    state: RobotState,
    torques: Torques,
    diverged: Option<Divergence>,
}

impl PlantRun {
    /// Validates the plant's parameters; the robot starts at `initial.*`.
    pub fn new(params: Params, start_time: f64, torques: Torques) -> Result<Self, ParamError> {
        params.validate_for(Fmu::Plant)?;
        if !start_time.is_finite() {
            return Err(ParamError::new("startTime", start_time, "must be finite"));
        }
        Ok(Self {
            params,
            start_time,
            index: 0,
            state: initial_state(&params),
            torques,
            diverged: None,
        })
    }

    /// The parameters of this run.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// Time of the current state.
    pub fn time(&self) -> f64 {
        self.start_time + self.index as f64 * self.params.step_size
    }

    /// The robot's state now.
    pub fn state(&self) -> &RobotState {
        &self.state
    }

    /// The robot's state, writable: Model Exchange sets it (fmi2SetContinuousStates).
    pub fn state_mut(&mut self) -> &mut RobotState {
        &mut self.state
    }

    /// The rates of the state under the applied torques (Model Exchange's derivatives).
    pub fn rate(&self) -> RobotState {
        self.state.rate(&self.params.robot, self.torques)
    }

    /// Why the run stopped, if it diverged.
    pub fn divergence(&self) -> Option<&Divergence> {
        self.diverged.as_ref()
    }

    /// The torques applied from now on.
    pub fn set_torques(&mut self, torques: Torques) {
        self.torques = torques;
    }

    /// One Euler step; on divergence the state is kept and every later call fails the same.
    pub fn step(&mut self) -> Result<(), Divergence> {
        if let Some(divergence) = &self.diverged {
            return Err(divergence.clone());
        }
        let next = self
            .state
            .advanced(&self.params.robot, self.torques, self.params.step_size);
        if let Some((quantity, value)) = diverged_quantity(next.quantities()) {
            let divergence = Divergence {
                time: self.time(),
                quantity: quantity.to_owned(),
                value,
            };
            self.diverged = Some(divergence.clone());
            return Err(divergence);
        }
        self.state = next;
        self.index += 1;
        Ok(())
    }

    /// Steps while the next sample lies at or before `target`.
    pub fn advance_to(&mut self, target: f64) -> Result<(), Divergence> {
        let last = last_index(self.start_time, self.params.step_size, target);
        while (self.index as f64) < last {
            self.step()?;
        }
        Ok(())
    }
}
