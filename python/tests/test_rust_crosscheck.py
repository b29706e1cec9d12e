"""The Python side against the Rust `wmr-tuner`: two drivers, one FMU, the same numbers
(the gradient method, and the multi-start global method built on it).

Skipped (with the reason) only when the tuner binary is not built; the FMU itself is
required as everywhere else.
"""

from __future__ import annotations

import itertools
import json
import subprocess
from pathlib import Path
from typing import Any

import pytest

from wmr_fmu.fmu import Runner, WmrFmu
from wmr_fmu.global_search import GlobalSettings
from wmr_fmu.optimizer import Settings
from wmr_fmu.scenarios import CONTROLLERS, SCENARIOS
from wmr_fmu.tuner import global_report_json, report_json, scenario_parameters, tune, tune_global

CASES = list(itertools.product(sorted(SCENARIOS), sorted(CONTROLLERS)))


def _tuner(binary: Path, fmu_file: Path, command_line: str) -> dict[str, Any]:
    """The tuner's `--json` report for `command_line` on the FMU under test."""
    args = [*command_line.split(), "--fmu", str(fmu_file), "--json"]
    done = subprocess.run(
        [str(binary), *args],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert done.returncode == 0, f"{binary} {command_line} failed:\n{done.stderr}"
    return json.loads(done.stdout)


@pytest.mark.parametrize(("scenario", "controller"), CASES)
def test_metrics_equal_the_rust_tuner(
    fmu_file: Path, runner: Runner, tuner_binary: Path, scenario: str, controller: str
) -> None:
    # clap spells the enumeration items in kebab case (model-based).
    rust_controller = controller.replace("_", "-")
    rust = _tuner(
        tuner_binary, fmu_file, f"simulate --scenario {scenario} --controller {rust_controller}"
    )
    ours = runner.run(scenario_parameters(SCENARIOS[scenario], controller))
    assert not ours.failed, ours.error
    python = {k.removeprefix("metrics."): v for k, v in ours.metrics.items()}
    assert python == rust["metrics"]


def _close(a: Any, b: Any) -> bool:
    """Equal, or for floats within 1e-6 relative (the agreement docs/OPTIMIZER.md demands)."""
    if isinstance(a, float) and isinstance(b, (int, float)):
        return a == b or abs(a - b) <= 1e-6 * max(abs(a), abs(b))
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_close(x, y) for x, y in zip(a, b))
    return a == b


@pytest.mark.parametrize(
    ("scenario", "max_iterations"),
    [("circle", 5), ("circle", 100), ("spiral", 100), ("parabolic", 100)],
)
def test_optimiser_matches_the_rust_tuner(
    fmu: WmrFmu,
    fmu_file: Path,
    tuner_binary: Path,
    tmp_path: Path,
    scenario: str,
    max_iterations: int,
) -> None:
    """Same iterates, stop, schemes 1 and 2 (gains, settling time) as `wmr-tuner optimize`;
    scheme 2 and its grid search bit for bit."""
    rust_log = tmp_path / "rust.jsonl"
    rust = _tuner(
        tuner_binary,
        fmu_file,
        f"optimize --scenario {scenario} --max-iterations {max_iterations} --quiet"
        f" --log {rust_log}",
    )
    python = report_json(tune(fmu, SCENARIOS[scenario], Settings(max_iterations=max_iterations)))

    theirs_log = [json.loads(line) for line in rust_log.read_text().splitlines()]
    assert len(python["log"]) == len(theirs_log)
    for ours, theirs in zip(python["log"], theirs_log):
        assert ours.keys() == theirs.keys()
        for key in ours:
            assert _close(ours[key], theirs[key]), (ours["iteration"], key, ours, theirs)

    for key in ("stop", "iterations", "evaluations", "failed_runs"):
        assert python[key] == rust[key], key
    for scheme in ("start", "scheme1", "scheme2_rounded", "scheme2"):
        ours, theirs = python[scheme], rust[scheme]
        assert (ours is None) == (theirs is None), scheme
        if ours is None:
            continue
        assert _close(ours["gains"], theirs["gains"]), (scheme, ours["gains"], theirs["gains"])
        ts_ours, ts_theirs = ours["metrics"]["settling_time"], theirs["metrics"]["settling_time"]
        assert _close(ts_ours, ts_theirs), (scheme, ts_ours, ts_theirs)
        assert ours["keeps_limits"] == theirs["keeps_limits"], scheme
    # The grid search: the same points, the same count, the same result, exactly.
    assert python["scheme2_search"] == rust["scheme2_search"]
    if python["scheme2"] is not None:
        assert python["scheme2"]["gains"] == rust["scheme2"]["gains"]
        assert python["scheme2"]["metrics"] == rust["scheme2"]["metrics"]
        assert python["scheme2_search"]["best"]["gains"] == python["scheme2"]["gains"]
    search = python["scheme2_search"]
    assert (python["scheme2"] is None) == (search is None or search["best"] is None)


