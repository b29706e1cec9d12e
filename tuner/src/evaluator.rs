//! Runs a batch of gain vectors on all cores: each point's run set ([`RunSet`]: every case,
//! each on every sampled plant of a robust experiment) goes to FMU instances of its own, all
//! in one parallel batch, and each point's runs reduce to its result. The one place that
//! fans runs out.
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
use crate::run_set::{CaseRuns, Member, Objective, RunSet};

/// One case of a study: its name and its closed loop (which holds its experiment).
#[derive(Clone, Copy)]
pub struct CaseLoop<'a> {
    pub name: &'a str,
    pub closed_loop: &'a dyn ClosedLoop,
}

/// A thread pool bound to the closed loops of a study's cases.
pub struct BatchEvaluator<'a> {
    closed_loops: Vec<Box<dyn ClosedLoop + 'a>>,
    set: RunSet,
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
        let set = RunSet::new(vec![CaseRuns::of("", experiment)], Objective::Worst);
        Self::build(vec![Box::new(Monolithic { fmu, experiment })], set, threads)
    }

    /// The same for any closed loop, e.g. the controller FMU co-simulated with a plant FMU.
    pub fn with_loop(
        closed_loop: &'a dyn ClosedLoop,
        threads: Option<usize>,
    ) -> anyhow::Result<Self> {
        Self::for_cases(
            &[CaseLoop {
                name: "",
                closed_loop,
            }],
            Objective::Worst,
            threads,
        )
    }

    /// Several cases, reduced per `objective`.
    pub fn for_cases(
        cases: &[CaseLoop<'a>],
        objective: Objective,
        threads: Option<usize>,
    ) -> anyhow::Result<Self> {
        let set = RunSet::new(
            cases
                .iter()
                .map(|c| CaseRuns::of(c.name, c.closed_loop.experiment()))
                .collect(),
            objective,
        );
        let loops = cases
            .iter()
            .map(|c| Box::new(c.closed_loop) as Box<dyn ClosedLoop + 'a>)
            .collect();
        Self::build(loops, set, threads)
    }

    fn build(
        closed_loops: Vec<Box<dyn ClosedLoop + 'a>>,
        set: RunSet,
        threads: Option<usize>,
    ) -> anyhow::Result<Self> {
        let threads = threads.unwrap_or_else(default_threads).max(1);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .thread_name(|i| format!("wmr-eval-{i}"))
            .build()?;
        Ok(Self {
            closed_loops,
            set,
            pool,
            failures: AtomicUsize::new(0),
            first_failure: Mutex::new(None),
            unordered_failure: Mutex::new(None),
        })
    }

    /// Whether each point runs on the sampled plants of a robust experiment.
    pub fn is_robust(&self) -> bool {
        self.set.is_robust()
    }

    /// The runs each point makes and how they reduce.
    pub fn run_set(&self) -> &RunSet {
        &self.set
    }

    /// Threads in the pool.
    pub fn threads(&self) -> usize {
        self.pool.current_num_threads()
    }

    /// One member's run of `gains`.
    fn run_member(&self, gains: &Vector, member: Member) -> Result<Metrics, RunError> {
        let closed_loop = &self.closed_loops[member.case];
        let plant = member.plant.map(|p| &closed_loop.experiment().plants[p]);
        closed_loop.run_on(gains, plant)
    }

    /// Runs every point; results in input order, each point's the reduction of its run set
    /// ([`RunSet::reduce`]).
    pub fn run(&self, points: &[Vector]) -> Vec<Result<Metrics, RunError>> {
        let members = self.set.members();
        let n = members.len();
        let runs: Vec<_> = self.pool.install(|| {
            (0..points.len() * n)
                .into_par_iter()
                .map(|k| self.run_member(&points[k / n], members[k % n]))
                .collect()
        });
        let mut runs = runs.into_iter();
        (0..points.len())
            .map(|_| self.set.reduce(runs.by_ref().take(n).collect()))
            .collect()
    }

    /// Every member's own run of `gains` (one case's nominal run alone for a nominal
    /// experiment), in the set's order.
    pub fn run_plants(&self, gains: &Vector) -> Vec<Result<Metrics, RunError>> {
        if self.set.is_single_run() {
            return vec![self.run_member(gains, self.set.members()[0])];
        }
        self.pool.install(|| {
            self.set
                .members()
                .par_iter()
                .map(|&member| self.run_member(gains, member))
                .collect()
        })
    }

    /// One point's result (called from inside the pool).
    fn run_one(&self, gains: &Vector) -> Result<Metrics, RunError> {
        // `install` from a thread of the same pool runs in place.
        self.set.reduce(self.run_plants(gains))
    }

    /// The reduction of one point's runs ([`BatchEvaluator::run_plants`]).
    pub fn worst_case(&self, runs: Vec<Result<Metrics, RunError>>) -> Result<Metrics, RunError> {
        self.set.reduce(runs)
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
