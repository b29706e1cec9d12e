"""The global methods (docs/OPTIMIZER.md, "Global methods"): analytic problems, then the FMU.

The analytic stand-ins are the Rust twin's (tuner/src/global/tests.rs), so both sides are
held to the same guarantees: the global optimum found where the gradient method is stuck,
never worse than the gradient method, the budget and the box kept, a seed reproducible.
"""

from __future__ import annotations

import csv
import json
import math
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

from wmr_fmu.bounds import HARD_LOWER, HARD_UPPER
from wmr_fmu.fmu import WmrFmu
from wmr_fmu.global_search import (
    FAILED,
    INFEASIBLE,
    GlobalSettings,
    LogBox,
    SplitMix64,
    explore,
    penalised,
    search,
)
from wmr_fmu.optimizer import Optimizer, Outcome, Settings, Vector
from wmr_fmu.scenarios import SCENARIOS
from wmr_fmu.tuner import tune_global

START: Vector = (2.0, 8.0, 10.0, 1.0, 1.0)
LIMITS = (60.0, 1.0)
METHODS = ("multistart", "cmaes")


def two_basins(z: Vector) -> Outcome:
    """A broad bowl far from the start (J = 1 at its centre, which needs k1·ρ1 = 180 > 60)
    and a narrow dip next to the start that traps the gradient method (J ≈ 2.7)."""
    u0 = [math.log(x) for x in START]
    dip = [x - 0.3 for x in u0]
    far = [x + d for x, d in zip(u0, (2.5, 1.5, 2.0, 2.0, 3.0))]
    u = [math.log(x) for x in z]

    def d2(c: list[float]) -> float:
        return sum((a - b) ** 2 for a, b in zip(u, c))

    j = 1.0 + d2(far) / 10.0 - 1.5 * math.exp(-d2(dip) / 0.25)
    return Outcome(False, j, 1.0, z[0] * z[3], 0.0)


#: On k1·ρ1 = 60, at distance ln 3 / √2 from the bowl's centre.
OPTIMUM = 1.0 + math.log(3.0) ** 2 / 20.0


def batch(function):
    return lambda zetas: [function(z) for z in zetas]


def run(method: str, function=two_basins, limits=LIMITS, **settings):
    return search(method, batch(function), limits, START, Settings(), GlobalSettings(**settings))


def test_splitmix_matches_the_reference_outputs() -> None:
    rng = SplitMix64(1234567)
    assert [rng.next_u64() for _ in range(3)] == [
        6457827717110365317,
        3203168211198807973,
        9817491932198370423,
    ]
    assert all(0.0 <= SplitMix64(s).next_float() < 1.0 for s in range(1000))


def test_penalty_ranks_feasible_before_infeasible_before_failed() -> None:
    opt = Optimizer(batch(two_basins), (2.0, 2.0))
    u = (0.0,) * 5
    z = (1.0,) * 5
    feasible_slow = opt.point(u, z, Outcome(False, 80.0, 1e300, 1.0, 2.0))
    infeasible = opt.point(u, z, Outcome(False, 1.0, 0.5, 2.0, 2.0000001))
    far = opt.point(u, z, Outcome(False, 1.0, 0.5, 1e300, 1.0))
    failed = opt.point(u, z, Outcome(True))
    values = [penalised(p) for p in (feasible_slow, infeasible, far, failed)]
    assert values[0] == feasible_slow.objective
    assert values[0] < INFEASIBLE <= values[1] < values[2] < values[3] == FAILED
    assert penalised(opt.point(u, z, Outcome(False, 3.0, 0.5, 2.0, 2.0))) == 3.0


def test_the_box_clamps_k2_to_one() -> None:
    box = LogBox(HARD_LOWER, HARD_UPPER)
    inside, moved = box.clamp((0.0, -2.0, 9.0, 0.0, 0.0))
    assert inside[1] == 0.0 and inside[2] == math.log(1e3)
    assert moved == pytest.approx(4.0 + (9.0 - math.log(1e3)) ** 2)
    z = box.gains(inside)
    assert z[1] == 1.0 and z[2] <= 1e3


