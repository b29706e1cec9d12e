//! One tuning study: Algorithm 1 on the FMU from a config's start gains, then the two
//! schemes of the paper, each re-simulated so it is reported with its full metrics.

use std::time::{Duration, Instant};

use anyhow::Context;
use serde::Serialize;

use crate::config::Config;
use crate::evaluator::BatchEvaluator;
use crate::fmu::{Controller, Experiment, Fmu};
use crate::metrics::Metrics;
use crate::optimizer::{self, Iteration, Outcome, Problem, StopReason, Vector};

/// A gain vector with what the FMU reports for it.
#[derive(Clone, Debug, Serialize)]
pub struct Scheme {
    pub gains: Vector,
    pub metrics: Metrics,
    /// Both peak torques within the limits (direct comparison, no tolerance).
    pub keeps_limits: bool,
}

/// The result of [`tune`].
#[derive(Clone, Debug, Serialize)]
pub struct Tuning {
    pub scenario: String,
    pub torque_limits: [f64; 2],
    /// The start gains (the FMU's start values unless the config says otherwise).
    pub start: Scheme,
    /// Scheme 1: the optimiser's final feasible gains at full precision.
    pub scheme1: Option<Scheme>,
    /// Scheme 2: scheme 1 rounded to one decimal.
    pub scheme2: Option<Scheme>,
    pub stop: StopReason,
    pub iterations: usize,
    /// Simulations the optimiser ran (the scheme re-simulations not included).
    pub evaluations: usize,
    /// Runs that failed (diverged or an FMI error); they count as `J = +∞`.
    pub failed_runs: usize,
    pub first_failure: Option<String>,
    pub threads: usize,
    #[serde(serialize_with = "seconds")]
    pub elapsed: Duration,
}

impl Tuning {
    /// Optimiser simulations per second of wall time.
    pub fn evaluations_per_second(&self) -> f64 {
        self.evaluations as f64 / self.elapsed.as_secs_f64().max(1e-9)
    }
}

/// Serialises a duration as seconds.
pub(crate) fn seconds<S: serde::Serializer>(d: &Duration, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_f64(d.as_secs_f64())
}

/// Runs Algorithm 1 for `config` on `threads` threads (`None`: all cores), calling
/// `observe` after every iteration.
pub fn tune(
    fmu: &Fmu,
    config: &Config,
    threads: Option<usize>,
    observe: impl FnMut(&Iteration),
) -> anyhow::Result<Tuning> {
    let experiment = fmu.experiment(config, Controller::ModelBased)?;
    let evaluator = BatchEvaluator::new(fmu, &experiment, threads)?;
    let limits = experiment.torque_limits;
    let problem = Problem::new(experiment.start_gains, limits);

    let started = Instant::now();
    let outcome: Outcome = optimizer::optimize(
        &problem,
        &config.optimizer,
        |points: &[Vector]| evaluator.evaluate(points),
        observe,
    )?;
    let elapsed = started.elapsed();

    let resimulate = |gains: Vector| resimulate(fmu, &experiment, gains);
    let start = resimulate(outcome.start.gains).context("the start gains cannot be simulated")?;
    let scheme1 = outcome
        .best
        .map(|best| resimulate(best.gains))
        .transpose()?;
    if let (Some(s1), Some(best)) = (&scheme1, &outcome.best) {
        // Runs are deterministic: the re-simulation must reproduce what the optimiser saw.
        anyhow::ensure!(
            s1.metrics.evaluation() == best.evaluation,
            "the FMU is not deterministic: scheme 1 re-simulated to {:?}, the optimiser saw {:?}",
            s1.metrics.evaluation(),
            best.evaluation
        );
    }
    let scheme2 = scheme1
        .as_ref()
        .map(|s1| resimulate(optimizer::round_gains(&s1.gains)))
        .transpose()?;
    let (failed_runs, first_failure) = evaluator.failures();
    Ok(Tuning {
        scenario: config.name.clone(),
        torque_limits: limits,
        start,
        scheme1,
        scheme2,
        stop: outcome.stop,
        iterations: outcome.iterations,
        evaluations: outcome.evaluations,
        failed_runs,
        first_failure: first_failure.map(|e| e.to_string()),
        threads: evaluator.threads(),
        elapsed,
    })
}

/// Runs `gains` once more for the report, with its full metrics.
pub(crate) fn resimulate(
    fmu: &Fmu,
    experiment: &Experiment,
    gains: Vector,
) -> anyhow::Result<Scheme> {
    let metrics = fmu
        .run(experiment, &gains)
        .with_context(|| format!("re-simulating gains {gains:?}"))?;
    Ok(Scheme {
        gains,
        keeps_limits: metrics.keeps_limits(),
        metrics,
    })
}
