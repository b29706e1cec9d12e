"""The gains' box from a config's `[bounds]` (docs/OPTIMIZER.md, "Decision vector and box"):
both tuners refuse bad bounds with the same one line, and every method keeps within them,
the twins bit for bit where their methods are."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from twins import both_json, both_refuse_config
from twins import run_python as _python
from twins import run_rust as _rust

from wmr_fmu.bounds import DEFAULT_UPPER, parse_bounds

#: Bounds the circle's gradient run and grid press against (its scheme 1 has k1 ≈ 1.3 and
#: k3 ≈ 16, outside them); the paper's start [2, 8, 10, 1, 1] is inside.
TIGHT = "[bounds]\nk1 = [1.5, 3]\nk3 = [1, 12.0]\n"
LOWER, UPPER = (1.5, 1.0, 1.0, 1e-3, 1e-3), (3.0, 100.0, 12.0, 100.0, 100.0)

BAD = [
    (
        "[bounds]\nk4 = [1, 2]\n",
        "[bounds] has an unknown gain `k4`: expected k1, k2, k3, rho1 or rho2",
    ),
    ("[bounds]\nk1 = 3\n", "[bounds] k1 = 3 must be [lo, hi], two numbers"),
    ("[bounds]\nk1 = [1, true]\n", "[bounds] k1 = [1, true] must be [lo, hi], two numbers"),
    ("[bounds]\nk1 = [5, 2]\n", "[bounds] k1 = [5, 2]: lo = 5 must be below hi = 2"),
    ("[bounds]\nk3 = [2.0, 2.0]\n", "[bounds] k3 = [2.0, 2.0]: lo = 2.0 must be below hi = 2.0"),
    ("[bounds]\nrho1 = [0, 2]\n", "[bounds] rho1 = [0, 2]: lo = 0 must be at least 0.001"),
    (
        "[bounds]\nk2 = [0.5, 2]\n",
        "[bounds] k2 = [0.5, 2]: lo = 0.5 must be at least 1 (the model needs k2 >= 1)",
    ),
    (
        "[bounds]\nrho2 = [1, 2000]\n",
        "[bounds] rho2 = [1, 2000]: hi = 2000 must be at most 1000 (the hard cap)",
    ),
    ("bounds = 3\n", "bounds = 3 must be a table"),
]


def test_the_default_box_caps_every_gain_at_100() -> None:
    lower, upper = parse_bounds({})
    assert upper == (DEFAULT_UPPER,) * 5 == (100.0,) * 5
    assert lower == (1e-3, 1.0, 1e-3, 1e-3, 1e-3)
    assert parse_bounds({"k2": [2, 50.5]}) == (
        (1e-3, 2.0, 1e-3, 1e-3, 1e-3),
        (100.0, 50.5, 100.0, 100.0, 100.0),
    )


@pytest.mark.parametrize(("text", "rule"), BAD)
def test_bad_bounds_are_one_line_the_same_in_both(
    fmu_file: Path,
    tuner_binary: Path,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    text: str,
    rule: str,
) -> None:
    both_refuse_config(fmu_file, tuner_binary, tmp_path, capsys, text, rule)


def _inside(gains: list[float]) -> bool:
    return all(lo <= z <= hi for z, lo, hi in zip(gains, LOWER, UPPER))


def test_the_gradient_method_and_the_grid_keep_within_the_bounds_in_both(
    fmu_file: Path, tuner_binary: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    config = tmp_path / "tight.toml"
    config.write_text('name = "tight"\n' + TIGHT)
    argv = ["optimize", "--fmu", str(fmu_file), "--config", str(config), "--quiet"]
    python, rust = both_json(tuner_binary, [*argv, "--max-iterations", "15"], capsys, (0, 3))
    for key in ("scheme1", "scheme2", "stop", "evaluations"):
        assert python[key] == rust[key], key
    for key in ("scheme1", "scheme2"):
        gains = rust[key]["gains"]
        assert _inside(gains), (key, gains)
    # The box binds: scheme 1 would leave it (k1 down, k3 up) without it.
    assert rust["scheme1"]["gains"][2] == 12.0 or rust["scheme1"]["gains"][0] == 1.5


@pytest.mark.parametrize("method", ["multistart", "cmaes"])
def test_the_global_methods_keep_within_the_bounds_in_both(
    fmu_file: Path,
    tuner_binary: Path,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    method: str,
) -> None:
    """Multi-start is bit for bit in the twins; CMA-ES comes from different libraries, so
    only its rules agree: its samples, and so its scheme, stay in the box."""
    config = tmp_path / "tight.toml"
    config.write_text('name = "tight"\n' + TIGHT)
    argv = ["optimize", "--fmu", str(fmu_file), "--config", str(config), "--method", method]
    argv += ["--budget", "60", "--seed", "2", "--max-iterations", "2", "--quiet", "--json"]
    rust_code, rust_out, rust_err = _rust(tuner_binary, argv)
    code, out, _ = _python(argv, capsys)
    assert rust_code == code == 0, rust_err
    python, rust = json.loads(out), json.loads(rust_out)
    if method == "multistart":
        assert python["global"]["scheme"] == rust["global"]["scheme"]
    for report in (python, rust):
        assert _inside(report["global"]["scheme"]["gains"]), report["global"]["scheme"]


@pytest.mark.parametrize("method", [[], ["--method", "cmaes", "--budget", "30"]], ids=str)
def test_start_gains_outside_the_bounds_are_one_line_the_same_in_both(
    fmu_file: Path,
    tuner_binary: Path,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    method: list[str],
) -> None:
    """The FMU's start gain k3 = 10 lies below `[bounds] k3 = [20, 50]`."""
    config = tmp_path / "above.toml"
    config.write_text('name = "above"\n[bounds]\nk3 = [20, 50]\n')
    argv = ["optimize", "--fmu", str(fmu_file), "--config", str(config), "--quiet", *method]
    rust_code, _, rust_err = _rust(tuner_binary, argv)
    code, _, err = _python(argv, capsys)
    assert rust_code == code == 1
    assert err == rust_err == "error: start gain 2 = 10 is outside its box [20, 50]\n"
