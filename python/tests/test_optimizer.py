"""Algorithm 1 on analytic problems, without the FMU: each rule of docs/OPTIMIZER.md in turn."""

from __future__ import annotations

import itertools
import math
import re

import pytest

from wmr_fmu.bounds import HARD_LOWER, HARD_UPPER
from wmr_fmu.optimizer import (
    Optimizer,
    Outcome,
    Point,
    Settings,
    Vector,
    grid_bounds,
    grid_corners,
    grid_gains,
    grid_scheme2,
    round_scheme2,
)

START: Vector = (2.0, 8.0, 10.0, 1.0, 1.0)


class Quadratic:
    """t_s = 1 + Σ (ln ζ_i − ln target_i)², settled; torques chosen per test; logs every batch."""

    def __init__(self, target: Vector, torque=lambda z: (1.0, 1.0), fail=lambda z: False):
        self.centre = [math.log(t) for t in target]
        self.torque = torque
        self.fail = fail
        self.batches: list[list[Vector]] = []

    def __call__(self, batch: list[Vector]) -> list[Outcome]:
        self.batches.append(batch)
        out = []
        for z in batch:
            if self.fail(z):
                out.append(Outcome(failed=True))
                continue
            ts = 1.0
            for zi, ci in zip(z, self.centre):
                ts += (math.log(zi) - ci) ** 2
            tau1, tau2 = self.torque(z)
            out.append(Outcome(False, ts, 0.5, tau1, tau2))
        return out


def test_unconstrained_minimum_is_found_and_log_is_monotone() -> None:
    target = (3.0, 5.0, 20.0, 0.5, 2.0)
    problem = Quadratic(target)
    result = Optimizer(problem, (2.0, 2.0)).run(START)
    assert result.stop in {"converged", "stationary"}
    assert result.best is not None
    for got, want in zip(result.best.zeta, target):
        assert got == pytest.approx(want, rel=1e-2)
    accepted = [r.objective for r in result.log if r.event != "shrink"]
    assert all(b < a for a, b in itertools.pairwise(accepted))
    assert result.evaluations == sum(len(b) for b in problem.batches)


def test_batches_follow_the_spec_order() -> None:
    problem = Quadratic((3.0, 5.0, 20.0, 0.5, 2.0))
    opt = Optimizer(problem, (2.0, 2.0), Settings(max_iterations=2))
    opt.run(START)
    sizes = [len(b) for b in problem.batches]
    # start, gradient, line search, gradient, line search
    assert sizes == [1, 10, 4, 10, 4]
    u0 = [math.log(z) for z in START]
    grad_batch = [[math.log(z) for z in zeta] for zeta in problem.batches[1]]
    h = opt.settings.fd_step
    for i in range(5):
        plus, minus = grad_batch[2 * i], grad_batch[2 * i + 1]
        assert plus[i] == pytest.approx(u0[i] + h, abs=1e-12)
        assert minus[i] == pytest.approx(u0[i] - h, abs=1e-12)
        others = [j for j in range(5) if j != i]
        assert all(plus[j] == pytest.approx(u0[j], abs=1e-12) for j in others)


def test_first_step_on_a_linear_objective() -> None:
    """J = 10 + w·u: the gradient is w, d̂ = −w / max|w|, and the first trial s0 is taken."""
    w = (1.0, -0.5, 0.25, 2.0, -1.0)

    def linear(batch: list[Vector]) -> list[Outcome]:
        out = []
        for z in batch:
            j = 10.0
            for wi, zi in zip(w, z):
                j += wi * math.log(zi)
            out.append(Outcome(False, j, 1.0, 1.0, 1.0))
        return out

    result = Optimizer(linear, (2.0, 2.0), Settings(max_iterations=1)).run(START)
    step = result.log[1]
    assert step.event == "step" and step.step == pytest.approx(0.2)
    for zi, z0, wi in zip(step.zeta, START, w):
        assert math.log(zi) == pytest.approx(math.log(z0) - 0.1 * wi / 2.0, abs=1e-9)


