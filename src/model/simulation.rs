//! The fixed-step loop: explicit Euler at `step_size`, the controller evaluated at every
//! sample, metrics updated online. The sample at `t_j` is the state at `t_j` and the torque
//! the controller computes from it, which then acts over `[t_j, t_j+1)` (MODEL.md §6).
//!
//! A step is the plant's step ([`RobotState::advanced`]) then the controller's
//! ([`advance_reference`], [`Sample::measured`]): the split FMUs call the same functions,
//! so a master that wires them at `step_size` reproduces this loop bit for bit.
#![forbid(unsafe_code)]

use serde::{Deserialize, Serialize};
use thiserror::Error;

use super::controller::{ControlInput, Law};
use super::maths;
use super::metrics::{Metrics, Summary};
use super::params::{ParamError, Params, ReferenceSource, Robot, Sensors};
use super::plant::{Pose, RobotState, Torques};
use super::reference::ReferenceVelocity;
use super::table::{ReferenceTable, TableRun};
use super::tracking_error::TrackingError;

/// Magnitude beyond which a state or torque counts as diverged, well before overflow.
pub const DIVERGENCE_BOUND: f64 = 1e12;

/// Why a run stopped.
#[derive(Clone, Debug, PartialEq, Error, Serialize, Deserialize)]
#[error(
    "the run diverged after t = {time}: {quantity} = {value:.6e} is not finite or exceeds 1e12"
)]
pub struct Divergence {
    /// Time of the last good sample.
    pub time: f64,
    /// Which quantity blew up.
    pub quantity: String,
    /// Its value.
    pub value: f64,
}

/// The current sample: everything the outputs show.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    /// Robot pose.
    pub pose: Pose,
    /// Robot speed.
    pub v: f64,
    /// Robot turn rate.
    pub w: f64,
    /// Reference pose.
    pub reference_pose: Pose,
    /// Reference velocities in use.
    pub reference: ReferenceVelocity,
    /// Tracking errors (6).
    pub error: TrackingError,
    /// Commanded torques (32).
    pub torques: Torques,
    /// Whether the velocity guard limited this command.
    pub guarded: bool,
}

impl Sample {
    /// The controller's sample: the errors (6) between the robot's `state` and the
    /// reference, and the torques (32) the controller commands from what its sensors
    /// measure of `state`. The sample shows the true state and errors; only the controller
    /// sees the measurement.
    pub fn measured(
        params: &Params,
        state: RobotState,
        reference_pose: Pose,
        reference: ReferenceVelocity,
    ) -> Sample {
        Self::measured_with(
            &Constants::new(params),
            state,
            state.pose.heading(),
            reference_pose,
            reference,
        )
    }

    /// [`Sample::measured`] with the parameters' [`Constants`] and the robot's
    /// [`Pose::heading`] already at hand (the loop computes the heading once for this
    /// rotation and the next Euler step).
    // Inlined: the loop's step is then one function, like the floor (BENCHMARKS.md).
    #[inline(always)]
    pub fn measured_with(
        constants: &Constants,
        state: RobotState,
        heading: (f64, f64),
        reference_pose: Pose,
        reference: ReferenceVelocity,
    ) -> Sample {
        let c = constants;
        let error = TrackingError::between_at(&state.pose, heading, &reference_pose);
        // Ideal sensors skip the rounding: checked once a run, not per quantity.
        let seen = match &c.sensors {
            None => state,
            Some(sensors) => sensors.measure(&state),
        };
        let seen_error = if c.exact_pose {
            error
        } else {
            TrackingError::between(&seen.pose, &reference_pose)
        };
        let input = ControlInput {
            v: seen.v,
            w: seen.w,
            error: seen_error,
            reference,
        };
        let command = c.law.acceleration(&input);
        Sample {
            pose: state.pose,
            v: state.v,
            w: state.w,
            reference_pose,
            reference,
            error,
            torques: c.robot.torques_for(command.v_dot, command.w_dot),
            guarded: command.guarded,
        }
    }

    /// The robot's state in this sample.
    pub fn state(&self) -> RobotState {
        RobotState {
            pose: self.pose,
            v: self.v,
            w: self.w,
        }
    }
}

