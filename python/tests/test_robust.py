"""Robust tuning (docs/OPTIMIZER.md, "Robust tuning"): the uncertainty set's samples and
config rules, the worst-case evaluation against separately simulated plants, a robust
tuning against a nominal one, and the worker count never changing a result."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

from wmr_fmu.cli import main
from wmr_fmu.config import ConfigError, load_config
from wmr_fmu.executors import InProcess, LocalPool
from wmr_fmu.fmu import REAL_METRICS, RunResult, WmrFmu
from wmr_fmu.optimizer import Optimizer, Settings
from wmr_fmu.robust import RobustEvaluator, combine
from wmr_fmu.scenarios import SCENARIOS, gains_parameters
from wmr_fmu.tuner import FmuEvaluator, outcome_of, scenario_parameters
from wmr_fmu.uncertainty import (
    DEFAULT_UNCERTAINTY,
    Range,
    Uncertainty,
    UncertaintyError,
    parse_uncertainty,
)


def load_uncertainty(path: Path, fmu: WmrFmu) -> Uncertainty:
    return load_config(path, fmu).uncertainty


SPIRAL = SCENARIOS["spiral"]
SPIRAL_LIMITS = (SPIRAL.tau_max, SPIRAL.tau_max)
REPO = Path(__file__).resolve().parents[2]


def _uniforms(seed: int, count: int) -> list[float]:
    """SplitMix64 uniforms written out from the spec, independently of the package's."""
    mask = (1 << 64) - 1
    state, out = seed, []
    for _ in range(count):
        state = (state + 0x9E3779B97F4A7C15) & mask
        z = state
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & mask
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & mask
        out.append(((z ^ (z >> 31)) >> 11) * 2.0**-53)
    return out


# --- samples -----------------------------------------------------------------------------


def test_splitmix64_reference_vector() -> None:
    # SplitMix64 from seed 0 starts 0xE220A8397B1DCDAF (Vigna's reference implementation).
    assert _uniforms(0, 1) == [(0xE220A8397B1DCDAF >> 11) * 2.0**-53]


def test_a_hand_checked_small_set() -> None:
    """One absolute range [1, 3], two random points: nominal, lo, hi, then 1 + 2U."""
    u = Uncertainty((Range("plant.r", low=1.0, high=3.0),), random=2, seed=7)
    u1, u2 = _uniforms(7, 2)
    assert u.samples({"plant.r": 2.5}) == [
        {"plant.r": 2.5},
        {"plant.r": 1.0},
        {"plant.r": 3.0},
        {"plant.r": 1.0 + u1 * 2.0},
        {"plant.r": 1.0 + u2 * 2.0},
    ]
    assert u.size == 5


def test_corners_take_hi_where_their_bit_is_set_in_name_order(fmu: WmrFmu) -> None:
    table = {
        "random": 3,
        "seed": 11,
        "sensors.heading_resolution": {"min": 0.0, "max": 0.002},
        "plant.m": {"relative": 0.2},
        "plant.J": {"relative": 0.1},
    }
    u = parse_uncertainty(table, "t.toml", fmu)
    # Byte order: "plant.J" < "plant.m" ('J' < 'm') < "sensors.…".
    assert u.names == ("plant.J", "plant.m", "sensors.heading_resolution")
    nominal = {"plant.J": 5.0, "plant.m": 40.0, "sensors.heading_resolution": 0.001}
    samples = u.samples(nominal)
    assert len(samples) == u.size == 1 + 8 + 3
    assert samples[0] == nominal
    lo = (5.0 * (1.0 - 0.1), 40.0 * (1.0 - 0.2), 0.0)
    hi = (5.0 * (1.0 + 0.1), 40.0 * (1.0 + 0.2), 0.002)
    for c in range(8):
        expected = [hi[i] if c >> i & 1 else lo[i] for i in range(3)]
        assert list(samples[1 + c].values()) == expected, c
        assert tuple(samples[1 + c]) == u.names
    # Random points: point by point, parameter by parameter, from one stream.
    us = _uniforms(11, 9)
    for k in range(3):
        got = samples[9 + k]
        for i, name in enumerate(u.names):
            assert got[name] == lo[i] + us[3 * k + i] * (hi[i] - lo[i])
            assert lo[i] <= got[name] <= hi[i]


