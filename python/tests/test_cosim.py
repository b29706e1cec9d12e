"""Tuning WmrController.fmu co-simulated with a plant FMU (`optimize --plant`).

With our WmrPlant the optimiser sees the monolithic runs bit for bit; a plant that does not fit
is rejected before any run, naming the variable; and against a foreign plant (the C plant of
tuner/tests/foreign_plant: heavier, motor lag, other names) the tuner adapts the gains.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import zipfile
from collections.abc import Iterator
from pathlib import Path

import pytest
from conftest import REPO_ROOT, fmu_file_path

from wmr_fmu.cli import main
from wmr_fmu.cosim import CoSimExecutor, Plant, PlantError, check, load_plant_map, plant_map
from wmr_fmu.executors import InProcess
from wmr_fmu.fmu import WmrFmu
from wmr_fmu.optimizer import Optimizer, Settings
from wmr_fmu.scenarios import SCENARIOS, gains_parameters
from wmr_fmu.tuner import FmuEvaluator, outcome_of, scenario_parameters

FMU_DIR = fmu_file_path().parent
FOREIGN = REPO_ROOT / "tuner" / "tests" / "foreign_plant"
IDENTIFIER = "HeavyLagPlant"
MAPPING = {
    "tau1": "torque_left",
    "tau2": "torque_right",
    "x": "pos_x",
    "y": "pos_y",
    "theta": "heading",
    "v": "speed",
    "w": "yaw_rate",
}


@pytest.fixture(scope="module")
def library(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The foreign plant compiled once with `cc`."""
    if shutil.which("cc") is None:
        pytest.fail("the C compiler `cc` is needed to build the foreign plant", pytrace=False)
    out = tmp_path_factory.mktemp("plant") / f"{IDENTIFIER}.so"
    subprocess.run(
        ["cc", "-shared", "-fPIC", "-O2", "-o", str(out), str(FOREIGN / "plant.c"), "-lm"],
        check=True,
    )
    return out


def build(directory: Path, library: Path, name: str, edit=lambda md: md) -> Path:
    """`directory/NAME.fmu`: the compiled plant and its (edited) modelDescription.xml."""
    description = edit((FOREIGN / "modelDescription.xml").read_text())
    path = directory / f"{name}.fmu"
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("modelDescription.xml", description)
        z.write(library, f"binaries/linux64/{IDENTIFIER}.so")
    return path


@pytest.fixture(scope="module")
def controller() -> Iterator[WmrFmu]:
    with WmrFmu(FMU_DIR / "WmrController.fmu") as opened:
        yield opened


def optimise(fmu: WmrFmu, executor, scenario: str, settings: Settings, start=None, extra=None):
    limits = (SCENARIOS[scenario].tau_max,) * 2
    base = {**scenario_parameters(SCENARIOS[scenario]), **(extra or {})}
    with FmuEvaluator(fmu, base, executor=executor) as evaluator:
        result = Optimizer(evaluator, limits, settings).run(start or fmu.start_gains())
    return result


def test_with_wmr_plant_the_optimiser_sees_the_monolithic_runs_bit_for_bit(
    fmu: WmrFmu, controller: WmrFmu
) -> None:
    settings = Settings(max_iterations=2)
    # A robot heavier than the controller's model, simulated at another step: the same to
    # WmrPlant (its robot.* is WmrTracking's plant.*) as to the monolithic FMU.
    heavier = {"plant.m": 55.0, "plant.J": 6.0, "step_size": 0.02}
    mono = InProcess(fmu)
    try:
        expected = optimise(fmu, mono, "spiral", settings, extra=heavier)
    finally:
        mono.close()
    plant = Plant(FMU_DIR / "WmrPlant.fmu")
    # Two worker processes: the pool, as `--workers 2` uses it.
    split = CoSimExecutor(controller, plant, workers=2)
    try:
        got = optimise(controller, split, "spiral", settings, extra=heavier)
    finally:
        split.close()
        plant.close()
    assert got.log == expected.log
    assert got.best == expected.best and got.stop == expected.stop
    assert expected.iterations == 2 and expected.best is not None
    assert expected.best.zeta != expected.start.zeta


