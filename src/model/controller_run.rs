//! The controller on its own (the WmrController FMU): the measured robot state comes in, the
//! torques, errors, reference and metrics go out. It computes with the closed loop's
//! functions ([`Sample::measured`], [`advance_reference`]), so wired to the plant at
//! `step_size` it reproduces [`super::Simulation`] bit for bit.
#![forbid(unsafe_code)]

use serde::{Deserialize, Serialize};

use super::metrics::{Metrics, Summary};
use super::params::{ControllerKind, ParamError, Params, ReferenceSource};
use super::plant::Pose;
use super::plant::RobotState;
use super::reference::ReferenceVelocity;
use super::simulation::{
    advance_reference, diverged_quantity, initial_reference_pose, last_index, reference_at,
    table_missing, Constants, Divergence, Sample,
};
use super::table::{ReferenceTable, TableRun};
use crate::variables::Fmu;

/// A controller run in progress.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ControllerRun {
    params: Params,
    /// The reference table, when the source is one.
    table: Option<TableRun>,
    start_time: f64,
    index: u64,
    capacity: usize,
    sample: Sample,
    /// The samples before the current one.
    committed: Metrics,
    /// `committed` and the current sample: the measurement may still change until the step.
    metrics: Metrics,
    diverged: Option<Divergence>,
    /// The law's constants, made from `params` at first use (twice a step otherwise).
    #[serde(skip)]
    constants: Derived,
}

/// [`Constants`] of a run's parameters, made at first use. Not part of the run's state: not
/// saved (a restored run makes them again) and not compared.
#[derive(Clone, Debug, Default)]
struct Derived(std::cell::OnceCell<Constants>);

impl PartialEq for Derived {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// A measurement the controller cannot act on.
#[derive(Clone, Debug, PartialEq)]
pub struct Unusable(pub String);

impl ControllerRun {
    /// Validates the controller's parameters and computes the first sample at `start_time`
    /// from the measured `state`.
    pub fn new(
        params: Params,
        start_time: f64,
        inputs: ReferenceVelocity,
        state: RobotState,
        capacity: usize,
    ) -> Result<Self, ParamError> {
        Self::with_table(params, None, start_time, inputs, state, capacity)
    }

    /// [`ControllerRun::new`] with the reference `table`, which the table source needs (and
    /// the others ignore).
    pub fn with_table(
        params: Params,
        table: Option<ReferenceTable>,
        start_time: f64,
        inputs: ReferenceVelocity,
        state: RobotState,
        capacity: usize,
    ) -> Result<Self, ParamError> {
        params.validate_for(Fmu::Controller)?;
        if let Some(error) = table_missing(&params, table.as_ref()) {
            return Err(error);
        }
        if !start_time.is_finite() {
            return Err(ParamError::new("startTime", start_time, "must be finite"));
        }
        let mut table = table
            .filter(|_| params.reference.source == ReferenceSource::Table)
            .map(TableRun::new);
        let reference = reference_at(&params, start_time, inputs, table.as_mut());
        let sample = Sample::measured(&params, state, initial_reference_pose(&params), reference);
        let committed = Metrics::new(params.settling_band, &sample.error, capacity);
        let mut run = Self {
            params,
            table,
            start_time,
            index: 0,
            capacity,
            sample,
            metrics: committed.clone(),
            committed,
            diverged: None,
            constants: Derived::default(),
        };
        run.preview();
        Ok(run)
    }

    /// The parameters of this run.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The reference table with its cursor, when the source is one.
    pub fn table(&self) -> Option<&TableRun> {
        self.table.as_ref()
    }

    /// Time of the current sample.
    pub fn time(&self) -> f64 {
        self.start_time + self.index as f64 * self.params.step_size
    }

    /// The current sample.
    pub fn sample(&self) -> &Sample {
        &self.sample
    }

    /// The figures of merit over every sample so far, the current one included.
    pub fn summary(&self) -> Summary {
        let s = &self.sample;
        let limits = &self.params.limits;
        self.metrics.summary(
            self.time(),
            &s.error,
            &s.torques,
            s.guarded,
            [limits.tau1_max, limits.tau2_max],
        )
    }

