//! Global, derivative-free tuning beyond the paper's local gradient descent
//! (`docs/OPTIMIZER.md`, "Global methods"): CMA-ES in log coordinates and a multi-start of the
//! gradient method, both under the same constraints as scheme 1.
//!
//! Like [`crate::optimizer`] this knows nothing about FMUs: it is generic over a per-point
//! evaluation `Fn(&ζ) -> Evaluation + Sync`, run in parallel on a caller's thread pool with every
//! result placed by index, so the thread count never changes a number. Every search starts with
//! the gradient method's own result from the same start as its first candidate and returns the
//! best feasible candidate, so a global method can never do worse than the gradient method.

mod cma_es;
mod multistart;
mod space;
mod splitmix;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::optimizer::{
    self, Evaluation, Iteration, OptimizeError, Outcome, Point, Problem, Settings, Vector, DIM,
};

pub use space::{penalised, LogBox, FAILED, INFEASIBLE};
pub use splitmix::SplitMix64;

/// A global method.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GlobalMethod {
    /// The start point plus seeded random starts, each a full gradient run.
    Multistart,
    /// CMA-ES (the `cmaes` crate) on the penalised objective, then a gradient polish.
    Cmaes,
}

impl GlobalMethod {
    /// Both, in report order.
    pub const ALL: [GlobalMethod; 2] = [GlobalMethod::Multistart, GlobalMethod::Cmaes];

    /// The command-line spelling.
    pub fn name(self) -> &'static str {
        match self {
            GlobalMethod::Multistart => "multistart",
            GlobalMethod::Cmaes => "cmaes",
        }
    }

    /// For people.
    pub fn label(self) -> &'static str {
        match self {
            GlobalMethod::Multistart => "multi-start",
            GlobalMethod::Cmaes => "CMA-ES",
        }
    }
}

impl std::fmt::Display for GlobalMethod {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The settings of the global methods, with the defaults of `docs/OPTIMIZER.md`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GlobalSettings {
    /// Simulations the global search may run beyond the gradient run from the start.
    pub budget: usize,
    /// Seeds every random choice (multi-start points, CMA-ES restarts).
    pub seed: u64,
    /// CMA-ES initial step size `σ0`, in log units (`e^2 ≈ 7.4`: a factor on every gain).
    pub sigma0: f64,
    /// CMA-ES population size `λ` of the first run; each restart doubles it (IPOP).
    pub population: usize,
    /// A CMA-ES run ends (and the next restarts) once its best `J_pen` per generation has
    /// spanned less than this over the last `10 + ⌈30·5/λ⌉` generations (TolFunHist, in s).
    pub tol_fun_hist: f64,
    /// Multi-start points are uniform in the box ∩ `[u0 − spread, u0 + spread]` (log units).
    pub spread: f64,
}

impl Default for GlobalSettings {
    fn default() -> Self {
        Self {
            budget: 3000,
            seed: 1,
            sigma0: 2.0,
            // CMA-ES's default 4 + ⌊3 ln n⌋ for n = 5.
            population: 8,
            // Once a run's best settling time moves by less than 10 ms over ~30 generations it
            // has settled into its basin; restarting (IPOP) then finds better basins far more
            // often than refining the same one (measured over 16 seeds, OPTIMIZER.md).
            tol_fun_hist: 1e-2,
            spread: 1.5,
        }
    }
}

/// Bad input to a global search, or a failure inside it.
#[derive(Debug, Error, PartialEq)]
pub enum GlobalError {
    /// A setting is out of range.
    #[error("global setting {name} = {value} {rule}")]
    BadSetting {
        name: &'static str,
        value: f64,
        rule: &'static str,
    },
    /// A gradient run (the reference, a multi-start run or the polish) failed.
    #[error(transparent)]
    Optimize(#[from] OptimizeError),
    /// The `cmaes` crate refused its options.
    #[error("CMA-ES could not start: {0}")]
    Cmaes(String),
}

/// Checks a settings block.
pub fn check_global_settings(settings: &GlobalSettings) -> Result<(), GlobalError> {
    let bad = |name, value, rule| Err(GlobalError::BadSetting { name, value, rule });
    if settings.budget == 0 {
        return bad(
            "budget",
            0.0,
            "must be at least 1 simulation (the global search runs on top of the gradient run)",
        );
    }
    if !(settings.sigma0 > 0.0 && settings.sigma0.is_normal()) {
        return bad("sigma0", settings.sigma0, "must be positive and finite");
    }
    if settings.population < 2 {
        return bad(
            "population",
            settings.population as f64,
            "must be at least 2",
        );
    }
    if !(settings.spread > 0.0 && settings.spread.is_finite()) {
        return bad("spread", settings.spread, "must be positive and finite");
    }
    Ok(())
}

/// Where a candidate came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Source {
    /// The gradient method from the start (scheme 1).
    Gradient,
    /// Multi-start run `index` (1, 2, …; run 0 is the gradient run from the start).
    Start { index: usize },
    /// The best feasible point CMA-ES sampled.
    Cmaes,
    /// The gradient method started from that point.
    Polish,
}

impl std::fmt::Display for Source {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Source::Gradient => f.write_str("the gradient run from the start"),
            Source::Start { index } => write!(f, "multi-start run {index}"),
            Source::Cmaes => f.write_str("a CMA-ES sample"),
            Source::Polish => f.write_str("the gradient polish of the best CMA-ES sample"),
        }
    }
}