def test_samples_are_seeded() -> None:
    ranges = DEFAULT_UNCERTAINTY.ranges
    nominal = {
        "plant.m": 50.0,
        "plant.J": 5.4,
        "sensors.heading_resolution": 0.0,
        "sensors.position_resolution": 0.0,
    }
    a = Uncertainty(ranges, random=5, seed=3).samples(nominal)
    assert a == Uncertainty(ranges, random=5, seed=3).samples(nominal)
    b = Uncertainty(ranges, random=5, seed=4).samples(nominal)
    assert a[:17] == b[:17], "the nominal plant and the corners do not depend on the seed"
    assert a[17:] != b[17:]


def test_the_default_set(fmu: WmrFmu, tmp_path: Path) -> None:
    config = tmp_path / "plain.toml"
    config.write_text('name = "plain"\n')
    assert load_uncertainty(config, fmu) == DEFAULT_UNCERTAINTY
    assert DEFAULT_UNCERTAINTY.names == (
        "plant.J",
        "plant.m",
        "sensors.heading_resolution",
        "sensors.position_resolution",
    )
    assert (DEFAULT_UNCERTAINTY.seed, DEFAULT_UNCERTAINTY.random) == (1, 8)
    assert DEFAULT_UNCERTAINTY.size == 25
    # Written out as docs/OPTIMIZER.md shows it, the table gives the same set.
    config.write_text(
        '[uncertainty]\nseed = 1\nrandom = 8\n"plant.m" = { relative = 0.1 }\n'
        '"plant.J" = { relative = 0.1 }\n'
        '"sensors.heading_resolution" = { min = 0.0, max = 0.002 }\n'
        '"sensors.position_resolution" = { min = 0.0, max = 0.005 }\n'
    )
    assert load_uncertainty(config, fmu) == DEFAULT_UNCERTAINTY


def test_the_python_readme_table_is_a_valid_set(fmu: WmrFmu, tmp_path: Path) -> None:
    readme = (REPO / "python" / "README.md").read_text(encoding="utf-8")
    block = readme.split("```toml\n", 1)[1].split("```", 1)[0]
    config = tmp_path / "readme.toml"
    config.write_text(block)
    assert load_uncertainty(config, fmu) == DEFAULT_UNCERTAINTY, "the README shows the default"


# --- config errors -----------------------------------------------------------------------


@pytest.mark.parametrize(
    ("body", "message"),
    [
        (
            '"plant.m" = { relative = 1.5 }',
            'config foo.toml: [uncertainty] "plant.m" relative = 1.5 must be in [0, 1)',
        ),
        ('"plant.m" = { relative = -0.1 }', '"plant.m" relative = -0.1 must be in [0, 1)'),
        ('"plant.m" = { relative = true }', '"plant.m" relative = True must be in [0, 1)'),
        ('"plant.m" = { min = 3, max = 2 }', '"plant.m" min = 3 must be at most max = 2'),
        ('"plant.m" = { min = 1, max = inf }', '"plant.m" max = inf must be a finite number'),
        ('"plant.m" = { min = 1 }', "exactly the key relative, or exactly the keys min and max"),
        (
            '"plant.m" = { relative = 0.1, min = 1, max = 2 }',
            "exactly the key relative, or exactly the keys min and max",
        ),
        ('"plant.m" = 0.1', '"plant.m" = 0.1 must be { relative = f } or { min = a, max = b }'),
        ('"plant.mass" = { relative = 0.1 }', "\"plant.mass\" = {'relative': 0.1} is not a Real"),
        ('"metrics.v_max" = { relative = 0.1 }', "is not a Real parameter of the FMU"),
        ('"controller" = { relative = 0.1 }', "is not a Real parameter of the FMU"),
        ("plant.m = { relative = 0.1 }", 'quote a dotted name: "plant.m" = { ... }'),
        ('"gains.k1" = { relative = 0.1 }', "is a gain the optimiser sets"),
        (
            'random = -1\n"plant.m" = { relative = 0.1 }',
            "random = -1 must be a whole number in 0..=100000",
        ),
        ('random = 2.0\n"plant.m" = { relative = 0.1 }', "random = 2.0 must be a whole number"),
        ('random = 100001\n"plant.m" = { relative = 0.1 }', "random = 100001 must be a whole"),
        (
            'seed = -1\n"plant.m" = { relative = 0.1 }',
            "seed = -1 must be a whole number in 0..2^64",
        ),
        ("seed = 3", "[uncertainty] names no parameter; it needs at least 1"),
    ],
)
def test_bad_tables_are_rejected_naming_key_value_and_rule(
    fmu: WmrFmu, tmp_path: Path, body: str, message: str
) -> None:
    config = tmp_path / "foo.toml"
    config.write_text(f"[uncertainty]\n{body}\n")
    with pytest.raises(UncertaintyError) as error:
        load_uncertainty(config, fmu)
    assert message in str(error.value).replace(str(tmp_path) + "/", "")


