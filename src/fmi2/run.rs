//! The run behind an instance, one kind per FMU the library serves: the closed loop
//! (WmrTracking), the controller alone (WmrController) or the plant alone (WmrPlant).
#![forbid(unsafe_code)]

use serde::{Deserialize, Serialize};

use super::access::{self, Inputs};
use crate::model::params::Params;
use crate::model::{ControllerRun, Divergence, PlantRun, Simulation};
use crate::variables::{Fmu, Value, Var};

/// A run in progress.
// One per instance, never in a collection: the plant's small variant wastes nothing that
// boxing the others would save.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Run {
    /// WmrTracking.
    Tracking(Simulation),
    /// WmrController.
    Controller(ControllerRun),
    /// WmrPlant.
    Plant(PlantRun),
}

impl Run {
    /// Builds the run of `fmu` from the parameters and inputs; a message on failure.
    pub fn new(
        fmu: Fmu,
        params: Params,
        start_time: f64,
        inputs: &Inputs,
        capacity: usize,
    ) -> Result<Self, String> {
        let invalid = |first: crate::model::ParamError| {
            // Every broken rule at once, so a host can fix them in one go.
            let all = params.violations_for(fmu);
            if all.len() > 1 {
                let each: Vec<String> = all.iter().map(ToString::to_string).collect();
                format!("invalid parameters: {}", each.join("; "))
            } else {
                format!("invalid parameter: {first}")
            }
        };
        match fmu {
            Fmu::Tracking => Simulation::new(params, start_time, inputs.reference, capacity)
                .map(Run::Tracking)
                .map_err(invalid),
            Fmu::Controller => {
                let mut run = ControllerRun::new(
                    params,
                    start_time,
                    inputs.reference,
                    inputs.measurement,
                    capacity,
                )
                .map_err(invalid)?;
                run.measure(inputs.measurement, inputs.reference)
                    .map_err(|e| e.0)?;
                Ok(Run::Controller(run))
            }
            Fmu::Plant => PlantRun::new(params, start_time, inputs.torques)
                .map(Run::Plant)
                .map_err(invalid),
        }
    }

    /// The parameters of the run.
    pub fn params(&self) -> &Params {
        match self {
            Run::Tracking(run) => run.params(),
            Run::Controller(run) => run.params(),
            Run::Plant(run) => run.params(),
        }
    }

    /// Time of the current sample.
    pub fn time(&self) -> f64 {
        match self {
            Run::Tracking(run) => run.time(),
            Run::Controller(run) => run.time(),
            Run::Plant(run) => run.time(),
        }
    }

    /// Steps while the next sample lies at or before `target`.
    pub fn advance_to(&mut self, target: f64) -> Result<(), Divergence> {
        match self {
            Run::Tracking(run) => run.advance_to(target),
            Run::Controller(run) => run.advance_to(target),
            Run::Plant(run) => run.advance_to(target),
        }
    }

    /// The inputs changed after initialisation: the current sample follows them.
    pub fn inputs_changed(&mut self, inputs: &Inputs) -> Result<(), String> {
        match self {
            Run::Tracking(run) => {
                run.set_reference_inputs(inputs.reference);
                Ok(())
            }
            Run::Controller(run) => run
                .measure(inputs.measurement, inputs.reference)
                .map_err(|e| e.0),
            Run::Plant(run) => {
                run.set_torques(inputs.torques);
                Ok(())
            }
        }
    }

    /// Why [`Run::inputs_changed`] would refuse `inputs`, if it would: checked before any
    /// value is stored, so a refused fmi2SetReal changes nothing.
    pub fn refuses(&self, inputs: &Inputs) -> Option<String> {
        match self {
            Run::Controller(run) => run
                .check(inputs.measurement, inputs.reference)
                .err()
                .map(|e| e.0),
            _ => None,
        }
    }

    /// The output `var` now.
    pub fn output(&self, var: Var) -> Option<Value> {
        match self {
            Run::Tracking(run) => access::output(run.sample(), &run.summary(), var),
            Run::Controller(run) => access::output(run.sample(), &run.summary(), var),
            Run::Plant(run) => access::state_output(run.state(), var),
        }
    }

    /// The state quantities a saved state must hold finite.
    pub fn quantities(&self) -> Vec<f64> {
        let sample = |s: &crate::model::simulation::Sample| {
            vec![
                s.pose.x,
                s.pose.y,
                s.pose.theta,
                s.v,
                s.w,
                s.torques.tau1,
                s.torques.tau2,
            ]
        };
        let mut values = match self {
            Run::Tracking(run) => sample(run.sample()),
            Run::Controller(run) => sample(run.sample()),
            Run::Plant(run) => run.state().quantities().iter().map(|q| q.1).collect(),
        };
        values.push(self.time());
        values
    }
}
