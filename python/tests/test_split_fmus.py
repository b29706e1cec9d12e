"""WmrController.fmu and WmrPlant.fmu, co-simulated by a small master of our own.

The claim (docs/FMU.md, docs/GUARANTEES.md): a fixed-step master at `step_size` that respects the
controller's direct feedthrough (plant outputs → controller inputs, controller torques →
plant inputs, then both step) reproduces WmrTracking.fmu bit for bit, every output at every
step, for each controller on each scenario.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from typing import Any

import fmpy
import numpy as np
import pytest
from conftest import fmu_file_path
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu

from wmr_fmu.fmu import REAL_METRICS, WmrFmu
from wmr_fmu.scenarios import CONTROLLERS, SCENARIOS
from wmr_fmu.tuner import scenario_parameters

FMU_DIR = fmu_file_path().parent
STATE = ("x", "y", "theta", "v", "w")
TORQUES = ("tau1", "tau2")
#: The controller's outputs that WmrTracking also has, compared at every step.
CONTROLLER_SIGNALS = (
    *TORQUES,
    "xd",
    "yd",
    "thetad",
    "vd",
    "wd",
    "xe",
    "ye",
    "thetae",
    *REAL_METRICS,
)
STEP = 0.01
STEPS = 8000


def _open(name: str) -> WmrFmu:
    path = FMU_DIR / f"{name}.fmu"
    if not path.is_file():
        pytest.fail(f"{path} not found: run `cargo xtask bundle`", pytrace=False)
    return WmrFmu(path)


@pytest.fixture(scope="module")
def fmus() -> Iterator[dict[str, WmrFmu]]:
    opened = {name: _open(name) for name in ("WmrTracking", "WmrController", "WmrPlant")}
    yield opened
    for fmu in opened.values():
        fmu.close()


def _split(fmu: WmrFmu, parameters: Mapping[str, Any]) -> dict[str, Any]:
    """The parameters `fmu` has (the plant has no gains, the controller no initial state)."""
    return {k: v for k, v in parameters.items() if k in fmu.variables}


def _start(fmu: WmrFmu, parameters: Mapping[str, Any], name: str) -> FMU2Slave:
    slave = fmu.new_slave(name)
    slave.instantiate()
    slave.setupExperiment(startTime=0.0, stopTime=STEP * STEPS)
    slave.enterInitializationMode()
    fmu.set_values(slave, _split(fmu, parameters))
    return slave


def monolithic(fmus: Mapping[str, WmrFmu], parameters: Mapping[str, Any]) -> np.ndarray:
    """WmrTracking's state and controller signals at every step."""
    fmu = fmus["WmrTracking"]
    slave = _start(fmu, parameters, "tracking")
    slave.exitInitializationMode()
    refs = [fmu.vr(n) for n in STATE + CONTROLLER_SIGNALS]
    rows = [slave.getReal(refs)]
    for j in range(STEPS):
        slave.doStep(currentCommunicationPoint=j * STEP, communicationStepSize=STEP)
        rows.append(slave.getReal(refs))
    slave.terminate()
    slave.freeInstance()
    return np.array(rows)


def gauss_seidel(fmus: Mapping[str, WmrFmu], parameters: Mapping[str, Any]) -> np.ndarray:
    """The feedthrough-respecting master: plant outputs → controller inputs → torques →
    plant inputs, then both step; the same rows as `monolithic`."""
    controller, plant = fmus["WmrController"], fmus["WmrPlant"]
    c = _start(controller, parameters, "controller")
    p = _start(plant, parameters, "plant")
    p.exitInitializationMode()
    c_state = [controller.vr(n) for n in STATE]
    c_torques = [controller.vr(n) for n in TORQUES]
    c_signals = [controller.vr(n) for n in CONTROLLER_SIGNALS]
    p_state = [plant.vr(n) for n in STATE]
    p_torques = [plant.vr(n) for n in TORQUES]

    def exchange() -> list[float]:
        state = p.getReal(p_state)
        c.setReal(c_state, state)
        p.setReal(p_torques, c.getReal(c_torques))
        return [*state, *c.getReal(c_signals)]

    # The controller's initial error comes from its inputs, so they are set before it
    # leaves initialisation, as a master propagating initial values does.
    c.setReal(c_state, p.getReal(p_state))
    c.exitInitializationMode()
    rows = [exchange()]
    for j in range(STEPS):
        t = j * STEP
        c.doStep(currentCommunicationPoint=t, communicationStepSize=STEP)
        p.doStep(currentCommunicationPoint=t, communicationStepSize=STEP)
        rows.append(exchange())
    for slave in (c, p):
        slave.terminate()
        slave.freeInstance()
    return np.array(rows)


