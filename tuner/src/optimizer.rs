//! Algorithm 1 of the paper exactly as made precise in `docs/OPTIMIZER.md`.
//!
//! The optimiser knows nothing about FMUs: it is generic over a batch evaluation function
//! `FnMut(&[[f64; 5]]) -> Vec<Evaluation>` that maps gain vectors `ζ` to simulation results,
//! so it can be tested on analytic functions. The Python driver implements the same document
//! and must reach the same numbers, so this file follows it operation for operation: the order
//! of evaluation, every clamp, the line-search batch, the Gram–Schmidt order and the rounding
//! rule. Vector reductions (dot products, norms, maxima) run left to right from index 0.
//! Where the document leaves a choice open, the comment at that spot says which was taken.

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Number of decision variables `ζ = [k1, k2, k3, ρ1, ρ2]`.
pub const DIM: usize = 5;

/// One point in gain space (or in its log coordinates).
pub type Vector = [f64; DIM];

/// Lower end of the box on `ζ`: all gains `≥ 1e-3`, and `k2 ≥ 1` (MODEL.md §4).
pub const LOWER: Vector = [1e-3, 1.0, 1e-3, 1e-3, 1e-3];

/// Upper end of the box on `ζ`.
pub const UPPER: Vector = [1e3; DIM];

/// Below this norm a constraint gradient is taken to lie in the span of the basis already built.
const GRAM_SCHMIDT_EPS: f64 = 1e-12;

/// The tunable settings of the algorithm, with the defaults of `docs/OPTIMIZER.md`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Settings {
    /// Central-difference step `h` in log coordinates.
    pub fd_step: f64,
    /// A constraint with ratio `r ≥ 1 − η` is near-active.
    pub active_margin: f64,
    /// Trial step lengths per line search: `s, s/2, …, s/2^(n−1)`.
    pub line_search_points: usize,
    /// Armijo constant `c`.
    pub armijo: f64,
    /// Initial step length `s0`.
    pub s0: f64,
    /// Largest step length `s_max`.
    pub s_max: f64,
    /// The search stops once the step length falls below `s_min`.
    pub s_min: f64,
    /// Iteration budget: each iteration is one accepted step or one shrink.
    pub max_iterations: usize,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            fd_step: 1e-3,
            active_margin: 1e-3,
            line_search_points: 4,
            armijo: 1e-4,
            s0: 0.1,
            s_max: 1.0,
            s_min: 1e-4,
            max_iterations: 100,
        }
    }
}

/// What one simulation reported, as far as the optimiser is concerned.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    /// Any FMI call failed or the run diverged (`fmi2Discard`, `fmi3Discard`).
    pub failed: bool,
    /// `metrics.settling_time` (the stop time when unsettled).
    pub settling_time: f64,
    /// `metrics.band_ratio`: `≤ 1` once every error is inside its band.
    pub band_ratio: f64,
    /// `metrics.tau1_max`, the peak `|τ1|` of the run.
    pub tau1_max: f64,
    /// `metrics.tau2_max`, the peak `|τ2|` of the run.
    pub tau2_max: f64,
}

impl Evaluation {
    /// A successful run.
    pub fn new(settling_time: f64, band_ratio: f64, tau1_max: f64, tau2_max: f64) -> Self {
        Self {
            failed: false,
            settling_time,
            band_ratio,
            tau1_max,
            tau2_max,
        }
    }

    /// A failed run: infinite objective and torques, so it is never accepted.
    pub fn failure() -> Self {
        Self {
            failed: true,
            settling_time: f64::INFINITY,
            band_ratio: f64::INFINITY,
            tau1_max: f64::INFINITY,
            tau2_max: f64::INFINITY,
        }
    }

    /// `J = t_s + ln(max(1, band_ratio))`, `+∞` for a failed run.
    pub fn objective(&self) -> f64 {
        if self.failed {
            f64::INFINITY
        } else {
            // The log term keeps a slope towards settling while t_s is pinned at the stop time.
            self.settling_time + self.band_ratio.max(1.0).ln()
        }
    }

    /// Torque ratios `r_j = tau_j_max / τjm`; `+∞` for a failed run.
    pub fn ratios(&self, limits: [f64; 2]) -> [f64; 2] {
        if self.failed {
            [f64::INFINITY; 2]
        } else {
            [self.tau1_max / limits[0], self.tau2_max / limits[1]]
        }
    }

    /// Not failed and both peaks within their limits, compared directly (no tolerance).
    pub fn is_feasible(&self, limits: [f64; 2]) -> bool {
        !self.failed && self.tau1_max <= limits[0] && self.tau2_max <= limits[1]
    }
}

/// The problem: where to start and which torque limits to keep.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Problem {
    /// Start gains `ζ0` (the paper's defaults in every study).
    pub start: Vector,
    /// `[τ1m, τ2m]`.
    pub torque_limits: [f64; 2],
    /// Lower end of the box on `ζ`.
    pub lower: Vector,
    /// Upper end of the box on `ζ`.
    pub upper: Vector,
}