/// A feasible point a search produced.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Candidate {
    pub source: Source,
    pub point: Point,
}

impl Candidate {
    /// The objective `J` it is ranked by.
    pub fn objective(&self) -> f64 {
        self.point.evaluation.objective()
    }
}

/// What a sub-run of a search was.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RunKind {
    /// One CMA-ES run (the first, or an IPOP restart).
    Cmaes,
    /// One multi-start gradient run.
    Start,
    /// The gradient polish of the best CMA-ES point.
    Polish,
}

/// One sub-run of a search, for the report.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunSummary {
    pub kind: RunKind,
    /// CMA-ES restart (0, 1, …), multi-start run (1, 2, …) or 0 for the polish.
    pub index: usize,
    /// Start gains (the CMA-ES mean at the start).
    pub start: Vector,
    /// CMA-ES population size; `None` for gradient runs.
    pub population: Option<usize>,
    /// CMA-ES generations or gradient iterations.
    pub steps: usize,
    pub evaluations: usize,
    /// The gradient stop reason, or the CMA-ES termination reasons (`budget` when it was cut).
    pub stop: String,
    /// Its best feasible point.
    pub best: Option<Point>,
}

/// The result of a global search.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GlobalOutcome {
    pub method: GlobalMethod,
    pub settings: GlobalSettings,
    /// The global scheme: the best candidate, `None` if nothing feasible was found.
    pub best: Option<Candidate>,
    /// Every candidate, the gradient run from the start first, in the order found.
    pub candidates: Vec<Candidate>,
    /// The sub-runs in order.
    pub runs: Vec<RunSummary>,
    /// Simulations of the global search (at most the budget).
    pub evaluations: usize,
    /// Simulations of the gradient run from the start.
    pub reference_evaluations: usize,
}

impl GlobalOutcome {
    /// The reference gradient run and the global search together.
    pub fn total_evaluations(&self) -> usize {
        self.reference_evaluations + self.evaluations
    }
}

/// What the gradient run from the start (scheme 1) contributes to a global search.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reference {
    /// Its final feasible point, if any.
    pub best: Option<Point>,
    /// Its simulations.
    pub evaluations: usize,
}

impl From<&Outcome> for Reference {
    fn from(outcome: &Outcome) -> Self {
        Self {
            best: outcome.best,
            evaluations: outcome.evaluations,
        }
    }
}

/// Which part of a search a progress record belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Stage {
    /// The gradient run from the start (reported by callers that run it themselves).
    Reference,
    /// CMA-ES generations, or the multi-start gradient runs.
    Explore,
    /// The gradient polish of the best CMA-ES point.
    Polish,
}

/// One progress record: after every CMA-ES generation and every gradient iteration.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Progress {
    pub stage: Stage,
    /// CMA-ES restart, multi-start run, or 0.
    pub run: usize,
    /// Generation or iteration within the run.
    pub step: usize,
    /// Simulations of the global search so far.
    pub evaluations: usize,
    pub budget: usize,
    /// This step's value: the gradient iterate's `J`, or the generation's best `J_pen`.
    pub current: f64,
    /// Best feasible `J` so far, the reference included (`+∞` while there is none).
    pub best_objective: f64,
    /// Its settling time (`+∞` while there is none).
    pub best_settling_time: f64,
    /// Its gains.
    pub best_gains: Option<Vector>,
}

/// Runs the gradient method from `problem.start`, then [`explore`] from it.
pub fn search<E, O>(
    method: GlobalMethod,
    problem: &Problem,
    settings: &Settings,
    global: &GlobalSettings,
    pool: &rayon::ThreadPool,
    evaluate: E,
    observe: O,
) -> Result<GlobalOutcome, GlobalError>
where
    E: Fn(&Vector) -> Evaluation + Sync,
    O: FnMut(&Progress),
{
    check_global_settings(global)?;
    let outcome = optimizer::optimize(
        problem,
        settings,
        |points: &[Vector]| batch(pool, &evaluate, points),
        |_: &Iteration| {},
    )?;
    explore(
        method,
        problem,
        settings,
        global,
        &Reference::from(&outcome),
        pool,
        evaluate,
        observe,
    )
}