def test_k2_stops_exactly_at_its_lower_bound() -> None:
    result = Optimizer(Quadratic((3.0, 0.2, 20.0, 0.5, 2.0)), (2.0, 2.0)).run(START)
    assert result.best is not None
    assert result.best.zeta[1] == pytest.approx(1.0, abs=1e-12)
    assert result.best.u[1] == 0.0


def test_active_torque_constraint_is_kept_exactly() -> None:
    """The unconstrained optimum needs k1 = 6, but tau1 = k1 must stay ≤ 4.

    Once r1 ≥ 1 − η the k1 component is projected out of the direction, so k1 stops inside
    [0.95·4, 4] while the other gains still reach their optimum.
    """
    problem = Quadratic((6.0, 8.0, 20.0, 0.5, 1.0), torque=lambda z: (z[0], 1.0))
    result = Optimizer(problem, (4.0, 4.0)).run(START)
    assert result.best is not None and result.best.feasible
    assert 0.95 <= result.best.r1 <= 1.0
    for got, want in zip(result.best.zeta[2:], (20.0, 0.5, 1.0)):
        assert got == pytest.approx(want, rel=1e-2)
    assert all(r.r1 <= 1.0 for r in result.log)


def test_phase_one_reaches_feasibility_then_optimises() -> None:
    """Start with tau2 = k3 = 10 > 3: phase 1 lowers k3 first, phase 2 then runs from s0."""
    problem = Quadratic((3.0, 8.0, 10.0, 1.0, 1.0), torque=lambda z: (1.0, z[2]))
    result = Optimizer(problem, (3.0, 3.0)).run(START)
    phases = [r.phase for r in result.log]
    assert phases[0] == 1 and phases[-1] == 2
    switch = phases.index(2)
    assert result.log[switch].step == Optimizer(problem, (3.0, 3.0)).settings.s0
    assert result.best is not None and result.best.outcome.tau2_max <= 3.0


def test_phase_one_gives_up_when_the_limit_cannot_be_met() -> None:
    problem = Quadratic((3.0, 8.0, 10.0, 1.0, 1.0), torque=lambda z: (5.0, 1.0))
    result = Optimizer(problem, (2.0, 2.0)).run(START)
    # Torque independent of the gains: zero gradient, no direction.
    assert result.stop == "stationary" and result.best is None


def test_failed_evaluations_are_infinite_and_avoided() -> None:
    """Runs with k1 > 2.5 'diverge': the search must stay where runs succeed."""
    problem = Quadratic((6.0, 8.0, 10.0, 1.0, 1.0), fail=lambda z: z[0] > 2.5)
    result = Optimizer(problem, (2.0, 2.0)).run(START)
    assert result.best is not None and not result.best.outcome.failed
    assert result.best.zeta[0] <= 2.5
    assert all(math.isfinite(r.objective) for r in result.log)


def _point(opt: Optimizer, u: Vector, r1: float, r2: float) -> Point:
    return Point(
        u, tuple(math.exp(x) for x in u), Outcome(False, 1.0, 1.0, r1, r2), 1.0, r1, r2, True
    )


def test_direction_projects_out_near_active_constraints_in_order() -> None:
    opt = Optimizer(Quadratic(START), (1.0, 1.0))
    u = tuple(math.log(z) for z in START)
    grad_j = [-1.0, -1.0, 0.0, 0.0, 0.0]
    grad_r1 = [1.0, 0.0, 0.0, 0.0, 0.0]
    grad_r2 = [1.0, 1.0, 0.0, 0.0, 0.0]
    # r1 near-active, r2 not: only ∇r1 is removed.
    d = opt.direction(2, _point(opt, u, 0.9995, 0.5), (grad_j, grad_r1, grad_r2))
    assert d == (0.0, 1.0, 0.0, 0.0, 0.0)
    # Both near-active: after ∇r1, the rest of ∇r2 is e_1, and nothing remains.
    assert opt.direction(2, _point(opt, u, 0.9995, 0.9999), (grad_j, grad_r1, grad_r2)) is None
    # Below 1 − η nothing is projected.
    d = opt.direction(2, _point(opt, u, 0.998, 0.998), (grad_j, grad_r1, grad_r2))
    assert d == (1.0, 1.0, 0.0, 0.0, 0.0)