impl Problem {
    /// A problem with the box of `docs/OPTIMIZER.md`.
    pub fn new(start: Vector, torque_limits: [f64; 2]) -> Self {
        Self {
            start,
            torque_limits,
            lower: LOWER,
            upper: UPPER,
        }
    }
}

/// Which phase an iteration ran in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    /// Phase 1: the current point violates a torque limit; descend the larger ratio.
    Restore,
    /// Phase 2: the current point is feasible; descend `J` along the near-active constraints.
    Descend,
}

impl Phase {
    /// The phase number used in the document and the logs.
    pub fn number(self) -> u8 {
        match self {
            Phase::Restore => 1,
            Phase::Descend => 2,
        }
    }
}

/// What an iteration record describes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Event {
    /// The start point (iteration 0).
    Start,
    /// A trial step was accepted.
    Step,
    /// No trial was acceptable; the step length was shrunk.
    Shrink,
}

/// One line of the iteration log: the state after the iteration.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Iteration {
    /// 0 for the start point, then 1, 2, …
    pub iteration: usize,
    /// Phase the next iteration runs in.
    pub phase: u8,
    /// What happened.
    pub event: Event,
    /// Current gains `ζ = exp(u)`.
    pub gains: Vector,
    /// Objective `J` at the current point.
    pub objective: f64,
    /// Settling time at the current point.
    pub settling_time: f64,
    /// Torque ratio `r1` at the current point.
    pub r1: f64,
    /// Torque ratio `r2` at the current point.
    pub r2: f64,
    /// Step length `s` the next iteration starts from.
    pub step: f64,
    /// Simulations run so far.
    pub evaluations: usize,
}

/// Why the search ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// The projected direction vanished.
    Stationary,
    /// Phase 2 shrank the step below `s_min`.
    Converged,
    /// Phase 1 shrank the step below `s_min` without reaching a feasible point.
    Infeasible,
    /// The iteration budget ran out.
    MaxIterations,
    /// The next iteration would have exceeded the evaluation cap of [`optimize_with_budget`].
    Budget,
}

impl std::fmt::Display for StopReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            StopReason::Stationary => "stationary",
            StopReason::Converged => "converged",
            StopReason::Infeasible => "infeasible",
            StopReason::MaxIterations => "max_iterations",
            StopReason::Budget => "budget",
        })
    }
}

/// A point the optimiser evaluated.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Point {
    /// Gains `ζ = exp(u)`, at full precision.
    pub gains: Vector,
    /// The simulation's result there.
    pub evaluation: Evaluation,
}

/// The result of a search.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    /// Why it stopped.
    pub stop: StopReason,
    /// The start point.
    pub start: Point,
    /// The final point (feasible or not).
    pub last: Point,
    /// Scheme 1: the final point if it is feasible, which it always is after phase 1.
    pub best: Option<Point>,
    /// Iterations run.
    pub iterations: usize,
    /// Simulations run, the start included.
    pub evaluations: usize,
}

/// Bad input to [`optimize`].
#[derive(Debug, Error, PartialEq)]
pub enum OptimizeError {
    /// The start point is outside the box.
    #[error("start gain {index} = {value} is outside its box [{lower}, {upper}]")]
    StartOutsideBox {
        index: usize,
        value: f64,
        lower: f64,
        upper: f64,
    },
    /// A setting is out of range.
    #[error("optimizer setting {name} = {value} {rule}")]
    BadSetting {
        name: &'static str,
        value: f64,
        rule: &'static str,
    },
    /// The evaluation function returned the wrong number of results.
    #[error("the evaluation function returned {got} results for {expected} points")]
    BatchSize { expected: usize, got: usize },
    /// [`optimize_with_budget`] was given no evaluation at all.
    #[error("the evaluation cap must allow at least the start point (got 0)")]
    ZeroBudget,
}

/// Checks a settings block; the same rules the config validation reports with field names.
pub fn check_settings(settings: &Settings) -> Result<(), OptimizeError> {
    let bad = |name, value, rule| Err(OptimizeError::BadSetting { name, value, rule });
    if !(settings.fd_step > 0.0 && settings.fd_step.is_finite()) {
        return bad("fd_step", settings.fd_step, "must be positive and finite");
    }
    if !(0.0..1.0).contains(&settings.active_margin) {
        return bad("active_margin", settings.active_margin, "must be in [0, 1)");
    }
    if !(1..=16).contains(&settings.line_search_points) {
        return bad(
            "line_search_points",
            settings.line_search_points as f64,
            "must be in 1..=16",
        );
    }
    if !(settings.armijo > 0.0 && settings.armijo < 1.0) {
        return bad("armijo", settings.armijo, "must be in (0, 1)");
    }
    if !(settings.s_min > 0.0 && settings.s_min.is_finite()) {
        return bad("s_min", settings.s_min, "must be positive and finite");
    }
    if !(settings.s0 > settings.s_min && settings.s0.is_finite()) {
        return bad("s0", settings.s0, "must be finite and above s_min");
    }
    if !(settings.s_max >= settings.s0 && settings.s_max.is_finite()) {
        return bad("s_max", settings.s_max, "must be finite and at least s0");
    }
    Ok(())
}