@pytest.mark.parametrize(
    ("scenario", "budget", "seed"), [("circle", 400, 3), ("parabolic", 600, 2)]
)
def test_multistart_matches_the_rust_tuner(
    fmu: WmrFmu, fmu_file: Path, tuner_binary: Path, scenario: str, budget: int, seed: int
) -> None:
    """The same SplitMix64 starts, gradient runs, candidates and global scheme (docs/OPTIMIZER.md,
    "Global methods"); CMA-ES is not compared, its two libraries differ."""
    rust = _tuner(
        tuner_binary,
        fmu_file,
        f"optimize --scenario {scenario} --method multistart --budget {budget} --seed {seed}"
        " --quiet",
    )["global"]
    python = global_report_json(
        tune_global(
            fmu, SCENARIOS[scenario], "multistart", GlobalSettings(budget=budget, seed=seed)
        )
    )["global"]
    for key in ("evaluations", "reference_evaluations", "total_evaluations", "source"):
        assert python[key] == rust[key], key
    assert len(python["runs"]) == len(rust["runs"]) > 0
    for ours, theirs in zip(python["runs"], rust["runs"]):
        for key in ("kind", "index", "steps", "evaluations", "stop"):
            assert ours[key] == theirs[key], (key, ours, theirs)
        assert _close(ours["start"], theirs["start"]), (ours["start"], theirs["start"])
    assert [c["source"] for c in python["candidates"]] == [c["source"] for c in rust["candidates"]]
    assert _close(python["scheme"]["gains"], rust["scheme"]["gains"])
    assert _close(
        python["scheme"]["metrics"]["settling_time"], rust["scheme"]["metrics"]["settling_time"]
    )


@pytest.fixture(scope="module")
def robust_tuner(tuner_binary: Path) -> Path:
    """The tuner, which must have `--robust` (docs/OPTIMIZER.md, "Robust tuning")."""
    done = subprocess.run(
        [str(tuner_binary), "optimize", "--help"], capture_output=True, text=True, check=False
    )
    assert "--robust" in done.stdout, f"{tuner_binary} has no optimize --robust"
    return tuner_binary


def _metrics(run) -> dict[str, Any]:
    return {k.removeprefix("metrics."): v for k, v in run.metrics.items()}


