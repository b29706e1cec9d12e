//! WmrTracking for Model Exchange: the robot is a continuous state the importer integrates;
//! the controller, with its reference generator and metrics, is the closed loop's
//! ([`Simulation`]), sampled at `step_size`: at each sample (a time event) it measures the
//! robot as the importer left it, and its torques hold until the next one. Under an explicit
//! Euler step of `step_size` between the samples this is the closed loop's run exactly.
#![forbid(unsafe_code)]

use serde::{Deserialize, Serialize};

use super::plant::RobotState;
use super::simulation::{Divergence, Simulation};

/// A sampled closed loop with a continuous robot.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SampledTracking {
    closed_loop: Simulation,
    robot: RobotState,
}

impl SampledTracking {
    /// From the closed loop at its first sample; the robot starts where it does.
    pub fn new(closed_loop: Simulation) -> Self {
        let robot = closed_loop.sample().state();
        Self { closed_loop, robot }
    }

    /// The sampled closed loop: its last sample and metrics.
    pub fn closed_loop(&self) -> &Simulation {
        &self.closed_loop
    }

    /// The sampled closed loop, writable (its reference inputs).
    pub fn closed_loop_mut(&mut self) -> &mut Simulation {
        &mut self.closed_loop
    }

    /// The robot's continuous state now.
    pub fn robot(&self) -> &RobotState {
        &self.robot
    }

    /// The robot's continuous state, writable (the importer's states).
    pub fn robot_mut(&mut self) -> &mut RobotState {
        &mut self.robot
    }

    /// The robot's rates under the torques of the last sample.
    pub fn rate(&self) -> RobotState {
        self.closed_loop.rate_at(&self.robot)
    }

    /// The next sample's time: the next time event.
    pub fn next_event_time(&self) -> f64 {
        self.closed_loop.next_sample_time()
    }

    /// Takes every sample due at `time` (the next one, where the importer stopped at its
    /// event, within a billionth of a step), each measuring the robot as it is now; whether
    /// one was taken.
    pub fn sample_until(&mut self, time: f64) -> Result<bool, Divergence> {
        let tolerance = 1e-9 * self.closed_loop.params().step_size;
        let mut sampled = false;
        while self.next_event_time() - time <= tolerance {
            self.closed_loop.sample_measuring(self.robot)?;
            sampled = true;
        }
        Ok(sampled)
    }
}
