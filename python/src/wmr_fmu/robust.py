"""The robust evaluation (docs/OPTIMIZER.md, "Robust tuning"): one gain vector is simulated
on every plant of an uncertainty set and the optimiser sees the worst case.

A batch of gain vectors becomes one flattened batch of (gains × samples) runs on the
executor (so a robust sweep spreads over a pool or a Dask cluster like any batch), and the
results are regrouped by gains and combined into one `RobustRun` each (`run_set.RunSet`,
the one type for a set of runs reduced to a worst case). A `RobustRun` is a
`RunResult` whose metrics are the worst case, so the optimiser, the scheme-2 grid and the
report use it unchanged; it also carries the nominal run (sample 0).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from fmpy.fmi1 import FMICallException

from .executors import Executor
from .fmu import LogCapture, RunResult, WmrFmu
from .optimizer import Vector
from .reference import stop_time_of
from .run_set import CaseRuns, RunSet, SetRun
from .tuner import FmuEvaluator
from .uncertainty import Uncertainty, UncertaintyError

#: The velocity limits every sample must keep, as the experiment sets them.
VELOCITY_LIMITS = ("limits.v_cm1", "limits.w_cm1")


#: The worst case of one gain vector over the samples, and its nominal run.
RobustRun = SetRun


def check_samples(fmu: WmrFmu, base: Mapping[str, Any], uncertainty: Uncertainty) -> None:
    """Initialise one instance per sample (no step), as the FMU validates its parameters: a
    plant the FMU refuses is an error in the set, naming the sample and the FMU's rule."""
    capture = LogCapture()
    slave = fmu.new_slave("wmr-check")
    stop = stop_time_of(base, fmu.stop_time)
    try:
        for k, sample in enumerate(uncertainty.samples(nominal_values(fmu, base, uncertainty))):
            capture.messages.clear()
            try:
                fmu.initialise_once(slave, capture, {**base, **sample}, stop)
            except FMICallException as exc:
                plant = ", ".join(f"{n} = {v!r}" for n, v in sample.items())
                rule = "; ".join(m.message for m in capture.messages) or str(exc)
                raise UncertaintyError(
                    f"{uncertainty.origin} [uncertainty], sampled plant {k} ({plant}):"
                    f" the FMU rejects it: {rule}"
                ) from None
    finally:
        slave.freeLibrary()
        capture.close()


def nominal_values(
    fmu: WmrFmu, base: Mapping[str, Any], uncertainty: Uncertainty
) -> dict[str, float]:
    """Each uncertain parameter's nominal value: the experiment's, else the FMU's start value."""
    return {n: float(base.get(n, fmu.start_value(n))) for n in uncertainty.names}


def combine(runs: Sequence[RunResult], limits: tuple[float, float]) -> RobustRun:
    """The worst case of `runs` (sample order); `limits` is the experiment's (v_cm1, ω_cm1):
    `RunSet.reduce`."""
    result = RunSet((CaseRuns("", {}, [{}] * len(runs), limits),)).reduce(runs)
    assert isinstance(result, SetRun)
    return result


class RobustEvaluator(FmuEvaluator):
    """An `FmuEvaluator` whose every run is the worst case over `uncertainty`'s samples."""

    def __init__(
        self,
        fmu: WmrFmu,
        base: Mapping[str, Any],
        uncertainty: Uncertainty,
        workers: int = 1,
        executor: Executor | None = None,
    ) -> None:
        # Before any executor starts: a bad set is the config's error, not a failed run.
        check_samples(fmu, base, uncertainty)
        super().__init__(fmu, base, workers, executor)
        self.uncertainty = uncertainty
        v_cm1, w_cm1 = (float(base.get(n, fmu.start_value(n))) for n in VELOCITY_LIMITS)
        self.limits = (v_cm1, w_cm1)
        self.samples = uncertainty.samples(nominal_values(fmu, base, uncertainty))
        self.run_set = RunSet((CaseRuns("", self._base, self.samples, self.limits),))
        #: Single simulations run (each robust evaluation is `len(samples)` of them).
        self.simulations = 0

    def run(self, gains_batch: list[Vector]) -> list[RunResult]:
        """The worst case of each gain vector over the samples, in order."""
        runs = self._executor.run(self.run_set.batch(gains_batch))
        self.simulations += len(runs)
        return list(self.run_set.reduce_all(runs))


class CasesEvaluator(FmuEvaluator):
    """An `FmuEvaluator` whose every run is a `RunSet` over several cases (`[[case]]`), each
    on `uncertainty`'s samples when given, reduced per `objective`."""

    def __init__(
        self,
        fmu: WmrFmu,
        cases: Sequence[tuple[str, Mapping[str, Any], tuple[float, float]]],
        uncertainty: Uncertainty | None,
        objective: str = "worst",
        workers: int = 1,
        executor: Executor | None = None,
    ) -> None:
        runs = []
        for name, base, torque_limits in cases:
            samples: list[dict[str, float]] = []
            if uncertainty is not None:
                check_samples(fmu, base, uncertainty)
                samples = uncertainty.samples(nominal_values(fmu, base, uncertainty))
            v_cm1, w_cm1 = (float(base.get(n, fmu.start_value(n))) for n in VELOCITY_LIMITS)
            runs.append(CaseRuns(name, dict(base), samples, (v_cm1, w_cm1), torque_limits))
        super().__init__(fmu, cases[0][1], workers, executor)
        self.uncertainty = uncertainty
        self.run_set = RunSet(tuple(runs), objective)

    def run(self, gains_batch: list[Vector]) -> list[RunResult]:
        """Each gain vector's reduction over the set, in order."""
        runs = self._executor.run(self.run_set.batch(gains_batch))
        self.simulations += len(runs)
        return self.run_set.reduce_all(runs)

    def run_cases(self, gains: Vector) -> tuple[RunResult, list[RunResult]]:
        """One gain vector's reduction and each case's own worst case (the report's rows)."""
        runs = self._executor.run(self.run_set.batch([gains]))
        self.simulations += len(runs)
        return self.run_set.reduce(runs), self.run_set.per_case(runs)