def test_direction_phase_one_and_bounds() -> None:
    opt = Optimizer(Quadratic(START), (1.0, 1.0))
    u = (0.0, 0.0, 0.0, 0.0, 0.0)  # k2 = 1 sits on its lower bound
    grad_r1 = [0.0, 2.0, 0.0, 0.0, 0.0]
    grad_r2 = [4.0, 0.0, 0.0, 0.0, -2.0]
    zero = [0.0] * 5
    # Tie: constraint 1; its descent would push k2 below 1, so nothing is left.
    assert opt.direction(1, _point(opt, u, 1.5, 1.5), (zero, grad_r1, grad_r2)) is None
    d = opt.direction(1, _point(opt, u, 1.2, 1.5), (zero, grad_r1, grad_r2))
    assert d == (-1.0, 0.0, 0.0, 0.0, 0.5)


def test_round_scheme2() -> None:
    assert round_scheme2((2.662004181965706, 8.846506030156295, 0.04, 0.25, 1.55)) == (
        2.7,
        8.8,
        0.1,
        0.3,
        1.6,
    )


def test_a_failed_line_search_shrinks_by_two_to_the_batch_size() -> None:
    """Every trial worse than the start: s → s/16 without a new gradient, down to s_min."""

    def spike(batch: list[Vector]) -> list[Outcome]:
        if len(batch) == 10:  # the gradient sees a slope in k1 ...
            return [Outcome(False, 1.0 + math.log(z[0]), 1.0, 1.0, 1.0) for z in batch]
        # ... but the start is a spike: every trial of the line search is worse.
        return [Outcome(False, 1.0 if len(batch) == 1 else 9.0, 1.0, 1.0, 1.0) for _ in batch]

    result = Optimizer(spike, (2.0, 2.0)).run(START)
    shrinks = [r for r in result.log if r.event == "shrink"]
    # 0.1 → 6.25e-3 → 3.9e-4 → 2.4e-5 < s_min: three shrinks, one gradient.
    assert [r.step for r in shrinks] == [0.1 / 16, 0.1 / 256, 0.1 / 4096]
    assert result.stop == "converged" and result.iterations == 3
    assert result.evaluations == 1 + 10 + 3 * 4


def test_start_outside_the_box_and_bad_settings_are_refused() -> None:
    with pytest.raises(ValueError, match=re.escape("start gain 1 = 0.5 is outside its box")):
        Optimizer(Quadratic(START), (1.0, 1.0)).run((2.0, 0.5, 10.0, 1.0, 1.0))
    with pytest.raises(ValueError, match=re.escape("s0 = 1e-05 must be finite and above s_min")):
        Settings(s0=1e-5)
    with pytest.raises(ValueError, match="line_search_points = 0"):
        Settings(line_search_points=0)


def _bowl(target: Vector, limit: float):
    """J = 1 + Σ (ζ_i − target_i)², keeping the limits while k1 + ρ1 ≤ limit (a batch)."""

    def one(z: Vector) -> float | None:
        j = 1.0 + sum((zi - ti) ** 2 for zi, ti in zip(z, target))
        return j if z[0] + z[3] <= limit else None

    return one, lambda batch: [one(z) for z in batch]


