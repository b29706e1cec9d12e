//! The search space of the global methods: the log box of `docs/OPTIMIZER.md` and the penalised
//! objective that CMA-ES ranks.
//!
//! Both methods search `u = ln ζ` inside `[ln lower, ln upper]`, so positivity and `k2 ≥ 1` hold
//! by construction exactly as for the gradient method. CMA-ES samples the whole real line, so
//! its samples are clamped into the box before they are simulated, and the squared distance
//! they were moved is added to their rank value to pull the distribution back inside.

use crate::optimizer::{Evaluation, Problem, Vector, DIM};

/// Added to the violation of an infeasible point, so it ranks after every feasible point: a
/// feasible `J = t_s + ln(max(1, band_ratio))` is at most the stop time plus ~710 (the log of
/// the largest `f64`), far below this for any sensible stop time.
pub const INFEASIBLE: f64 = 1e9;

/// The violation term is capped here, so an infeasible point always ranks before a failed one.
const VIOLATION_CAP: f64 = 1e8;

/// The rank value of a failed run (or one whose numbers are not comparable): last of all.
pub const FAILED: f64 = 2.0 * INFEASIBLE;

/// `J_pen`: `J` when feasible, `INFEASIBLE + min(g, 1e8)` when infeasible (`g` the torque
/// violation `max(r1, r2) − 1`), [`FAILED`] when the run failed.
pub fn penalised(evaluation: &Evaluation, limits: [f64; 2]) -> f64 {
    if evaluation.failed {
        return FAILED;
    }
    if evaluation.is_feasible(limits) {
        let j = evaluation.objective();
        return if j.is_finite() { j } else { FAILED };
    }
    let [r1, r2] = evaluation.ratios(limits);
    let g = r1.max(r2) - 1.0;
    if g.is_nan() {
        FAILED
    } else {
        INFEASIBLE + g.min(VIOLATION_CAP)
    }
}

/// The box `[lo, hi]` in log coordinates, and the same box on `ζ`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LogBox {
    /// `ln lower`.
    pub lo: Vector,
    /// `ln upper`.
    pub hi: Vector,
    lower: Vector,
    upper: Vector,
}

impl LogBox {
    /// The box of a problem.
    pub fn of(problem: &Problem) -> Self {
        Self {
            lo: problem.lower.map(f64::ln),
            hi: problem.upper.map(f64::ln),
            lower: problem.lower,
            upper: problem.upper,
        }
    }

    /// `u` clamped into the box, and the squared distance it moved.
    pub fn clamp(&self, u: &Vector) -> (Vector, f64) {
        let mut inside = *u;
        let mut moved = 0.0;
        for i in 0..DIM {
            inside[i] = u[i].max(self.lo[i]).min(self.hi[i]);
            moved += (u[i] - inside[i]) * (u[i] - inside[i]);
        }
        (inside, moved)
    }

    /// `ζ = exp(u)`, clamped into the box on `ζ` too: `exp(ln 1e3)` can round one ulp above
    /// `1e3`, and a start outside the box would be refused by the gradient method.
    pub fn gains(&self, u: &Vector) -> Vector {
        let mut z = [0.0; DIM];
        for i in 0..DIM {
            z[i] = u[i].exp().max(self.lower[i]).min(self.upper[i]);
        }
        z
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn penalty_ranks_feasible_before_infeasible_before_failed() {
        let limits = [2.0, 2.0];
        let feasible_slow = Evaluation::new(80.0, 1e300, 1.0, 2.0);
        let infeasible_fast = Evaluation::new(1.0, 0.5, 2.0, 2.000_000_1);
        let infeasible_far = Evaluation::new(1.0, 0.5, 1e300, 1.0);
        let failed = Evaluation::failure();
        let values =
            [feasible_slow, infeasible_fast, infeasible_far, failed].map(|e| penalised(&e, limits));
        assert_eq!(values[0], feasible_slow.objective());
        assert!(values[0] < values[1] && values[1] < values[2] && values[2] < values[3]);
        // The limit itself is feasible: the exact `tau_max <= limit` test.
        let on_limit = Evaluation::new(3.0, 0.5, 2.0, 2.0);
        assert_eq!(penalised(&on_limit, limits), 3.0);
    }

    #[test]
    fn clamping_keeps_k2_at_least_one_and_measures_the_move() {
        let space = LogBox::of(&Problem::new([2.0, 8.0, 10.0, 1.0, 1.0], [1.0, 1.0]));
        let (inside, moved) = space.clamp(&[0.0, -2.0, 9.0, 0.0, 0.0]);
        assert_eq!(inside[1], 0.0);
        assert_eq!(inside[2], 1e3f64.ln());
        let expected = 4.0 + (9.0 - 1e3f64.ln()).powi(2);
        assert!((moved - expected).abs() < 1e-12);
        let z = space.gains(&inside);
        assert_eq!(z[1], 1.0);
        assert!(z[2] <= 1e3);
    }
}
