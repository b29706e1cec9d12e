"""A set of (reference, plant, sensors) runs of one gain vector reduced to one result
(docs/OPTIMIZER.md, "Run sets"), the twin of the Rust tuner's `run_set.rs`: the cases of a
study × the sampled plants of `--robust`. `RunSet.batch` turns a batch of gain vectors into
one flat batch of parameter sets (so the executors, a pool or a Dask cluster, fan them out
like any batch) and `RunSet.reduce` folds each vector's runs back into one `RunResult`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from .fmu import BOOLEAN_METRICS, INTEGER_METRICS, REAL_METRICS, RunResult
from .optimizer import Vector
from .scenarios import gains_parameters

#: How a set's runs reduce: every figure at its worst, or the settling time's mean.
OBJECTIVES = ("worst", "mean")


@dataclass(frozen=True)
class SetRun(RunResult):
    """The reduction of one gain vector's runs, and its first run (the nominal one)."""

    nominal: RunResult | None = None
    #: The first case's sampled plants (1 without `--robust`).
    samples: int = 0
    #: Whether the cases ran on sampled plants.
    robust: bool = True


@dataclass(frozen=True)
class CaseRuns:
    """One case: its parameters `base` on each of `samples` (parameter overrides, the nominal
    plant first; empty: the configured plant alone), its (v_cm1, ω_cm1) and torque limits."""

    name: str
    base: Mapping[str, Any]
    samples: Sequence[Mapping[str, Any]]
    velocity_limits: tuple[float, float]
    torque_limits: tuple[float, float] = (math.inf, math.inf)

    def runs(self) -> Sequence[Mapping[str, Any] | None]:
        return list(self.samples) if self.samples else [None]


@dataclass(frozen=True)
class RunSet:
    """Every case, each on every sampled plant (case by case, the plants in order)."""

    cases: tuple[CaseRuns, ...]
    objective: str = "worst"

    @property
    def members(self) -> list[tuple[int, int | None]]:
        """(case, sample index or None) of every run, in the order `reduce` takes them."""
        return [
            (c, None if sample is None else s)
            for c, case in enumerate(self.cases)
            for s, sample in enumerate(case.runs())
        ]

    def __len__(self) -> int:
        return len(self.members)

    @property
    def torque_limits(self) -> tuple[float, float]:
        """The limits the optimiser holds the reduction to: the first case's (another case's
        peak torques are scaled by first / its own limit)."""
        return self.cases[0].torque_limits

    def is_single_run(self) -> bool:
        return len(self.cases) == 1 and not self.cases[0].samples

    def batch(self, gains_batch: Sequence[Vector]) -> list[dict[str, Any]]:
        """Every run of every gain vector, vector by vector, in the set's order."""
        return [
            {**case.base, **gains_parameters(g), **(sample or {})}
            for g in gains_batch
            for case in self.cases
            for sample in case.runs()
        ]

    def reduce_all(self, runs: Sequence[RunResult]) -> list[RunResult]:
        """`batch`'s results regrouped by gain vector and reduced."""
        n = len(self)
        return [self.reduce(runs[i : i + n]) for i in range(0, len(runs), n)]

    def reduce(self, runs: Sequence[RunResult]) -> RunResult:
        """The reduction of `runs` (the set's order); one run on the configured plant as it is.

        Failed if any run failed, broke its case's velocity limit (v_max ≥ v_cm1 or
        w_max ≥ ω_cm1) or has a NaN metric; else every Real and Integer metric is its maximum
        over the runs (taken in order with `>`; with several cases each peak torque first
        scaled by the first case's limit over its own), `settled` true when all settled and
        `torque_limit_exceeded` when any exceeded; with objective "mean" the settling time is
        the sum over the runs in order divided by their number.
        """
        if self.is_single_run():
            return runs[0]
        nominal = runs[0]
        count = len(self.cases[0].samples) or 1
        robust = any(case.samples for case in self.cases)
        several = len(self.cases) > 1

        def failed(error: str, log: tuple = ()) -> SetRun:
            return SetRun(
                failed=True,
                metrics={},
                error=error,
                log=log,
                nominal=nominal,
                samples=count,
                robust=robust,
            )

        first = self.torque_limits
        worst: dict[str, Any] | None = None
        settling_sum = 0.0
        for (c, s), run in zip(self.members, runs, strict=True):
            case = self.cases[c]
            where = "" if s is None else f"sample {s}"
            if several:
                where = f"in case {case.name}" + (f", {where}" if where else "")
            if run.failed:
                return failed(f"{where}: {run.error}", run.log)
            m = run.metrics
            for name in REAL_METRICS:
                if math.isnan(float(m[name])):
                    return failed(f"{where}: {name} is NaN", run.log)
            v_cm1, w_cm1 = case.velocity_limits
            if m["metrics.v_max"] >= v_cm1:
                return failed(
                    f"{where} broke the velocity limit: v_max = {m['metrics.v_max']}"
                    f" >= limits.v_cm1 = {v_cm1}"
                )
            if m["metrics.w_max"] >= w_cm1:
                return failed(
                    f"{where} broke the velocity limit: w_max = {m['metrics.w_max']}"
                    f" >= limits.w_cm1 = {w_cm1}"
                )
            m = dict(m)
            if several:
                m["metrics.tau1_max"] *= first[0] / case.torque_limits[0]
                m["metrics.tau2_max"] *= first[1] / case.torque_limits[1]
            settling_sum += m["metrics.settling_time"]
            if worst is None:
                worst = m
                continue
            for name in REAL_METRICS + INTEGER_METRICS:
                if m[name] > worst[name]:
                    worst[name] = m[name]
            worst["metrics.settled"] = worst["metrics.settled"] and m["metrics.settled"]
            worst["metrics.torque_limit_exceeded"] = (
                worst["metrics.torque_limit_exceeded"] or m["metrics.torque_limit_exceeded"]
            )
        assert worst is not None
        assert set(worst) == set(REAL_METRICS + BOOLEAN_METRICS + INTEGER_METRICS)
        if self.objective == "mean":
            worst["metrics.settling_time"] = settling_sum / len(runs)
        return SetRun(
            failed=False,
            metrics=worst,
            error=None,
            log=(),
            nominal=nominal,
            samples=count,
            robust=robust,
        )

    def per_case(self, runs: Sequence[RunResult]) -> list[RunResult]:
        """Each case's own worst case over its plants, at its own limits (the report's rows)."""
        members = self.members
        return [
            RunSet((case,)).reduce([r for (m, _), r in zip(members, runs, strict=True) if m == c])
            for c, case in enumerate(self.cases)
        ]