@pytest.mark.parametrize("scenario", list(SCENARIOS))
@pytest.mark.parametrize("controller", list(CONTROLLERS))
def test_the_split_fmus_reproduce_the_monolithic_one_bit_for_bit(
    fmus: dict[str, WmrFmu], scenario: str, controller: str
) -> None:
    parameters = scenario_parameters(SCENARIOS[scenario], controller)
    expected = monolithic(fmus, parameters)
    got = gauss_seidel(fmus, parameters)
    assert expected.shape == got.shape == (STEPS + 1, len(STATE) + len(CONTROLLER_SIGNALS))
    differ = np.flatnonzero((expected.view(np.uint64) != got.view(np.uint64)).any(axis=0))
    names = STATE + CONTROLLER_SIGNALS
    assert differ.size == 0, f"differ: {[names[i] for i in differ]}"
    # Something moved: the comparison is not of two constant arrays.
    assert np.ptp(expected[:, 0]) > 0.1 and np.ptp(expected[:, len(STATE)]) > 0.0


@pytest.mark.parametrize("name", ["WmrTracking", "WmrController", "WmrPlant"])
def test_fmpy_validate_finds_no_problem(name: str) -> None:
    path = FMU_DIR / f"{name}.fmu"
    assert path.is_file(), f"{path} not found: run `cargo xtask bundle`"
    assert validate_fmu(str(path)) == []
    md = fmpy.read_model_description(str(path))
    assert md.coSimulation.modelIdentifier == name


def test_each_fmu_has_its_own_guid_and_rejects_the_others(
    fmus: dict[str, WmrFmu], capsys: pytest.CaptureFixture[str]
) -> None:
    guids = {name: fmu.model_description.guid for name, fmu in fmus.items()}
    assert len(set(guids.values())) == 3
    for name, fmu in fmus.items():
        for other, guid in guids.items():
            slave = FMU2Slave(
                guid=guid,
                unzipDirectory=fmu.unzip_dir,
                modelIdentifier=name,
                instanceName="mixed-up",
            )
            if other == name:
                slave.instantiate()
                slave.freeInstance()
            else:
                with pytest.raises(Exception, match="Failed to instantiate"):
                    slave.instantiate()
                said = capsys.readouterr().out
                assert f"is the GUID of {other}, but this library is {name}" in said


def test_the_declared_feedthrough(fmus: dict[str, WmrFmu]) -> None:
    """fmpy reads the exact dependencies: the torques follow every input, the errors only
    the pose, the reference pose none; the plant's outputs none, and at initialisation only
    their start parameters (so an importer finds no loop through the torques); the
    plant's derivatives at initialisation their states' starts, the torques and the robot."""

    def dependents(unknowns: list[Any]) -> dict[str, list[str]]:
        return {u.variable.name: sorted(d.name for d in (u.dependencies or [])) for u in unknowns}

    inputs = sorted(
        v.name
        for v in fmus["WmrController"].model_description.modelVariables
        if v.causality == "input"
    )
    controller = dependents(fmus["WmrController"].model_description.outputs)
    for name in ("tau1", "tau2", "metrics.tau1_max", "metrics.guard_steps"):
        assert controller[name] == inputs
    for name in ("xe", "ye", "metrics.settling_time"):
        assert controller[name] == ["theta", "x", "y"]
    assert controller["xd"] == []
    plant = fmus["WmrPlant"].model_description
    assert all(deps == [] for deps in dependents(plant.outputs).values())
    initial = dependents(plant.initialUnknowns)
    assert {n: initial[n] for n in STATE} == {n: [f"initial.{n}0"] for n in STATE}
    # Model Exchange's derivatives are initial unknowns too (docs/MODEL_EXCHANGE.md).
    assert initial["der(x)"] == ["initial.theta0", "initial.v0"]
    assert initial["der(v)"] == ["robot.m", "robot.r", "tau1", "tau2"]