def test_a_plant_that_does_not_fit_is_rejected_naming_the_variable(
    tmp_path: Path, library: Path, controller: WmrFmu
) -> None:
    plant = build(tmp_path, library, "heavy")

    def error(path: Path, mapping: dict[str, str]) -> str:
        with pytest.raises(PlantError) as info:
            Plant(path, mapping)
        return str(info.value)

    e = error(plant, {})
    assert 'heavy.fmu: no variable "tau1" (mapped from tau1)' in e and "[plant_fmu]" in e
    e = error(plant, {**MAPPING, "tau1": "applied_left"})
    assert 'variable "applied_left" (mapped from tau1) has causality local, must be input' in e
    e = error(plant, {**MAPPING, "v": "mass"})
    assert 'variable "mass" (mapped from v) has causality parameter, must be output' in e
    e = error(plant, {**MAPPING, "initial.x0": "x_begin"})
    assert 'no variable "x_begin" (mapped from initial.x0)' in e
    e = error(plant, {**MAPPING, "initial.x0": "applied_right"})
    assert "(mapped from initial.x0) has causality local, must be parameter" in e
    local = build(
        tmp_path,
        library,
        "local",
        lambda md: md.replace(
            'name="pos_y" valueReference="3" causality="output"',
            'name="pos_y" valueReference="3" causality="local"',
        ),
    )
    e = error(local, MAPPING)
    assert 'variable "pos_y" (mapped from y) has causality local, must be output' in e
    me = build(
        tmp_path,
        library,
        "me",
        lambda md: md.replace(
            '<CoSimulation modelIdentifier="HeavyLagPlant" '
            'canHandleVariableCommunicationStepSize="true"/>',
            '<ModelExchange modelIdentifier="HeavyLagPlant"/>',
        ),
    )
    assert "me.fmu has no Co-Simulation interface (it is Model Exchange only)" in error(me, MAPPING)
    with pytest.raises(PlantError, match="maps to that variable already"):
        plant_map({"tau1": "t", "tau2": "t"})
    # Parameters neither FMU has, and values the plant refuses, before any run.
    fitting = Plant(plant, MAPPING)
    try:
        with pytest.raises(PlantError, match=r"unknown parameter 'robot\.wheels'"):
            check(controller, fitting, {"robot.wheels": 3.0})
        with pytest.raises(PlantError, match="motor_lag must be positive"):
            check(controller, fitting, {"motor_lag": 0.0})
    finally:
        fitting.close()


def test_the_cli_rejects_before_any_run(
    tmp_path: Path, library: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    plant = build(tmp_path, library, "heavy")
    code = main(["optimize", "--plant", str(plant), "--quiet", "--max-iterations", "1"])
    captured = capsys.readouterr()
    assert code == 1 and captured.out == ""
    assert 'no variable "tau1" (mapped from tau1)' in captured.err
    config = tmp_path / "map.toml"
    config.write_text(
        "[plant_fmu]\n" + "".join(f'{k} = "{v}"\n' for k, v in {**MAPPING, "w": "x"}.items())
    )
    assert main(["optimize", "--plant", str(plant), "--plant-map", str(config)]) == 1
    assert 'no variable "x" (mapped from w)' in capsys.readouterr().err


def test_against_a_heavier_lagging_plant_the_tuner_adapts_the_gains(
    tmp_path: Path, library: Path, fmu: WmrFmu, controller: WmrFmu
) -> None:
    config = tmp_path / "map.toml"
    config.write_text("[plant_fmu]\n" + "".join(f'{k} = "{v}"\n' for k, v in MAPPING.items()))
    mapping = load_plant_map(config)
    assert mapping == MAPPING
    plant = Plant(build(tmp_path, library, "heavy"), mapping)
    mono = InProcess(fmu)
    heavy = CoSimExecutor(controller, plant)
    try:
        ours = optimise(fmu, mono, "circle", Settings(max_iterations=60)).best
        assert ours is not None
        base = scenario_parameters(SCENARIOS["circle"])
        there = outcome_of(heavy.run([{**base, **gains_parameters(ours.zeta)}])[0])
        # Our gains break the heavy plant's torque limits (2 N·m), or settle later on it.
        tuned = optimise(controller, heavy, "circle", Settings(max_iterations=4), ours.zeta)
        assert tuned.best is not None, "no gains keeping the limits on the heavy plant"
        assert tuned.best.zeta != ours.zeta
        mine = tuned.best.outcome
        assert max(mine.tau1_max, mine.tau2_max) <= 2.0
        assert (
            max(there.tau1_max, there.tau2_max) > 2.0 or there.settling_time > mine.settling_time
        ), there
        # Our robot's run differs from the heavy plant's with the same gains.
        assert there != ours.outcome
    finally:
        mono.close()
        heavy.close()
        plant.close()


def test_the_cli_with_wmr_plant_reports_what_the_monolithic_fmu_does(
    capsys: pytest.CaptureFixture[str],
) -> None:
    def report(*extra: str) -> dict:
        args = ["optimize", "--scenario", "circle", "--max-iterations", "1", "--json", "--quiet"]
        code = main([*args, *extra])
        out = capsys.readouterr().out
        assert code in (0, 3), out
        data = json.loads(out)
        data.pop("elapsed")
        return data

    mono = report()
    split = report("--plant", str(FMU_DIR / "WmrPlant.fmu"))
    assert split == mono
    assert mono["evaluations"] > 1 and mono["log"]
