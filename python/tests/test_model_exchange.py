"""Model Exchange through fmpy (docs/MODEL_EXCHANGE.md): WmrPlant and WmrTracking of both FMI
versions validate, and under fmpy's own integrators reproduce the Co-Simulation FMU: the
`Euler` solver at step_size within 1e-9 relative (not bit for bit: fmpy's Euler steps by
`t_next - t`, which rounds away from step_size), CVODE to its tolerance.
"""

from __future__ import annotations

import json
from pathlib import Path

import fmpy
import numpy as np
import pytest
from conftest import fmu_file_path
from fmpy.validation import validate_fmu

from wmr_fmu.fmu import REAL_METRICS

FMU_DIR = fmu_file_path().parent
STEP = 0.01
METRICS = tuple(m for m in REAL_METRICS if m != "metrics.band_ratio")
STATE = ("x", "y", "theta", "v", "w")


def _path(version: str, name: str) -> str:
    path = FMU_DIR / version / f"{name}.fmu" if version else FMU_DIR / f"{name}.fmu"
    if not Path(path).is_file():
        pytest.fail(f"{path} not found: run `cargo xtask bundle`", pytrace=False)
    return str(path)


VERSIONS = ("", "fmi3")


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("name", ("WmrPlant", "WmrTracking"))
def test_both_interfaces_validate(version: str, name: str) -> None:
    path = _path(version, name)
    assert validate_fmu(path) == []
    md = fmpy.read_model_description(path)
    assert md.modelExchange.modelIdentifier == md.coSimulation.modelIdentifier == name
    assert [u.variable.name for u in md.derivatives] == [f"der({s})" for s in STATE]
    assert [u.variable.derivative.name for u in md.derivatives] == list(STATE)
    assert md.numberOfEventIndicators == 0


@pytest.mark.parametrize("version", VERSIONS)
def test_the_controller_is_co_simulation_only(version: str) -> None:
    assert fmpy.read_model_description(_path(version, "WmrController")).modelExchange is None


def _simulate(path: str, fmi_type: str, outputs: tuple[str, ...], **options: object) -> np.ndarray:
    return fmpy.simulate_fmu(
        path,
        fmi_type=fmi_type,
        stop_time=5.0,
        step_size=STEP,
        output_interval=STEP,
        output=list(outputs),
        **options,
    )


@pytest.mark.parametrize("version", VERSIONS)
def test_euler_model_exchange_reproduces_the_co_simulation_metrics(version: str) -> None:
    path = _path(version, "WmrTracking")
    me = _simulate(path, "ModelExchange", METRICS + STATE, solver="Euler")
    cs = _simulate(path, "CoSimulation", METRICS + STATE)
    for name in METRICS + STATE:
        assert me[name][-1] == pytest.approx(cs[name][-1], rel=1e-9, abs=0.0), name


@pytest.mark.parametrize("version", VERSIONS)
def test_cvode_integrates_the_plant(version: str) -> None:
    # Constant torques: v and w are exactly linear in t, which CVODE must find.
    start = {"tau1": 0.5, "tau2": 0.3}
    path = _path(version, "WmrPlant")
    me = _simulate(
        path, "ModelExchange", STATE, solver="CVode", relative_tolerance=1e-8, start_values=start
    )
    t = me["time"][-1]
    assert me["v"][-1] == pytest.approx(t * (0.5 + 0.3) / (50.0 * 0.1), rel=1e-7)
    assert me["w"][-1] == pytest.approx(t * (0.5 - 0.3) * 0.25 / (5.4 * 0.1), rel=1e-7)
    cs = _simulate(path, "CoSimulation", STATE, start_values=start)
    # Euler's error at 0.01 s against the variable-step solution: small, but not zero.
    assert 0.0 < abs(me["x"][-1] - cs["x"][-1]) < 1e-2


def _cli_metrics(capsys: pytest.CaptureFixture[str], *flags: str) -> dict[str, object]:
    from wmr_fmu.cli import main

    assert main(["simulate", "--scenario", "spiral", "--json", *flags]) == 0
    return json.loads(capsys.readouterr().out)


def test_the_cli_runs_the_model_exchange_interface(capsys: pytest.CaptureFixture[str]) -> None:
    cs = _cli_metrics(capsys)
    euler = _cli_metrics(capsys, "--interface", "model-exchange", "--solver", "euler")
    assert euler["interface"] == {"model-exchange": "euler"}
    for name, value in cs["metrics"].items():
        assert euler["metrics"][name] == pytest.approx(value, rel=1e-9, abs=0.0), name
    cvode = _cli_metrics(capsys, "--interface", "model-exchange")
    assert cvode["interface"] == {"model-exchange": "cvode"}
    # A different integrator, the same closed loop: close, not equal.
    assert cvode["metrics"]["settling_time"] != cs["metrics"]["settling_time"]
    assert cvode["metrics"]["tau1_max"] == pytest.approx(cs["metrics"]["tau1_max"], rel=0.02)