def test_controller_outputs_follow_the_inputs_last_set_before_and_after_a_step(
    fmus: dict[str, WmrFmu],
) -> None:
    fmu = fmus["WmrController"]
    slave = _start(fmu, scenario_parameters(SCENARIOS["circle"]), "feedthrough")
    state = [fmu.vr(n) for n in STATE]
    read = [fmu.vr(n) for n in ("tau1", "tau2", "xe", "ye")]
    slave.setReal(state, [-0.5, -0.5, -0.7, 0.0, 0.0])
    slave.exitInitializationMode()
    first = slave.getReal(read)
    slave.setReal(state, [-0.4, -0.5, -0.7, 0.1, 0.0])
    moved = slave.getReal(read)
    assert moved != first
    slave.setReal(state, [-0.5, -0.5, -0.7, 0.0, 0.0])
    assert slave.getReal(read) == first  # a function of the inputs, nothing accumulated
    slave.doStep(currentCommunicationPoint=0.0, communicationStepSize=STEP)
    after = slave.getReal(read)
    slave.setReal(state, [-0.4, -0.5, -0.7, 0.1, 0.0])
    assert slave.getReal(read) != after
    slave.terminate()
    slave.freeInstance()


def test_a_measurement_the_controller_cannot_act_on_is_an_error(
    fmus: dict[str, WmrFmu],
) -> None:
    fmu = fmus["WmrController"]
    slave = _start(fmu, scenario_parameters(SCENARIOS["circle"]), "bad-input")
    slave.exitInitializationMode()
    before = slave.getReal([fmu.vr("tau1")])
    with pytest.raises(FMICallException):
        # v at the model-based controller's limit: its barrier has no finite torque there.
        slave.setReal([fmu.vr("v")], [1.5])
    slave.freeInstance()
    assert np.isfinite(before).all()


# --- The SSP archive and fmpy's Jacobi master --------------------------------------------

SSP = FMU_DIR / "WmrTracking.ssp"


def _ssp_parameters(parameters: Mapping[str, Any]) -> Any:
    from fmpy.ssp.ssd import Parameter, ParameterSet

    values = ParameterSet(name="scenario")
    for name, value in parameters.items():
        kind = "Integer" if name == "controller" else "Real"
        values.parameters.append(Parameter(name=f"controller.{name}", type=kind, value=value))
    return values


def test_the_ssp_holds_both_fmus_and_their_connections() -> None:
    import zipfile

    from fmpy.ssp.ssd import read_ssd

    assert SSP.is_file(), f"{SSP} not found: run `cargo xtask bundle`"
    ssd = read_ssd(str(SSP))  # validates against the SSP 1.0 schema
    assert [e.name for e in ssd.system.elements] == ["controller", "plant"]
    wired = sorted(
        (c.startElement, c.startConnector, c.endElement, c.endConnector)
        for c in ssd.system.connections
    )
    assert wired == sorted(
        [("plant", n, "controller", n) for n in STATE]
        + [("controller", n, "plant", n) for n in TORQUES]
    )
    with zipfile.ZipFile(SSP) as archive:
        for name in ("WmrController", "WmrPlant"):
            packaged = archive.read(f"resources/{name}.fmu")
            assert packaged == (FMU_DIR / f"{name}.fmu").read_bytes()