/// A point in log coordinates together with what its simulation reported.
#[derive(Clone, Copy, Debug)]
struct Probe {
    u: Vector,
    /// The gains simulated: `exp(u)` clamped into the box on `ζ` too.
    gains: Vector,
    evaluation: Evaluation,
    objective: f64,
    ratios: [f64; 2],
    feasible: bool,
}

impl Probe {
    /// Violation `g = max(r1, r2) − 1`.
    fn violation(&self) -> f64 {
        self.ratios[0].max(self.ratios[1]) - 1.0
    }

    fn point(&self) -> Point {
        Point {
            gains: self.gains,
            evaluation: self.evaluation,
        }
    }
}

/// Central-difference gradients of `J`, `r1` and `r2` in log coordinates.
#[derive(Clone, Copy, Debug)]
struct Gradients {
    objective: Vector,
    ratios: [Vector; 2],
}

/// The evaluation function plus the running count of simulations.
struct Evaluator<F> {
    evaluate: F,
    limits: [f64; 2],
    count: usize,
    /// Evaluation cap ([`optimize_with_budget`]); `usize::MAX` for [`optimize`].
    cap: usize,
    /// The box on `ζ`, which `exp(ln upper)` may leave by one ulp.
    lower: Vector,
    upper: Vector,
}

impl<F: FnMut(&[Vector]) -> Vec<Evaluation>> Evaluator<F> {
    /// Whether `n` more evaluations stay within the cap.
    fn affords(&self, n: usize) -> bool {
        n <= self.cap - self.count
    }

    /// Evaluates points given in log coordinates, as one batch, results in input order.
    fn batch(&mut self, us: &[Vector]) -> Result<Vec<Probe>, OptimizeError> {
        let gains: Vec<Vector> = us
            .iter()
            .map(|u| std::array::from_fn(|i| clamp(u[i].exp(), self.lower[i], self.upper[i])))
            .collect();
        let evaluations = (self.evaluate)(&gains);
        if evaluations.len() != us.len() {
            return Err(OptimizeError::BatchSize {
                expected: us.len(),
                got: evaluations.len(),
            });
        }
        self.count += us.len();
        Ok(us
            .iter()
            .zip(gains)
            .zip(evaluations)
            .map(|((u, gains), evaluation)| Probe {
                u: *u,
                gains,
                evaluation,
                objective: evaluation.objective(),
                ratios: evaluation.ratios(self.limits),
                feasible: evaluation.is_feasible(self.limits),
            })
            .collect())
    }
}

/// Runs Algorithm 1 from `problem.start`.
///
/// `evaluate` receives batches of gain vectors (10 for a gradient, `line_search_points` for a
/// line search, 1 for the start) and must return one [`Evaluation`] per point, in order.
/// `observe` is called with the start point and after every iteration.
pub fn optimize<F, O>(
    problem: &Problem,
    settings: &Settings,
    evaluate: F,
    observe: O,
) -> Result<Outcome, OptimizeError>
where
    F: FnMut(&[Vector]) -> Vec<Evaluation>,
    O: FnMut(&Iteration),
{
    run_capped(problem, settings, usize::MAX, evaluate, observe)
}

/// [`optimize`] with at most `max_evaluations` simulations, the start included.
///
/// The search is exactly [`optimize`]'s until the next iteration's batches (a gradient when one
/// is due, then a line search) would go past the cap; it then stops with
/// [`StopReason::Budget`] before evaluating them, so no evaluation is wasted on an iteration
/// that cannot finish. The global methods run their gradient searches through this.
pub fn optimize_with_budget<F, O>(
    problem: &Problem,
    settings: &Settings,
    max_evaluations: usize,
    evaluate: F,
    observe: O,
) -> Result<Outcome, OptimizeError>
where
    F: FnMut(&[Vector]) -> Vec<Evaluation>,
    O: FnMut(&Iteration),
{
    if max_evaluations == 0 {
        return Err(OptimizeError::ZeroBudget);
    }
    run_capped(problem, settings, max_evaluations, evaluate, observe)
}

