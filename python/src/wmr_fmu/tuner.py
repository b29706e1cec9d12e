"""Algorithm 1 on the WmrTracking FMU: each evaluation is one FMU instance, run through fmpy.

`FmuEvaluator` turns a batch of gain vectors into `Outcome`s on an executor (`executors`:
this process, a local process pool, or a Dask cluster; each worker loads the shared library
once and runs one instance per evaluation); results come back in request order, so neither
the executor nor the worker count ever changes them. `tune` runs the optimiser from the
FMU's start gains, searches the 0.1 grid for scheme 2 and re-simulates schemes 1 and 2 (and
scheme 1 rounded, the paper's scheme 2) for the report;
`tune_global` adds a global method on top of it and re-simulates its global scheme.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from .executors import Executor, local_executor
from .fmu import RunResult, WmrFmu
from .global_search import Candidate, GlobalResult, GlobalSettings, Progress, RunSummary, explore
from .optimizer import (
    GridPoint,
    GridSearch,
    IterationRecord,
    Optimizer,
    Outcome,
    Point,
    Result,
    Settings,
    Vector,
    grid_scheme2,
    round_scheme2,
)
from .scenarios import CONTROLLERS, Scenario, gains_parameters
from .uncertainty import Uncertainty


def scenario_parameters(scenario: Scenario, controller: str = "model_based") -> dict[str, Any]:
    """FMU parameters of a scenario under a controller (the gains stay at their defaults)."""
    return {"controller": CONTROLLERS[controller], **scenario.parameters()}


def outcome_of(run: RunResult) -> Outcome:
    """The optimiser's view of a run."""
    if run.failed:
        return Outcome(failed=True)
    m = run.metrics
    return Outcome(
        failed=False,
        settling_time=float(m["metrics.settling_time"]),
        band_ratio=float(m["metrics.band_ratio"]),
        tau1_max=float(m["metrics.tau1_max"]),
        tau2_max=float(m["metrics.tau2_max"]),
    )


class FmuEvaluator:
    """A `BatchEvaluator`: ζ vectors → outcomes of full FMU runs with `base` parameters.

    The runs go to `executor` when one is given (left open by `close`: its owner closes it),
    else to a local one of `workers` processes; a spawned pool needs the usual
    `if __name__ == "__main__":` guard in a script.
    """

    def __init__(
        self,
        fmu: WmrFmu,
        base: Mapping[str, Any],
        workers: int = 1,
        executor: Executor | None = None,
    ) -> None:
        self._base = dict(base)
        self._owned = executor is None
        self._executor = local_executor(fmu, workers) if executor is None else executor
        self.workers = self._executor.workers
        self.failed_runs = 0
        self.first_failure: str | None = None
        #: Single simulations run so far.
        self.simulations = 0

    def run(self, gains_batch: list[Vector]) -> list[RunResult]:
        """Full runs of each gain vector, in order."""
        self.simulations += len(gains_batch)
        return self._executor.run([{**self._base, **gains_parameters(g)} for g in gains_batch])

    def __call__(self, gains_batch: list[Vector]) -> list[Outcome]:
        runs = self.run(gains_batch)
        for run in runs:
            if run.failed:
                self.failed_runs += 1
                if self.first_failure is None:
                    detail = "; ".join(m.message for m in run.log)
                    self.first_failure = f"{run.error}: {detail}" if detail else run.error
        return [outcome_of(r) for r in runs]

    def close(self) -> None:
        """Close the executor if this evaluator made it."""
        if self._owned:
            self._executor.close()
            self._owned = False

    def __enter__(self) -> FmuEvaluator:
        return self

    def __exit__(self, *_exc: object) -> None:
        self.close()


def make_evaluator(
    fmu: WmrFmu,
    base: Mapping[str, Any],
    workers: int = 1,
    executor: Executor | None = None,
    uncertainty: Uncertainty | None = None,
    scenario: Any = None,
) -> FmuEvaluator:
    """An `FmuEvaluator`, or with `uncertainty` a `RobustEvaluator` (the worst case over its
    samples, docs/OPTIMIZER.md "Robust tuning"), or for a `scenario` with cases (`[[case]]`)
    a `CasesEvaluator` over them all."""
    cases = getattr(scenario, "cases", ())
    if len(cases) > 1:  # one case is its own experiment, `scenario` itself
        from .robust import CasesEvaluator

        return CasesEvaluator(
            fmu,
            [(c.name, scenario_parameters(c), c.torque_limits) for c in cases],
            uncertainty,
            scenario.objective,
            workers,
            executor,
        )
    if uncertainty is None:
        return FmuEvaluator(fmu, base, workers, executor)
    from .robust import RobustEvaluator  # it builds on FmuEvaluator

    return RobustEvaluator(fmu, base, uncertainty, workers, executor)