@pytest.mark.parametrize("name", list(SCENARIOS))
def test_each_scenarios_parameter_set_in_the_ssp_reaches_the_fmus(
    fmus: dict[str, WmrFmu], name: str
) -> None:
    """resources/<scenario>.ssv: an SSV 1.0 parameter set (fmpy checks the schema) binding
    every Real parameter of both elements to the scenario's values, which simulate_ssp
    applies: its reference (open loop, which the Jacobi delay leaves alone) is WmrTracking's
    for that scenario, bit for bit."""
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import read_ssv

    values = read_ssv(str(SSP), resource=f"resources/{name}.ssv")
    assert values.name == name
    bound = {p.name: float(p.value) for p in values.parameters}
    for element, fmu in (("controller", "WmrController"), ("plant", "WmrPlant")):
        reals = {
            v.name
            for v in fmus[fmu].model_description.modelVariables
            if v.causality == "parameter" and v.type == "Real"
        }
        assert {n[len(element) + 1 :] for n in bound if n.startswith(f"{element}.")} == reals
    for key, value in SCENARIOS[name].parameters().items():
        assert bound[f"controller.{key}"] == value
    result = simulate_ssp(str(SSP), stop_time=2.0, step_size=STEP, parameter_set=values)
    exact = monolithic(fmus, scenario_parameters(SCENARIOS[name]))
    # Row k of simulate_ssp holds the outputs after step k + 1, row k + 1 of `monolithic`.
    for signal in ("xd", "yd", "thetad", "vd", "wd"):
        got = result[f"controller.{signal}"]
        want = exact[1 : len(got) + 1, len(STATE) + CONTROLLER_SIGNALS.index(signal)]
        assert len(got) >= 199
        assert np.array_equal(got, want), f"{name}: controller.{signal}"


def test_the_scenarios_parameter_sets_differ_where_the_scenarios_do() -> None:
    from fmpy.ssp.ssd import read_ssv

    sets = {
        name: {p.name: p.value for p in read_ssv(str(SSP), f"resources/{name}.ssv").parameters}
        for name in SCENARIOS
    }
    for a, b in (("circle", "spiral"), ("circle", "parabolic"), ("spiral", "parabolic")):
        differ = {k for k in sets[a] if sets[a][k] != sets[b][k]}
        own = {
            f"controller.{k}"
            for k, v in SCENARIOS[a].parameters().items()
            if v != SCENARIOS[b].parameters()[k]
        }
        assert differ == own, (a, b)


def _jacobi_end(parameters: Mapping[str, Any]) -> Any:
    from fmpy.ssp.simulation import simulate_ssp

    result = simulate_ssp(
        str(SSP), stop_time=80.0, step_size=STEP, parameter_set=_ssp_parameters(parameters)
    )
    return result[-1]


def test_fmpys_jacobi_master_sees_a_one_step_delay_as_documented(
    fmus: dict[str, WmrFmu],
) -> None:
    """The figures docs/FMU.md quotes for simulate_ssp (circle)."""
    model_based = scenario_parameters(SCENARIOS["circle"], "model_based")
    end = _jacobi_end(model_based)
    exact = monolithic(fmus, model_based)[-1]
    settling = len(STATE) + CONTROLLER_SIGNALS.index("metrics.settling_time")
    assert exact[settling] == pytest.approx(19.97, abs=0.005)
    assert bool(end["controller.metrics.settled"])
    assert end["controller.metrics.settling_time"] == pytest.approx(15.27, abs=0.005)
    assert end["controller.metrics.tau1_max"] == pytest.approx(2.86, abs=0.005)
    assert end["controller.metrics.tau2_max"] == pytest.approx(3.29, abs=0.005)
    # The baselines' deadbeat velocity servo does not survive the delay.
    backstepping = _jacobi_end(scenario_parameters(SCENARIOS["circle"], "backstepping"))
    assert not bool(backstepping["controller.metrics.settled"])
    assert backstepping["controller.metrics.tau1_max"] > 1e5
    with pytest.raises(FMICallException):
        _jacobi_end(scenario_parameters(SCENARIOS["circle"], "sliding_mode"))