/// What a step needs from the parameters, derived once per run of steps (an
/// [`Simulation::advance_to`]) instead of at every step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Constants {
    /// The controller with its per-run constants.
    law: Law,
    /// The sensors, or None when they measure the state itself.
    sensors: Option<Sensors>,
    /// Whether the pose is measured exactly, so the measured errors are the true ones.
    exact_pose: bool,
    /// The controller's model of the robot (inverse dynamics).
    robot: Robot,
    /// The simulated robot.
    plant: Robot,
    /// The torque limits when the actuators saturate.
    saturation: Option<(f64, f64)>,
}

impl Constants {
    /// The constants of `params`.
    pub fn new(params: &Params) -> Self {
        let l = params.limits;
        Self {
            law: Law::new(params),
            sensors: (!params.sensors.ideal()).then_some(params.sensors),
            exact_pose: params.sensors.exact_pose(),
            robot: params.robot,
            plant: params.plant,
            saturation: params
                .actuator_saturation
                .then_some((l.tau1_max, l.tau2_max)),
        }
    }

    /// The torques the actuators apply for the commanded `torques`.
    #[inline(always)]
    fn applied(&self, torques: Torques) -> Torques {
        match self.saturation {
            Some((tau1_max, tau2_max)) => Torques {
                tau1: torques.tau1.clamp(-tau1_max, tau1_max),
                tau2: torques.tau2.clamp(-tau2_max, tau2_max),
            },
            None => torques,
        }
    }
}

/// The sample after `s`, at `t_next`: the plant's step (the simulated robot) under the
/// applied torques, the reference's, then the controller's on the new state. `heading` is
/// `s.pose`'s [`Pose::heading`]; the new pose's comes back with the sample.
/// `velocity_at(t, held)` gives the reference velocities at `t` ([`reference_at`]).
#[inline(always)]
fn next_sample(
    params: &Params,
    constants: &Constants,
    velocity_at: &mut impl FnMut(f64, ReferenceVelocity) -> ReferenceVelocity,
    s: &Sample,
    heading: (f64, f64),
    t_next: f64,
    measured: Option<RobotState>,
) -> (Sample, (f64, f64)) {
    let dt = params.step_size;
    // Model Exchange: the importer integrated the robot to t_next.
    let state = measured.unwrap_or_else(|| {
        s.state()
            .advanced_at(heading, &constants.plant, constants.applied(s.torques), dt)
    });
    let (reference_pose, reference) =
        advance_reference_with(params, s.reference_pose, s.reference, t_next, velocity_at);
    let next_heading = state.pose.heading();
    let next = Sample::measured_with(constants, state, next_heading, reference_pose, reference);
    (next, next_heading)
}

/// Why the candidate sample `s` diverged, if it did; `time` is the last good sample's.
// Inlined: the loop's step stays one function (BENCHMARKS.md), in both of its copies.
#[inline(always)]
fn divergence_of(s: &Sample, time: f64) -> Option<Divergence> {
    let values = [
        s.pose.x,
        s.pose.y,
        s.pose.theta,
        s.v,
        s.w,
        s.reference_pose.x,
        s.reference_pose.y,
        s.reference_pose.theta,
        s.torques.tau1,
        s.torques.tau2,
    ];
    if within_bound(&values) {
        return None;
    }
    let names = [
        "x", "y", "theta", "v", "w", "xd", "yd", "thetad", "tau1", "tau2",
    ];
    diverged_quantity(names.into_iter().zip(values)).map(|(quantity, value)| Divergence {
        time,
        quantity: quantity.to_owned(),
        value,
    })
}

/// The reference's step: its pose integrated over one step with the current velocities,
/// and the velocities at `t_next` (`velocity` held when they come from the inputs).
pub fn advance_reference(
    params: &Params,
    pose: Pose,
    velocity: ReferenceVelocity,
    t_next: f64,
    table: Option<&mut TableRun>,
) -> (Pose, ReferenceVelocity) {
    advance_reference_with(params, pose, velocity, t_next, |t, held| {
        reference_at(params, t, held, table)
    })
}

/// [`advance_reference`] with the velocities at `t_next` from `velocity_at(t_next, velocity)`.
#[inline(always)]
fn advance_reference_with(
    params: &Params,
    pose: Pose,
    velocity: ReferenceVelocity,
    t_next: f64,
    velocity_at: impl FnOnce(f64, ReferenceVelocity) -> ReferenceVelocity,
) -> (Pose, ReferenceVelocity) {
    let next_pose = pose.advanced(velocity.vd, velocity.wd, params.step_size);
    (next_pose, velocity_at(t_next, velocity))
}

