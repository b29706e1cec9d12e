"""`python -m wmr_fmu integrator` ("The integrator" of the study's report): each scheme of a
study summary through Co-Simulation, which must give the summary's settling time exactly, and
through Model Exchange under CVODE; a summary the FMU does not reproduce is one line.
"""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from wmr_fmu import integrator
from wmr_fmu.cli import main
from wmr_fmu.fmu import WmrFmu, final_metrics
from wmr_fmu.scenarios import PAPER_GAINS, SCENARIOS, gains_parameters
from wmr_fmu.tuner import scenario_parameters

HEADER = "scenario,scheme,controller,k1,k2,k3,rho1,rho2,t_s\n"


def _summary(fmu_file: Path, tmp_path: Path, shift: float = 0.0) -> Path:
    """A two-row summary of the circle, with the settling times the FMU gives (plus `shift`)."""
    rows = []
    with WmrFmu(fmu_file) as fmu:
        for scheme, controller, gains in (
            ("backstepping", "backstepping", None),
            ("scheme1", "model_based", integrator.PAPER_SCHEME1["circle"]),
        ):
            parameters = scenario_parameters(SCENARIOS["circle"], controller)
            parameters.update(gains_parameters(gains or PAPER_GAINS))
            t_s = final_metrics(fmu.simulate(parameters, fmu.step_size))["metrics.settling_time"]
            k = ",".join(repr(g) for g in gains) if gains else ",,,,"
            rows.append(f"circle,{scheme},{controller},{k},{t_s + shift!r}\n")
    path = tmp_path / "summary.csv"
    path.write_text(HEADER + "".join(rows), encoding="utf-8")
    return path


def test_each_scheme_of_a_summary_runs_under_both_integrators(
    fmu_file: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "integrator.csv"
    code = main(
        [
            "integrator",
            "--fmu",
            str(fmu_file),
            "--summary",
            str(_summary(fmu_file, tmp_path)),
            "--out",
            str(out),
        ]
    )
    assert code == 0
    with out.open(newline="", encoding="utf-8") as file:
        rows = list(csv.DictReader(file))
    assert [r["scheme"] for r in rows] == ["backstepping", "scheme1"]
    assert tuple(rows[0]) == integrator.COLUMNS
    for row in rows:
        # CVODE integrates the same loop: close to the Euler step's figures, not equal.
        t_s_cs, t_s_cvode = float(row["t_s_cs"]), float(row["t_s_cvode"])
        assert t_s_cs != t_s_cvode
        assert abs(t_s_cvode - t_s_cs) < 0.5
        assert abs(float(row["tau2_max_cvode"]) / float(row["tau2_max_cs"]) - 1) < 0.01
        assert row["keeps_limit_cs"] == row["keeps_limit_cvode"] == "false"
    printed = capsys.readouterr().out.strip().splitlines()
    assert printed[0].startswith("| scenario | scheme | t_s CS (s) |")
    assert len([line for line in printed if line.startswith("| circle |")]) == 2
    assert printed[-1].startswith("Under CVODE no scheme's torque-limit verdict changes")


def test_a_summary_this_fmu_does_not_reproduce_is_one_line(
    fmu_file: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    summary = _summary(fmu_file, tmp_path, shift=1e-9)
    assert main(["integrator", "--fmu", str(fmu_file), "--summary", str(summary)]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert err.startswith("error: circle backstepping: this FMU's Co-Simulation run settles at")
