//! One tuning study: Algorithm 1 on the FMU from a config's start gains, then the schemes of
//! the paper (scheme 2 both as the best 0.1 grid point that keeps the limits and as the
//! paper's plain rounding), each re-simulated so it is reported with its full metrics.

use std::time::{Duration, Instant};

use anyhow::Context;
use serde::Serialize;

use crate::closed_loop::{ClosedLoop, Monolithic};
use crate::config::Config;
use crate::evaluator::BatchEvaluator;
use crate::fmu::{Controller, Fmu};
use crate::grid::{self, GridSearch};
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
    /// Scheme 2: the best point of the 0.1 grid around scheme 1 that keeps every limit
    /// (torques and settling); `None` if the grid search found none.
    pub scheme2: Option<Scheme>,
    /// Scheme 2 as the paper makes it: scheme 1 rounded to one decimal, whatever it breaks.
    pub scheme2_rounded: Option<Scheme>,
    /// How the grid search for scheme 2 went (`None` without scheme 1).
    pub scheme2_search: Option<GridSearch>,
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
    let closed_loop = Monolithic {
        fmu,
        experiment: &experiment,
    };
    tune_loop(&closed_loop, config, threads, observe)
}

/// [`tune`] on any closed loop (e.g. the controller FMU co-simulated with a plant FMU); only
/// the config's name and optimiser settings are read, the loop holds the rest.
pub fn tune_loop(
    closed_loop: &dyn ClosedLoop,
    config: &Config,
    threads: Option<usize>,
    observe: impl FnMut(&Iteration),
) -> anyhow::Result<Tuning> {
    let evaluator = BatchEvaluator::with_loop(Box::new(closed_loop), threads)?;
    let limits = closed_loop.torque_limits();
    let problem = Problem::new(closed_loop.start_gains(), limits);

    let started = Instant::now();
    let outcome: Outcome = optimizer::optimize(
        &problem,
        &config.optimizer,
        |points: &[Vector]| evaluator.evaluate(points),
        observe,
    )?;
    let elapsed = started.elapsed();

    let resimulate = |gains: Vector| resimulate(closed_loop, gains);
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
    let scheme2_rounded = scheme1
        .as_ref()
        .map(|s1| resimulate(optimizer::round_gains(&s1.gains)))
        .transpose()?;
    let scheme2_search = scheme1
        .as_ref()
        .map(|s1| {
            grid::search(&s1.gains, &problem.lower, &problem.upper, |points| {
                evaluator
                    .run(points)
                    .into_iter()
                    .map(|run| run.ok().and_then(|m| grid_objective(&m, limits)))
                    .collect()
            })
        })
        .transpose()?;
    let scheme2 = match scheme2_search.as_ref().and_then(|s| s.best) {
        Some(best) => {
            let s2 = resimulate(best.gains)?;
            anyhow::ensure!(
                grid_objective(&s2.metrics, limits) == Some(best.objective),
                "the FMU is not deterministic: scheme 2 re-simulated to {:?}, the search saw {}",
                s2.metrics,
                best.objective
            );
            Some(s2)
        }
        None => None,
    };
    let (failed_runs, first_failure) = evaluator.failures();
    Ok(Tuning {
        scenario: config.name.clone(),
        torque_limits: limits,
        start,
        scheme1,
        scheme2,
        scheme2_rounded,
        scheme2_search,
        stop: outcome.stop,
        iterations: outcome.iterations,
        evaluations: outcome.evaluations,
        failed_runs,
        first_failure: first_failure.map(|e| e.to_string()),
        threads: evaluator.threads(),
        elapsed,
    })
}

/// What the scheme-2 grid search sees of a run: `J` (= `t_s`, the run has settled) if it
/// keeps every limit, `None` if not. The torques are tested exactly as the optimiser tests
/// them; the velocity limits need no test, the FMU's guard keeps them on every run.
pub fn grid_objective(metrics: &Metrics, limits: [f64; 2]) -> Option<f64> {
    let keeps = metrics.tau1_max <= limits[0] && metrics.tau2_max <= limits[1];
    (keeps && metrics.settled).then(|| metrics.evaluation().objective())
}

/// Runs `gains` once more for the report, with its full metrics.
pub(crate) fn resimulate(closed_loop: &dyn ClosedLoop, gains: Vector) -> anyhow::Result<Scheme> {
    let metrics = closed_loop
        .run(&gains)
        .with_context(|| format!("re-simulating gains {gains:?}"))?;
    Ok(Scheme {
        gains,
        keeps_limits: metrics.keeps_limits(),
        metrics,
    })
}