/// The reference velocities at `t`: the internal profile, `inputs`, or the table's (a run
/// with the table source always has one: `inputs` stand in only where none is given).
#[inline(always)]
pub fn reference_at(
    params: &Params,
    t: f64,
    inputs: ReferenceVelocity,
    table: Option<&mut TableRun>,
) -> ReferenceVelocity {
    match (params.reference.source, table) {
        (ReferenceSource::Internal, _) => params.reference.velocity_at(t),
        (ReferenceSource::Table, Some(table)) => table.at(t),
        (ReferenceSource::Inputs | ReferenceSource::Table, _) => inputs,
    }
}

/// Why a run with these parameters cannot use `table`, if it cannot: the table source
/// without a table.
pub fn table_missing(params: &Params, table: Option<&ReferenceTable>) -> Option<ParamError> {
    (params.reference.source == ReferenceSource::Table && table.is_none()).then(|| {
        ParamError::new(
            "reference.source",
            f64::from(ReferenceSource::Table as i32),
            "(table) needs reference.table, which is empty",
        )
    })
}

/// Whether every value is finite and within the divergence bound: one test, since a sum of
/// magnitudes within the bound has every term within it, and a NaN or infinity fails it.
/// A false alarm (a sum just over it) only costs the exact [`diverged_quantity`].
pub fn within_bound(values: &[f64]) -> bool {
    values.iter().map(|v| v.abs()).sum::<f64>() <= DIVERGENCE_BOUND
}

/// The first quantity beyond the divergence bound or not finite.
pub fn diverged_quantity(
    quantities: impl IntoIterator<Item = (&'static str, f64)>,
) -> Option<(&'static str, f64)> {
    quantities
        .into_iter()
        .find(|(_, value)| !value.is_finite() || value.abs() > DIVERGENCE_BOUND)
}

/// The index of the last sample at or before `target` (a millionth of a step tolerance),
/// computed once: a loop on `start + (j+1)·dt <= target` would never end where adding dt no
/// longer changes a huge start time.
pub fn last_index(start_time: f64, step_size: f64, target: f64) -> f64 {
    maths::floor((target - start_time) / step_size + 1e-6)
}

/// The initial robot state of the parameters.
pub fn initial_state(params: &Params) -> RobotState {
    let i = params.initial;
    RobotState {
        pose: Pose {
            x: i.x0,
            y: i.y0,
            theta: i.theta0,
        },
        v: i.v0,
        w: i.w0,
    }
}

/// The reference pose at the start.
pub fn initial_reference_pose(params: &Params) -> Pose {
    Pose {
        x: params.reference.xd0,
        y: params.reference.yd0,
        theta: params.reference.thetad0,
    }
}

/// A run in progress.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Simulation {
    params: Params,
    /// The reference table, when the source is one.
    table: Option<TableRun>,
    start_time: f64,
    index: u64,
    sample: Sample,
    metrics: Metrics,
    diverged: Option<Divergence>,
}

impl Simulation {
    /// Validates the parameters and computes the first sample at `start_time`.
    /// `inputs` are the reference velocities used when the source is [`ReferenceSource::Inputs`];
    /// `expected_samples` only sizes the rare relative-band tracker.
    pub fn new(
        params: Params,
        start_time: f64,
        inputs: ReferenceVelocity,
        expected_samples: usize,
    ) -> Result<Self, ParamError> {
        Self::with_table(params, None, start_time, inputs, expected_samples)
    }

    /// [`Simulation::new`] with the reference `table`, which the table source needs (and
    /// the others ignore).
    pub fn with_table(
        params: Params,
        table: Option<ReferenceTable>,
        start_time: f64,
        inputs: ReferenceVelocity,
        expected_samples: usize,
    ) -> Result<Self, ParamError> {
        params.validate()?;
        if let Some(error) = table_missing(&params, table.as_ref()) {
            return Err(error);
        }
        if !start_time.is_finite() {
            return Err(ParamError::new("startTime", start_time, "must be finite"));
        }
        let mut table = table
            .filter(|_| params.reference.source == ReferenceSource::Table)
            .map(TableRun::new);
        let sample = Sample::measured(
            &params,
            initial_state(&params),
            initial_reference_pose(&params),
            reference_at(&params, start_time, inputs, table.as_mut()),
        );
        let mut simulation = Self {
            params,
            table,
            start_time,
            index: 0,
            sample,
            metrics: Metrics::new(params.settling_band, &sample.error, expected_samples),
            diverged: None,
        };
        let s = simulation.sample;
        simulation
            .metrics
            .record_state(start_time, &s.error, s.v, s.w);
        Ok(simulation)
    }