def test_the_gradient_method_stays_in_the_dip() -> None:
    result = Optimizer(batch(two_basins), LIMITS).run(START)
    assert result.best is not None and result.best.objective > 2.5


@pytest.mark.parametrize("seed", [1, 2])
def test_cmaes_finds_the_global_constrained_optimum(seed: int) -> None:
    result = run("cmaes", budget=3000, seed=seed)
    assert result.best is not None
    assert OPTIMUM - 1e-9 <= result.best.objective < OPTIMUM + 0.01
    assert result.best.point.outcome.tau1_max <= LIMITS[0]
    assert result.best.source != "gradient"
    assert result.evaluations <= 3000


def test_multistart_finds_the_far_basin() -> None:
    result = run("multistart", budget=3000, seed=1)
    assert result.best is not None and result.best.source.startswith("start ")
    assert result.best.objective < OPTIMUM + 0.02
    assert result.best.point.outcome.tau1_max <= LIMITS[0]


@pytest.mark.parametrize("method", METHODS)
def test_a_seed_gives_the_same_search_and_another_seed_another(method: str) -> None:
    a = run(method, budget=400, seed=7)
    b = run(method, budget=400, seed=7)
    c = run(method, budget=400, seed=8)
    assert a == b
    assert a.runs != c.runs


def bowl(z: Vector) -> Outcome:
    """A convex bowl whose constrained optimum the gradient method already reaches."""
    target = (4.0, 3.0, 10.0, 2.0, 1.5)
    j = 1.0 + sum(math.log(x / t) ** 2 for x, t in zip(z, target))
    return Outcome(False, j, 1.0, 0.5 * (z[0] + z[3]), 0.0)


@pytest.mark.parametrize("method", METHODS)
def test_never_worse_than_the_gradient_method_from_the_same_start(method: str) -> None:
    limits = (2.0, 1.0)
    gradient = Optimizer(batch(bowl), limits).run(START).best
    assert gradient is not None
    for budget in (1, 9, 15, 40, 300):
        for seed in (0, 1, 2):
            result = run(method, bowl, limits, budget=budget, seed=seed)
            assert result.best is not None
            assert result.best.objective <= gradient.objective, (budget, seed)
            assert result.best.point.feasible
            assert result.candidates[0].source == "gradient"
            assert result.candidates[0].point == gradient
            if budget < 15:
                assert result.best.point == gradient


@pytest.mark.parametrize("method", METHODS)
def test_the_budget_is_never_exceeded(method: str) -> None:
    for budget in (1, 7, 15, 16, 100, 1000):
        seen: list[Vector] = []

        def counting(zetas: list[Vector], seen: list[Vector] = seen) -> list[Outcome]:
            seen.extend(zetas)
            return [two_basins(z) for z in zetas]

        result = explore(
            method, counting, LIMITS, START, None, 0, Settings(), GlobalSettings(budget=budget)
        )
        assert len(seen) == result.evaluations <= budget
        assert sum(r.evaluations for r in result.runs) == len(seen)


@pytest.mark.parametrize("method", METHODS)
def test_every_simulated_point_is_inside_the_box(method: str) -> None:
    target = (2.0, 0.01, 1e5, 1.0, 1.0)
    seen: list[Vector] = []

    def pull(zetas: list[Vector]) -> list[Outcome]:
        seen.extend(zetas)
        return [
            Outcome(False, 1.0 + sum(math.log(x / t) ** 2 for x, t in zip(z, target)), 1.0, 0, 0)
            for z in zetas
        ]

    result = search(method, pull, (1.0, 1.0), START, Settings(), GlobalSettings(budget=1500))
    lower, upper = Settings().lower, Settings().upper
    assert all(lo <= x <= hi for z in seen for x, lo, hi in zip(z, lower, upper))
    assert result.best is not None and 1.0 <= result.best.point.zeta[1] < 1.01


