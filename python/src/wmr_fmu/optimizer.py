"""Algorithm 1 (gradient descent on the settling time under torque limits), per docs/OPTIMIZER.md.

This module knows nothing about FMUs: it asks a batch evaluator for the metrics of a list of
gain vectors and does the rest itself. The Rust `wmr-tuner` implements the same spec, and the
two must agree to 1e-6 relative, so the arithmetic here is deliberately plain and ordered:

- `math.exp` / `math.log` / `math.sqrt` on Python floats, which call the same C library
  functions as Rust's `f64::exp` / `f64::ln` / `f64::sqrt`;
- dot products accumulate left to right in an explicit loop (the builtin `sum` uses
  compensated summation from Python 3.12 on, which Rust's `Iterator::sum` does not);
- evaluations are requested in the spec's order and results are placed by index, so a
  parallel evaluator cannot change anything.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

from .bounds import DEFAULT_LOWER, DEFAULT_UPPERS

Vector = tuple[float, ...]


class BoxError(ValueError):
    """Start gains outside the box (the config's `[bounds]`): one line, the Rust twin's."""


def _shortest(x: float) -> str:
    """`x` as Rust's `{}` writes an f64 (`10` for 10.0) for the values a box holds."""
    return str(int(x)) if x.is_integer() and abs(x) < 1e16 else repr(x)


@dataclass(frozen=True)
class Settings:
    """The tunables of docs/OPTIMIZER.md, with its defaults."""

    fd_step: float = 1e-3
    active_margin: float = 1e-3
    line_search_points: int = 4
    armijo: float = 1e-4
    s0: float = 0.1
    s_max: float = 1.0
    s_min: float = 1e-4
    max_iterations: int = 100
    #: Box on ζ = [k1, k2, k3, ρ1, ρ2]: a config's `[bounds]`, by default all in
    #: [1e-3, 100] and k2 ≥ 1 exactly (wmr_fmu.bounds).
    lower: Vector = DEFAULT_LOWER
    upper: Vector = DEFAULT_UPPERS

    def __post_init__(self) -> None:
        """Reject settings the algorithm cannot run with (the Rust twin's rules)."""
        rules = (
            (
                "fd_step",
                self.fd_step > 0.0 and math.isfinite(self.fd_step),
                "must be positive and finite",
            ),
            ("active_margin", 0.0 <= self.active_margin < 1.0, "must be in [0, 1)"),
            ("line_search_points", 1 <= self.line_search_points <= 16, "must be in 1..=16"),
            ("armijo", 0.0 < self.armijo < 1.0, "must be in (0, 1)"),
            (
                "s_min",
                self.s_min > 0.0 and math.isfinite(self.s_min),
                "must be positive and finite",
            ),
            (
                "s0",
                self.s0 > self.s_min and math.isfinite(self.s0),
                "must be finite and above s_min",
            ),
            (
                "s_max",
                self.s_max >= self.s0 and math.isfinite(self.s_max),
                "must be finite and at least s0",
            ),
        )
        for name, ok, rule in rules:
            if not ok:
                raise ValueError(f"optimizer setting {name} = {getattr(self, name)} {rule}")


@dataclass(frozen=True)
class Outcome:
    """The metrics one evaluation (one full simulation) produced, or `failed`."""

    failed: bool
    settling_time: float = math.inf
    band_ratio: float = math.inf
    tau1_max: float = math.inf
    tau2_max: float = math.inf


@dataclass(frozen=True)
class Point:
    """An evaluated point `u = ln ζ` with the derived quantities the algorithm uses."""

    u: Vector
    zeta: Vector
    outcome: Outcome
    #: J = t_s + ln(max(1, band_ratio)); +∞ when the evaluation failed.
    objective: float
    #: Torque ratios r_j = tau_j_max / τjm (+∞ when failed).
    r1: float
    r2: float
    feasible: bool

    @property
    def violation(self) -> float:
        """g = max(r1, r2) − 1, the phase-1 merit."""
        return max(self.r1, self.r2) - 1.0


@dataclass(frozen=True)
class IterationRecord:
    """One line of the iteration log (iteration 0 is the start point)."""

    iteration: int
    phase: int
    zeta: Vector
    objective: float
    settling_time: float
    r1: float
    r2: float
    #: The step length the next iteration starts from.
    step: float
    evaluations: int
    #: `start` (iteration 0), `step` (a trial was accepted) or `shrink` (none was).
    event: str


@dataclass(frozen=True)
class Result:
    """How the search ended and where.

    `stop` is one of `converged` (phase 2, step below s_min), `stationary` (projected
    direction zero), `max_iterations`, `infeasible` (phase 1 gave up; `best` is None), or
    `budget` (the next iteration would have gone past `max_evaluations`).
    """

    stop: str
    start: Point
    best: Point | None
    iterations: int
    evaluations: int
    log: list[IterationRecord] = field(default_factory=list)


#: Evaluates a batch of gain vectors ζ; returns one Outcome per vector, in order.
BatchEvaluator = Callable[[list[Vector]], list[Outcome]]


def _dot(a: Sequence[float], b: Sequence[float]) -> float:
    total = 0.0
    for x, y in zip(a, b):
        total += x * y
    return total


class Optimizer:
    """Algorithm 1 for one problem: a start ζ0, the torque limits and a batch evaluator."""

    def __init__(
        self,
        evaluate: BatchEvaluator,
        tau_limits: tuple[float, float],
        settings: Settings = Settings(),
        on_iteration: Callable[[IterationRecord], None] | None = None,
    ) -> None:
        self._evaluate = evaluate
        self._tau1m, self._tau2m = tau_limits
        self.settings = settings
        self._on_iteration = on_iteration
        self._lo = tuple(math.log(x) for x in settings.lower)
        self._hi = tuple(math.log(x) for x in settings.upper)
        self.evaluations = 0

    def clamp(self, u: Sequence[float]) -> Vector:
        """Clamp each component of `u` into [lo_i, hi_i]."""
        return tuple(min(max(x, lo), hi) for x, lo, hi in zip(u, self._lo, self._hi))

    def evaluate(self, points: list[Vector]) -> list[Point]:
        """Evaluate a batch of `u` vectors (in one call, so it may run in parallel)."""
        # exp(ln upper) may leave the box on ζ by one ulp: clamp there too (the Rust twin's).
        box = self.settings
        zetas = [
            tuple(min(max(math.exp(x), lo), hi) for x, lo, hi in zip(u, box.lower, box.upper))
            for u in points
        ]
        outcomes = self._evaluate(zetas)
        if len(outcomes) != len(points):
            raise RuntimeError(f"evaluator returned {len(outcomes)} results for {len(points)}")
        self.evaluations += len(points)
        return [self.point(u, z, o) for u, z, o in zip(points, zetas, outcomes)]

    def point(self, u: Vector, zeta: Vector, outcome: Outcome) -> Point:
        """The evaluated point `u` (simulated at gains `zeta`) with J, r1, r2, feasibility."""
        if outcome.failed:
            return Point(u, zeta, outcome, math.inf, math.inf, math.inf, False)
        objective = outcome.settling_time + math.log(max(1.0, outcome.band_ratio))
        feasible = outcome.tau1_max <= self._tau1m and outcome.tau2_max <= self._tau2m
        return Point(
            u,
            zeta,
            outcome,
            objective,
            outcome.tau1_max / self._tau1m,
            outcome.tau2_max / self._tau2m,
            feasible,
        )

    def gradients(self, u: Vector) -> tuple[list[float], list[float], list[float]]:
        """Central differences of (J, r1, r2) in `u`: 10 evaluations, i = 0..4, + before −."""
        h = self.settings.fd_step
        batch: list[Vector] = []
        for i in range(len(u)):
            for shifted_i in (u[i] + h, u[i] - h):
                shifted = list(u)
                shifted[i] = shifted_i
                batch.append(self.clamp(shifted))
        points = self.evaluate(batch)
        grads: tuple[list[float], list[float], list[float]] = ([], [], [])
        for i in range(len(u)):
            plus, minus = points[2 * i], points[2 * i + 1]
            denominator = plus.u[i] - minus.u[i]
            pairs = (
                (plus.objective, minus.objective),
                (plus.r1, minus.r1),
                (plus.r2, minus.r2),
            )
            for grad, (f_plus, f_minus) in zip(grads, pairs):
                usable = math.isfinite(f_plus) and math.isfinite(f_minus) and denominator != 0.0
                grad.append((f_plus - f_minus) / denominator if usable else 0.0)
        return grads

    def direction(
        self,
        phase: int,
        point: Point,
        grads: tuple[list[float], list[float], list[float]],
    ) -> Vector | None:
        """The normalised search direction d̂ (max |d̂_i| = 1), or None when stationary."""
        grad_j, grad_r1, grad_r2 = grads
        if phase == 1:
            worst = grad_r1 if point.r1 >= point.r2 else grad_r2
            d = [-x for x in worst]
        else:
            d = [-x for x in grad_j]
            basis: list[list[float]] = []
            threshold = 1.0 - self.settings.active_margin
            for ratio, grad in ((point.r1, grad_r1), (point.r2, grad_r2)):
                if ratio >= threshold and _dot(d, grad) > 0.0:
                    w = list(grad)
                    for b in basis:
                        c = _dot(w, b)
                        w = [wi - c * bi for wi, bi in zip(w, b)]
                    norm = math.sqrt(_dot(w, w))
                    if norm > 1e-12:
                        basis.append([wi / norm for wi in w])
            # d ← d − Σ_b (d·b) b: every coefficient from the unprojected d, as the formula
            # reads (the Rust twin does the same); the subtraction runs over the basis in order.
            coefficients = [_dot(d, b) for b in basis]
            for b, c in zip(basis, coefficients):
                d = [di - c * bi for di, bi in zip(d, b)]
        for i, x in enumerate(point.u):
            if (x <= self._lo[i] and d[i] < 0.0) or (x >= self._hi[i] and d[i] > 0.0):
                d[i] = 0.0
        largest = max(abs(x) for x in d)
        if largest == 0.0:
            return None
        return tuple(x / largest for x in d)

    def run(self, start: Sequence[float], max_evaluations: int | None = None) -> Result:
        """Minimise from the gains `start` (ζ, not ln ζ).

        With `max_evaluations` the search is the same until the next iteration's batches (a
        gradient when one is due, then a line search) would go past that many simulations, the
        start included; it then stops with `budget` before running them (the Rust twin's
        `optimize_with_budget`). The global methods run their gradient searches this way.
        """
        cfg = self.settings
        if max_evaluations is not None and max_evaluations < 1:
            raise ValueError("the evaluation cap must allow at least the start point (got 0)")
        cap = math.inf if max_evaluations is None else max_evaluations
        for i, (z, lo, hi) in enumerate(zip(start, cfg.lower, cfg.upper)):
            if not lo <= z <= hi:
                raise BoxError(
                    f"start gain {i} = {_shortest(z)} is outside its box"
                    f" [{_shortest(lo)}, {_shortest(hi)}]"
                )
        self.evaluations = 0
        current = self.evaluate([tuple(math.log(x) for x in start)])[0]
        first = current
        phase = 2 if current.feasible else 1
        s = cfg.s0
        log = [self._record(0, phase, current, s, "start")]
        grads = None
        stop = "max_iterations"
        iteration = 0
        while iteration < cfg.max_iterations:
            due = 0 if grads is not None else 2 * len(current.u)
            if self.evaluations + due + cfg.line_search_points > cap:
                stop = "budget"
                break
            if grads is None:
                grads = self.gradients(current.u)
            d = self.direction(phase, current, grads)
            if d is None:
                stop = "stationary"
                break
            steps = [s / 2.0**k for k in range(cfg.line_search_points)]
            trials = self.evaluate(
                [self.clamp([x + t * dx for x, dx in zip(current.u, d)]) for t in steps]
            )
            slope = _dot([-g for g in grads[0]], d)
            taken: tuple[float, Point] | None = None
            for t, trial in zip(steps, trials):
                if phase == 1:
                    ok = trial.feasible or trial.violation < current.violation
                else:
                    ok = (
                        trial.feasible
                        and trial.objective < current.objective - cfg.armijo * t * slope
                    )
                if ok:
                    taken = (t, trial)
                    break
            iteration += 1
            if taken is not None:
                t, current = taken
                grads = None
                if phase == 1 and current.feasible:
                    phase, s = 2, cfg.s0
                else:
                    s = min(2.0 * t, cfg.s_max)
            else:
                # Continue the halving sequence where the batch left off (s/16 for 4 points).
                s = s / 2.0**cfg.line_search_points
            log.append(
                self._record(iteration, phase, current, s, "shrink" if taken is None else "step")
            )
            if taken is None and s < cfg.s_min:
                stop = "converged" if phase == 2 else "infeasible"
                break
        best = current if current.feasible else None
        return Result(stop, first, best, iteration, self.evaluations, log)

    def _record(
        self, iteration: int, phase: int, point: Point, s: float, event: str
    ) -> IterationRecord:
        record = IterationRecord(
            iteration=iteration,
            phase=phase,
            zeta=point.zeta,
            objective=point.objective,
            settling_time=point.outcome.settling_time,
            r1=point.r1,
            r2=point.r2,
            step=s,
            evaluations=self.evaluations,
            event=event,
        )
        if self._on_iteration is not None:
            self._on_iteration(record)
        return record


def round_scheme2(zeta: Sequence[float]) -> Vector:
    """Scheme 2: each gain rounded to one decimal, half away from zero, 0 raised to 0.1."""
    rounded = []
    for z in zeta:
        r = math.floor(10.0 * z + 0.5) / 10.0
        rounded.append(0.1 if r == 0.0 else r)
    return tuple(rounded)


#: At most this many grid-descent moves (each strictly lowers J; the cap only bounds the cost).
GRID_MAX_MOVES = 1000

#: A grid point as integer tenths n; its gains are n / 10.0 (the Rust twin's `Tenths`).
Tenths = tuple[int, ...]

#: Evaluates a batch of grid gains; per point J if the run keeps every limit, else None.
GridEvaluator = Callable[[list[Vector]], list[float | None]]


def grid_gains(n: Sequence[int]) -> Vector:
    """The gains of grid point `n` (integer tenths): n / 10.0."""
    return tuple(k / 10.0 for k in n)


def grid_bounds(lower: Sequence[float], upper: Sequence[float]) -> tuple[Tenths, Tenths]:
    """The grid's bounds in tenths inside the box: every gain ≥ 0.1 (k2 ≥ 1), none above it."""
    lo = tuple(max(math.ceil(10.0 * x), 1) for x in lower)
    hi = tuple(math.floor(10.0 * x) for x in upper)
    return lo, hi


def grid_corners(center: Sequence[float], lo: Tenths, hi: Tenths) -> list[Tenths]:
    """⌊10·ζ⌋ and ⌊10·ζ⌋ + 1 per gain, clamped (duplicates dropped), in lexicographic order."""
    choices = []
    for z, a, b in zip(center, lo, hi):
        floor = math.floor(10.0 * z)
        c = [min(max(floor, a), b)]
        up = min(max(floor + 1, a), b)
        if up != c[0]:
            c.append(up)
        choices.append(c)
    points: list[Tenths] = [()]
    for c in choices:
        points = [(*p, n) for p in points for n in c]
    return points


@dataclass(frozen=True)
class GridPoint:
    """An evaluated grid point."""

    tenths: Tenths
    gains: Vector
    #: J, which is t_s on a settled run.
    objective: float


@dataclass(frozen=True)
class GridSearch:
    """The scheme-2 grid search (docs/OPTIMIZER.md, "Scheme 2").

    `stop` is `local_optimum`, `max_moves`, or `infeasible` (no corner keeps the limits,
    `best` is None).
    """

    best: GridPoint | None
    #: The best corner that keeps every limit, where the descent started.
    best_corner: GridPoint | None
    corners: int
    feasible_corners: int
    moves: int
    evaluations: int
    stop: str


def _better(a: float, na: Tenths, b: float, nb: Tenths) -> bool:
    """A lower objective, or the same and smaller tenths."""
    return a < b or (a == b and na < nb)


def grid_scheme2(
    center: Sequence[float],
    evaluate: GridEvaluator,
    lower: Sequence[float] = Settings.lower,
    upper: Sequence[float] = Settings.upper,
) -> GridSearch:
    """The best 0.1 grid point around `center` (scheme 1) that keeps every limit.

    The 32 floor/ceil corners as one batch, then from the best a descent by ±0.1 per gain
    (each move's unseen neighbours as one batch), taking the best improving neighbour until
    none improves. Ties go to the smaller tenths; the Rust twin (`grid::search`) is the same.
    """
    lo, hi = grid_bounds(lower, upper)
    seen: dict[Tenths, float | None] = {}

    def run(points: list[Tenths]) -> None:
        if not points:
            return
        values = evaluate([grid_gains(n) for n in points])
        if len(values) != len(points):
            raise RuntimeError(f"evaluator returned {len(values)} results for {len(points)}")
        for n, value in zip(points, values):
            # A NaN objective cannot be ranked: it counts as breaking a limit.
            seen[n] = None if value is None or math.isnan(value) else value

    corners = grid_corners(center, lo, hi)
    run(corners)
    current: tuple[Tenths, float] | None = None
    feasible_corners = 0
    for n in corners:
        j = seen[n]
        if j is not None:
            feasible_corners += 1
            if current is None or _better(j, n, current[1], current[0]):
                current = (n, j)
    if current is None:
        return GridSearch(None, None, len(corners), feasible_corners, 0, len(seen), "infeasible")

    at, objective = current
    best_corner = GridPoint(at, grid_gains(at), objective)
    moves = 0
    while True:
        if moves >= GRID_MAX_MOVES:
            stop = "max_moves"
            break
        neighbours = []
        for i in range(len(at)):
            for delta in (-1, 1):
                m = (*at[:i], at[i] + delta, *at[i + 1 :])
                if lo[i] <= m[i] <= hi[i]:
                    neighbours.append(m)
        run([m for m in neighbours if m not in seen])
        step: tuple[Tenths, float] | None = None
        for m in neighbours:
            j = seen[m]
            if (
                j is not None
                and j < objective
                and (step is None or _better(j, m, step[1], step[0]))
            ):
                step = (m, j)
        if step is None:
            stop = "local_optimum"
            break
        at, objective = step
        moves += 1
    best = GridPoint(at, grid_gains(at), objective)
    return GridSearch(best, best_corner, len(corners), feasible_corners, moves, len(seen), stop)