    /// The parameters of this run.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The reference table with its cursor, when the source is one.
    pub fn table(&self) -> Option<&TableRun> {
        self.table.as_ref()
    }

    /// Time of the current sample, `start + j·Δt` (no accumulated rounding).
    pub fn time(&self) -> f64 {
        self.start_time + self.index as f64 * self.params.step_size
    }

    /// The current sample.
    pub fn sample(&self) -> &Sample {
        &self.sample
    }

    /// The rates of the simulated robot's state now, under the torques it applies.
    pub fn rate(&self) -> RobotState {
        self.rate_at(&self.sample.state())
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

    /// New reference inputs for the current sample; recomputes its torque.
    /// Ignored unless the reference source is the inputs.
    pub fn set_reference_inputs(&mut self, inputs: ReferenceVelocity) {
        if self.params.reference.source == ReferenceSource::Inputs {
            let s = self.sample;
            self.sample = Sample::measured(&self.params, s.state(), s.reference_pose, inputs);
        }
    }

    /// One Euler step to the next sample. On divergence the current sample is kept and
    /// every later call fails the same way.
    pub fn step(&mut self) -> Result<(), Divergence> {
        self.steps_to(self.index as f64 + 1.0)
    }

    /// Steps while the next sample lies at or before `target` (with a tolerance of a
    /// millionth of a step), so communication points off the grid hold the last sample.
    pub fn advance_to(&mut self, target: f64) -> Result<(), Divergence> {
        self.steps_to(last_index(self.start_time, self.params.step_size, target))
    }

    /// Steps while the index is below `last`, in a loop made for the run's reference
    /// (the table's or the parameters'), so a ramp's step does no table check.
    fn steps_to(&mut self, last: f64) -> Result<(), Divergence> {
        // A closure, not an Option: inlined, Co-Simulation's loop keeps no branch for it.
        self.steps_measuring(last, &mut || None)
    }

    /// Model Exchange's sample at the next sample time, with the robot at `state` (which the
    /// importer integrated there) instead of the closed loop's Euler step: the reference and
    /// the controller step and the metrics record as in [`Simulation::step`].
    pub fn sample_measuring(&mut self, state: RobotState) -> Result<(), Divergence> {
        let mut once = Some(state);
        self.steps_measuring(self.index as f64 + 1.0, &mut move || once.take())
    }

    /// The time of the next sample.
    pub fn next_sample_time(&self) -> f64 {
        self.start_time + (self.index as f64 + 1.0) * self.params.step_size
    }

    /// The rates of the simulated robot at `state` under the torques the current sample
    /// applies (held until the next sample).
    pub fn rate_at(&self, state: &RobotState) -> RobotState {
        let constants = Constants::new(&self.params);
        state.rate(&constants.plant, constants.applied(self.sample.torques))
    }

    fn steps_measuring(
        &mut self,
        last: f64,
        measured: &mut impl FnMut() -> Option<RobotState>,
    ) -> Result<(), Divergence> {
        if let Some(divergence) = &self.diverged {
            // A diverged run fails every step, and holds at a target it already reached.
            return if (self.index as f64) < last {
                Err(divergence.clone())
            } else {
                Ok(())
            };
        }
        let params = self.params;
        match self.table.take() {
            None => self.steps_with(last, measured, |t, held| {
                reference_at(&params, t, held, None)
            }),
            Some(mut table) => {
                let outcome = self.steps_with(last, measured, |t, _| table.at(t));
                self.table = Some(table);
                outcome
            }
        }
    }

    /// The loop of [`Simulation::steps_to`], the velocities from `velocity_at`. It keeps the
    /// sample in locals and writes it back once; the step index counts as a float too,
    /// exact below 2^53.
    #[inline(always)]
    fn steps_with(
        &mut self,
        last: f64,
        measured: &mut impl FnMut() -> Option<RobotState>,
        mut velocity_at: impl FnMut(f64, ReferenceVelocity) -> ReferenceVelocity,
    ) -> Result<(), Divergence> {
        let mut index = self.index as f64;
        let constants = Constants::new(&self.params);
        let (start, dt) = (self.start_time, self.params.step_size);
        let mut sample = self.sample;
        // Each step hands its new heading on to the next: one sin_cos a step fewer.
        let mut heading = sample.pose.heading();
        let mut steps = 0;
        let mut outcome = Ok(());
        while index < last {
            let t_next = start + (index + 1.0) * dt;
            let (next, next_heading) = next_sample(
                &self.params,
                &constants,
                &mut velocity_at,
                &sample,
                heading,
                t_next,
                measured(),
            );
            if let Some(divergence) = divergence_of(&next, start + index * dt) {
                self.diverged = Some(divergence.clone());
                outcome = Err(divergence);
                break;
            }
            self.metrics.commit_control(&sample.torques, sample.guarded);
            (sample, heading) = (next, next_heading);
            index += 1.0;
            steps += 1;
            self.metrics
                .record_state(t_next, &sample.error, sample.v, sample.w);
        }
        self.sample = sample;
        self.index += steps;
        outcome
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::params::{ControllerKind, Scenario};

    fn run(params: Params, stop: f64) -> Simulation {
        let mut sim = Simulation::new(params, 0.0, ReferenceVelocity::default(), 0).unwrap();
        sim.advance_to(stop).unwrap();
        sim
    }

    #[test]
    fn at_rest_on_a_resting_reference_every_controller_holds_still() {
        for controller in [
            ControllerKind::Backstepping,
            ControllerKind::SlidingMode,
            ControllerKind::ModelBased,
        ] {
            let mut params = Params {
                controller,
                ..Params::default()
            };
            params.reference.vd0 = 0.0;
            params.reference.wd0 = 0.0;
            params.initial.x0 = params.reference.xd0;
            params.initial.y0 = params.reference.yd0;
            params.initial.theta0 = params.reference.thetad0;
            let sim = run(params, 10.0);
            let s = sim.sample();
            assert_eq!(s.torques, Torques::default(), "{controller:?}");
            assert_eq!(
                (s.pose.x, s.pose.y, s.v, s.w),
                (0.0, 0.0, 0.0, 0.0),
                "{controller:?}"
            );
            let summary = sim.summary();
            assert_eq!(summary.settling_time, 0.0);
            assert!(summary.settled);
        }
    }

    /// A table sampling the ramp of `params` every `spacing` s over [0, 80].
    fn ramp_table(params: &Params, spacing: f64, slopes: bool) -> ReferenceTable {
        let r = params.reference;
        let text: String = (0..=(80.0 / spacing).ceil() as usize)
            .map(|j| {
                let t = j as f64 * spacing;
                let (vd, wd) = (r.vd0 + r.vd1 * t, r.wd0 + r.wd1 * t);
                match slopes {
                    true => format!("{t} {vd} {wd} {} {}\n", r.vd1, r.wd1),
                    false => format!("{t} {vd} {wd}\n"),
                }
            })
            .collect();
        ReferenceTable::parse(&text).unwrap()
    }

    #[test]
    fn a_table_sampling_a_ramp_reproduces_its_metrics() {
        for scenario in [Scenario::Circle, Scenario::Spiral] {
            for slopes in [false, true] {
                let ramp = Params::scenario(scenario);
                let mut params = ramp;
                params.reference.source = ReferenceSource::Table;
                let table = Some(ramp_table(&ramp, 0.7, slopes));
                let mut sim =
                    Simulation::with_table(params, table, 0.0, ReferenceVelocity::default(), 0)
                        .unwrap();
                sim.advance_to(80.0).unwrap();
                let (a, b) = (sim.summary(), run(ramp, 80.0).summary());
                let pairs = [
                    (a.xe_max, b.xe_max),
                    (a.ye_max, b.ye_max),
                    (a.thetae_max, b.thetae_max),
                    (a.v_max, b.v_max),
                    (a.w_max, b.w_max),
                    (a.tau1_max, b.tau1_max),
                    (a.tau2_max, b.tau2_max),
                    (a.settling_time, b.settling_time),
                ];
                for (i, (x, y)) in pairs.into_iter().enumerate() {
                    assert!(
                        (x - y).abs() <= 1e-12 * y.abs(),
                        "{scenario:?}, slopes {slopes}, metric {i}: {x} vs {y}"
                    );
                }
            }
        }
    }

    #[test]
    fn the_table_source_needs_a_table() {
        let mut params = Params::default();
        params.reference.source = ReferenceSource::Table;
        let error = Simulation::new(params, 0.0, ReferenceVelocity::default(), 0).unwrap_err();
        assert_eq!(
            error.to_string(),
            "reference.source = 3 (table) needs reference.table, which is empty"
        );
    }

    #[test]
    fn eighty_seconds_is_8001_samples() {
        let sim = run(Params::default(), 80.0);
        assert_eq!(sim.index, 8000);
        assert!((sim.time() - 80.0).abs() < 1e-12);
    }

    #[test]
    fn single_steps_and_one_long_advance_agree_exactly() {
        for controller in [
            ControllerKind::Backstepping,
            ControllerKind::SlidingMode,
            ControllerKind::ModelBased,
        ] {
            let mut params = Params::scenario(Scenario::Spiral);
            params.controller = controller;
            params.actuator_saturation = true;
            let whole = run(params, 80.0);
            let mut stepped =
                Simulation::new(params, 0.0, ReferenceVelocity::default(), 0).unwrap();
            for _ in 0..8000 {
                stepped.step().unwrap();
            }
            assert_eq!(stepped, whole, "{controller:?}");
            assert_eq!(stepped.summary(), whole.summary(), "{controller:?}");
        }
    }

    #[test]
    fn guard_never_lets_speed_reach_the_limit() {
        for scenario in [Scenario::Circle, Scenario::Spiral, Scenario::Parabolic] {
            let mut params = Params::scenario(scenario);
            params.gains.k1 = 50.0; // aggressive, to push against the limits
            params.gains.rho1 = 30.0;
            params.gains.rho2 = 30.0;
            let mut sim = Simulation::new(params, 0.0, ReferenceVelocity::default(), 0).unwrap();
            for _ in 0..8000 {
                sim.step().unwrap();
                assert!(sim.sample().v.abs() < params.limits.v_cm1);
                assert!(sim.sample().w.abs() < params.limits.w_cm1);
            }
        }
    }

    #[test]
    fn baselines_reach_their_command_in_one_step() {
        let params = Params {
            controller: ControllerKind::Backstepping,
            ..Params::default()
        };
        let mut sim = run(params, 0.0);
        let e = sim.sample().error;
        let v_c = 0.2 * maths::cos(e.thetae) + 5.0 * e.xe;
        sim.step().unwrap();
        assert!((sim.sample().v - v_c).abs() < 1e-9);
    }

    #[test]
    fn one_test_bounds_every_value() {
        assert!(within_bound(&[1.0, -2.0, 0.0]));
        assert!(within_bound(&[DIVERGENCE_BOUND, 0.0]));
        for bad in [
            f64::NAN,
            f64::INFINITY,
            -f64::INFINITY,
            -1.5 * DIVERGENCE_BOUND,
        ] {
            assert!(!within_bound(&[1.0, bad, 2.0]), "{bad}");
        }
        // Each within but the sum beyond: a false alarm, which the exact check clears.
        let values = [0.75 * DIVERGENCE_BOUND, 0.75 * DIVERGENCE_BOUND];
        assert!(!within_bound(&values));
        assert_eq!(
            diverged_quantity([("a", values[0]), ("b", values[1])]),
            None
        );
    }

    #[test]
    fn divergence_is_reported_and_sticky() {
        let mut params = Params {
            controller: ControllerKind::Backstepping,
            ..Params::default()
        };
        params.backstepping.c1 = 1e9;
        let mut sim = Simulation::new(params, 0.0, ReferenceVelocity::default(), 0).unwrap();
        let error = sim.advance_to(80.0).unwrap_err();
        assert!(sim.time() < 80.0);
        assert_eq!(sim.step().unwrap_err(), error);
        assert_eq!(sim.advance_to(80.0).unwrap_err(), error);
        // A target it already reached needs no step, so nothing fails.
        assert_eq!(sim.advance_to(sim.time()), Ok(()));
        let s = sim.sample();
        assert!(s.pose.is_finite() && s.v.is_finite() && s.torques.tau1.is_finite());
    }
}