def test_at_most_eight_parameters(fmu: WmrFmu) -> None:
    names = [
        "plant.m",
        "plant.J",
        "plant.l",
        "plant.r",
        "sensors.position_resolution",
        "sensors.heading_resolution",
        "sensors.speed_resolution",
        "sensors.turn_rate_resolution",
    ]
    eight = {n: {"min": 0.0, "max": 1.0} for n in names}
    assert len(parse_uncertainty(eight, "c.toml", fmu).ranges) == 8
    with pytest.raises(UncertaintyError, match=r"names 9 parameters .*at most 8"):
        parse_uncertainty({**eight, "robot.m": {"relative": 0.1}}, "c.toml", fmu)


def test_a_broken_config_is_refused(fmu: WmrFmu, tmp_path: Path) -> None:
    config = tmp_path / "broken.toml"
    config.write_text("[uncertainty\n")
    with pytest.raises(ConfigError, match="is not valid TOML"):
        load_uncertainty(config, fmu)


# --- the worst case ----------------------------------------------------------------------


def test_the_worst_case_is_the_max_over_separately_simulated_plants(fmu: WmrFmu) -> None:
    base = scenario_parameters(SPIRAL)
    gains = (1.8, 8.1, 11.7, 0.9, 1.6)
    u = Uncertainty(DEFAULT_UNCERTAINTY.ranges, random=3, seed=5)
    evaluator = RobustEvaluator(fmu, base, u)
    worst = evaluator.run([gains])[0]
    evaluator.close()
    assert not worst.failed and worst.samples == u.size == 1 + 16 + 3
    here = InProcess(fmu)
    nominal = {n: fmu.start_value(n) for n in DEFAULT_UNCERTAINTY.names}
    runs = [here.run([{**base, **gains_parameters(gains), **s}])[0] for s in u.samples(nominal)]
    here.close()
    assert worst.nominal == runs[0]
    for name in REAL_METRICS:
        assert worst.metrics[name] == max(r.metrics[name] for r in runs), name
    assert worst.metrics["metrics.settled"] == all(r.metrics["metrics.settled"] for r in runs)
    # The plants really differ, so the maximum is not just the nominal run.
    assert len({r.metrics["metrics.tau2_max"] for r in runs}) == len(runs)
    assert worst.metrics["metrics.tau2_max"] > runs[0].metrics["metrics.tau2_max"]


def _run(**metrics: float) -> RunResult:
    values = {name: 1.0 for name in REAL_METRICS}
    values.update({f"metrics.{k}": v for k, v in metrics.items()})
    values.update(
        {"metrics.settled": True, "metrics.torque_limit_exceeded": False, "metrics.guard_steps": 0}
    )
    return RunResult(failed=False, metrics=values, error=None, log=())