@dataclass(frozen=True)
class Scheme:
    """A gain vector re-simulated for the report."""

    gains: Vector
    run: RunResult
    #: Not failed and both peak torques within the limits: the FMU's own verdict,
    #: `metrics.torque_limit_exceeded`.
    keeps_limits: bool
    #: Each case's own worst case, for a config with several (`[[case]]`).
    cases: tuple[tuple[str, RunResult], ...] | None = None


@dataclass(frozen=True)
class TuningReport:
    """Everything `optimize` reports: the search, its start and schemes 1 and 2.

    `scheme2` is the best 0.1 grid point that keeps every limit (None if the grid search
    found none), `scheme2_rounded` scheme 1 rounded as the paper does, whatever it breaks.
    """

    scenario: Scenario
    settings: Settings
    result: Result
    start: Scheme
    scheme1: Scheme | None
    scheme2: Scheme | None
    scheme2_rounded: Scheme | None
    scheme2_search: GridSearch | None
    failed_runs: int
    first_failure: str | None
    workers: int
    elapsed: float
    #: The uncertainty set of a robust tuning (None: the nominal plant only).
    uncertainty: Uncertainty | None = None
    #: Single simulations run (a robust evaluation is one per sample).
    simulations: int = 0


def _keeps(run: RunResult) -> bool:
    return not run.failed and not run.metrics["metrics.torque_limit_exceeded"]


def _resimulate(evaluator: FmuEvaluator, gains: Vector) -> Scheme:
    run_cases = getattr(evaluator, "run_cases", None)
    if run_cases is not None:
        run, per_case = run_cases(gains)
        names = [c.name for c in evaluator.run_set.cases]  # type: ignore[attr-defined]
        return Scheme(gains, run, _keeps(run), tuple(zip(names, per_case, strict=True)))
    run = evaluator.run([gains])[0]
    return Scheme(gains, run, _keeps(run))


def grid_objective(run: RunResult, scenario: Scenario) -> float | None:
    """What the scheme-2 grid search sees of a run: J (= t_s, settled) if it keeps every
    limit, else None. Torques as the optimiser tests them; the FMU's guard keeps the
    velocity limits on every run."""
    outcome = outcome_of(run)
    keeps = (
        not outcome.failed
        and outcome.tau1_max <= scenario.torque_limits[0]
        and outcome.tau2_max <= scenario.torque_limits[1]
        and bool(run.metrics["metrics.settled"])
    )
    if not keeps:
        return None
    return outcome.settling_time + math.log(max(1.0, outcome.band_ratio))


