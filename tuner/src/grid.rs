//! Scheme 2: the best point of the 0.1 grid around scheme 1 that keeps every limit
//! (`docs/OPTIMIZER.md`, "Scheme 2").
//!
//! Like the optimiser, the search knows nothing about FMUs: it asks a batch evaluation
//! function for the objective of grid points, `None` for a point that breaks a limit (or
//! failed), so it can be tested on synthetic objectives. The Python twin
//! (`wmr_fmu.optimizer.grid_scheme2`) follows the same steps and must return the same point.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::optimizer::{OptimizeError, Vector, DIM};

/// A grid point as integer tenths `n`; its gains are `n / 10.0`, computed the same way in
/// both twins, so a grid value is always the double nearest to its decimal.
pub type Tenths = [i64; DIM];

/// At most this many descent moves (each strictly lowers the objective, so the search ends
/// anyway; the cap only bounds the cost).
pub const MAX_MOVES: usize = 1000;

/// The gains of a grid point.
pub fn gains(n: &Tenths) -> Vector {
    n.map(|n| n as f64 / 10.0)
}

/// The grid's bounds in tenths inside the box `[lower, upper]`: every gain at least 0.1 (and
/// `k2 ≥ 1` where the box says so), none above the box.
pub fn bounds(lower: &Vector, upper: &Vector) -> (Tenths, Tenths) {
    let lo = lower.map(|x| ((10.0 * x).ceil() as i64).max(1));
    let hi = upper.map(|x| (10.0 * x).floor() as i64);
    (lo, hi)
}

/// One evaluated grid point.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct GridPoint {
    pub tenths: Tenths,
    pub gains: Vector,
    /// `J`, which is `t_s` on a settled run.
    pub objective: f64,
}

/// Why the descent ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GridStop {
    /// No neighbour keeps the limits with a lower objective.
    LocalOptimum,
    /// [`MAX_MOVES`] moves were made.
    MaxMoves,
    /// No corner keeps the limits: there is no scheme 2.
    Infeasible,
}

impl std::fmt::Display for GridStop {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            GridStop::LocalOptimum => "local_optimum",
            GridStop::MaxMoves => "max_moves",
            GridStop::Infeasible => "infeasible",
        })
    }
}

/// The result of [`search`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GridSearch {
    /// The best point found that keeps every limit; `None` if no corner does.
    pub best: Option<GridPoint>,
    /// The best corner that keeps every limit, where the descent started.
    pub best_corner: Option<GridPoint>,
    /// Distinct floor/ceil corners (32 unless a bound merges some).
    pub corners: usize,
    /// Corners that keep every limit.
    pub feasible_corners: usize,
    /// Descent moves taken.
    pub moves: usize,
    /// Simulations run (every distinct point once).
    pub evaluations: usize,
    pub stop: GridStop,
}

/// The corners around `center`: per gain the tenths `⌊10·ζ⌋` and `⌊10·ζ⌋ + 1`, clamped into
/// `[lo, hi]` (duplicates dropped), combined in lexicographic order (k1 slowest, low first).
pub fn corners(center: &Vector, lo: &Tenths, hi: &Tenths) -> Vec<Tenths> {
    let choices: Vec<Vec<i64>> = (0..DIM)
        .map(|i| {
            let floor = (10.0 * center[i]).floor() as i64;
            let mut c = vec![floor.clamp(lo[i], hi[i])];
            let up = (floor + 1).clamp(lo[i], hi[i]);
            if up != c[0] {
                c.push(up);
            }
            c
        })
        .collect();
    let mut points = vec![[0i64; DIM]];
    for (i, choice) in choices.iter().enumerate() {
        points = points
            .iter()
            .flat_map(|p| {
                choice.iter().map(move |&n| {
                    let mut q = *p;
                    q[i] = n;
                    q
                })
            })
            .collect();
    }
    points
}