def test_grid_corners_are_32_distinct_points_in_lexicographic_order() -> None:
    lo, hi = grid_bounds(HARD_LOWER, HARD_UPPER)  # the hard box, as the Rust twin's test
    assert lo == (1, 10, 1, 1, 1) and hi == (10_000,) * 5
    corners = grid_corners((2.66, 8.85, 11.5, 0.33, 1.55), lo, hi)
    assert len(corners) == 32 and corners == sorted(set(corners))
    assert corners[0] == (26, 88, 115, 3, 15) and corners[-1] == (27, 89, 116, 4, 16)
    assert round_scheme2((2.66, 8.85, 11.5, 0.33, 1.55)) in [grid_gains(n) for n in corners]
    # ⌊10·0.04⌋ = 0 is raised to 0.1 and ρ2 = 1000 is the box's top: their corners merge.
    merged = grid_corners((0.04, 1.0, 3.0, 2.0, 1000.0), lo, hi)
    assert len(merged) == 8 and all(n[0] == 1 and n[1] >= 10 and n[4] <= 10_000 for n in merged)


def test_grid_descent_walks_to_the_best_feasible_grid_point() -> None:
    target = (1.23, 4.0, 2.2, 0.5, 0.7)
    one, batch = _bowl(target, 1.5)
    search = grid_scheme2((0.64, 3.61, 1.55, 0.22, 1.02), batch)
    assert search.best is not None and search.stop == "local_optimum"
    candidates = [(k1, 40, 22, rho1, 7) for k1 in range(1, 30) for rho1 in range(1, 30)]
    feasible = [(j, n) for n in candidates if (j := one(grid_gains(n))) is not None]
    j, n = min(feasible)
    assert search.best.tenths == n == (11, 40, 22, 4, 7)
    assert search.best.objective == j and search.best.gains == grid_gains(n)
    assert search.moves > 5 and search.corners == 32


def test_grid_search_never_returns_a_point_that_breaks_a_limit() -> None:
    one, batch = _bowl((3.0, 8.0, 10.0, 3.0, 1.0), 1.95)
    asked: list[Vector] = []

    def logged(points: list[Vector]) -> list[float | None]:
        asked.extend(points)
        return batch(points)

    search = grid_scheme2((1.05, 8.0, 10.0, 0.95, 1.0), logged)
    assert search.feasible_corners == 8
    assert search.best is not None and one(search.best.gains) is not None
    assert len(set(asked)) == len(asked) == search.evaluations
    # No corner keeps the limits: no scheme 2.
    _, tight = _bowl((3.0, 8.0, 10.0, 3.0, 1.0), 0.5)
    none = grid_scheme2((2.0, 8.0, 10.0, 1.0, 1.0), tight)
    assert none.best is None and none.stop == "infeasible" and none.evaluations == 32


def test_grid_ties_go_to_the_smallest_tenths() -> None:
    def tie(batch: list[Vector]) -> list[float | None]:
        out: list[float | None] = []
        for z in batch:
            n = [round(10.0 * x) for x in z]
            out.append(-1.0 if (n[0] == 19) != (n[2] == 29) else 0.0)
        return out

    search = grid_scheme2((2.0, 1.0, 3.0, 1.0, 1.0), tie)
    assert search.feasible_corners == 32 and search.moves == 1
    assert search.best is not None and search.best.tenths == (19, 10, 30, 10, 10)


@pytest.mark.parametrize(
    "center",
    [(1.04, 4.05, 2.16, 0.41, 0.74), (0.33, 3.96, 2.24, 1.1, 0.65), (1.1, 4.0, 2.2, 0.4, 0.7)],
)
def test_grid_search_is_never_worse_than_a_feasible_rounding(center: Vector) -> None:
    one, batch = _bowl((1.23, 4.0, 2.2, 0.5, 0.7), 1.5)
    rounded = one(round_scheme2(center))
    assert rounded is not None
    search = grid_scheme2(center, batch)
    assert search.best is not None and search.best.objective <= rounded