@pytest.mark.parametrize("method", METHODS)
def test_failed_runs_are_never_chosen(method: str) -> None:
    def fragile(z: Vector) -> Outcome:
        return Outcome(True) if z[0] > 4.0 else two_basins(z)

    result = run(method, fragile, budget=800, seed=1)
    for c in result.candidates:
        assert not c.point.outcome.failed and c.point.zeta[0] <= 4.0


def test_an_unreached_evaluation_cap_changes_nothing() -> None:
    free = Optimizer(batch(bowl), (2.0, 1.0)).run(START)
    capped = Optimizer(batch(bowl), (2.0, 1.0)).run(START, max_evaluations=free.evaluations)
    assert free == capped


def test_the_evaluation_cap_stops_before_an_iteration_that_cannot_finish() -> None:
    for cap in (1, 14, 15, 16, 30, 100):
        result = Optimizer(batch(two_basins), LIMITS).run(START, max_evaluations=cap)
        assert result.stop == "budget"
        assert result.evaluations <= cap and cap - result.evaluations < 14
    with pytest.raises(ValueError, match="at least the start point"):
        Optimizer(batch(bowl), (2.0, 1.0)).run(START, max_evaluations=0)


def test_bad_settings_are_rejected() -> None:
    with pytest.raises(ValueError, match="budget = 0"):
        GlobalSettings(budget=0)
    with pytest.raises(ValueError, match="sigma0"):
        GlobalSettings(sigma0=0.0)
    with pytest.raises(ValueError, match="population"):
        GlobalSettings(population=1)
    with pytest.raises(ValueError, match="unknown global method"):
        run("annealing")


@pytest.mark.parametrize("method", METHODS)
def test_on_the_fmu_workers_do_not_change_the_result(fmu: WmrFmu, method: str) -> None:
    scenario = SCENARIOS["circle"]
    settings = GlobalSettings(budget=60, seed=2)
    serial = tune_global(fmu, scenario, method, settings, workers=1)
    pooled = tune_global(fmu, scenario, method, settings, workers=2)
    assert serial.result == pooled.result
    assert serial.scheme is not None and serial.scheme.keeps_limits
    gradient = serial.gradient.result.best
    assert gradient is not None
    assert serial.result.best is not None
    assert serial.result.best.objective <= gradient.objective


def _cli(command_line: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "wmr_fmu", *shlex.split(command_line)],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )


@pytest.mark.parametrize("method", METHODS)
def test_optimize_with_a_global_method(fmu_file: Path, tmp_path: Path, method: str) -> None:
    log = tmp_path / "search.csv"
    done = _cli(
        f"optimize --scenario parabolic --method {method} --budget 120 --seed 5 --json"
        f" --log {log} --fmu {fmu_file}"
    )
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    tau = SCENARIOS["parabolic"].tau_max
    scheme = report["global"]["scheme"]
    m = scheme["metrics"]
    assert report["method"] == method and scheme["keeps_limits"] is True
    assert m["tau1_max"] <= tau and m["tau2_max"] <= tau and scheme["gains"][1] >= 1.0

    def objective(metrics: dict) -> float:
        return metrics["settling_time"] + math.log(max(1.0, metrics["band_ratio"]))

    assert objective(m) <= objective(report["scheme1"]["metrics"])
    assert report["global"]["evaluations"] <= 120
    assert f"{method} explore" in done.stderr, "progress goes to stderr"
    with open(log, newline="") as f:
        rows = list(csv.DictReader(f))
    assert rows[0]["stage"] == "reference" and rows[-1]["stage"] != "reference"


def test_bad_global_flags_are_usage_errors(fmu_file: Path) -> None:
    done = _cli(f"optimize --method cmaes --budget 0 --fmu {fmu_file}")
    assert done.returncode == 2
    assert "the budget must be at least 1 simulation" in done.stderr
    done = _cli(f"optimize --budget 100 --fmu {fmu_file}")
    assert done.returncode == 2
    assert "--method multistart or --method cmaes" in done.stderr