/// The body of [`optimize`] and [`optimize_with_budget`]; `cap = usize::MAX` never binds.
fn run_capped<F, O>(
    problem: &Problem,
    settings: &Settings,
    cap: usize,
    evaluate: F,
    mut observe: O,
) -> Result<Outcome, OptimizeError>
where
    F: FnMut(&[Vector]) -> Vec<Evaluation>,
    O: FnMut(&Iteration),
{
    check_settings(settings)?;
    for i in 0..DIM {
        let value = problem.start[i];
        if !(value >= problem.lower[i] && value <= problem.upper[i]) {
            return Err(OptimizeError::StartOutsideBox {
                index: i,
                value,
                lower: problem.lower[i],
                upper: problem.upper[i],
            });
        }
    }
    let lo = problem.lower.map(f64::ln);
    let hi = problem.upper.map(f64::ln);
    let mut evaluator = Evaluator {
        evaluate,
        limits: problem.torque_limits,
        count: 0,
        cap,
        lower: problem.lower,
        upper: problem.upper,
    };

    let mut current = evaluator.batch(&[problem.start.map(f64::ln)])?[0];
    let start = current.point();
    let mut phase = if current.feasible {
        Phase::Descend
    } else {
        Phase::Restore
    };
    let mut s = settings.s0;
    let record = |iteration, phase: Phase, event, probe: &Probe, step, evaluations| Iteration {
        iteration,
        phase: phase.number(),
        event,
        gains: probe.gains,
        objective: probe.objective,
        settling_time: probe.evaluation.settling_time,
        r1: probe.ratios[0],
        r2: probe.ratios[1],
        step,
        evaluations,
    };
    observe(&record(
        0,
        phase,
        Event::Start,
        &current,
        s,
        evaluator.count,
    ));

    // The gradient belongs to the current point: it is recomputed only after a step is taken.
    let mut gradients: Option<Gradients> = None;
    let mut iteration = 0;
    let stop = loop {
        if iteration >= settings.max_iterations {
            break StopReason::MaxIterations;
        }
        let due = if gradients.is_some() { 0 } else { 2 * DIM };
        if !evaluator.affords(due + settings.line_search_points) {
            break StopReason::Budget;
        }
        let grad = match gradients {
            Some(grad) => grad,
            None => {
                let grad = gradients_at(&current, settings.fd_step, &lo, &hi, &mut evaluator)?;
                gradients = Some(grad);
                grad
            }
        };
        let mut d = match phase {
            Phase::Restore => restore_direction(&current, &grad),
            Phase::Descend => descend_direction(&current, &grad, settings.active_margin),
        };
        for i in 0..DIM {
            let at_lower = current.u[i] <= lo[i] && d[i] < 0.0;
            let at_upper = current.u[i] >= hi[i] && d[i] > 0.0;
            if at_lower || at_upper {
                d[i] = 0.0;
            }
        }
        let scale = max_abs(&d);
        if scale == 0.0 {
            break StopReason::Stationary;
        }
        // Normalised by the largest component, so a step s changes no gain by more than e^s.
        let direction = d.map(|x| x / scale);

        let steps: Vec<f64> = (0..settings.line_search_points)
            .map(|t| s / f64::from(1u32 << t))
            .collect();
        let trials: Vec<Vector> = steps
            .iter()
            .map(|&step| {
                let mut u = [0.0; DIM];
                for i in 0..DIM {
                    u[i] = clamp(current.u[i] + step * direction[i], lo[i], hi[i]);
                }
                u
            })
            .collect();
        let probes = evaluator.batch(&trials)?;
        let slope = dot(&grad.objective.map(|x| -x), &direction);
        let taken = probes
            .iter()
            .zip(&steps)
            .position(|(probe, &step)| match phase {
                Phase::Restore => probe.feasible || probe.violation() < current.violation(),
                Phase::Descend => {
                    probe.feasible
                        && probe.objective < current.objective - settings.armijo * step * slope
                }
            });
        iteration += 1;

        match taken {
            Some(t) => {
                current = probes[t];
                gradients = None;
                if phase == Phase::Restore && current.feasible {
                    phase = Phase::Descend;
                    s = settings.s0;
                } else {
                    s = (2.0 * steps[t]).min(settings.s_max);
                }
                observe(&record(
                    iteration,
                    phase,
                    Event::Step,
                    &current,
                    s,
                    evaluator.count,
                ));
            }
            None => {
                // Continue the halving sequence where the batch left off (s/16 for 4 points).
                s /= f64::from(1u32 << settings.line_search_points);
                observe(&record(
                    iteration,
                    phase,
                    Event::Shrink,
                    &current,
                    s,
                    evaluator.count,
                ));
                if s < settings.s_min {
                    break match phase {
                        Phase::Descend => StopReason::Converged,
                        Phase::Restore => StopReason::Infeasible,
                    };
                }
            }
        }
    };

    let last = current.point();
    Ok(Outcome {
        stop,
        start,
        last,
        best: current.feasible.then_some(last),
        iterations: iteration,
        evaluations: evaluator.count,
    })
}

