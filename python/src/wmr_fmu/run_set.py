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


@dataclass(frozen=True)
class SetRun(RunResult):
    """The reduction of one gain vector's runs, and its first run (the nominal one)."""

    nominal: RunResult | None = None
    samples: int = 0


@dataclass(frozen=True)
class RunSet:
    """One case's parameters `base` on each of `samples` (parameter overrides, the nominal
    plant first); `velocity_limits` is the case's (v_cm1, ω_cm1)."""

    base: Mapping[str, Any]
    samples: Sequence[Mapping[str, Any]]
    velocity_limits: tuple[float, float]

    def __len__(self) -> int:
        return len(self.samples)

    def batch(self, gains_batch: Sequence[Vector]) -> list[dict[str, Any]]:
        """Every run of every gain vector, vector by vector, in the set's order."""
        return [
            {**self.base, **gains_parameters(g), **sample}
            for g in gains_batch
            for sample in self.samples
        ]

    def reduce_all(self, runs: Sequence[RunResult]) -> list[SetRun]:
        """`batch`'s results regrouped by gain vector and reduced."""
        n = len(self.samples)
        return [self.reduce(runs[i : i + n]) for i in range(0, len(runs), n)]

    def reduce(self, runs: Sequence[RunResult]) -> SetRun:
        """The worst case of `runs` (the set's order).

        Failed if any run failed, broke a velocity limit (v_max ≥ v_cm1 or w_max ≥ ω_cm1) or
        has a NaN metric; else every Real and Integer metric is its maximum over the runs
        (taken in order with `>`), `settled` true when all settled and
        `torque_limit_exceeded` when any exceeded.
        """
        nominal = runs[0]
        count = len(runs)

        def failed(error: str, log: tuple = ()) -> SetRun:
            return SetRun(
                failed=True, metrics={}, error=error, log=log, nominal=nominal, samples=count
            )

        v_cm1, w_cm1 = self.velocity_limits
        for s, run in enumerate(runs):
            if run.failed:
                return failed(f"sample {s}: {run.error}", run.log)
            m = run.metrics
            for name in REAL_METRICS:
                if math.isnan(float(m[name])):
                    return failed(f"sample {s}: {name} is NaN", run.log)
            if m["metrics.v_max"] >= v_cm1:
                return failed(
                    f"sample {s} broke the velocity limit: v_max = {m['metrics.v_max']}"
                    f" >= limits.v_cm1 = {v_cm1}"
                )
            if m["metrics.w_max"] >= w_cm1:
                return failed(
                    f"sample {s} broke the velocity limit: w_max = {m['metrics.w_max']}"
                    f" >= limits.w_cm1 = {w_cm1}"
                )
        worst: dict[str, Any] = dict(nominal.metrics)
        for run in runs[1:]:
            m = run.metrics
            for name in REAL_METRICS + INTEGER_METRICS:
                if m[name] > worst[name]:
                    worst[name] = m[name]
            worst["metrics.settled"] = worst["metrics.settled"] and m["metrics.settled"]
            worst["metrics.torque_limit_exceeded"] = (
                worst["metrics.torque_limit_exceeded"] or m["metrics.torque_limit_exceeded"]
            )
        assert set(worst) == set(REAL_METRICS + BOOLEAN_METRICS + INTEGER_METRICS)
        return SetRun(
            failed=False, metrics=worst, error=None, log=(), nominal=nominal, samples=count
        )