def tune(
    fmu: WmrFmu,
    scenario: Scenario,
    settings: Settings = Settings(),
    workers: int = 1,
    on_iteration: Callable[[IterationRecord], None] | None = None,
    start: Vector | None = None,
    executor: Executor | None = None,
    uncertainty: Uncertainty | None = None,
) -> TuningReport:
    """Run Algorithm 1 on `scenario` from `start` (default: the FMU's start gains), then
    re-simulate the schemes.

    The batches run on `executor` (left open) if given, else on a local one of `workers`
    processes. The start is reported as the optimiser saw it, ζ0 = exp(ln ζ_start) (which can
    differ from the given value in the last bit), like the Rust tuner does. With
    `uncertainty` every evaluation is the worst case over its samples (a robust tuning).
    """
    if start is None:
        start = fmu.start_gains()
    base = scenario_parameters(scenario)
    with make_evaluator(fmu, base, workers, executor, uncertainty, scenario) as evaluator:
        optimizer = Optimizer(evaluator, scenario.torque_limits, settings, on_iteration)
        started = time.perf_counter()
        result = optimizer.run(start)
        elapsed = time.perf_counter() - started
        start_scheme = _resimulate(evaluator, result.start.zeta)
        scheme1 = scheme2 = scheme2_rounded = None
        search = None
        if result.best is not None:
            scheme1 = _resimulate(evaluator, result.best.zeta)
            # Runs are deterministic: the re-simulation must reproduce what the optimiser saw.
            if outcome_of(scheme1.run) != result.best.outcome:
                raise RuntimeError(
                    f"the FMU is not deterministic: scheme 1 re-simulated to "
                    f"{outcome_of(scheme1.run)}, the optimiser saw {result.best.outcome}"
                )
            scheme2_rounded = _resimulate(evaluator, round_scheme2(result.best.zeta))
            search = grid_scheme2(
                result.best.zeta,
                lambda batch: [grid_objective(r, scenario) for r in evaluator.run(batch)],
                settings.lower,
                settings.upper,
            )
            if search.best is not None:
                scheme2 = _resimulate(evaluator, search.best.gains)
                if grid_objective(scheme2.run, scenario) != search.best.objective:
                    raise RuntimeError(
                        f"the FMU is not deterministic: scheme 2 re-simulated to "
                        f"{outcome_of(scheme2.run)}, the search saw {search.best.objective}"
                    )
        return TuningReport(
            scenario=scenario,
            settings=settings,
            result=result,
            start=start_scheme,
            scheme1=scheme1,
            scheme2=scheme2,
            scheme2_rounded=scheme2_rounded,
            scheme2_search=search,
            failed_runs=evaluator.failed_runs,
            first_failure=evaluator.first_failure,
            workers=evaluator.workers,
            elapsed=elapsed,
            uncertainty=uncertainty,
            simulations=evaluator.simulations,
        )


def _metrics_json(run: RunResult) -> dict[str, Any]:
    return {k.removeprefix("metrics."): v for k, v in run.metrics.items()}


def _cases_json(scheme: Scheme) -> dict[str, Any]:
    """Each case's own figures, as the Rust tuner's `CaseFigures` (none for one case)."""
    if scheme.cases is None:
        return {}
    rows = []
    for name, run in scheme.cases:
        row: dict[str, Any] = {
            "name": name,
            "metrics": None if run.failed else _metrics_json(run),
            "keeps_limits": _keeps(run),
        }
        if run.failed:
            row["failure"] = run.error
        rows.append(row)
    return {"cases": rows}


def _scheme_json(scheme: Scheme | None) -> dict[str, Any] | None:
    if scheme is None:
        return None
    nominal = getattr(scheme.run, "nominal", None)
    if nominal is not None and not getattr(scheme.run, "robust", True):
        # Several cases on the configured plant: the reduction, or the first case's run.
        shown = nominal if scheme.run.failed else scheme.run
        return {
            "gains": list(scheme.gains),
            "metrics": _metrics_json(shown) if not shown.failed else {},
            "keeps_limits": scheme.keeps_limits,
            **_cases_json(scheme),
        }
    if nominal is None:
        return {
            "gains": list(scheme.gains),
            "metrics": _metrics_json(scheme.run),
            "keeps_limits": scheme.keeps_limits,
        }
    # A robust run, as the Rust tuner reports it: `metrics` is the worst case over the
    # samples, or the nominal run's when some sample failed (`failure` says which).
    shown = nominal if scheme.run.failed else scheme.run
    return {
        "gains": list(scheme.gains),
        "metrics": _metrics_json(shown) if not shown.failed else {},
        "keeps_limits": scheme.keeps_limits,
        "robust": {
            "plants": scheme.run.samples,
            "nominal": _metrics_json(nominal) if not nominal.failed else None,
            "failure": scheme.run.error if scheme.run.failed else None,
        },
        **_cases_json(scheme),
    }


def uncertainty_json(uncertainty: Uncertainty | None) -> dict[str, Any] | None:
    """The set of a robust tuning as the Rust tuner serialises it (None for a nominal one)."""
    if uncertainty is None:
        return None
    return {
        "seed": uncertainty.seed,
        "random": uncertainty.random,
        "ranges": {
            r.name: {"relative": r.relative}
            if r.relative is not None
            else {"absolute": {"min": r.low, "max": r.high}}
            for r in uncertainty.ranges
        },
    }


def grid_search_json(search: GridSearch | None) -> dict[str, Any] | None:
    """The scheme-2 grid search as the Rust tuner's `GridSearch` serialises it."""
    if search is None:
        return None

    def point(p: GridPoint | None) -> dict[str, Any] | None:
        if p is None:
            return None
        return {"tenths": list(p.tenths), "gains": list(p.gains), "objective": p.objective}

    return {
        "best": point(search.best),
        "best_corner": point(search.best_corner),
        "corners": search.corners,
        "feasible_corners": search.feasible_corners,
        "moves": search.moves,
        "evaluations": search.evaluations,
        "stop": search.stop,
    }


