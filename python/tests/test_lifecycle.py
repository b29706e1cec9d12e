"""FMU life cycle through fmpy: many instances, divergence, rejected parameters, FMU state."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import fmpy
import numpy as np
import pytest
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave, fmi2Discard, fmi2Error, fmi2LastSuccessfulTime, fmi2Terminated

from wmr_fmu.fmu import (
    BOOLEAN_METRICS,
    INTEGER_METRICS,
    REAL_METRICS,
    SIGNALS,
    LogMessage,
    Runner,
    WmrFmu,
)
from wmr_fmu.scenarios import SCENARIOS
from wmr_fmu.tuner import scenario_parameters

CIRCLE = scenario_parameters(SCENARIOS["circle"])

#: Backstepping with c1 = 500: c1·Δt = 5 > 2, so the explicit-Euler error dynamics
#: xe ← (1 − c1·Δt)·xe blow up within a fraction of a second. (The model-based controller
#: does not diverge even with gains of 1e6: its velocity guard holds.)
DIVERGING: Mapping[str, Any] = {
    **scenario_parameters(SCENARIOS["circle"], "backstepping"),
    "backstepping.c1": 500.0,
}


def _initialise(fmu: WmrFmu, slave: FMU2Slave, parameters: Mapping[str, Any]) -> None:
    slave.instantiate()
    slave.setupExperiment(startTime=0.0, stopTime=fmu.stop_time)
    fmu.set_values(slave, parameters)
    slave.enterInitializationMode()
    slave.exitInitializationMode()


def _snapshot(fmu: WmrFmu, slave: FMU2Slave) -> list[Any]:
    """Every signal and metric now, bit for bit."""
    reals = slave.getReal([fmu.vr(n) for n in SIGNALS + REAL_METRICS])
    bools = slave.getBoolean([fmu.vr(n) for n in BOOLEAN_METRICS])
    ints = slave.getInteger([fmu.vr(n) for n in INTEGER_METRICS])
    return [*reals, *bools, *ints]


def test_a_thousand_instances_in_one_process(runner: Runner) -> None:
    first = runner.run(CIRCLE)
    assert not first.failed, first.error
    for _ in range(999):
        again = runner.run(CIRCLE)
        assert again.metrics == first.metrics


def test_loading_and_unloading_the_library_repeatedly(fmu: WmrFmu, runner: Runner) -> None:
    """fmpy's own freeInstance() also unloads the library; simulate_fmu does this every call."""
    reference = runner.run(CIRCLE).metrics
    for i in range(50):
        slave = fmu.new_slave(instance_name=f"cycle{i}")
        _initialise(fmu, slave, CIRCLE)
        slave.doStep(0.0, fmu.stop_time)
        assert fmu.read_metrics(slave) == reference
        slave.terminate()
        slave.freeInstance()


def test_divergence_is_a_discard_and_fmpy_stops_cleanly(fmu: WmrFmu, runner: Runner) -> None:
    slave = fmu.new_slave()
    _initialise(fmu, slave, DIVERGING)
    with pytest.raises(FMICallException) as raised:
        slave.doStep(0.0, fmu.stop_time)
    assert raised.value.status == fmi2Discard
    assert slave.getBooleanStatus(fmi2Terminated) is True
    last_time = slave.getRealStatus(fmi2LastSuccessfulTime)
    assert 0.0 <= last_time < fmu.stop_time
    slave.terminate()
    slave.freeInstance()

    # simulate_fmu treats Discard + terminated as the end of the run: partial, finite results,
    # both from the archive as fmpy opens it and through our wrapper, which keeps the message.
    plain = fmpy.simulate_fmu(str(fmu.path), start_values=DIVERGING, output_interval=0.01)
    messages: list[LogMessage] = []
    result = fmu.simulate(DIVERGING, output_interval=0.01, messages=messages)
    for run in (plain, result):
        assert run["time"][-1] == pytest.approx(last_time)
        for name in SIGNALS:
            assert np.all(np.isfinite(run[name])), name
    assert any(m.status == "Discard" and "diverged" in m.message for m in messages), messages

    # The optimiser's runner reports a failed evaluation and stays usable.
    failed = runner.run(DIVERGING)
    assert failed.failed and "fmi2Discard" in (failed.error or "")
    assert not runner.run(CIRCLE).failed


def test_bad_parameter_is_rejected_with_a_message(fmu: WmrFmu, runner: Runner) -> None:
    """simulate_fmu raises at fmi2ExitInitializationMode; the Error message says why."""
    messages: list[LogMessage] = []
    with pytest.raises(FMICallException) as raised:
        fmu.simulate({"limits.v_cm2": 1.6}, messages=messages)
    assert raised.value.function == "fmi2ExitInitializationMode"
    assert raised.value.status == fmi2Error
    errors = [m.message for m in messages if m.status == "Error"]
    assert any("limits.v_cm2 = 1.6" in m and "limits.v_cm1 = 1.5" in m for m in errors), messages

    rejected = runner.run({**CIRCLE, "limits.v_cm2": 1.6})
    assert rejected.failed
    assert any("limits.v_cm2 = 1.6" in str(m) for m in rejected.log)


def test_fmu_state_round_trip_reproduces_the_run(fmu: WmrFmu, runner: Runner) -> None:
    reference = runner.run(CIRCLE).metrics
    t_snap = 20.0
    rest = fmu.stop_time - t_snap

    original = fmu.new_slave("original")
    _initialise(fmu, original, CIRCLE)
    original.doStep(0.0, t_snap)
    at_snap = _snapshot(fmu, original)
    state = original.getFMUstate()
    blob = original.serializeFMUstate(state)
    original.doStep(t_snap, rest)
    finished = _snapshot(fmu, original)
    assert fmu.read_metrics(original) == reference, "stepping in two pieces changed the run"

    # Back to t = 20 in the same instance.
    original.setFMUstate(state)
    assert _snapshot(fmu, original) == at_snap
    original.doStep(t_snap, rest)
    assert _snapshot(fmu, original) == finished
    original.freeFMUstate(state)
    original.terminate()
    original.freeInstance()

    # A serialized state restored into a fresh instance.
    restored = fmu.new_slave("restored")
    _initialise(fmu, restored, CIRCLE)
    copy = restored.deSerializeFMUstate(blob)
    restored.setFMUstate(copy)
    restored.freeFMUstate(copy)
    assert _snapshot(fmu, restored) == at_snap
    restored.doStep(t_snap, rest)
    assert _snapshot(fmu, restored) == finished
    assert all(not isinstance(v, float) or math.isfinite(v) for v in finished)
    restored.terminate()
    restored.freeInstance()
