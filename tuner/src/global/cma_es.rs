//! CMA-ES exploration (the maintained `cmaes` crate) in `u = ln ζ`, with IPOP restarts while
//! the budget lasts, then a gradient polish of the best feasible sample.
//!
//! The crate evaluates a generation through rayon inside our pool and collects it by index;
//! its covariance update runs serially (`parallel_update` off, the crate's own advice for
//! determinism) and its random numbers come from its seeded ChaCha generator, so a seed gives
//! the same search on any number of threads.

use std::cmp::Ordering;
use std::sync::Mutex;

use cmaes::{CMAESOptions, DVector};

use super::{penalised, GlobalError, Point, Progress, RunKind, RunSummary, Search, Source, Stage};
use crate::optimizer::{Evaluation, Vector, DIM};

/// Every simulated sample of a generation, as `(gains, result)`.
type Samples = Mutex<Vec<(Vector, Evaluation)>>;

/// CMA-ES within the budget less the polish's share, then the polish.
pub(super) fn explore<E>(
    search: &mut Search<'_, E>,
    observe: &mut dyn FnMut(&Progress),
) -> Result<(), GlobalError>
where
    E: Fn(&Vector) -> Evaluation + Sync,
{
    let budget = search.global.budget;
    let settings = search.settings;
    // The polish usually stops within a few iterations (the best sample sits on a torque
    // limit, where the settling time has a kink); a tenth of the budget covers it.
    let polish_most = 1 + settings.max_iterations * (2 * DIM + settings.line_search_points);
    let cma_budget = budget - (budget / 10).min(polish_most);
    let limits = search.problem.torque_limits;
    let space = search.space;
    let evaluate = search.evaluate;
    let (mean, _) = space.clamp(&search.problem.start.map(f64::ln));

    let mut seeds = super::SplitMix64::new(search.global.seed);
    let mut population = search.global.population;
    let mut best: Option<Point> = None;
    let mut restart = 0;
    while search.spent + population <= cma_budget {
        let seed = seeds.next_u64();
        let samples: Samples = Mutex::new(Vec::with_capacity(population));
        let objective = |x: &DVector<f64>| -> f64 {
            let u: Vector = std::array::from_fn(|i| x[i]);
            let (inside, moved) = space.clamp(&u);
            let gains = space.gains(&inside);
            let evaluation = evaluate(&gains);
            samples
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .push((gains, evaluation));
            penalised(&evaluation, limits) + moved
        };
        let mut cma = CMAESOptions::new(mean.to_vec(), search.global.sigma0)
            .population_size(population)
            .seed(seed)
            .parallel_update(false)
            .tol_fun_hist(search.global.tol_fun_hist)
            .build(objective)
            .map_err(|e| GlobalError::Cmaes(format!("{e:?}")))?;
        let started = search.spent;
        let mut generations = 0;
        let mut run_best: Option<Point> = None;
        let stop = loop {
            if search.spent + population > cma_budget {
                break "budget".to_owned();
            }
            let terminated = search.pool.install(|| cma.next_parallel());
            search.spent += population;
            generations += 1;
            let mut generation =
                std::mem::take(&mut *samples.lock().unwrap_or_else(|e| e.into_inner()));
            // Threads push in any order; sorting by gains makes the choice below order-free.
            generation.sort_by(|a, b| lexicographic(&a.0, &b.0));
            for (gains, evaluation) in generation {
                if evaluation.is_feasible(limits)
                    && run_best.is_none_or(|b| evaluation.objective() < b.evaluation.objective())
                {
                    run_best = Some(Point { gains, evaluation });
                }
            }
            if run_best.is_some_and(|r| {
                best.is_none_or(|b| r.evaluation.objective() < b.evaluation.objective())
            }) {
                best = run_best;
            }
            let current = cma.current_best_individual().map_or(f64::NAN, |i| i.value);
            let extra = best.map(|b| {
                (
                    b.evaluation.objective(),
                    b.evaluation.settling_time,
                    b.gains,
                )
            });
            observe(&search.progress(
                Stage::Explore,
                restart,
                generations,
                search.spent,
                current,
                extra,
            ));
            if let Some(data) = terminated {
                let reasons: Vec<String> = data.reasons.iter().map(|r| r.to_string()).collect();
                break reasons.join("+");
            }
        };
        search.runs.push(RunSummary {
            kind: RunKind::Cmaes,
            index: restart,
            start: space.gains(&mean),
            population: Some(population),
            steps: generations,
            evaluations: search.spent - started,
            stop,
            best: run_best,
        });
        restart += 1;
        population *= 2;
    }

    let Some(best) = best else {
        return Ok(());
    };
    search.offer(Source::Cmaes, best);
    if search.remaining() >= search.smallest_useful_run() {
        let cap = search.remaining();
        let started = search.spent;
        let outcome = search.gradient_run(Stage::Polish, 0, best.gains, cap, observe)?;
        search.runs.push(RunSummary {
            kind: RunKind::Polish,
            index: 0,
            start: best.gains,
            population: None,
            steps: outcome.iterations,
            evaluations: search.spent - started,
            stop: outcome.stop.to_string(),
            best: outcome.best,
        });
        if let Some(point) = outcome.best {
            search.offer(Source::Polish, point);
        }
    }
    Ok(())
}

/// Component by component, with `f64::total_cmp`.
fn lexicographic(a: &Vector, b: &Vector) -> Ordering {
    a.iter()
        .zip(b)
        .map(|(x, y)| x.total_cmp(y))
        .find(|o| o.is_ne())
        .unwrap_or(Ordering::Equal)
}