def record_json(record: IterationRecord) -> dict[str, Any]:
    """One iteration as the Rust tuner's `Iteration` serialises it."""
    return {
        "iteration": record.iteration,
        "phase": record.phase,
        "event": record.event,
        "gains": list(record.zeta),
        "objective": record.objective,
        "settling_time": record.settling_time,
        "r1": record.r1,
        "r2": record.r2,
        "step": record.step,
        "evaluations": record.evaluations,
    }


def report_json(report: TuningReport) -> dict[str, Any]:
    """The report as JSON-able data, with the Rust tuner's field names plus the log."""
    result = report.result
    return {
        "scenario": report.scenario.name,
        "torque_limits": list(report.scenario.torque_limits),
        "start": _scheme_json(report.start),
        "scheme1": _scheme_json(report.scheme1),
        "scheme2": _scheme_json(report.scheme2),
        "scheme2_rounded": _scheme_json(report.scheme2_rounded),
        "scheme2_search": grid_search_json(report.scheme2_search),
        "stop": result.stop,
        "iterations": result.iterations,
        "evaluations": result.evaluations,
        "failed_runs": report.failed_runs,
        "first_failure": report.first_failure,
        "workers": report.workers,
        "elapsed": report.elapsed,
        "uncertainty": uncertainty_json(report.uncertainty),
        "plants": 1 if report.uncertainty is None else report.uncertainty.size,
        "simulations": report.simulations,
        "log": [record_json(r) for r in result.log],
        **_tuning_cases_json(report.scenario, report.uncertainty),
    }


def _tuning_cases_json(scenario: Any, uncertainty: Uncertainty | None) -> dict[str, Any]:
    """The cases of a tuning, as the Rust tuner's `CasesFigures` (none for one case)."""
    cases = getattr(scenario, "cases", ())
    if len(cases) < 2:
        return {}
    return {
        "cases": {
            "names": [c.name for c in cases],
            "objective": scenario.objective,
            "simulations_per_evaluation": len(cases)
            * (1 if uncertainty is None else uncertainty.size),
        }
    }


@dataclass(frozen=True)
class GlobalReport:
    """A global method on top of a gradient tuning from the same start."""

    gradient: TuningReport
    result: GlobalResult
    #: The global scheme (the best candidate, gradient result included), re-simulated.
    scheme: Scheme | None
    failed_runs: int
    first_failure: str | None
    workers: int
    elapsed: float
    #: Single simulations of the global search (a robust evaluation is one per sample).
    simulations: int = 0


def tune_global(
    fmu: WmrFmu,
    scenario: Scenario,
    method: str,
    global_settings: GlobalSettings = GlobalSettings(),
    settings: Settings = Settings(),
    workers: int = 1,
    on_iteration: Callable[[IterationRecord], None] | None = None,
    on_progress: Callable[[Progress], None] | None = None,
    start: Vector | None = None,
    executor: Executor | None = None,
    uncertainty: Uncertainty | None = None,
) -> GlobalReport:
    """`tune` from `start` (default: the FMU's start gains), then the global search `method`
    on top of its result, both on `executor` (left open) if given, else on one local
    executor of `workers` processes."""
    if start is None:
        start = fmu.start_gains()
    # One executor for both stages: a pool or cluster is started once.
    used = local_executor(fmu, workers) if executor is None else executor
    try:
        return _tune_global(
            fmu,
            scenario,
            method,
            global_settings,
            settings,
            on_iteration,
            on_progress,
            start,
            used,
            uncertainty,
        )
    finally:
        if executor is None:
            used.close()