    /// Why the run stopped, if it diverged.
    pub fn divergence(&self) -> Option<&Divergence> {
        self.diverged.as_ref()
    }

    /// The sample a measured `state` and reference `inputs` would give, or why the
    /// controller cannot act on them (a torque not finite or beyond 1e12, e.g. a speed at the
    /// model-based controller's limit).
    pub fn check(&self, state: RobotState, inputs: ReferenceVelocity) -> Result<Sample, Unusable> {
        // A table's velocities at this time are the current sample's already.
        let reference = match self.params.reference.source {
            ReferenceSource::Table => self.sample.reference,
            _ => reference_at(&self.params, self.time(), inputs, None),
        };
        let sample = self.measured(state, self.sample.reference_pose, reference);
        let torques = [("tau1", sample.torques.tau1), ("tau2", sample.torques.tau2)];
        match diverged_quantity(torques) {
            None => Ok(sample),
            Some((name, value)) => {
                let l = &self.params.limits;
                let limits = match self.params.controller {
                    ControllerKind::ModelBased => format!(
                        " (the model-based controller needs |v| < limits.v_cm1 = {} and \
                         |w| < limits.w_cm1 = {})",
                        l.v_cm1, l.w_cm1
                    ),
                    _ => String::new(),
                };
                Err(Unusable(format!(
                    "the measured state (x = {}, y = {}, theta = {}, v = {}, w = {}) gives \
                     {name} = {value:e}, which is not finite or exceeds 1e12{limits}",
                    state.pose.x, state.pose.y, state.pose.theta, state.v, state.w
                )))
            }
        }
    }

    /// [`Sample::measured`] with the run's constants.
    fn measured(
        &self,
        state: RobotState,
        reference_pose: Pose,
        reference: ReferenceVelocity,
    ) -> Sample {
        let constants = self
            .constants
            .0
            .get_or_init(|| Constants::new(&self.params));
        Sample::measured_with(
            constants,
            state,
            state.pose.heading(),
            reference_pose,
            reference,
        )
    }

    /// A new measurement (and reference inputs) of the current sample: its errors, torques
    /// and metrics follow.
    pub fn measure(
        &mut self,
        state: RobotState,
        inputs: ReferenceVelocity,
    ) -> Result<(), Unusable> {
        self.sample = self.check(state, inputs)?;
        if self.index == 0 {
            // The bands are fractions of the initial error, which this measurement fixes.
            self.committed =
                Metrics::new(self.params.settling_band, &self.sample.error, self.capacity);
        }
        self.preview();
        Ok(())
    }

    fn preview(&mut self) {
        self.metrics.clone_from(&self.committed);
        let s = self.sample;
        self.metrics.record_state(self.time(), &s.error, s.v, s.w);
    }

    /// Applies the current torques for one step: the reference moves on, and the sample
    /// holds the last measurement until the next one arrives.
    pub fn step(&mut self) -> Result<(), Divergence> {
        if let Some(divergence) = &self.diverged {
            return Err(divergence.clone());
        }
        let s = self.sample;
        let t_next = self.start_time + (self.index + 1) as f64 * self.params.step_size;
        let (reference_pose, reference) = advance_reference(
            &self.params,
            s.reference_pose,
            s.reference,
            t_next,
            self.table.as_mut(),
        );
        let next = self.measured(s.state(), reference_pose, reference);
        let quantities = [
            ("xd", next.reference_pose.x),
            ("yd", next.reference_pose.y),
            ("thetad", next.reference_pose.theta),
            ("tau1", next.torques.tau1),
            ("tau2", next.torques.tau2),
        ];
        if let Some((quantity, value)) = diverged_quantity(quantities) {
            let divergence = Divergence {
                time: self.time(),
                quantity: quantity.to_owned(),
                value,
            };
            self.diverged = Some(divergence.clone());
            return Err(divergence);
        }
        std::mem::swap(&mut self.committed, &mut self.metrics);
        self.committed.commit_control(&s.torques, s.guarded);
        self.index += 1;
        self.sample = next;
        self.preview();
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
