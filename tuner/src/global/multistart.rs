//! Multi-start: seeded random starts around the start point, each a full gradient run, while
//! the budget lasts. Run 0 is the gradient run from the start itself (the reference).
//!
//! Start `k` is drawn from [`SplitMix64`](super::SplitMix64) seeded with the global seed:
//! component `i` is `a_i + U·(b_i − a_i)` in log coordinates, the five uniforms `U` drawn in
//! order `i = 0..4`, with `[a, b]` the box ∩ `[u0 − spread, u0 + spread]`. The draw is
//! specified to the bit so the Python twin starts from exactly the same points.

use super::{GlobalError, Progress, RunKind, RunSummary, Search, Source, Stage};
use crate::optimizer::{Evaluation, Vector, DIM};

/// Gradient runs from random starts until fewer simulations remain than one iteration needs.
pub(super) fn explore<E>(
    search: &mut Search<'_, E>,
    observe: &mut dyn FnMut(&Progress),
) -> Result<(), GlobalError>
where
    E: Fn(&Vector) -> Evaluation + Sync,
{
    let u0 = search.problem.start.map(f64::ln);
    let spread = search.global.spread;
    let (lo, hi) = (search.space.lo, search.space.hi);
    let a: Vector = std::array::from_fn(|i| lo[i].max(u0[i] - spread));
    let b: Vector = std::array::from_fn(|i| hi[i].min(u0[i] + spread));
    let mut rng = super::SplitMix64::new(search.global.seed);
    let mut index = 0;
    while search.remaining() >= search.smallest_useful_run() {
        index += 1;
        let mut u = [0.0; DIM];
        for i in 0..DIM {
            u[i] = a[i] + rng.next_f64() * (b[i] - a[i]);
        }
        let start = search.space.gains(&u);
        let cap = search.remaining();
        let started = search.spent;
        let outcome = search.gradient_run(Stage::Explore, index, start, cap, observe)?;
        search.runs.push(RunSummary {
            kind: RunKind::Start,
            index,
            start,
            population: None,
            steps: outcome.iterations,
            evaluations: search.spent - started,
            stop: outcome.stop.to_string(),
            best: outcome.best,
        });
        if let Some(point) = outcome.best {
            search.offer(Source::Start { index }, point);
        }
    }
    Ok(())
}