/// Scheme 2: each gain rounded to one decimal, half away from zero, and at least 0.1.
pub fn round_gains(gains: &Vector) -> Vector {
    gains.map(|z| {
        let rounded = (10.0 * z + 0.5).floor() / 10.0;
        if rounded == 0.0 {
            0.1
        } else {
            rounded
        }
    })
}

/// The 10 central-difference evaluations, in the order `i = 0..4`, `+` before `−`.
fn gradients_at<F: FnMut(&[Vector]) -> Vec<Evaluation>>(
    current: &Probe,
    h: f64,
    lo: &Vector,
    hi: &Vector,
    evaluator: &mut Evaluator<F>,
) -> Result<Gradients, OptimizeError> {
    let mut points = Vec::with_capacity(2 * DIM);
    for i in 0..DIM {
        let mut plus = current.u;
        plus[i] = clamp(current.u[i] + h, lo[i], hi[i]);
        let mut minus = current.u;
        minus[i] = clamp(current.u[i] - h, lo[i], hi[i]);
        points.push(plus);
        points.push(minus);
    }
    let probes = evaluator.batch(&points)?;
    let mut grad = Gradients {
        objective: [0.0; DIM],
        ratios: [[0.0; DIM]; 2],
    };
    for i in 0..DIM {
        let (plus, minus) = (&probes[2 * i], &probes[2 * i + 1]);
        let denominator = plus.u[i] - minus.u[i];
        grad.objective[i] = difference(plus.objective, minus.objective, denominator);
        for j in 0..2 {
            grad.ratios[j][i] = difference(plus.ratios[j], minus.ratios[j], denominator);
        }
    }
    Ok(grad)
}

/// `(f⁺ − f⁻) / Δ`, or 0 when a value is not finite or `Δ = 0`.
fn difference(plus: f64, minus: f64, denominator: f64) -> f64 {
    if !plus.is_finite() || !minus.is_finite() || denominator == 0.0 {
        0.0
    } else {
        (plus - minus) / denominator
    }
}

/// Phase 1: `−∇r_k` for the constraint with the larger ratio (`k = 1` on a tie).
fn restore_direction(current: &Probe, grad: &Gradients) -> Vector {
    let k = if current.ratios[1] > current.ratios[0] {
        1
    } else {
        0
    };
    grad.ratios[k].map(|x| -x)
}

/// Phase 2: `−∇J` with the components along near-active, opposing constraints removed.
fn descend_direction(current: &Probe, grad: &Gradients, margin: f64) -> Vector {
    let d = grad.objective.map(|x| -x);
    let mut basis: Vec<Vector> = Vec::with_capacity(2);
    for j in 0..2 {
        if current.ratios[j] >= 1.0 - margin && dot(&d, &grad.ratios[j]) > 0.0 {
            let mut w = grad.ratios[j];
            for b in &basis {
                let c = dot(&w, b);
                for i in 0..DIM {
                    w[i] -= c * b[i];
                }
            }
            let norm = dot(&w, &w).sqrt();
            if norm > GRAM_SCHMIDT_EPS {
                basis.push(w.map(|x| x / norm));
            }
        }
    }
    // `d ← d − Σ_b (d·b) b`: every coefficient is taken from the unprojected d, as the formula
    // reads; the subtraction then runs over the basis in order.
    let coefficients: Vec<f64> = basis.iter().map(|b| dot(&d, b)).collect();
    let mut projected = d;
    for (b, c) in basis.iter().zip(coefficients) {
        for i in 0..DIM {
            projected[i] -= c * b[i];
        }
    }
    projected
}

fn clamp(x: f64, lo: f64, hi: f64) -> f64 {
    x.max(lo).min(hi)
}

fn dot(a: &Vector, b: &Vector) -> f64 {
    let mut sum = 0.0;
    for i in 0..DIM {
        sum += a[i] * b[i];
    }
    sum
}

