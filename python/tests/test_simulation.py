"""The FMU through fmpy: validation, simulate_fmu at several output intervals, all scenarios."""

from __future__ import annotations

import itertools
from pathlib import Path

import fmpy
import numpy as np
import pytest
from fmpy.validation import validate_fmu

from wmr_fmu.fmu import Runner, WmrFmu, final_metrics
from wmr_fmu.scenarios import CONTROLLERS, GAIN_NAMES, PAPER_GAINS, SCENARIOS
from wmr_fmu.tuner import scenario_parameters

CASES = list(itertools.product(sorted(SCENARIOS), sorted(CONTROLLERS)))


def test_validate_fmu_finds_no_problem(fmu_file: Path) -> None:
    assert validate_fmu(str(fmu_file)) == []


def test_default_experiment(fmu: WmrFmu) -> None:
    md = fmu.model_description
    assert md.coSimulation.modelIdentifier == "WmrTracking"
    assert float(md.defaultExperiment.startTime) == 0.0
    assert (fmu.stop_time, fmu.step_size) == (80.0, 0.01)


def test_the_start_gains_are_the_fmus(fmu: WmrFmu) -> None:
    """The drivers' default start is read from the modelDescription, not copied."""
    declared = tuple(float(fmu.variable(name).start) for name in GAIN_NAMES)
    assert fmu.start_gains() == declared == PAPER_GAINS


def test_keeps_limits_is_the_fmus_verdict(runner: Runner) -> None:
    """The driver reports the FMU's metrics.torque_limit_exceeded; it agrees with the peaks."""
    for scenario in SCENARIOS.values():
        for controller in CONTROLLERS:
            run = runner.run(scenario_parameters(scenario, controller))
            m = run.metrics
            within = m["metrics.tau1_max"] <= scenario.tau_max >= m["metrics.tau2_max"]
            assert m["metrics.torque_limit_exceeded"] is not within, (scenario, controller)


@pytest.fixture(scope="module")
def circle_default(fmu: WmrFmu) -> np.ndarray:
    """simulate_fmu of the archive itself with nothing but the DefaultExperiment."""
    return fmpy.simulate_fmu(str(fmu.path))


def test_simulate_fmu_default_experiment(circle_default: np.ndarray, fmu: WmrFmu) -> None:
    assert circle_default["time"][0] == 0.0
    assert circle_default["time"][-1] == pytest.approx(fmu.stop_time)
    metrics = final_metrics(circle_default)
    assert metrics["metrics.settled"] is True
    assert 0.0 < metrics["metrics.settling_time"] < fmu.stop_time


@pytest.mark.parametrize("interval", [0.01, 0.05, 0.1])
def test_metrics_do_not_depend_on_the_output_interval(
    fmu: WmrFmu, circle_default: np.ndarray, interval: float
) -> None:
    result = fmu.simulate(scenario_parameters(SCENARIOS["circle"]), output_interval=interval)
    assert len(result) == round(fmu.stop_time / interval) + 1
    assert final_metrics(result) == final_metrics(circle_default)


def test_signals_agree_between_output_intervals(fmu: WmrFmu) -> None:
    """Samples at shared times are the same state whatever the interval: t = 0.1·j."""
    fine = fmu.simulate({}, output_interval=0.01)
    coarse = fmu.simulate({}, output_interval=0.1)
    for name in ("x", "y", "theta", "xe", "ye", "thetae", "tau1", "tau2"):
        np.testing.assert_array_equal(fine[name][::10], coarse[name])


@pytest.mark.parametrize(("scenario", "controller"), CASES)
def test_simulate_fmu_matches_one_do_step(
    fmu: WmrFmu, runner: Runner, scenario: str, controller: str
) -> None:
    """simulate_fmu (8000 steps of 0.01 s) and one fmi2DoStep(0, 80) give the same metrics."""
    parameters = scenario_parameters(SCENARIOS[scenario], controller)
    single = runner.run(parameters)
    assert not single.failed, single.error
    recorded = final_metrics(fmu.simulate(parameters, output_interval=0.01))
    assert recorded == dict(single.metrics)
