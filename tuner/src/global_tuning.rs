//! One global tuning study on the FMU: a global method from a config's start gains, on top of
//! the gradient method's result from the same start (a [`Tuning`]), with the global scheme
//! re-simulated for the report.

use std::time::{Duration, Instant};

use serde::Serialize;

use crate::closed_loop::{ClosedLoop, Monolithic};
use crate::config::Config;
use crate::evaluator::{BatchEvaluator, CaseLoop};
use crate::fmu::{Controller, Fmu};
use crate::global::{
    self, Candidate, GlobalMethod, GlobalSettings, Progress, Reference, RunSummary, Source,
};
use crate::optimizer::{Point, Problem, Vector};
use crate::tuning::{resimulate, seconds, Scheme, Tuning};

/// The result of [`tune_global`].
#[derive(Clone, Debug, Serialize)]
pub struct GlobalTuning {
    pub method: GlobalMethod,
    pub settings: GlobalSettings,
    /// The global scheme: the best feasible candidate, gradient result included, re-simulated.
    pub scheme: Option<Scheme>,
    /// Where the global scheme came from.
    pub source: Option<Source>,
    /// Simulations of the global search (at most the budget).
    pub evaluations: usize,
    /// Simulations of the gradient run from the start, which the search builds on.
    pub reference_evaluations: usize,
    /// Both together: what the global scheme cost from the start gains.
    pub total_evaluations: usize,
    /// The CMA-ES runs and the polish, or the multi-start runs.
    pub runs: Vec<RunSummary>,
    /// Every feasible candidate, the gradient run's first.
    pub candidates: Vec<Candidate>,
    /// Runs of the global search that failed (they count as `J = +∞`).
    pub failed_runs: usize,
    pub first_failure: Option<String>,
    pub threads: usize,
    #[serde(serialize_with = "seconds")]
    pub elapsed: Duration,
}

impl GlobalTuning {
    /// The global scheme's settling time, if there is one.
    pub fn settling_time(&self) -> Option<f64> {
        self.scheme.as_ref().map(|s| s.metrics.settling_time)
    }
}

/// Runs `method` for `config` from its start gains, given `gradient`, the gradient method's
/// tuning of the same config ([`crate::tuning::tune`]); `observe` sees every progress record.
pub fn tune_global(
    fmu: &Fmu,
    config: &Config,
    gradient: &Tuning,
    method: GlobalMethod,
    settings: &GlobalSettings,
    threads: Option<usize>,
    observe: impl FnMut(&Progress),
) -> anyhow::Result<GlobalTuning> {
    let experiment = fmu.experiment(config, Controller::ModelBased)?;
    let closed_loop = Monolithic {
        fmu,
        experiment: &experiment,
    };
    tune_global_loop(
        &closed_loop,
        config,
        gradient,
        method,
        settings,
        threads,
        observe,
    )
}

/// [`tune_global`] on any closed loop; `gradient` must be [`crate::tuning::tune_loop`]'s
/// tuning of the same loop.
pub fn tune_global_loop(
    closed_loop: &dyn ClosedLoop,
    config: &Config,
    gradient: &Tuning,
    method: GlobalMethod,
    settings: &GlobalSettings,
    threads: Option<usize>,
    observe: impl FnMut(&Progress),
) -> anyhow::Result<GlobalTuning> {
    let case = CaseLoop {
        name: &config.name,
        closed_loop,
    };
    tune_global_cases(
        &[case],
        config,
        gradient,
        method,
        settings,
        threads,
        observe,
    )
}

/// [`tune_global_loop`] on several cases at once (as [`crate::tuning::tune_cases`]);
/// `gradient` must be `tune_cases`'s tuning of the same cases.
pub fn tune_global_cases(
    cases: &[CaseLoop],
    config: &Config,
    gradient: &Tuning,
    method: GlobalMethod,
    settings: &GlobalSettings,
    threads: Option<usize>,
    observe: impl FnMut(&Progress),
) -> anyhow::Result<GlobalTuning> {
    let experiment = cases[0].closed_loop.experiment();
    let evaluator = BatchEvaluator::for_cases(cases, config.objective, threads)?;
    let problem = Problem {
        lower: config.bounds.lower,
        upper: config.bounds.upper,
        ..Problem::new(experiment.start_gains, evaluator.run_set().torque_limits())
    };
    let reference = Reference {
        best: gradient.scheme1.as_ref().map(|s| Point {
            gains: s.gains,
            evaluation: s.metrics.evaluation(),
        }),
        evaluations: gradient.evaluations,
    };

    let started = Instant::now();
    let outcome = global::explore(
        method,
        &problem,
        &config.optimizer,
        settings,
        &reference,
        evaluator.pool(),
        |gains: &Vector| evaluator.evaluate_one(gains),
        observe,
    )?;
    let elapsed = started.elapsed();

    let scheme = outcome
        .best
        .map(|best| -> anyhow::Result<Scheme> {
            let scheme = resimulate(&evaluator, best.point.gains)?;
            // Runs are deterministic: the re-simulation must reproduce what the search saw.
            anyhow::ensure!(
                scheme.metrics.evaluation() == best.point.evaluation,
                "the FMU is not deterministic: the global scheme re-simulated to {:?}, the \
                 search saw {:?}",
                scheme.metrics.evaluation(),
                best.point.evaluation
            );
            Ok(scheme)
        })
        .transpose()?;
    let (failed_runs, first_failure) = evaluator.failures();
    Ok(GlobalTuning {
        method,
        settings: *settings,
        scheme,
        source: outcome.best.map(|b| b.source),
        evaluations: outcome.evaluations,
        reference_evaluations: outcome.reference_evaluations,
        total_evaluations: outcome.total_evaluations(),
        runs: outcome.runs,
        candidates: outcome.candidates,
        failed_runs,
        first_failure: first_failure.map(|e| e.to_string()),
        threads: evaluator.threads(),
        elapsed,
    })
}