fn max_abs(v: &Vector) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An analytic stand-in for the FMU: `J` is a bowl in log coordinates with its free
    /// minimum at `target`, and `tau1 = a·k1·ρ1`, `tau2 = b·k3` grow with the gains, so the
    /// free minimum violates the torque limits whenever `a·target_k1·target_ρ1 > limit`.
    /// `Σ (ln z_i − ln t_i)²`.
    fn log_distance(z: &Vector, target: &Vector) -> f64 {
        z.iter()
            .zip(target)
            .map(|(z, t)| (z.ln() - t.ln()).powi(2))
            .sum()
    }

    /// Largest `|ln(a_i / b_i)|`.
    fn max_log_ratio(a: &Vector, b: &Vector) -> f64 {
        a.iter()
            .zip(b)
            .fold(0.0, |m, (a, b)| m.max((a / b).ln().abs()))
    }

    struct Bowl {
        target: Vector,
        a: f64,
        b: f64,
    }

    impl Bowl {
        fn evaluate(&self, z: &Vector) -> Evaluation {
            let j = 1.0 + log_distance(z, &self.target);
            Evaluation::new(j, 1.0, self.a * z[0] * z[3], self.b * z[2])
        }

        fn batch(&self, points: &[Vector]) -> Vec<Evaluation> {
            points.iter().map(|z| self.evaluate(z)).collect()
        }
    }

    fn run(bowl: &Bowl, start: Vector, limits: [f64; 2], settings: &Settings) -> Outcome {
        optimize(
            &Problem::new(start, limits),
            settings,
            |p: &[Vector]| bowl.batch(p),
            |_: &Iteration| {},
        )
        .unwrap()
    }

    #[test]
    fn unconstrained_minimum_is_found() {
        let bowl = Bowl {
            target: [3.0, 5.0, 12.0, 0.5, 2.0],
            a: 0.0,
            b: 0.0,
        };
        let settings = Settings {
            max_iterations: 500,
            ..Settings::default()
        };
        let outcome = run(&bowl, [2.0, 8.0, 10.0, 1.0, 1.0], [1.0, 1.0], &settings);
        let best = outcome.best.unwrap();
        let error = max_log_ratio(&best.gains, &bowl.target);
        assert!(error < 1e-2, "{:?} vs {:?}", best.gains, bowl.target);
        assert!(matches!(
            outcome.stop,
            StopReason::Converged | StopReason::Stationary
        ));
    }

    /// The bowl of [`Bowl`] with `τ1 = ½(k1 + ρ1)`: its free minimum (k1 = 4, ρ1 = 2) needs
    /// τ1 = 3 > 2, so the constrained minimum lies on `k1 + ρ1 = 4`, a curved surface in log
    /// coordinates. Returns the evaluation function and the constrained optimum `(k1, J)`.
    fn curved_problem() -> (impl Fn(&Vector) -> Evaluation, f64, f64) {
        let target: Vector = [4.0, 3.0, 10.0, 2.0, 1.5];
        let evaluate = move |z: &Vector| {
            let j = 1.0 + log_distance(z, &target);
            Evaluation::new(j, 1.0, 0.5 * (z[0] + z[3]), 0.0)
        };
        // On the boundary ρ1 = 4 − k1; golden-section search for the best k1.
        let on_boundary = |k1: f64| {
            let (a, b) = ((k1 / 4.0).ln(), ((4.0 - k1) / 2.0).ln());
            1.0 + a * a + b * b
        };
        let (mut lo, mut hi) = (0.01, 3.99);
        for _ in 0..200 {
            let (m1, m2) = (lo + 0.382 * (hi - lo), lo + 0.618 * (hi - lo));
            if on_boundary(m1) < on_boundary(m2) {
                hi = m2;
            } else {
                lo = m1;
            }
        }
        (evaluate, lo, on_boundary(lo))
    }

    #[test]
    fn constrained_minimum_on_the_torque_boundary_is_found() {
        let (evaluate, k1, j_opt) = curved_problem();
        let limits = [2.0, 1.0];
        // A narrow near-active band lets the search walk up to the boundary (see the next test).
        let settings = Settings {
            active_margin: 1e-3,
            max_iterations: 300,
            ..Settings::default()
        };
        let outcome = optimize(
            &Problem::new([1.0, 1.5, 10.0, 1.0, 1.0], limits),
            &settings,
            |p: &[Vector]| p.iter().map(&evaluate).collect(),
            |_: &Iteration| {},
        )
        .unwrap();
        let best = outcome.best.expect("a feasible point");
        assert!(best.evaluation.tau1_max <= limits[0]);
        assert!(best.evaluation.tau1_max / limits[0] > 0.999);
        assert!(
            best.evaluation.settling_time - j_opt < 1e-3,
            "J = {}",
            best.evaluation.settling_time
        );
        let expected = [k1, 3.0, 10.0, 4.0 - k1, 1.5];
        let error = max_log_ratio(&best.gains, &expected);
        assert!(error < 5e-3, "{:?} vs {expected:?}", best.gains);
    }

    #[test]
    fn default_margin_reaches_the_boundary_feasibly() {
        // With the default η = 1e-3 the projection only engages next to the boundary, so the
        // search ends on it (but never beyond it) close to the constrained optimum.
        let (evaluate, _, j_opt) = curved_problem();
        let limits = [2.0, 1.0];
        let outcome = optimize(
            &Problem::new([1.0, 1.5, 10.0, 1.0, 1.0], limits),
            &Settings::default(),
            |p: &[Vector]| p.iter().map(&evaluate).collect(),
            |_: &Iteration| {},
        )
        .unwrap();
        let best = outcome.best.unwrap();
        let r1 = best.evaluation.tau1_max / limits[0];
        assert!((0.99..=1.0).contains(&r1), "r1 = {r1}");
        let j = best.evaluation.settling_time;
        assert!(j < outcome.start.evaluation.settling_time);
        assert!(j - j_opt < 0.02, "J = {j}, optimum {j_opt}");
    }

    #[test]
    fn infeasible_start_is_restored_then_optimised() {
        let bowl = Bowl {
            target: [4.0, 3.0, 10.0, 2.0, 1.5],
            a: 0.5,
            b: 0.0,
        };
        let limits = [2.0, 1.0];
        let mut phases = Vec::new();
        let outcome = optimize(
            &Problem::new([8.0, 3.0, 10.0, 2.0, 1.5], limits),
            &Settings::default(),
            |p: &[Vector]| bowl.batch(p),
            |it: &Iteration| phases.push(it.phase),
        )
        .unwrap();
        assert_eq!(phases[0], 1);
        assert_eq!(*phases.last().unwrap(), 2);
        assert!(outcome.best.is_some());
    }

    #[test]
    fn every_accepted_phase_two_point_is_exactly_feasible() {
        // The limit sits where the free minimum would exceed it by a hair, so line-search
        // trials land on both sides of it; every point the search moves to must be feasible.
        let bowl = Bowl {
            target: [2.0, 8.0, 10.0, 1.0, 1.0],
            a: 1.0,
            b: 0.1,
        };
        let limits = [1.999_999, 1.0];
        let mut accepted = Vec::new();
        let outcome = optimize(
            &Problem::new([1.0, 4.0, 5.0, 1.0, 1.0], limits),
            &Settings::default(),
            |p: &[Vector]| bowl.batch(p),
            |it: &Iteration| {
                if it.phase == 2 && it.event != Event::Shrink {
                    accepted.push(it.gains);
                }
            },
        )
        .unwrap();
        assert!(!accepted.is_empty());
        for gains in accepted {
            assert!(bowl.evaluate(&gains).is_feasible(limits), "{gains:?}");
        }
        assert!(outcome.best.unwrap().evaluation.is_feasible(limits));
    }

    #[test]
    fn k2_never_goes_below_one() {
        // The bowl pulls k2 towards 0.01; the box must hold it at exactly 1.
        let bowl = Bowl {
            target: [2.0, 0.01, 10.0, 1.0, 1.0],
            a: 0.0,
            b: 0.0,
        };
        let mut min_k2 = f64::INFINITY;
        let outcome = optimize(
            &Problem::new([2.0, 8.0, 10.0, 1.0, 1.0], [1.0, 1.0]),
            &Settings {
                max_iterations: 300,
                ..Settings::default()
            },
            |p: &[Vector]| {
                for z in p {
                    min_k2 = min_k2.min(z[1]);
                }
                bowl.batch(p)
            },
            |_: &Iteration| {},
        )
        .unwrap();
        assert!(min_k2 >= 1.0, "an evaluation saw k2 = {min_k2}");
        let k2 = outcome.best.unwrap().gains[1];
        assert!((k2 - 1.0).abs() < 1e-12, "k2 = {k2}");
    }

    #[test]
    fn failed_evaluations_are_never_accepted() {
        // Runs with k1 > 3 "diverge": the search must stay below.
        let bowl = Bowl {
            target: [10.0, 8.0, 10.0, 1.0, 1.0],
            a: 0.0,
            b: 0.0,
        };
        let outcome = run_with(&bowl, |z| z[0] > 3.0);
        let best = outcome.best.unwrap();
        assert!(best.gains[0] <= 3.0);
        assert!(!best.evaluation.failed);
    }

    fn run_with(bowl: &Bowl, fails: impl Fn(&Vector) -> bool) -> Outcome {
        optimize(
            &Problem::new([2.0, 8.0, 10.0, 1.0, 1.0], [1.0, 1.0]),
            &Settings::default(),
            |p: &[Vector]| {
                p.iter()
                    .map(|z| {
                        if fails(z) {
                            Evaluation::failure()
                        } else {
                            bowl.evaluate(z)
                        }
                    })
                    .collect()
            },
            |_: &Iteration| {},
        )
        .unwrap()
    }

    #[test]
    fn batches_have_the_documented_sizes_and_order() {
        let bowl = Bowl {
            target: [3.0, 5.0, 12.0, 0.5, 2.0],
            a: 0.0,
            b: 0.0,
        };
        let mut batches: Vec<Vec<Vector>> = Vec::new();
        let outcome = optimize(
            &Problem::new([2.0, 8.0, 10.0, 1.0, 1.0], [1.0, 1.0]),
            &Settings {
                max_iterations: 1,
                ..Settings::default()
            },
            |p: &[Vector]| {
                batches.push(p.to_vec());
                bowl.batch(p)
            },
            |_: &Iteration| {},
        )
        .unwrap();
        let sizes: Vec<usize> = batches.iter().map(Vec::len).collect();
        assert_eq!(sizes, [1, 10, 4]);
        assert_eq!(outcome.evaluations, 15);
        let u0 = [2.0f64, 8.0, 10.0, 1.0, 1.0].map(f64::ln);
        for (i, u) in u0.iter().enumerate() {
            assert_eq!(batches[1][2 * i][i], (u + 1e-3).exp(), "+ of gain {i}");
            assert_eq!(batches[1][2 * i + 1][i], (u - 1e-3).exp(), "− of gain {i}");
        }
    }

    #[test]
    fn zero_budget_evaluates_only_the_start() {
        let bowl = Bowl {
            target: [3.0, 5.0, 12.0, 0.5, 2.0],
            a: 0.0,
            b: 0.0,
        };
        let outcome = optimize(
            &Problem::new([2.0, 8.0, 10.0, 1.0, 1.0], [1.0, 1.0]),
            &Settings {
                max_iterations: 0,
                ..Settings::default()
            },
            |p: &[Vector]| bowl.batch(p),
            |_: &Iteration| {},
        )
        .unwrap();
        assert_eq!(outcome.stop, StopReason::MaxIterations);
        assert_eq!(outcome.evaluations, 1);
        assert_eq!(outcome.best.unwrap().gains, outcome.start.gains);
    }

    #[test]
    fn an_unreached_evaluation_cap_changes_nothing() {
        let (evaluate, _, _) = curved_problem();
        let problem = Problem::new([1.0, 1.5, 10.0, 1.0, 1.0], [2.0, 1.0]);
        let mut free_log = Vec::new();
        let free = optimize(
            &problem,
            &Settings::default(),
            |p: &[Vector]| p.iter().map(&evaluate).collect(),
            |it: &Iteration| free_log.push(*it),
        )
        .unwrap();
        let mut capped_log = Vec::new();
        let capped = optimize_with_budget(
            &problem,
            &Settings::default(),
            free.evaluations,
            |p: &[Vector]| p.iter().map(&evaluate).collect(),
            |it: &Iteration| capped_log.push(*it),
        )
        .unwrap();
        assert_eq!(free, capped);
        assert_eq!(free_log, capped_log);
    }

    #[test]
    fn the_evaluation_cap_stops_before_an_iteration_that_cannot_finish() {
        let (evaluate, _, _) = curved_problem();
        let problem = Problem::new([1.0, 1.5, 10.0, 1.0, 1.0], [2.0, 1.0]);
        for cap in [1, 14, 15, 16, 30, 100] {
            let mut used = 0;
            let outcome = optimize_with_budget(
                &problem,
                &Settings::default(),
                cap,
                |p: &[Vector]| {
                    used += p.len();
                    p.iter().map(&evaluate).collect()
                },
                |_: &Iteration| {},
            )
            .unwrap();
            assert_eq!(outcome.stop, StopReason::Budget, "cap {cap}");
            assert_eq!(used, outcome.evaluations);
            assert!(used <= cap, "cap {cap}: {used}");
            // Whatever is left could not pay for the next batch (a line search at least).
            assert!(cap - used < 2 * DIM + 4, "cap {cap}: {used}");
        }
        let err = optimize_with_budget(
            &problem,
            &Settings::default(),
            0,
            |p: &[Vector]| p.iter().map(&evaluate).collect(),
            |_: &Iteration| {},
        )
        .unwrap_err();
        assert_eq!(err, OptimizeError::ZeroBudget);
    }

    #[test]
    fn start_outside_the_box_is_rejected() {
        let err = optimize(
            &Problem::new([2.0, 0.5, 10.0, 1.0, 1.0], [1.0, 1.0]),
            &Settings::default(),
            |p: &[Vector]| vec![Evaluation::failure(); p.len()],
            |_: &Iteration| {},
        )
        .unwrap_err();
        assert!(matches!(
            err,
            OptimizeError::StartOutsideBox { index: 1, .. }
        ));
    }

    #[test]
    fn objective_adds_the_log_band_ratio_only_when_unsettled() {
        assert_eq!(Evaluation::new(12.5, 0.3, 1.0, 1.0).objective(), 12.5);
        let unsettled = Evaluation::new(80.0, std::f64::consts::E, 1.0, 1.0).objective();
        assert!((unsettled - 81.0).abs() < 1e-12);
        assert_eq!(Evaluation::failure().objective(), f64::INFINITY);
    }

    #[test]
    fn rounding_is_half_away_from_zero_with_a_floor_of_one_tenth() {
        let rounded = round_gains(&[2.662004181965706, 8.85, 0.04, 0.05, 1.551636615967679]);
        assert_eq!(rounded, [2.7, 8.9, 0.1, 0.1, 1.6]);
        assert_eq!(
            round_gains(&[1.0, 1.0, 0.25, 12.349, 20.45])[2..],
            [0.3, 12.3, 20.5]
        );
    }
}
