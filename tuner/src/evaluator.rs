//! Runs a batch of gain vectors on all cores, each point on its own FMU instance (for a
//! robust experiment, one instance per point and sampled plant, all in one parallel batch).
//!
//! Results are collected by index, and every run is a fresh instance whose result depends only
//! on its inputs, so the thread count can never change a number.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use rayon::prelude::*;

use crate::closed_loop::{ClosedLoop, Monolithic};
use crate::fmu::{Experiment, Fmu, RunError};
use crate::metrics::Metrics;
use crate::optimizer::{Evaluation, Vector};
use crate::robust;

/// A thread pool bound to one closed loop (an FMU experiment).
pub struct BatchEvaluator<'a> {
    closed_loop: Box<dyn ClosedLoop + 'a>,
    experiment: &'a Experiment,
    pool: rayon::ThreadPool,
    failures: AtomicUsize,
    first_failure: Mutex<Option<RunError>>,
    /// The failure [`BatchEvaluator::evaluate_one`] keeps, with its gains.
    unordered_failure: Mutex<Option<(Vector, RunError)>>,
}

impl<'a> BatchEvaluator<'a> {
    /// `threads = None` uses every available core.
    pub fn new(
        fmu: &'a Fmu,
        experiment: &'a Experiment,
        threads: Option<usize>,
    ) -> anyhow::Result<Self> {
        Self::build(
            Box::new(Monolithic { fmu, experiment }),
            experiment,
            threads,
        )
    }

    /// The same for any closed loop, e.g. the controller FMU co-simulated with a plant FMU.
    pub fn with_loop(
        closed_loop: &'a dyn ClosedLoop,
        threads: Option<usize>,
    ) -> anyhow::Result<Self> {
        Self::build(Box::new(closed_loop), closed_loop.experiment(), threads)
    }

    fn build(
        closed_loop: Box<dyn ClosedLoop + 'a>,
        experiment: &'a Experiment,
        threads: Option<usize>,
    ) -> anyhow::Result<Self> {
        let threads = threads.unwrap_or_else(default_threads).max(1);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .thread_name(|i| format!("wmr-eval-{i}"))
            .build()?;
        Ok(Self {
            closed_loop,
            experiment,
            pool,
            failures: AtomicUsize::new(0),
            first_failure: Mutex::new(None),
            unordered_failure: Mutex::new(None),
        })
    }

    /// Whether each point runs on the sampled plants of a robust experiment.
    pub fn is_robust(&self) -> bool {
        !self.experiment.plants.is_empty()
    }

    /// Threads in the pool.
    pub fn threads(&self) -> usize {
        self.pool.current_num_threads()
    }

    /// Runs every point; results in input order. For a robust experiment a point's result is
    /// its worst case over the sampled plants ([`robust::worst_case`]).
    pub fn run(&self, points: &[Vector]) -> Vec<Result<Metrics, RunError>> {
        let plants = &self.experiment.plants;
        if plants.is_empty() {
            return self.pool.install(|| {
                points
                    .par_iter()
                    .map(|gains| self.closed_loop.run_on(gains, None))
                    .collect()
            });
        }
        let runs: Vec<_> = self.pool.install(|| {
            (0..points.len() * plants.len())
                .into_par_iter()
                .map(|k| {
                    let (point, plant) = (k / plants.len(), k % plants.len());
                    self.closed_loop
                        .run_on(&points[point], Some(&plants[plant]))
                })
                .collect()
        });
        let mut runs = runs.into_iter();
        (0..points.len())
            .map(|_| self.worst_case(runs.by_ref().take(plants.len()).collect()))
            .collect()
    }

    /// Every sampled plant's own run of `gains` (the nominal run alone for a nominal
    /// experiment), in the experiment's order.
    pub fn run_plants(&self, gains: &Vector) -> Vec<Result<Metrics, RunError>> {
        let plants = &self.experiment.plants;
        if plants.is_empty() {
            return vec![self.closed_loop.run_on(gains, None)];
        }
        self.pool.install(|| {
            plants
                .par_iter()
                .map(|plant| self.closed_loop.run_on(gains, Some(plant)))
                .collect()
        })
    }

    /// One point's result (called from inside the pool): its worst case when robust.
    fn run_one(&self, gains: &Vector) -> Result<Metrics, RunError> {
        if self.is_robust() {
            // `install` from a thread of the same pool runs in place.
            self.worst_case(self.run_plants(gains))
        } else {
            self.closed_loop.run_on(gains, None)
        }
    }

    /// The worst case of one point's runs on the experiment's plants.
    pub fn worst_case(&self, runs: Vec<Result<Metrics, RunError>>) -> Result<Metrics, RunError> {
        let plants = &self.experiment.plants;
        robust::worst_case(
            runs,
            |i| plants[i].sample.label(),
            self.experiment.velocity_limits,
        )
    }

    /// [`BatchEvaluator::run`] as the optimiser's evaluation function: a failed run becomes
    /// [`Evaluation::failure`], and the first failure is kept for the report.
    pub fn evaluate(&self, points: &[Vector]) -> Vec<Evaluation> {
        self.run(points)
            .into_iter()
            .map(|result| self.record(result))
            .collect()
    }

    /// One run on the calling thread, as [`BatchEvaluator::evaluate`] reports it: the global
    /// methods call this from inside [`BatchEvaluator::pool`].
    ///
    /// Such runs finish in any order, so the failure kept for the report is the one with the
    /// smallest gains (compared component by component), which no thread count can change.
    pub fn evaluate_one(&self, gains: &Vector) -> Evaluation {
        match self.run_one(gains) {
            Ok(metrics) => metrics.evaluation(),
            Err(error) => {
                self.failures.fetch_add(1, Ordering::Relaxed);
                let mut kept = self
                    .unordered_failure
                    .lock()
                    .unwrap_or_else(|e| e.into_inner());
                let smaller = kept.as_ref().is_none_or(|(g, _)| {
                    gains
                        .iter()
                        .zip(g)
                        .map(|(a, b)| a.total_cmp(b))
                        .find(|o| o.is_ne())
                        .is_some_and(|o| o.is_lt())
                });
                if smaller {
                    *kept = Some((*gains, error));
                }
                Evaluation::failure()
            }
        }
    }

    /// The thread pool the batches run on.
    pub fn pool(&self) -> &rayon::ThreadPool {
        &self.pool
    }

    /// A run's result as the optimiser sees it, counting a failure.
    fn record(&self, result: Result<Metrics, RunError>) -> Evaluation {
        match result {
            Ok(metrics) => metrics.evaluation(),
            Err(error) => {
                self.failures.fetch_add(1, Ordering::Relaxed);
                let mut first = self.first_failure.lock().unwrap_or_else(|e| e.into_inner());
                first.get_or_insert(error);
                Evaluation::failure()
            }
        }
    }

    /// Failed runs so far, and the first one's error (or, for runs through
    /// [`BatchEvaluator::evaluate_one`] only, the one it kept).
    pub fn failures(&self) -> (usize, Option<RunError>) {
        let first = self
            .first_failure
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .clone()
            .or_else(|| {
                self.unordered_failure
                    .lock()
                    .unwrap_or_else(|e| e.into_inner())
                    .as_ref()
                    .map(|(_, e)| e.clone())
            });
        (self.failures.load(Ordering::Relaxed), first)
    }
}

/// Every core the process may use.
pub fn default_threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}