/// The global search from `problem.start`, given the gradient method's result from there.
///
/// `evaluate` maps gains to a simulation's result and is called from `pool`'s threads;
/// `observe` is called on the caller's thread after every generation and gradient iteration.
#[allow(clippy::too_many_arguments)]
pub fn explore<E, O>(
    method: GlobalMethod,
    problem: &Problem,
    settings: &Settings,
    global: &GlobalSettings,
    reference: &Reference,
    pool: &rayon::ThreadPool,
    evaluate: E,
    mut observe: O,
) -> Result<GlobalOutcome, GlobalError>
where
    E: Fn(&Vector) -> Evaluation + Sync,
    O: FnMut(&Progress),
{
    check_global_settings(global)?;
    optimizer::check_settings(settings)?;
    let mut search = Search {
        problem,
        settings,
        global,
        space: LogBox::of(problem),
        pool,
        evaluate: &evaluate,
        spent: 0,
        candidates: Vec::new(),
        runs: Vec::new(),
    };
    if let Some(point) = reference.best {
        search.offer(Source::Gradient, point);
    }
    match method {
        GlobalMethod::Multistart => multistart::explore(&mut search, &mut observe)?,
        GlobalMethod::Cmaes => cma_es::explore(&mut search, &mut observe)?,
    }
    let best = best_of(&search.candidates);
    Ok(GlobalOutcome {
        method,
        settings: *global,
        best,
        candidates: search.candidates,
        runs: search.runs,
        evaluations: search.spent,
        reference_evaluations: reference.evaluations,
    })
}

/// The first candidate with the smallest `J`: ties go to the earlier one, so the gradient
/// method's own result wins unless something is strictly better.
pub fn best_of(candidates: &[Candidate]) -> Option<Candidate> {
    let mut best: Option<Candidate> = None;
    for c in candidates {
        if best.is_none_or(|b| c.objective() < b.objective()) {
            best = Some(*c);
        }
    }
    best
}

/// A batch on `pool`, results in input order.
fn batch<E>(pool: &rayon::ThreadPool, evaluate: &E, points: &[Vector]) -> Vec<Evaluation>
where
    E: Fn(&Vector) -> Evaluation + Sync,
{
    pool.install(|| points.par_iter().map(evaluate).collect())
}

/// The state a search shares between its stages.
struct Search<'a, E> {
    problem: &'a Problem,
    settings: &'a Settings,
    global: &'a GlobalSettings,
    space: LogBox,
    pool: &'a rayon::ThreadPool,
    evaluate: &'a E,
    /// Simulations of the global search so far.
    spent: usize,
    candidates: Vec<Candidate>,
    runs: Vec<RunSummary>,
}

impl<E: Fn(&Vector) -> Evaluation + Sync> Search<'_, E> {
    fn remaining(&self) -> usize {
        self.global.budget - self.spent
    }

    /// The cost of one gradient iteration plus its start: below this a run cannot move.
    fn smallest_useful_run(&self) -> usize {
        1 + 2 * DIM + self.settings.line_search_points
    }

    /// Adds a feasible point as a candidate (the exact test; anything else is ignored).
    fn offer(&mut self, source: Source, point: Point) {
        if point.evaluation.is_feasible(self.problem.torque_limits) {
            self.candidates.push(Candidate { source, point });
        }
    }

    /// The best candidate so far.
    fn best(&self) -> Option<Candidate> {
        best_of(&self.candidates)
    }

    /// A progress record; `extra` is a feasible point of the running stage that may be better.
    fn progress(
        &self,
        stage: Stage,
        run: usize,
        step: usize,
        evaluations: usize,
        current: f64,
        extra: Option<(f64, f64, Vector)>,
    ) -> Progress {
        let mut best = self.best().map(|c| {
            (
                c.objective(),
                c.point.evaluation.settling_time,
                c.point.gains,
            )
        });
        if let Some(e) = extra {
            if best.is_none_or(|b| e.0 < b.0) {
                best = Some(e);
            }
        }
        Progress {
            stage,
            run,
            step,
            evaluations,
            budget: self.global.budget,
            current,
            best_objective: best.map_or(f64::INFINITY, |b| b.0),
            best_settling_time: best.map_or(f64::INFINITY, |b| b.1),
            best_gains: best.map(|b| b.2),
        }
    }

    /// A gradient run from `start` within `cap` simulations, counted against the budget.
    fn gradient_run(
        &mut self,
        stage: Stage,
        run: usize,
        start: Vector,
        cap: usize,
        observe: &mut dyn FnMut(&Progress),
    ) -> Result<Outcome, GlobalError> {
        let problem = Problem {
            start,
            ..*self.problem
        };
        let (pool, evaluate, spent) = (self.pool, self.evaluate, self.spent);
        let outcome = optimizer::optimize_with_budget(
            &problem,
            self.settings,
            cap,
            |points: &[Vector]| batch(pool, evaluate, points),
            |it: &Iteration| {
                // Phase 2 next means the current point is feasible.
                let extra = (it.phase == 2).then_some((it.objective, it.settling_time, it.gains));
                observe(&self.progress(
                    stage,
                    run,
                    it.iteration,
                    spent + it.evaluations,
                    it.objective,
                    extra,
                ));
            },
        )?;
        self.spent += outcome.evaluations;
        Ok(outcome)
    }
}

#[cfg(test)]
mod tests;
