"""Study configs in the Rust tuner's TOML format, read by the Python driver: the shipped
examples give the built-in scenarios' experiments, and what cannot be used is refused with
the file, the key and the rule."""

from __future__ import annotations

from pathlib import Path

import pytest

from wmr_fmu.config import ConfigError, load_config
from wmr_fmu.fmu import WmrFmu
from wmr_fmu.optimizer import Settings
from wmr_fmu.scenarios import PAPER_GAINS, SCENARIOS
from wmr_fmu.tuner import scenario_parameters
from wmr_fmu.uncertainty import DEFAULT_UNCERTAINTY

CONFIGS = Path(__file__).resolve().parents[2] / "tuner" / "configs"


@pytest.mark.parametrize("name", sorted(SCENARIOS))
def test_the_shipped_configs_are_the_built_in_scenarios(fmu: WmrFmu, name: str) -> None:
    config = load_config(CONFIGS / f"{name}.toml", fmu)
    scenario = SCENARIOS[name]
    assert config.scenario.name == name
    assert config.scenario.tau_max == scenario.tau_max
    # The same values for every parameter either sets (a config may set a few more).
    ours, theirs = scenario_parameters(config.scenario), scenario_parameters(scenario)
    assert {k: ours[k] for k in theirs} == theirs
    assert config.start == PAPER_GAINS and config.settings() == Settings()
    assert config.uncertainty == DEFAULT_UNCERTAINTY


def test_the_robust_example_writes_out_the_default_set_and_bounds(fmu: WmrFmu) -> None:
    config = load_config(CONFIGS / "circle-robust.toml", fmu)
    assert config.uncertainty.names == (
        "plant.J",
        "plant.m",
        "sensors.heading_resolution",
        "sensors.position_resolution",
    )
    assert config.uncertainty == DEFAULT_UNCERTAINTY
    assert config.uncertainty.size == 1 + 16 + 8
    assert config.settings() == Settings()
    assert config.scenario.tau_max == 2.0


def test_gains_and_optimizer_settings_come_from_the_config(fmu: WmrFmu, tmp_path: Path) -> None:
    path = tmp_path / "mine.toml"
    path.write_text(
        'name = "mine"\n[gains]\nk1 = 3\nk3 = 12.5\n[optimizer]\nmax_iterations = 7\ns0 = 0.2\n'
        "[robot]\nm = 60.0\n[simulation]\nsettling_band = 0.05\n"
    )
    config = load_config(path, fmu)
    assert config.start == (3.0, 8.0, 12.5, 1.0, 1.0)
    assert config.settings() == Settings(max_iterations=7, s0=0.2)
    assert config.settings(max_iterations=2).max_iterations == 2, "the command line wins"
    parameters = config.scenario.parameters()
    assert parameters["robot.m"] == 60.0 and parameters["settling_band"] == 0.05


@pytest.mark.parametrize(
    ("body", "message"),
    [
        ("[robot]\nmass = 60.0", "robot.mass = 60.0 is not a parameter of the FMU"),
        ("[metrics]\nv_max = 1.0", "metrics.v_max = 1.0 is not a parameter of the FMU"),
        ('[robot]\nm = "heavy"', "robot.m = 'heavy' does not fit the FMU's Real variable"),
        ("controller = 1", "controller = 1 is chosen by the command"),
        ("[simulation]\nstop_time = 40.0", "simulation.stop_time = 40.0: the Python driver"),
        ("[optimizer]\nspeed = 2", "[optimizer] has an unknown field `speed`"),
        ("[optimizer]\nmax_iterations = 2.5", "max_iterations = 2.5 must be a whole number"),
        ("[optimizer]\ns0 = -1.0", "[optimizer] optimizer setting s0 = -1.0 must be finite"),
        ("name = 3", "name = 3 must be a string"),
        ('[uncertainty]\n"plant.m" = { relative = 1.5 }', '"plant.m" relative = 1.5 must be'),
    ],
)
def test_what_the_python_driver_cannot_use_is_refused(
    fmu: WmrFmu, tmp_path: Path, body: str, message: str
) -> None:
    path = tmp_path / "bad.toml"
    path.write_text(body + "\n")
    with pytest.raises((ConfigError, ValueError)) as error:
        load_config(path, fmu).settings()
    assert message in str(error.value)
    assert str(path) in str(error.value), "the file is named"


def test_each_wheel_has_its_own_torque_limit(fmu: WmrFmu, tmp_path: Path) -> None:
    """As in wmr-tuner: the two limits may differ (the FMU's start value for the other)."""
    path = tmp_path / "two.toml"
    path.write_text("[limits]\ntau1_max = 3.0\n")
    assert load_config(path, fmu).scenario.torque_limits == (
        3.0,
        fmu.start_value("limits.tau2_max"),
    )


def test_the_shipped_all_cases_config_has_five_cases_at_their_own_limits(fmu: WmrFmu) -> None:
    config = load_config(Path(__file__).parents[2] / "tuner/configs/all-cases.toml", fmu)
    cases = config.scenario.cases
    assert [c.name for c in cases] == [
        "circle",
        "spiral",
        "parabolic",
        "lane-change",
        "figure-eight",
    ]
    assert [c.torque_limits for c in cases] == [(2.0, 2.0), (3.0, 3.0), (56.0, 56.0)] + [
        (2.0, 2.0)
    ] * 2
    assert [c.table is not None for c in cases] == [False, False, False, True, True]
    assert config.scenario.objective == "worst"


def test_a_missing_config_is_an_error(fmu: WmrFmu, tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="cannot read config"):
        load_config(tmp_path / "none.toml", fmu)