@pytest.mark.parametrize(
    ("study", "max_iterations"),
    [("--scenario circle", 100), ("--config tuner/configs/circle-robust.toml", 10)],
)
def test_robust_optimiser_matches_the_rust_tuner(
    fmu: WmrFmu,
    fmu_file: Path,
    robust_tuner: Path,
    tmp_path: Path,
    study: str,
    max_iterations: int,
) -> None:
    """The same worst-case iterates, stop and scheme 1, for the default set (25 plants, two
    absolute sensor ranges among them) from the scenario and from the shipped robust config,
    which writes it out with the default bounds; Rust's schemes
    re-simulated here give the same worst case and nominal run bit for bit."""
    from wmr_fmu.config import load_config
    from wmr_fmu.optimizer import Optimizer
    from wmr_fmu.robust import RobustEvaluator
    from wmr_fmu.tuner import record_json, uncertainty_json
    from wmr_fmu.uncertainty import DEFAULT_UNCERTAINTY

    repo = Path(__file__).resolve().parents[2]
    if study.startswith("--config"):
        config = load_config(repo / study.split()[1], fmu)
        scenario, uncertainty = config.scenario, config.uncertainty
        study = f"--config {repo / study.split()[1]}"
    else:
        scenario, uncertainty = SCENARIOS["circle"], DEFAULT_UNCERTAINTY
    rust_log = tmp_path / "rust.jsonl"
    rust = _tuner(
        robust_tuner,
        fmu_file,
        f"optimize {study} --robust --max-iterations {max_iterations} --quiet --log {rust_log}",
    )
    base = scenario_parameters(scenario)
    limits = (scenario.tau_max, scenario.tau_max)
    with RobustEvaluator(fmu, base, uncertainty) as evaluator:
        ours = Optimizer(evaluator, limits, Settings(max_iterations=max_iterations)).run(
            fmu.start_gains()
        )
    theirs_log = [json.loads(line) for line in rust_log.read_text().splitlines()]
    assert len(ours.log) == len(theirs_log)
    for record, theirs in zip(ours.log, theirs_log):
        mine = record_json(record)
        for key in mine:
            assert _close(mine[key], theirs[key]), (mine["iteration"], key, mine, theirs)
    assert (ours.stop, ours.iterations, ours.evaluations) == (
        rust["stop"],
        rust["iterations"],
        rust["evaluations"],
    )
    assert ours.best is not None
    assert _close(list(ours.best.zeta), rust["scheme1"]["gains"])
    assert rust["uncertainty"] == uncertainty_json(uncertainty)
    assert rust["plants"] == uncertainty.size
    with RobustEvaluator(fmu, base, uncertainty) as evaluator:
        for name in ("start", "scheme1", "scheme2"):
            theirs = rust[name]
            mine = evaluator.run([tuple(theirs["gains"])])[0]
            assert not mine.failed and theirs["robust"]["failure"] is None, name
            assert _metrics(mine) == theirs["metrics"], name
            assert _metrics(mine.nominal) == theirs["robust"]["nominal"], name


def test_robust_multistart_matches_the_rust_tuner(
    fmu: WmrFmu, fmu_file: Path, robust_tuner: Path
) -> None:
    from wmr_fmu.global_search import search
    from wmr_fmu.robust import RobustEvaluator
    from wmr_fmu.uncertainty import DEFAULT_UNCERTAINTY

    circle = SCENARIOS["circle"]
    rust = _tuner(
        robust_tuner,
        fmu_file,
        "optimize --scenario circle --robust --method multistart --budget 120 --seed 3"
        " --max-iterations 10 --quiet",
    )["global"]
    with RobustEvaluator(fmu, scenario_parameters(circle), DEFAULT_UNCERTAINTY) as evaluator:
        ours = search(
            "multistart",
            evaluator,
            (circle.tau_max, circle.tau_max),
            fmu.start_gains(),
            Settings(max_iterations=10),
            GlobalSettings(budget=120, seed=3),
        )
    assert ours.evaluations == rust["evaluations"]
    assert len(ours.runs) == len(rust["runs"]) > 0
    for mine, theirs in zip(ours.runs, rust["runs"]):
        assert (mine.kind, mine.index, mine.steps, mine.evaluations, mine.stop) == (
            theirs["kind"],
            theirs["index"],
            theirs["steps"],
            theirs["evaluations"],
            theirs["stop"],
        )
    assert (ours.best is None) == (rust["scheme"] is None)
    if ours.best is not None:
        assert _close(list(ours.best.point.zeta), rust["scheme"]["gains"])
