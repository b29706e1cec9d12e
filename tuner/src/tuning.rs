//! One tuning study: Algorithm 1 on the FMU from a config's start gains, then the schemes of
//! the paper (scheme 2 both as the best 0.1 grid point that keeps the limits and as the
//! paper's plain rounding), each re-simulated so it is reported with its full metrics.

use std::time::{Duration, Instant};

use anyhow::Context;
use serde::Serialize;

use crate::closed_loop::{ClosedLoop, Monolithic};
use crate::config::Config;
use crate::evaluator::{BatchEvaluator, CaseLoop};
use crate::fmu::{Controller, Fmu};
use crate::grid::{self, GridSearch};
use crate::metrics::Metrics;
use crate::optimizer::{self, Iteration, Outcome, Problem, StopReason, Vector};
use crate::run_set::Objective;
use crate::uncertainty::Uncertainty;

/// A gain vector with what the FMU reports for it.
#[derive(Clone, Debug, Serialize)]
pub struct Scheme {
    pub gains: Vector,
    /// The run's metrics; robust: the worst case over the sampled plants (the nominal run's
    /// when some plant fails, see [`RobustFigures::failure`]).
    pub metrics: Metrics,
    /// Both peak torques within the limits (direct comparison, no tolerance); robust: on
    /// every sampled plant, none failing.
    pub keeps_limits: bool,
    /// A robust experiment's view of the gains.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub robust: Option<RobustFigures>,
    /// Each case's own figures, for a config with several.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cases: Option<Vec<CaseFigures>>,
}

/// A scheme on the sampled plants of a robust experiment.
#[derive(Clone, Debug, Serialize)]
pub struct RobustFigures {
    /// Sampled plants, the nominal one included.
    pub plants: usize,
    /// The nominal plant's run.
    pub nominal: Metrics,
    /// Why the worst case is not defined: a plant whose run failed or broke a velocity limit.
    pub failure: Option<String>,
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
    /// Robust tuning's uncertainty set (`None`: the nominal plant only).
    pub uncertainty: Option<Uncertainty>,
    /// Simulations per evaluation: the sampled plants (1 without `--robust`); per case.
    pub plants: usize,
    /// The cases of a config with several (`[[case]]`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cases: Option<CasesFigures>,
}

/// What a tuning of several cases says about them.
#[derive(Clone, Debug, Serialize)]
pub struct CasesFigures {
    /// The cases, in the config's order.
    pub names: Vec<String>,
    /// How their runs reduce.
    pub objective: Objective,
    /// Runs per evaluation: every case on every sampled plant.
    pub simulations_per_evaluation: usize,
}

/// One case's own figures of a scheme (a config with several cases).
#[derive(Clone, Debug, Serialize)]
pub struct CaseFigures {
    pub name: String,
    /// Its worst case over its sampled plants (its only run without `--robust`), at its own
    /// limits; `None` when a run failed.
    pub metrics: Option<Metrics>,
    /// Both peak torques within the case's own limits, on every plant.
    pub keeps_limits: bool,
    /// Why its figures are not defined: a run that failed or broke a velocity limit.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub failure: Option<String>,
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

/// [`tune`] on any closed loop (e.g. the controller FMU co-simulated with a plant FMU): the
/// loop holds the experiment, the config gives the name, optimiser settings and robust set.
pub fn tune_loop(
    closed_loop: &dyn ClosedLoop,
    config: &Config,
    threads: Option<usize>,
    observe: impl FnMut(&Iteration),
) -> anyhow::Result<Tuning> {
    let case = CaseLoop {
        name: &config.name,
        closed_loop,
    };
    tune_cases(&[case], config, threads, observe)
}

/// [`tune_loop`] on several cases at once: each point is its run set over every case (and
/// sampled plant), reduced per the config's objective; the first case gives the start gains
/// and the torque limits the optimiser sees ([`crate::run_set::RunSet::torque_limits`]).
pub fn tune_cases(
    cases: &[CaseLoop],
    config: &Config,
    threads: Option<usize>,
    observe: impl FnMut(&Iteration),
) -> anyhow::Result<Tuning> {
    let experiment = cases[0].closed_loop.experiment();
    let evaluator = BatchEvaluator::for_cases(cases, config.objective, threads)?;
    let limits = evaluator.run_set().torque_limits();
    let problem = Problem {
        lower: config.bounds.lower,
        upper: config.bounds.upper,
        ..Problem::new(experiment.start_gains, limits)
    };

    let started = Instant::now();
    let outcome: Outcome = optimizer::optimize(
        &problem,
        &config.optimizer,
        |points: &[Vector]| evaluator.evaluate(points),
        observe,
    )?;
    let elapsed = started.elapsed();

    let resimulate = |gains: Vector| resimulate(&evaluator, gains);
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
        uncertainty: config.robust_set(),
        plants: experiment.plants.len().max(1),
        cases: (cases.len() > 1).then(|| CasesFigures {
            names: cases.iter().map(|c| c.name.to_owned()).collect(),
            objective: config.objective,
            simulations_per_evaluation: evaluator.run_set().members().len(),
        }),
    })
}

/// What the scheme-2 grid search sees of a run: `J` (= `t_s`, the run has settled) if it
/// keeps every limit, `None` if not. The torques are tested exactly as the optimiser tests
/// them; the velocity limits need no test, the FMU's guard keeps them on every run.
pub fn grid_objective(metrics: &Metrics, limits: [f64; 2]) -> Option<f64> {
    let keeps = metrics.tau1_max <= limits[0] && metrics.tau2_max <= limits[1];
    (keeps && metrics.settled).then(|| metrics.evaluation().objective())
}

/// Runs `gains` once more for the report, with its full metrics (robust: on every sampled
/// plant).
pub(crate) fn resimulate(evaluator: &BatchEvaluator, gains: Vector) -> anyhow::Result<Scheme> {
    let context = || format!("re-simulating gains {gains:?}");
    let mut runs = evaluator.run_plants(&gains);
    let set = evaluator.run_set();
    let cases = (set.cases().len() > 1).then(|| {
        set.per_case(&runs)
            .into_iter()
            .zip(set.cases())
            .map(|(result, case)| match result {
                Ok(m) => CaseFigures {
                    name: case.name.clone(),
                    keeps_limits: m.keeps_limits(),
                    metrics: Some(m),
                    failure: None,
                },
                Err(e) => CaseFigures {
                    name: case.name.clone(),
                    keeps_limits: false,
                    metrics: None,
                    failure: Some(e.to_string()),
                },
            })
            .collect::<Vec<_>>()
    });
    if set.is_single_run() {
        let metrics = runs.remove(0).with_context(context)?;
        return Ok(Scheme {
            gains,
            keeps_limits: metrics.keeps_limits(),
            metrics,
            robust: None,
            cases,
        });
    }
    let nominal = runs[0].clone().with_context(context)?;
    let robust = |failure: Option<String>| {
        evaluator.is_robust().then(|| RobustFigures {
            plants: set.cases()[0].plants.len(),
            nominal,
            failure,
        })
    };
    Ok(match evaluator.worst_case(runs) {
        Ok(worst) => Scheme {
            gains,
            keeps_limits: worst.keeps_limits(),
            metrics: worst,
            robust: robust(None),
            cases,
        },
        Err(failure) => Scheme {
            gains,
            keeps_limits: false,
            metrics: nominal,
            robust: robust(Some(failure.to_string())),
            cases,
        },
    })
}
