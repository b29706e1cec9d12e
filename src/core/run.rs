//! The run behind an instance, one kind per FMU the library serves: the closed loop
//! (WmrTracking), the controller alone (WmrController) or the plant alone (WmrPlant).
#![forbid(unsafe_code)]

use serde::{Deserialize, Serialize};

use super::access::{self, Inputs, Texts};
use crate::model::metrics::Summary;
use crate::model::params::{Params, ReferenceSource};
use crate::model::plant::RobotState;
use crate::model::sampled_tracking::SampledTracking;
use crate::model::simulation::Sample;
use crate::model::table::{ReferenceTable, TableRun};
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
    /// WmrTracking for Model Exchange: the robot continuous, the controller sampled. (New
    /// variants go at the end: the serialised-state format stores the variant's position.)
    SampledTracking(SampledTracking),
}

impl Run {
    /// Builds the run of `fmu` from the parameters (numbers and `texts`) and inputs over
    /// `[start_time, stop_time]`; a message on failure.
    pub fn new(
        fmu: Fmu,
        params: Params,
        texts: &Texts,
        (start_time, stop_time): (f64, Option<f64>),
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
        // The numbers first: a table is only parsed for a run they allow.
        if let Some(first) = params.violations_for(fmu).into_iter().next() {
            return Err(invalid(first));
        }
        let table = reference_table(fmu, &params, texts, start_time, stop_time)?;
        match fmu {
            Fmu::Tracking => {
                let run =
                    Simulation::with_table(params, table, start_time, inputs.reference, capacity)
                        .map_err(invalid)?;
                match unusable(run.sample()) {
                    Some(what) => Err(format!(
                        "the first sample (t = {start_time}) {what}: these parameters give no \
                         usable command"
                    )),
                    None => Ok(Run::Tracking(run)),
                }
            }
            Fmu::Controller => {
                let mut run = ControllerRun::with_table(
                    params,
                    table,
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

    /// The run for Model Exchange: WmrTracking's closed loop becomes a sampled one (the
    /// other runs serve both interfaces as they are).
    pub fn for_model_exchange(self) -> Self {
        match self {
            Run::Tracking(run) => Run::SampledTracking(SampledTracking::new(run)),
            other => other,
        }
    }

    /// The interface the run serves only, if it serves one only.
    pub fn interface(&self) -> Option<crate::core::Interface> {
        match self {
            Run::Tracking(_) => Some(crate::core::Interface::CoSimulation),
            Run::SampledTracking(_) => Some(crate::core::Interface::ModelExchange),
            _ => None,
        }
    }

    /// Model Exchange's event at `time`: the samples due then; the next time event, if the
    /// run has them.
    pub fn event(&mut self, time: f64) -> Result<Option<f64>, Divergence> {
        match self {
            Run::SampledTracking(run) => {
                run.sample_until(time)?;
                Ok(Some(run.next_event_time()))
            }
            _ => Ok(None),
        }
    }

    /// The parameters of the run.
    pub fn params(&self) -> &Params {
        match self {
            Run::SampledTracking(run) => run.closed_loop().params(),
            Run::Tracking(run) => run.params(),
            Run::Controller(run) => run.params(),
            Run::Plant(run) => run.params(),
        }
    }

    /// The reference table with its cursor, when the run follows one.
    pub fn table(&self) -> Option<&TableRun> {
        match self {
            Run::Tracking(run) => run.table(),
            Run::SampledTracking(run) => run.closed_loop().table(),
            Run::Controller(run) => run.table(),
            Run::Plant(_) => None,
        }
    }

    /// Time of the current sample.
    pub fn time(&self) -> f64 {
        match self {
            Run::Tracking(run) => run.time(),
            Run::SampledTracking(run) => run.closed_loop().time(),
            Run::Controller(run) => run.time(),
            Run::Plant(run) => run.time(),
        }
    }

    /// Steps while the next sample lies at or before `target`.
    pub fn advance_to(&mut self, target: f64) -> Result<(), Divergence> {
        match self {
            Run::Tracking(run) => run.advance_to(target),
            // Never reached: a Model Exchange instance refuses fmi2DoStep.
            Run::SampledTracking(run) => run.sample_until(target).map(|_| ()),
            Run::Controller(run) => run.advance_to(target),
            Run::Plant(run) => run.advance_to(target),
        }
    }

    /// The inputs changed after initialisation: the current sample follows them, or, if the
    /// run cannot act on them, nothing changes and the reason comes back.
    pub fn inputs_changed(&mut self, inputs: &Inputs) -> Result<(), String> {
        if let Some(reason) = self.refuses(inputs) {
            return Err(reason);
        }
        match self {
            Run::Tracking(run) => {
                run.set_reference_inputs(inputs.reference);
                Ok(())
            }
            Run::SampledTracking(run) => {
                run.closed_loop_mut().set_reference_inputs(inputs.reference);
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
    /// value is stored, so a refused fmi2SetReal changes nothing. (The controller's
    /// [`ControllerRun::measure`] checks for itself, computing its law once.)
    fn refuses(&self, inputs: &Inputs) -> Option<String> {
        match self {
            // The sample `set_reference_inputs` would make, computed without a clone.
            Run::Tracking(run) if run.params().reference.source == ReferenceSource::Inputs => {
                let (s, r) = (run.sample(), inputs.reference);
                let next = Sample::measured(run.params(), s.state(), s.reference_pose, r);
                unusable(&next).map(|what| {
                    format!(
                        "the reference inputs (input.vd = {}, input.wd = {}, input.vd_dot = {}, \
                         input.wd_dot = {}) make a sample that {what}",
                        r.vd, r.wd, r.vd_dot, r.wd_dot
                    )
                })
            }
            _ => None,
        }
    }

    /// The output or local `var` now (a derivative is the rate of the robot's state). The
    /// metrics' summary is computed only for a figure of it: a host reads the torques at
    /// every step.
    pub fn output(&self, var: Var) -> Option<Value> {
        match self {
            Run::Tracking(run) => access::sample_output(run.sample(), var)
                .or_else(|| access::rate_output(&run.rate(), var))
                .or_else(|| summary_output(var, || run.summary())),
            // The robot's outputs are the continuous state, the rest the last sample's.
            Run::SampledTracking(run) => access::state_output(run.robot(), var)
                .or_else(|| access::rate_output(&run.rate(), var))
                .or_else(|| {
                    let closed_loop = run.closed_loop();
                    access::sample_output(closed_loop.sample(), var)
                        .or_else(|| summary_output(var, || closed_loop.summary()))
                }),
            Run::Controller(run) => access::sample_output(run.sample(), var)
                .or_else(|| summary_output(var, || run.summary())),
            Run::Plant(run) => access::state_output(run.state(), var)
                .or_else(|| access::rate_output(&run.rate(), var)),
        }
    }

    /// The Jacobian of the rates of the continuous states with respect to the states and
    /// the inputs ([`RobotState::rate_jacobian`]), of a run that has continuous states.
    pub fn jacobian(&self) -> Option<[[f64; 7]; 5]> {
        match self {
            Run::Plant(run) => Some(run.state().rate_jacobian(&run.params().robot)),
            _ => None,
        }
    }

    /// The robot's state and its rates, of a run whose FMU has Model Exchange's continuous
    /// states (WmrPlant), writable.
    pub fn continuous(&mut self) -> Option<(&mut RobotState, RobotState)> {
        match self {
            Run::Plant(run) => {
                let rate = run.rate();
                Some((run.state_mut(), rate))
            }
            Run::SampledTracking(run) => {
                let rate = run.rate();
                Some((run.robot_mut(), rate))
            }
            _ => None,
        }
    }

    /// The state quantities a saved state must hold finite (the sample's pose, speeds and
    /// torques, and the time).
    pub fn quantities(&self) -> Vec<f64> {
        let sample = |s: &Sample| {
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
            Run::SampledTracking(run) => {
                let mut values = sample(run.closed_loop().sample());
                values.extend(run.robot().quantities().iter().map(|q| q.1));
                values
            }
            Run::Controller(run) => sample(run.sample()),
            Run::Plant(run) => run.state().quantities().iter().map(|q| q.1).collect(),
        };
        values.push(self.time());
        values
    }
}

/// The summary's figure `var`, the summary computed only if `var` is one.
fn summary_output(var: Var, summary: impl FnOnce() -> Summary) -> Option<Value> {
    access::is_summary(var)
        .then(summary)
        .and_then(|summary| access::summary_output(&summary, var))
}

/// The reference table a run of `fmu` with these parameters follows, parsed from `texts`
/// and checked to cover `[start_time, stop_time]`; None unless the source is the table.
pub fn reference_table(
    fmu: Fmu,
    params: &Params,
    texts: &Texts,
    start_time: f64,
    stop_time: Option<f64>,
) -> Result<Option<ReferenceTable>, String> {
    let Some(table) = parsed_table(fmu, params, texts)? else {
        return Ok(None);
    };
    let mut gaps = Vec::new();
    if table.start() > start_time {
        gaps.push(format!(
            "starts at t = {}, after startTime = {start_time}",
            table.start()
        ));
    }
    if let Some(stop) = stop_time.filter(|stop| table.end() < *stop) {
        gaps.push(format!(
            "ends at t = {}, before stopTime = {stop}",
            table.end()
        ));
    }
    if gaps.is_empty() {
        Ok(Some(table))
    } else {
        Err(format!(
            "reference.table {}: the table must cover the whole run",
            gaps.join(" and ")
        ))
    }
}

/// The reference table of a run of `fmu` with these parameters, parsed from `texts`;
/// None unless the source is the table.
pub fn parsed_table(
    fmu: Fmu,
    params: &Params,
    texts: &Texts,
) -> Result<Option<ReferenceTable>, String> {
    if fmu == Fmu::Plant || params.reference.source != ReferenceSource::Table {
        return Ok(None);
    }
    let text = &texts.reference_table;
    if text.is_empty() {
        return Err(format!(
            "reference.source = {} (table) needs reference.table, which is empty",
            ReferenceSource::Table as i32
        ));
    }
    ReferenceTable::parse(text)
        .map(Some)
        .map_err(|e| e.to_string())
}

/// Why `sample` cannot be WmrTracking's current one, if it cannot: a quantity that is not
/// finite, which would reach the outputs and which no saved state may hold. (A finite one
/// beyond the divergence bound is a Discard at the next step, as for any run.)
fn unusable(sample: &Sample) -> Option<String> {
    let s = sample;
    [
        ("x", s.pose.x),
        ("y", s.pose.y),
        ("theta", s.pose.theta),
        ("v", s.v),
        ("w", s.w),
        ("tau1", s.torques.tau1),
        ("tau2", s.torques.tau2),
    ]
    .into_iter()
    .find(|(_, value)| !value.is_finite())
    .map(|(name, value)| format!("gives {name} = {value}, which is not finite"))
}
