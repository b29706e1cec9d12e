"""The FMI 3.0 FMUs (target/fmu/fmi3/) through fmpy: validation, simulate_fmu, and the claim
(docs/FMI3.md, docs/GUARANTEES.md) that every output of each FMI 3.0 FMU at every communication
point equals the FMI 2.0 FMU's bit for bit (FMU3Slave against FMU2Slave), for each controller
on each scenario; the split FMI 3.0 FMUs under a feedthrough master equal the monolithic one.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

import fmpy
import numpy as np
import pytest
from conftest import fmu_file_path
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

from wmr_fmu.scenarios import CONTROLLERS, SCENARIOS
from wmr_fmu.tuner import scenario_parameters

FMU_DIR = fmu_file_path().parent
FMI3_DIR = FMU_DIR / "fmi3"
NAMES = ("WmrTracking", "WmrController", "WmrPlant")
STATE = ("x", "y", "theta", "v", "w")
TORQUES = ("tau1", "tau2")
STEP = 0.01
STEPS = 8000


def _path(directory: Path, name: str) -> Path:
    path = directory / f"{name}.fmu"
    if not path.is_file():
        pytest.fail(f"{path} not found: run `cargo xtask bundle`", pytrace=False)
    return path


class Opened:
    """One extracted FMU of either version, its description and a fresh slave per run."""

    def __init__(self, path: Path) -> None:
        self.unzip_dir = fmpy.extract(str(path))
        self.md = fmpy.read_model_description(self.unzip_dir)
        self.fmi3 = self.md.fmiVersion == "3.0"
        self.variables = {v.name: v for v in self.md.modelVariables}

    def vr(self, name: str) -> int:
        return self.variables[name].valueReference

    def outputs(self, kind: str) -> list[str]:
        """The output names of one type (FMI 2.0 and 3.0 spell the types differently)."""
        spelled = {
            "real": ("Real", "Float64"),
            "integer": ("Integer", "Int32"),
            "boolean": ("Boolean",),
        }[kind]
        return [
            v.name for v in self.md.modelVariables if v.causality == "output" and v.type in spelled
        ]

    def start(self, name: str, parameters: Mapping[str, Any]) -> FMU2Slave | FMU3Slave:
        kind = FMU3Slave if self.fmi3 else FMU2Slave
        slave = kind(
            guid=self.md.instantiationToken if self.fmi3 else self.md.guid,
            unzipDirectory=self.unzip_dir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        slave.instantiate()
        if self.fmi3:
            slave.enterInitializationMode(startTime=0.0, stopTime=STEP * STEPS)
        else:
            slave.setupExperiment(startTime=0.0, stopTime=STEP * STEPS)
            slave.enterInitializationMode()
        reals, enums = [], []
        for key, value in parameters.items():
            if key not in self.variables:
                continue
            (enums if self.variables[key].type == "Enumeration" else reals).append((key, value))
        self.set_reals(slave, [k for k, _ in reals], [float(v) for _, v in reals])
        if enums:
            refs = [self.vr(k) for k, _ in enums]
            values = [int(v) for _, v in enums]
            # FMI 3.0 sets Enumerations with fmi3SetInt64, FMI 2.0 with fmi2SetInteger.
            (slave.setInt64 if self.fmi3 else slave.setInteger)(refs, values)
        return slave

    def set_reals(self, slave: Any, names: list[str], values: list[float]) -> None:
        refs = [self.vr(n) for n in names]
        (slave.setFloat64 if self.fmi3 else slave.setReal)(refs, values)

    def reals(self, slave: Any, names: list[str]) -> list[float]:
        refs = [self.vr(n) for n in names]
        return list((slave.getFloat64 if self.fmi3 else slave.getReal)(refs))

    def row(self, slave: Any) -> list[float]:
        """Every output now; integers and booleans as floats (exact)."""
        integers = [self.vr(n) for n in self.outputs("integer")]
        booleans = [self.vr(n) for n in self.outputs("boolean")]
        row = self.reals(slave, self.outputs("real"))
        row += [float(i) for i in (slave.getInt32 if self.fmi3 else slave.getInteger)(integers)]
        row += [float(bool(b)) for b in slave.getBoolean(booleans)]
        return row

    def step(self, slave: Any, t: float) -> None:
        if self.fmi3:
            event, terminate, early, last = slave.doStep(
                currentCommunicationPoint=t, communicationStepSize=STEP
            )
            assert not (event or terminate or early) and last == t + STEP
        else:
            slave.doStep(currentCommunicationPoint=t, communicationStepSize=STEP)


@pytest.fixture(scope="module")
def fmus() -> Iterator[dict[tuple[int, str], Opened]]:
    opened = {}
    for version, directory in ((2, FMU_DIR), (3, FMI3_DIR)):
        for name in NAMES:
            opened[(version, name)] = Opened(_path(directory, name))
    yield opened


def run(fmu: Opened, parameters: Mapping[str, Any]) -> np.ndarray:
    slave = fmu.start("run", parameters)
    slave.exitInitializationMode()
    rows = [fmu.row(slave)]
    for j in range(STEPS):
        fmu.step(slave, j * STEP)
        rows.append(fmu.row(slave))
    slave.terminate()
    slave.freeInstance()
    return np.array(rows)


@pytest.mark.parametrize("name", NAMES)
def test_fmpy_validates_each_fmi3_fmu_with_no_problem(name: str) -> None:
    path = _path(FMI3_DIR, name)
    assert validate_fmu(str(path)) == []
    md = fmpy.read_model_description(str(path))
    assert md.fmiVersion == "3.0"
    assert md.coSimulation.modelIdentifier == name
    # fmpy spells the FMI 3.0 attributes (canGetAndSetFMUState) as its FMI 2.0 fields.
    assert md.coSimulation.canGetAndSetFMUstate and md.coSimulation.canSerializeFMUstate


@pytest.mark.parametrize("name", NAMES)
def test_simulate_fmu_runs_each_fmi3_fmu(name: str) -> None:
    result = fmpy.simulate_fmu(
        str(_path(FMI3_DIR, name)),
        stop_time=2.0,
        step_size=STEP,
        output_interval=STEP,
        fmi_type="CoSimulation",
    )
    assert len(result) == 201
    assert result["time"][-1] == pytest.approx(2.0)
    outputs = [n for n in result.dtype.names if n != "time"]
    assert outputs and all(np.isfinite(result[n].astype(float)).all() for n in outputs)


@pytest.mark.parametrize("scenario", list(SCENARIOS))
@pytest.mark.parametrize("controller", list(CONTROLLERS))
def test_fmi3_equals_fmi2_bit_for_bit(
    fmus: dict[tuple[int, str], Opened], scenario: str, controller: str
) -> None:
    parameters = scenario_parameters(SCENARIOS[scenario], controller)
    two, three = fmus[(2, "WmrTracking")], fmus[(3, "WmrTracking")]
    assert two.outputs("real") == three.outputs("real")
    expected, got = run(two, parameters), run(three, parameters)
    assert expected.shape == got.shape and expected.shape[0] == STEPS + 1
    differ = np.flatnonzero((expected.view(np.uint64) != got.view(np.uint64)).any(axis=0))
    assert differ.size == 0, f"columns that differ: {differ}"
    assert np.ptp(expected[:, 0]) > 0.1, "the run moved"


@pytest.mark.parametrize("controller", list(CONTROLLERS))
def test_split_fmi3_fmus_under_a_feedthrough_master_equal_the_monolithic_one(
    fmus: dict[tuple[int, str], Opened], controller: str
) -> None:
    parameters = scenario_parameters(SCENARIOS["spiral"], controller)
    tracking = fmus[(3, "WmrTracking")]
    c_fmu, p_fmu = fmus[(3, "WmrController")], fmus[(3, "WmrPlant")]
    shared = [n for n in c_fmu.outputs("real") if n in tracking.variables]
    mono = tracking.start("tracking", parameters)
    mono.exitInitializationMode()
    c = c_fmu.start("controller", parameters)
    p = p_fmu.start("plant", parameters)
    p.exitInitializationMode()

    def exchange() -> None:
        c_fmu.set_reals(c, list(STATE), p_fmu.reals(p, list(STATE)))
        p_fmu.set_reals(p, list(TORQUES), c_fmu.reals(c, list(TORQUES)))

    c_fmu.set_reals(c, list(STATE), p_fmu.reals(p, list(STATE)))
    c.exitInitializationMode()
    exchange()
    for j in range(STEPS):
        assert p_fmu.reals(p, list(STATE)) == tracking.reals(mono, list(STATE)), j
        assert c_fmu.reals(c, shared) == tracking.reals(mono, shared), j
        for fmu, slave in ((tracking, mono), (c_fmu, c), (p_fmu, p)):
            fmu.step(slave, j * STEP)
        exchange()
    for slave in (mono, c, p):
        slave.terminate()
        slave.freeInstance()


def test_a_state_serialised_in_fmi3_restores_bit_for_bit(
    fmus: dict[tuple[int, str], Opened],
) -> None:
    fmu = fmus[(3, "WmrTracking")]
    parameters = scenario_parameters(SCENARIOS["parabolic"], "sliding_mode")
    slave = fmu.start("states", parameters)
    slave.exitInitializationMode()
    for j in range(500):
        fmu.step(slave, j * STEP)
    state = slave.getFMUState()
    serialized = slave.serializeFMUState(state)
    later = []
    for j in range(500, 900):
        fmu.step(slave, j * STEP)
        later.append(fmu.row(slave))
    other = fmu.start("restored", parameters)
    restored = other.deserializeFMUState(serialized)
    other.setFMUState(restored)
    again = []
    for j in range(500, 900):
        fmu.step(other, j * STEP)
        again.append(fmu.row(other))
    assert np.array_equal(np.array(later).view(np.uint64), np.array(again).view(np.uint64))
    for s in (slave, other):
        s.freeInstance()


def test_the_python_tuner_reaches_the_same_gains_with_the_fmi3_fmu() -> None:
    from wmr_fmu.fmu import WmrFmu
    from wmr_fmu.optimizer import Settings
    from wmr_fmu.tuner import tune

    settings = Settings(max_iterations=3)
    results = []
    for directory in (FMU_DIR, FMI3_DIR):
        with WmrFmu(_path(directory, "WmrTracking")) as fmu:
            assert fmu.fmi3 == (directory == FMI3_DIR)
            results.append(tune(fmu, SCENARIOS["circle"], settings, workers=1))
    two, three = results
    assert three.result.log == two.result.log
    assert three.scheme1 is not None and two.scheme1 is not None
    assert three.scheme1.gains == two.scheme1.gains
    assert three.scheme1.run.metrics == two.scheme1.run.metrics


def test_the_python_runner_reports_an_fmi3_divergence_and_a_rejected_parameter() -> None:
    from wmr_fmu.fmu import Runner, WmrFmu

    with WmrFmu(_path(FMI3_DIR, "WmrTracking")) as fmu:
        runner = Runner(fmu)
        diverged = runner.run({"controller": 1, "backstepping.c1": 1e9})
        assert diverged.failed and "fmi3Discard" in (diverged.error or "")
        rejected = runner.run({"gains.k1": -1.0})
        assert rejected.failed
        assert any("gains.k1" in m.message for m in rejected.log), rejected.log
        ok = runner.run(scenario_parameters(SCENARIOS["circle"]), stop_time=1.0)
        assert not ok.failed and ok.metrics["metrics.tau1_max"] > 0.0
        runner.close()


def test_the_command_line_tunes_an_fmi3_fmu_to_the_fmi2_gains_robust_too(tmp_path: Path) -> None:
    import json
    import subprocess
    import sys

    config = tmp_path / "small.toml"
    config.write_text('[uncertainty]\nrandom = 1\n"plant.m" = { relative = 0.1 }\n')
    reports = {}
    for robust in (False, True):
        for version, directory in ((2, FMU_DIR), (3, FMI3_DIR)):
            args = ["optimize", "--max-iterations", "3", "--quiet", "--json"]
            args += ["--fmu", str(_path(directory, "WmrTracking"))]
            if robust:
                args += ["--robust", "--config", str(config)]
            done = subprocess.run(
                [sys.executable, "-m", "wmr_fmu", *args],
                capture_output=True,
                text=True,
                timeout=300,
                check=False,
            )
            assert done.returncode in (0, 3), done.stderr
            reports[(robust, version)] = json.loads(done.stdout)
    for robust in (False, True):
        two, three = reports[(robust, 2)], reports[(robust, 3)]
        assert three["scheme1"]["gains"] == two["scheme1"]["gains"], robust
        assert three["iterations"] == two["iterations"] == 3


#: (controller, plant) with the versions mixed: an FMI 3.0 controller with an FMI 2.0 plant,
#: and an FMI 2.0 controller with an FMI 3.0 plant.
MIXED = (((3, 2), "fmi3 controller, fmi2 plant"), ((2, 3), "fmi2 controller, fmi3 plant"))


def _pair(versions: tuple[int, int]) -> list[str]:
    """The `--controller-fmu`/`--plant` flags of one mixed pair."""
    directories = {2: FMU_DIR, 3: FMI3_DIR}
    controller, plant = versions
    return [
        "--controller-fmu",
        str(_path(directories[controller], "WmrController")),
        "--plant",
        str(_path(directories[plant], "WmrPlant")),
    ]


@pytest.mark.parametrize(("versions", "label"), MIXED, ids=[label for _, label in MIXED])
def test_simulate_plant_with_the_versions_mixed_writes_the_monolithic_csv(
    tmp_path: Path, versions: tuple[int, int], label: str
) -> None:
    from wmr_fmu.cli import main

    base = ["simulate", "--scenario", "spiral", "--gains", "2.5,8,11,0.4,1.4"]
    base += ["--fmu", str(_path(FMU_DIR, "WmrTracking"))]
    mono, split = tmp_path / "mono.csv", tmp_path / "split.csv"
    assert main([*base, "--out", str(mono)]) == 0
    assert main([*base, *_pair(versions), "--out", str(split)]) == 0
    expected = mono.read_text()
    assert len(expected.splitlines()) > 8000
    assert split.read_text() == expected, label


@pytest.mark.parametrize(("versions", "label"), MIXED, ids=[label for _, label in MIXED])
def test_optimize_plant_with_the_versions_mixed_reaches_the_monolithic_gains(
    capsys: pytest.CaptureFixture[str], versions: tuple[int, int], label: str
) -> None:
    import json

    from wmr_fmu.cli import main

    def report(*extra: str) -> dict:
        args = ["optimize", "--scenario", "circle", "--max-iterations", "1", "--json", "--quiet"]
        code = main([*args, "--fmu", str(_path(FMU_DIR, "WmrTracking")), *extra])
        out = capsys.readouterr().out
        assert code in (0, 3), out
        data = json.loads(out)
        data.pop("elapsed")
        return data

    mono = report()
    split = report(*_pair(versions))
    assert split == mono, label
    assert mono["evaluations"] > 1 and mono["log"]


def test_an_fmi3_plant_is_checked_like_an_fmi2_one() -> None:
    from wmr_fmu.cosim import Plant, PlantError, check
    from wmr_fmu.fmu import WmrFmu

    # The FMI 3.0 controller as the plant: its tau1 is an output.
    with pytest.raises(PlantError, match=r'"tau1" \(mapped from tau1\) has causality output'):
        Plant(_path(FMI3_DIR, "WmrController"))
    # A value the FMI 3.0 plant refuses, before any run, in the FMU's own words.
    plant = Plant(_path(FMI3_DIR, "WmrPlant"))
    try:
        assert plant.fmi3
        with (
            WmrFmu(_path(FMU_DIR, "WmrController")) as controller,
            pytest.raises(PlantError, match=r"robot\.m = -50 must be positive"),
        ):
            check(controller, plant, {"plant.m": -50.0})
    finally:
        plant.close()