def test_a_velocity_break_nan_or_failure_on_any_sample_fails_the_evaluation() -> None:
    limits = (1.5, 2.0)
    assert not combine([_run(), _run(v_max=1.49), _run()], limits).failed
    broke = combine([_run(), _run(v_max=1.5), _run()], limits)
    assert broke.failed and "sample 1" in broke.error and "limits.v_cm1 = 1.5" in broke.error
    assert combine([_run(), _run(), _run(w_max=2.0)], limits).failed
    assert combine([_run(), _run(settling_time=math.nan), _run()], limits).failed
    failed = RunResult(failed=True, metrics={}, error="fmi2DoStep returned fmi2Discard", log=())
    lost = combine([_run(), failed, _run()], limits)
    assert lost.failed and lost.error.startswith("sample 1: fmi2DoStep")
    assert outcome_of(lost).failed and lost.nominal == _run()
    # A NaN in any real metric of any sample, not only in what the optimiser reads.
    assert combine([_run(), _run(thetae_max=math.nan)], limits).failed


def test_a_sample_the_fmu_rejects_is_an_error_in_the_set(fmu: WmrFmu) -> None:
    # A negative mass at a corner: the FMU refuses it at initialisation, before any run.
    u = Uncertainty((Range("plant.m", low=-1.0, high=50.0),), random=0, origin="config x.toml")
    with pytest.raises(UncertaintyError) as error:
        RobustEvaluator(fmu, scenario_parameters(SPIRAL), u)
    message = str(error.value)
    assert message.startswith("config x.toml [uncertainty], sampled plant 1 (plant.m = -1.0)")
    assert "plant.m" in message.split("the FMU rejects it: ", 1)[1], "the FMU's rule"


# --- robust against nominal tuning -------------------------------------------------------


@pytest.fixture(scope="module")
def nominal_spiral(fmu: WmrFmu):
    with FmuEvaluator(fmu, scenario_parameters(SPIRAL)) as evaluator:
        return Optimizer(evaluator, SPIRAL_LIMITS).run(fmu.start_gains())


def test_robust_tuning_keeps_the_limits_on_every_plant_where_the_nominal_one_breaks_them(
    fmu: WmrFmu, nominal_spiral
) -> None:
    """Measured: the spiral's nominal optimum lies on the torque limit, so a heavier robot
    breaks it; ten robust iterations end on gains that keep it on all 25 plants."""
    assert nominal_spiral.best is not None
    with RobustEvaluator(fmu, scenario_parameters(SPIRAL), DEFAULT_UNCERTAINTY) as evaluator:
        nominal_worst = outcome_of(evaluator.run([nominal_spiral.best.zeta])[0])
        assert max(nominal_worst.tau1_max, nominal_worst.tau2_max) > SPIRAL.tau_max
        robust = Optimizer(evaluator, SPIRAL_LIMITS, Settings(max_iterations=10)).run(
            fmu.start_gains()
        )
        assert robust.best is not None and robust.best.feasible
        # Re-simulated plant by plant: every one keeps both torque limits.
        nominal = {n: fmu.start_value(n) for n in DEFAULT_UNCERTAINTY.names}
        batch = [
            {**scenario_parameters(SPIRAL), **gains_parameters(robust.best.zeta), **s}
            for s in DEFAULT_UNCERTAINTY.samples(nominal)
        ]
    here = InProcess(fmu)
    runs = here.run(batch)
    here.close()
    assert len(runs) == 25
    for run in runs:
        assert not run.failed
        assert run.metrics["metrics.tau1_max"] <= SPIRAL.tau_max
        assert run.metrics["metrics.tau2_max"] <= SPIRAL.tau_max


def test_one_and_two_workers_give_the_same_robust_tuning(fmu: WmrFmu) -> None:
    settings = Settings(max_iterations=3)
    u = Uncertainty(DEFAULT_UNCERTAINTY.ranges, random=2, seed=9)
    results = []
    for executor in (InProcess(fmu), LocalPool(fmu, 2)):
        try:
            evaluator = RobustEvaluator(fmu, scenario_parameters(SPIRAL), u, executor=executor)
            results.append(Optimizer(evaluator, SPIRAL_LIMITS, settings).run(fmu.start_gains()))
        finally:
            executor.close()
    assert results[0] == results[1]
    assert results[0].evaluations > 10


# --- the command line --------------------------------------------------------------------