/// Whether `(a, na)` beats `(b, nb)`: a lower objective, or the same and smaller tenths.
fn better(a: f64, na: &Tenths, b: f64, nb: &Tenths) -> bool {
    a < b || (a == b && na < nb)
}

/// The grid search around `center` (scheme 1) in the box `[lower, upper]`.
///
/// `evaluate` receives batches of grid gains (the corners, then each move's unseen
/// neighbours) and returns, per point in order, `Some(J)` if the run keeps every limit and
/// `None` if not. The returned point, if any, is one `evaluate` called feasible.
pub fn search<F>(
    center: &Vector,
    lower: &Vector,
    upper: &Vector,
    mut evaluate: F,
) -> Result<GridSearch, OptimizeError>
where
    F: FnMut(&[Vector]) -> Vec<Option<f64>>,
{
    let (lo, hi) = bounds(lower, upper);
    let mut seen: BTreeMap<Tenths, Option<f64>> = BTreeMap::new();
    let mut run = |points: &[Tenths], seen: &mut BTreeMap<Tenths, Option<f64>>| {
        if points.is_empty() {
            return Ok(());
        }
        let batch: Vec<Vector> = points.iter().map(gains).collect();
        let values = evaluate(&batch);
        if values.len() != points.len() {
            return Err(OptimizeError::BatchSize {
                expected: points.len(),
                got: values.len(),
            });
        }
        for (n, value) in points.iter().zip(values) {
            // A NaN objective cannot be ranked: it counts as breaking a limit.
            seen.insert(*n, value.filter(|j| !j.is_nan()));
        }
        Ok(())
    };

    let corner_points = corners(center, &lo, &hi);
    run(&corner_points, &mut seen)?;
    let mut current: Option<(Tenths, f64)> = None;
    let mut feasible_corners = 0;
    for n in &corner_points {
        if let Some(j) = seen[n] {
            feasible_corners += 1;
            if current.is_none_or(|(cn, cj)| better(j, n, cj, &cn)) {
                current = Some((*n, j));
            }
        }
    }
    let Some((mut at, mut objective)) = current else {
        return Ok(GridSearch {
            best: None,
            best_corner: None,
            corners: corner_points.len(),
            feasible_corners,
            moves: 0,
            evaluations: seen.len(),
            stop: GridStop::Infeasible,
        });
    };

    let best_corner = Some(GridPoint {
        tenths: at,
        gains: gains(&at),
        objective,
    });
    let mut moves = 0;
    let stop = loop {
        if moves >= MAX_MOVES {
            break GridStop::MaxMoves;
        }
        // Neighbours in the order i = 0..4, − before +, inside the bounds.
        let mut neighbours = Vec::with_capacity(2 * DIM);
        for i in 0..DIM {
            for delta in [-1, 1] {
                let mut m = at;
                m[i] += delta;
                if (lo[i]..=hi[i]).contains(&m[i]) {
                    neighbours.push(m);
                }
            }
        }
        let unseen: Vec<Tenths> = neighbours
            .iter()
            .filter(|m| !seen.contains_key(*m))
            .copied()
            .collect();
        run(&unseen, &mut seen)?;
        let mut step: Option<(Tenths, f64)> = None;
        for m in &neighbours {
            if let Some(j) = seen[m] {
                if j < objective && step.is_none_or(|(sn, sj)| better(j, m, sj, &sn)) {
                    step = Some((*m, j));
                }
            }
        }
        match step {
            Some((m, j)) => {
                at = m;
                objective = j;
                moves += 1;
            }
            None => break GridStop::LocalOptimum,
        }
    };
    Ok(GridSearch {
        best: Some(GridPoint {
            tenths: at,
            gains: gains(&at),
            objective,
        }),
        best_corner,
        corners: corner_points.len(),
        feasible_corners,
        moves,
        evaluations: seen.len(),
        stop,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optimizer::{round_gains, LOWER, UPPER};

    /// A bowl in the gains with its minimum at `target`, and a "torque" `k1 + ρ1` that must
    /// stay at or below `limit`.
    fn bowl(target: Vector, limit: f64) -> impl Fn(&Vector) -> Option<f64> {
        move |z: &Vector| {
            let j = 1.0
                + z.iter()
                    .zip(&target)
                    .map(|(z, t)| (z - t).powi(2))
                    .sum::<f64>();
            (z[0] + z[3] <= limit).then_some(j)
        }
    }

    fn batch(
        f: &impl Fn(&Vector) -> Option<f64>,
    ) -> impl FnMut(&[Vector]) -> Vec<Option<f64>> + '_ {
        move |p: &[Vector]| p.iter().map(f).collect()
    }

    #[test]
    fn the_corners_are_32_distinct_grid_points_in_lexicographic_order() {
        let (lo, hi) = bounds(&LOWER, &UPPER);
        assert_eq!(lo, [1, 10, 1, 1, 1]);
        assert_eq!(hi, [10_000; DIM]);
        let c = corners(&[2.66, 8.85, 11.5, 0.33, 1.55], &lo, &hi);
        assert_eq!(c.len(), 32);
        assert_eq!(c[0], [26, 88, 115, 3, 15]);
        assert_eq!(c[1], [26, 88, 115, 3, 16]);
        assert_eq!(c[31], [27, 89, 116, 4, 16]);
        assert!(c.windows(2).all(|w| w[0] < w[1]));
        // Scheme 2 as the paper rounds it is always one of them.
        let rounded = round_gains(&[2.66, 8.85, 11.5, 0.33, 1.55]);
        assert!(c.iter().any(|n| gains(n) == rounded));
    }

    #[test]
    fn bounds_merge_corners_and_keep_every_gain_positive_and_k2_at_least_one() {
        let (lo, hi) = bounds(&LOWER, &UPPER);
        // ⌊10·0.04⌋ = 0 is raised to 1 (0.1) and ρ2 = 1000 is the box's top: their corners
        // merge.
        let c = corners(&[0.04, 1.0, 3.0, 2.0, 1000.0], &lo, &hi);
        assert_eq!(c.len(), 8, "{c:?}");
        for n in &c {
            assert!(n[0] == 1 && n[1] >= 10 && n[4] <= 10_000, "{n:?}");
        }
        assert_eq!(
            gains(&[1, 10, 31, 20, 10_000]),
            [0.1, 1.0, 3.1, 2.0, 1000.0]
        );
    }

    #[test]
    fn the_descent_walks_to_the_best_feasible_grid_point() {
        // Unconstrained minimum at [1.23, 4.0, 2.2, 0.5, 0.7]; the limit k1 + ρ1 ≤ 1.5 cuts
        // it off, so the grid optimum lies on k1 + ρ1 = 1.5 (k1 = 1.1, ρ1 = 0.4), many moves
        // away from the corners.
        let target = [1.23, 4.0, 2.2, 0.5, 0.7];
        let f = bowl(target, 1.5);
        let result = search(&[0.64, 3.61, 1.55, 0.22, 1.02], &LOWER, &UPPER, batch(&f)).unwrap();
        let best = result.best.unwrap();
        // Brute force over the neighbourhood of the target in tenths.
        let mut expected: Option<(Tenths, f64)> = None;
        for k1 in 1..30 {
            for rho1 in 1..30 {
                let n = [k1, 40, 22, rho1, 7];
                if let Some(j) = f(&gains(&n)) {
                    if expected.is_none_or(|(en, ej)| better(j, &n, ej, &en)) {
                        expected = Some((n, j));
                    }
                }
            }
        }
        let (n, j) = expected.unwrap();
        assert_eq!(n, [11, 40, 22, 4, 7]);
        assert_eq!(best.tenths, n);
        assert_eq!(best.objective, j);
        assert_eq!(best.gains, gains(&n));
        assert!(f(&best.gains).is_some());
        assert_eq!(result.stop, GridStop::LocalOptimum);
        assert!(result.moves > 5, "{result:?}");
        assert_eq!(result.corners, 32);
    }

    #[test]
    fn it_never_returns_a_point_that_breaks_a_limit() {
        // Only k1 = 1.0, ρ1 = 0.9 keeps the limit; the unconstrained optimum lies beyond it.
        let f = bowl([3.0, 8.0, 10.0, 3.0, 1.0], 1.95);
        let mut asked = Vec::new();
        let result = search(
            &[1.05, 8.0, 10.0, 0.95, 1.0],
            &LOWER,
            &UPPER,
            |p: &[Vector]| {
                asked.extend_from_slice(p);
                p.iter().map(&f).collect()
            },
        )
        .unwrap();
        assert_eq!(result.feasible_corners, 8, "{result:?}");
        let best = result.best.unwrap();
        assert!(best.gains[0] + best.gains[3] <= 2.0, "{best:?}");
        // No point is simulated twice, and the count says so.
        let mut distinct = asked.clone();
        distinct.sort_by(|a, b| a.partial_cmp(b).unwrap());
        distinct.dedup();
        assert_eq!(distinct.len(), asked.len());
        assert_eq!(result.evaluations, asked.len());
    }

    #[test]
    fn no_feasible_corner_means_no_scheme_2() {
        let f = bowl([3.0, 8.0, 10.0, 3.0, 1.0], 0.5);
        let result = search(&[2.0, 8.0, 10.0, 1.0, 1.0], &LOWER, &UPPER, batch(&f)).unwrap();
        assert_eq!(result.best, None);
        assert_eq!(result.stop, GridStop::Infeasible);
        assert_eq!(result.evaluations, 32);
    }

    #[test]
    fn ties_go_to_the_lexicographically_smallest_tenths() {
        // Every corner ties (J = 0), so the smallest is the start; from it, k1 − 0.1 and
        // k3 − 0.1 tie at J = −1 and k1's move, the smaller tenths, is taken; then taking the
        // other as well gives J = 0 again, so the search ends on k1 = 1.9, k3 = 3.0.
        let tie = |z: &Vector| {
            let n = z.map(|x| (10.0 * x).round() as i64);
            Some(if (n[0] == 19) != (n[2] == 29) {
                -1.0
            } else {
                0.0
            })
        };
        let result = search(&[2.0, 1.0, 3.0, 1.0, 1.0], &LOWER, &UPPER, batch(&tie)).unwrap();
        assert_eq!(result.feasible_corners, 32);
        assert_eq!(result.best.unwrap().tenths, [19, 10, 30, 10, 10]);
        assert_eq!(result.moves, 1);
        assert_eq!(result.stop, GridStop::LocalOptimum);
    }

    #[test]
    fn when_rounding_keeps_the_limits_the_search_is_never_worse() {
        let f = bowl([1.23, 4.0, 2.2, 0.5, 0.7], 1.5);
        for center in [
            [1.04, 4.05, 2.16, 0.41, 0.74],
            [0.33, 3.96, 2.24, 1.1, 0.65],
            [1.1, 4.0, 2.2, 0.4, 0.7],
        ] {
            let rounded = f(&round_gains(&center)).expect("a feasible rounding");
            let best = search(&center, &LOWER, &UPPER, batch(&f))
                .unwrap()
                .best
                .unwrap();
            assert!(
                best.objective <= rounded,
                "{center:?}: {best:?} vs {rounded}"
            );
        }
    }

    #[test]
    fn a_wrong_batch_size_is_an_error() {
        let err = search(
            &[2.0, 8.0, 10.0, 1.0, 1.0],
            &LOWER,
            &UPPER,
            |_: &[Vector]| vec![Some(1.0)],
        )
        .unwrap_err();
        assert_eq!(
            err,
            OptimizeError::BatchSize {
                expected: 32,
                got: 1
            }
        );
    }
}
