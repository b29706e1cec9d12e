"""The Python side against the Rust `wmr-tuner`: two drivers, one FMU, the same numbers.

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
from wmr_fmu.optimizer import Settings
from wmr_fmu.scenarios import CONTROLLERS, SCENARIOS
from wmr_fmu.tuner import report_json, scenario_parameters, tune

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


def _relative_gap(a: float, b: float) -> float:
    return abs(a - b) / max(abs(a), abs(b), 1e-300)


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


def test_optimiser_matches_the_rust_tuner(fmu: WmrFmu, fmu_file: Path, tuner_binary: Path) -> None:
    """`optimize --scenario circle --max-iterations 5`: same gains and settling time."""
    rust = _tuner(tuner_binary, fmu_file, "optimize --scenario circle --max-iterations 5 --quiet")
    python = report_json(tune(fmu, SCENARIOS["circle"], Settings(max_iterations=5)))
    assert python["stop"] == rust["stop"]
    assert (python["iterations"], python["evaluations"]) == (
        rust["iterations"],
        rust["evaluations"],
    )
    for scheme in ("scheme1", "scheme2"):
        ours, theirs = python[scheme], rust[scheme]
        assert (ours is None) == (theirs is None), scheme
        if ours is None:
            continue
        for a, b in zip(ours["gains"], theirs["gains"], strict=True):
            assert _relative_gap(a, b) <= 1e-6, (scheme, ours["gains"], theirs["gains"])
        ts_a, ts_b = ours["metrics"]["settling_time"], theirs["metrics"]["settling_time"]
        assert _relative_gap(ts_a, ts_b) <= 1e-6, (scheme, ts_a, ts_b)
        assert ours["keeps_limits"] == theirs["keeps_limits"]