def test_optimize_robust_reports_worst_case_and_nominal(fmu_file: Path, tmp_path: Path) -> None:
    config = tmp_path / "small.toml"
    config.write_text('[uncertainty]\nrandom = 1\n"plant.m" = { relative = 0.1 }\n')
    # No experiment in the config: the FMU's start values, which are the circle's.
    args = ["optimize", "--robust", "--config", str(config)]
    args += ["--max-iterations", "10", "--quiet", "--json", "--fmu", str(fmu_file)]
    done = subprocess.run(
        [sys.executable, "-m", "wmr_fmu", *args],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert done.returncode in (0, 3), done.stderr
    report = json.loads(done.stdout)
    assert report["plants"] == 1 + 2 + 1
    assert report["uncertainty"] == {
        "seed": 1,
        "random": 1,
        "ranges": {"plant.m": {"relative": 0.1}},
    }
    start = report["start"]
    assert start["robust"]["plants"] == 4 and start["robust"]["failure"] is None
    worst, nominal = start["metrics"], start["robust"]["nominal"]
    assert worst["tau2_max"] >= nominal["tau2_max"]
    assert worst["settling_time"] >= nominal["settling_time"]
    assert report["simulations"] >= 4 * report["evaluations"]
    # Schemes 1 and 2 (the grid searched on the worst case) are reported the same way.
    for name in ("scheme1", "scheme2"):
        scheme = report[name]
        assert scheme is not None and scheme["robust"]["plants"] == 4, name
        assert scheme["metrics"]["tau2_max"] <= 2.0, "keeps the limit on every plant"
        assert scheme["metrics"]["tau2_max"] >= scheme["robust"]["nominal"]["tau2_max"]
    assert report["scheme2_search"]["evaluations"] > 0


@pytest.mark.parametrize("method", ["multistart", "cmaes"])
def test_the_global_methods_take_robust_too(fmu_file: Path, tmp_path: Path, method: str) -> None:
    config = tmp_path / "small.toml"
    config.write_text('[uncertainty]\nrandom = 0\n"plant.J" = { min = 5.0, max = 6.0 }\n')
    out = tmp_path / "out.json"
    args = ["optimize", "--method", method, "--budget", "20"]
    args += ["--robust", "--config", str(config), "--max-iterations", "1", "--quiet", "--json"]
    done = subprocess.run(
        [sys.executable, "-m", "wmr_fmu", *args, "--fmu", str(fmu_file)],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    out.write_text(done.stdout)
    assert done.returncode in (0, 3), done.stderr
    report = json.loads(done.stdout)
    assert report["plants"] == 3
    assert report["uncertainty"]["ranges"] == {"plant.J": {"absolute": {"min": 5.0, "max": 6.0}}}
    scheme = report["global"]["scheme"]
    # Measured: one CMA-ES generation finds a point that keeps the limits on both plants; the
    # one-iteration gradient runs of the multi-start do not.
    assert (scheme is not None) == (method == "cmaes")
    # Every evaluation of the search, and the global scheme's re-simulation, is 3 runs.
    resimulated = 0 if scheme is None else 1
    assert report["global"]["simulations"] == 3 * (report["global"]["evaluations"] + resimulated)
    if scheme is not None:
        assert scheme["robust"]["plants"] == 3
        assert scheme["metrics"]["tau1_max"] >= scheme["robust"]["nominal"]["tau1_max"]


def test_config_and_scenario_together_are_a_usage_error(capsys, tmp_path: Path) -> None:
    with pytest.raises(SystemExit) as done:
        main(["optimize", "--config", str(tmp_path / "x.toml"), "--scenario", "spiral"])
    assert done.value.code == 2
    assert "and --scenario spiral: choose one" in capsys.readouterr().err


def test_a_bad_table_on_the_command_line_exits_1(fmu_file: Path, tmp_path: Path, capsys) -> None:
    config = tmp_path / "foo.toml"
    config.write_text('[uncertainty]\n"plant.m" = { relative = 1.5 }\n')
    code = main(
        ["optimize", "--robust", "--config", str(config), "--fmu", str(fmu_file), "--quiet"]
    )
    assert code == 1
    assert '[uncertainty] "plant.m" relative = 1.5 must be in [0, 1)' in capsys.readouterr().err