def _tune_global(
    fmu: WmrFmu,
    scenario: Scenario,
    method: str,
    global_settings: GlobalSettings,
    settings: Settings,
    on_iteration: Callable[[IterationRecord], None] | None,
    on_progress: Callable[[Progress], None] | None,
    start: Vector,
    executor: Executor,
    uncertainty: Uncertainty | None,
) -> GlobalReport:
    gradient = tune(
        fmu,
        scenario,
        settings,
        on_iteration=on_iteration,
        start=start,
        executor=executor,
        uncertainty=uncertainty,
    )
    limits = scenario.torque_limits
    base = scenario_parameters(scenario)
    with make_evaluator(
        fmu, base, executor=executor, uncertainty=uncertainty, scenario=scenario
    ) as evaluator:
        started = time.perf_counter()
        result = explore(
            method,
            evaluator,
            limits,
            start,
            gradient.result.best,
            gradient.result.evaluations,
            settings,
            global_settings,
            on_progress,
        )
        elapsed = time.perf_counter() - started
        scheme = None
        if result.best is not None:
            scheme = _resimulate(evaluator, result.best.point.zeta)
            if outcome_of(scheme.run) != result.best.point.outcome:
                raise RuntimeError(
                    f"the FMU is not deterministic: the global scheme re-simulated to "
                    f"{outcome_of(scheme.run)}, the search saw {result.best.point.outcome}"
                )
        return GlobalReport(
            gradient=gradient,
            result=result,
            scheme=scheme,
            failed_runs=evaluator.failed_runs,
            first_failure=evaluator.first_failure,
            workers=evaluator.workers,
            elapsed=elapsed,
            simulations=evaluator.simulations,
        )


def _source_json(source: str) -> dict[str, Any]:
    """`start 3` → {"kind": "start", "index": 3}, as the Rust tuner tags its sources."""
    kind, _, index = source.partition(" ")
    return {"kind": kind, "index": int(index)} if index else {"kind": kind}


def _point_json(point: Point | None) -> dict[str, Any] | None:
    if point is None:
        return None
    o = point.outcome
    return {
        "gains": list(point.zeta),
        "evaluation": {
            "failed": o.failed,
            "settling_time": o.settling_time,
            "band_ratio": o.band_ratio,
            "tau1_max": o.tau1_max,
            "tau2_max": o.tau2_max,
        },
    }


def _candidate_json(c: Candidate) -> dict[str, Any]:
    return {"source": _source_json(c.source), "point": _point_json(c.point)}


def _run_json(r: RunSummary) -> dict[str, Any]:
    return {
        "kind": r.kind,
        "index": r.index,
        "start": list(r.start),
        "population": r.population,
        "steps": r.steps,
        "evaluations": r.evaluations,
        "stop": r.stop,
        "best": _point_json(r.best),
    }


def progress_json(p: Progress) -> dict[str, Any]:
    """One progress record as the Rust tuner's `Progress` serialises it."""
    return {
        "stage": p.stage,
        "run": p.run,
        "step": p.step,
        "evaluations": p.evaluations,
        "budget": p.budget,
        "current": p.current,
        "best_objective": p.best_objective,
        "best_settling_time": p.best_settling_time,
        "best_gains": None if p.best_gains is None else list(p.best_gains),
    }


def reference_progress(record: IterationRecord, budget: int) -> Progress:
    """A gradient iteration of the reference run as a search log record (stage `reference`)."""
    feasible = record.phase == 2
    return Progress(
        stage="reference",
        run=0,
        step=record.iteration,
        evaluations=record.evaluations,
        budget=budget,
        current=record.objective,
        best_objective=record.objective if feasible else float("inf"),
        best_settling_time=record.settling_time if feasible else float("inf"),
        best_gains=record.zeta if feasible else None,
    )


def global_report_json(report: GlobalReport) -> dict[str, Any]:
    """The gradient report's fields, then `method` and `global`, with the Rust tuner's names."""
    result = report.result
    cfg = result.settings
    return {
        **report_json(report.gradient),
        "method": result.method,
        "global": {
            "method": result.method,
            "settings": {
                "budget": cfg.budget,
                "seed": cfg.seed,
                "sigma0": cfg.sigma0,
                "population": cfg.population,
                "tol_fun_hist": cfg.tol_fun_hist,
                "spread": cfg.spread,
            },
            "scheme": _scheme_json(report.scheme),
            "source": None if result.best is None else _source_json(result.best.source),
            "evaluations": result.evaluations,
            "reference_evaluations": result.reference_evaluations,
            "total_evaluations": result.total_evaluations,
            "runs": [_run_json(r) for r in result.runs],
            "candidates": [_candidate_json(c) for c in result.candidates],
            "failed_runs": report.failed_runs,
            "first_failure": report.first_failure,
            "workers": report.workers,
            "elapsed": report.elapsed,
            "simulations": report.simulations,
        },
    }
