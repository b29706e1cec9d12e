"""Algorithm 1 on the FMU and the command line: determinism, feasibility, outputs."""

from __future__ import annotations

import csv
import json
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

from wmr_fmu.fmu import WmrFmu
from wmr_fmu.optimizer import Settings
from wmr_fmu.scenarios import PAPER_GAINS, SCENARIOS
from wmr_fmu.tuner import tune

CIRCLE = SCENARIOS["circle"]


def test_pool_and_serial_evaluation_agree_exactly(fmu: WmrFmu) -> None:
    settings = Settings(max_iterations=3)
    serial = tune(fmu, CIRCLE, settings, workers=1)
    pooled = tune(fmu, CIRCLE, settings, workers=2)
    assert serial.result.log == pooled.result.log
    assert serial.result.stop == pooled.result.stop
    assert serial.scheme1 is not None and pooled.scheme1 is not None
    assert serial.scheme1.gains == pooled.scheme1.gains
    # Every iterate is feasible in the exact sense, and the start is the paper's gains.
    assert serial.result.log[0].zeta == pytest.approx(PAPER_GAINS, rel=1e-15)
    assert serial.scheme1.keeps_limits
    assert serial.scheme1.run.metrics["metrics.tau1_max"] <= CIRCLE.tau_max
    assert serial.scheme1.run.metrics["metrics.tau2_max"] <= CIRCLE.tau_max


def _cli(command_line: str) -> subprocess.CompletedProcess[str]:
    """`python -m wmr_fmu` with these (shell-quoted) arguments, in a fresh process."""
    return subprocess.run(
        [sys.executable, "-m", "wmr_fmu", *shlex.split(command_line)],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )


def test_optimize_command(fmu_file: Path, tmp_path: Path) -> None:
    log, plot = tmp_path / "log.csv", tmp_path / "tuning.png"
    done = _cli(
        f"optimize --scenario circle --max-iterations 5 --json --log {log} --plot {plot}"
        f" --fmu {fmu_file}"
    )
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    assert report["scenario"] == "circle" and report["iterations"] == 5
    assert report["scheme1"]["keeps_limits"] is True
    assert len(report["scheme1"]["gains"]) == 5
    assert "it   1" in done.stderr, "progress goes to stderr"
    with open(log, newline="") as f:
        rows = list(csv.DictReader(f))
    assert [int(r["iteration"]) for r in rows] == [0, 1, 2, 3, 4, 5]
    assert plot.read_bytes().startswith(b"\x89PNG")


def test_simulate_command(fmu_file: Path, tmp_path: Path) -> None:
    out, plot = tmp_path / "run.csv", tmp_path / "run.png"
    done = _cli(
        f"simulate --scenario spiral --controller backstepping --json --out {out} --plot {plot}"
        f" --fmu {fmu_file}"
    )
    assert done.returncode == 0, done.stderr
    summary = json.loads(done.stdout)
    assert summary["diverged"] is False and summary["metrics"]["settled"] is True
    with open(out, newline="") as f:
        rows = list(csv.reader(f))
    assert len(rows) == 1 + 8001
    assert rows[0][0] == "time" and "tau1" in rows[0]
    assert plot.read_bytes().startswith(b"\x89PNG")


def test_no_feasible_point_exits_with_3(fmu_file: Path) -> None:
    """One iteration leaves the circle start (r2 = 1.65) still infeasible."""
    done = _cli(f"optimize --scenario circle --max-iterations 1 --json --quiet --fmu {fmu_file}")
    assert done.returncode == 3, done.stderr
    report = json.loads(done.stdout)
    assert report["scheme1"] is None and report["stop"] == "max_iterations"
    assert "no gains keeping the torque limits" in done.stderr


def test_missing_fmu_is_a_clear_error(tmp_path: Path) -> None:
    done = _cli(f"simulate --fmu {tmp_path / 'nope.fmu'}")
    assert done.returncode == 1
    assert "cargo xtask bundle" in done.stderr


def _keeps_every_limit(run_metrics: dict, tau_max: float) -> bool:
    return (
        run_metrics["metrics.tau1_max"] <= tau_max
        and run_metrics["metrics.tau2_max"] <= tau_max
        and bool(run_metrics["metrics.settled"])
    )


def _check_scheme2(report) -> float:
    """What holds for every scheme 2; returns its settling time."""
    s2, search = report.scheme2, report.scheme2_search
    assert s2 is not None and search is not None and search.best is not None
    assert s2.keeps_limits and _keeps_every_limit(s2.run.metrics, report.scenario.tau_max)
    assert s2.gains == tuple(n / 10.0 for n in search.best.tenths)
    assert all(n >= 1 for n in search.best.tenths) and search.best.tenths[1] >= 10
    ts = s2.run.metrics["metrics.settling_time"]
    assert ts == search.best.objective
    assert search.best_corner is not None and ts <= search.best_corner.objective
    return ts


@pytest.mark.parametrize(
    ("scenario", "rounding_keeps_the_limits"),
    [("circle", False), ("spiral", False), ("parabolic", True)],
)
def test_scheme2_keeps_every_limit(
    fmu: WmrFmu, scenario: str, rounding_keeps_the_limits: bool
) -> None:
    report = tune(fmu, SCENARIOS[scenario])
    ts = _check_scheme2(report)
    # The paper's rounding breaks a limit in the circle and the spiral (issue 13): the search
    # is what keeps them. In the parabolic scenario it keeps them, and the search beats it.
    rounded = report.scheme2_rounded
    assert rounded is not None
    keeps = _keeps_every_limit(rounded.run.metrics, SCENARIOS[scenario].tau_max)
    assert keeps == rounding_keeps_the_limits
    if keeps:
        assert ts < rounded.run.metrics["metrics.settling_time"]


@pytest.mark.parametrize(("scenario", "iterations"), [("circle", 4), ("spiral", 3)])
def test_scheme2_is_never_worse_than_a_rounding_that_keeps_the_limits(
    fmu: WmrFmu, scenario: str, iterations: int
) -> None:
    report = tune(fmu, SCENARIOS[scenario], Settings(max_iterations=iterations))
    rounded = report.scheme2_rounded
    assert rounded is not None
    assert _keeps_every_limit(rounded.run.metrics, SCENARIOS[scenario].tau_max)
    assert _check_scheme2(report) <= rounded.run.metrics["metrics.settling_time"]
