"""Several cases tuned at once (`[[case]]`, issue 25 item 1) in the Python driver, against the
Rust `wmr-tuner`: three cases (the circle at 2 N·m, the spiral at 3 N·m, a tuner/paths table
with its own start pose and run length) give the same iterates, schemes, grid search and
per-case figures bit for bit, for the gradient method (worst and mean), multi-start, CMA-ES,
robust tuning, a plant FMU and a local pool; a bad case is one line, the same in both.

Short on purpose: one to three iterations, small budgets.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
from twins import both_json, both_refuse_config
from twins import jsonl as _jsonl
from twins import run_python as _python
from twins import run_rust as _rust

REPO = Path(__file__).resolve().parents[2]
LANE = REPO / "tuner" / "paths" / "lane-change.csv"
THREE = f"""name = "three"
[limits]
tau1_max = 2
tau2_max = 2

[[case]]
name = "circle"
scenario = "circle"

[[case]]
name = "spiral"
scenario = "spiral"
[case.limits]
tau1_max = 3
tau2_max = 3

[[case]]
name = "lane"
table = "{LANE}"
[case.reference]
thetad0 = -1.570796327
[case.initial]
x0 = 0.05
y0 = -0.05
theta0 = -1.5
"""


@pytest.fixture
def three(tmp_path: Path) -> Path:
    path = tmp_path / "three.toml"
    path.write_text(THREE)
    return path


def _both(
    binary: Path, argv: list[str], capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> tuple[dict[str, Any], dict[str, Any]]:
    """Both tuners' `--json` reports of `argv`, their logs equal, the same exit code."""
    python_log, rust_log = tmp_path / "python.jsonl", tmp_path / "rust.jsonl"
    reports = both_json(
        binary, argv, capsys, (0, 3), ("--log", str(rust_log)), ("--log", str(python_log))
    )
    assert _jsonl(python_log) == _jsonl(rust_log)
    return reports


SCHEMES = ("start", "scheme1", "scheme2", "scheme2_rounded", "scheme2_search")


@pytest.mark.parametrize("objective", ["worst", "mean"])
def test_three_cases_tune_bit_for_bit_as_in_the_rust_tuner(
    fmu_file: Path,
    tuner_binary: Path,
    three: Path,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    objective: str,
) -> None:
    if objective == "mean":
        three.write_text('objective = "mean"\n' + THREE)
    argv = ["optimize", "--fmu", str(fmu_file), "--config", str(three)]
    python, rust = _both(
        tuner_binary, [*argv, "--max-iterations", "3", "--quiet"], capsys, tmp_path
    )
    for key in (*SCHEMES, "stop", "iterations", "evaluations", "failed_runs", "cases"):
        assert python[key] == rust[key], key
    assert rust["cases"] == {
        "names": ["circle", "spiral", "lane"],
        "objective": objective,
        "simulations_per_evaluation": 3,
    }
    assert rust["torque_limits"] == python["torque_limits"] == [2.0, 2.0]
    rows = {c["name"]: c for c in rust["scheme1"]["cases"]}
    # Each case is held to its own limit; the spiral's torques are its own, unscaled.
    assert all(row["keeps_limits"] for row in rows.values())
    assert rows["spiral"]["metrics"]["tau1_max"] <= 3.0
    worst = max(row["metrics"]["settling_time"] for row in rows.values())
    mean = sum(row["metrics"]["settling_time"] for row in rows.values()) / 3
    assert rust["scheme1"]["metrics"]["settling_time"] == (worst if objective == "worst" else mean)
    # The table case runs to its last sample, the scenarios to the FMU's stop time.
    assert rows["lane"]["metrics"]["settling_time"] <= 32.4 < 80.0


def test_multistart_on_three_cases_matches_the_rust_tuner(
    fmu_file: Path,
    tuner_binary: Path,
    three: Path,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    argv = ["optimize", "--fmu", str(fmu_file), "--config", str(three), "--method", "multistart"]
    argv += ["--budget", "60", "--seed", "2", "--max-iterations", "2", "--quiet"]
    python, rust = _both(tuner_binary, argv, capsys, tmp_path)
    for key in ("runs", "candidates", "scheme", "evaluations", "total_evaluations"):
        assert python["global"][key] == rust["global"][key], key
    assert len(rust["global"]["scheme"]["cases"]) == 3


def test_cmaes_on_three_cases_holds_every_case_to_its_limits_in_both(
    fmu_file: Path, tuner_binary: Path, three: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """CMA-ES comes from different libraries in the twins (docs/OPTIMIZER.md), so only its
    rules agree: each scheme is re-simulated on every case and keeps each case's limits."""
    argv = ["optimize", "--fmu", str(fmu_file), "--config", str(three), "--method", "cmaes"]
    argv += ["--budget", "80", "--seed", "1", "--max-iterations", "2", "--quiet", "--json"]
    rust_code, rust_out, rust_err = _rust(tuner_binary, argv)
    code, out, _ = _python(argv, capsys)
    assert rust_code == code == 0, rust_err
    for report in (json.loads(out), json.loads(rust_out)):
        scheme = report["global"]["scheme"]
        assert [c["name"] for c in scheme["cases"]] == ["circle", "spiral", "lane"]
        assert scheme["keeps_limits"] and all(c["keeps_limits"] for c in scheme["cases"])
        assert report["global"]["evaluations"] <= 80


@pytest.mark.parametrize(
    "extra",
    [["--robust", "--max-iterations", "1"], ["--max-iterations", "1", "--workers", "2"]],
    ids=["robust", "workers"],
)
def test_three_cases_robust_or_on_a_pool_match_the_rust_tuner(
    fmu_file: Path,
    tuner_binary: Path,
    three: Path,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    extra: list[str],
) -> None:
    argv = ["optimize", "--fmu", str(fmu_file), "--config", str(three), "--quiet", *extra]
    rust_argv = [a for a in argv if a not in ("--workers", "2")]
    rust_code, rust_out, rust_err = _rust(tuner_binary, [*rust_argv, "--json"])
    code, out, _ = _python([*argv, "--json"], capsys)
    assert rust_code in (0, 3), rust_err
    assert code == rust_code
    python, rust = json.loads(out), json.loads(rust_out)
    for key in (*SCHEMES, "stop", "evaluations", "cases"):
        assert python[key] == rust[key], key
    if "--robust" in extra:
        assert rust["cases"]["simulations_per_evaluation"] == 3 * rust["plants"] == 3 * 25


def test_three_cases_against_a_plant_fmu_match_the_rust_tuner(
    fmu_file: Path,
    tuner_binary: Path,
    three: Path,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    argv = ["optimize", "--fmu", str(fmu_file), "--config", str(three)]
    argv += ["--plant", str(fmu_file.parent / "WmrPlant.fmu"), "--max-iterations", "1", "--quiet"]
    python, rust = _both(tuner_binary, argv, capsys, tmp_path)
    for key in (*SCHEMES, "stop", "evaluations", "cases"):
        assert python[key] == rust[key], key


BAD_CASES = [
    ('[[case]]\nscenario = "circle"\n', "[[case]] 1 has no name"),
    (
        '[[case]]\nname = "a"\nscenario = "circle"\n[[case]]\nname = "a"\nscenario = "spiral"\n',
        '[[case]] "a" is named twice',
    ),
    (
        '[[case]]\nname = "a"\nscenario = "circle"\ntable = "t.csv"\n',
        '[[case]] "a" sets both scenario and table: choose one',
    ),
    ('[[case]]\nname = "a"\n', '[[case]] "a" sets neither scenario nor table: it needs one'),
    (
        '[[case]]\nname = "a"\nscenario = "circle"\nstop = 3\n',
        '[[case]] "a" has an unknown key `stop`: expected name, scenario, table, reference,'
        " initial or limits",
    ),
    ('objective = "median"\n', 'objective = "median" must be "worst" or "mean"'),
]


@pytest.mark.parametrize(("text", "rule"), BAD_CASES)
def test_a_bad_case_is_one_line_the_same_in_both(
    fmu_file: Path,
    tuner_binary: Path,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    text: str,
    rule: str,
) -> None:
    both_refuse_config(fmu_file, tuner_binary, tmp_path, capsys, text, rule)


def test_two_different_torque_limits_are_taken_as_in_the_rust_tuner(
    fmu_file: Path, tuner_binary: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    config = tmp_path / "two.toml"
    config.write_text('name = "two"\n[limits]\ntau1_max = 3\ntau2_max = 2\n')
    argv = ["optimize", "--fmu", str(fmu_file), "--config", str(config), "--quiet"]
    python, rust = _both(tuner_binary, [*argv, "--max-iterations", "2"], capsys, tmp_path)
    assert python["torque_limits"] == rust["torque_limits"] == [3.0, 2.0]
    for key in (*SCHEMES, "stop", "evaluations"):
        assert python[key] == rust[key], key


def test_reference_on_a_config_with_cases_is_one_line_the_same_in_both(
    fmu_file: Path, tuner_binary: Path, three: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    reference = REPO / "tuner" / "paths" / "figure-eight.toml"
    argv = ["optimize", "--fmu", str(fmu_file), "--config", str(three), "--quiet"]
    argv += ["--reference", str(reference)]
    rust_code, _, rust_err = _rust(tuner_binary, argv)
    code, _, err = _python(argv, capsys)
    assert rust_code == code == 1
    assert (
        err
        == rust_err
        == (
            f"error: --reference {reference} cannot replace the references of a config with"
            " [[case]] tables: each case names its own\n"
        )
    )


def test_one_case_is_the_config_as_without_cases_in_both(
    fmu_file: Path, tuner_binary: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A single [[case]] with the circle is `--scenario circle`, every number the same."""
    config = tmp_path / "one.toml"
    config.write_text(
        'name = "one"\n[limits]\ntau1_max = 2\ntau2_max = 2\n'
        '[[case]]\nname = "circle"\nscenario = "circle"\n'
    )
    common = ["optimize", "--fmu", str(fmu_file), "--max-iterations", "3", "--quiet", "--json"]
    _, plain, _ = _rust(tuner_binary, [*common, "--scenario", "circle"])
    _, one, _ = _rust(tuner_binary, [*common, "--config", str(config)])
    code, python_one, _ = _python([*common, "--config", str(config)], capsys)
    assert code == 0
    plain_json, one_json, python_json = (json.loads(t) for t in (plain, one, python_one))
    assert "cases" not in one_json and "cases" not in python_json
    for key in (*SCHEMES, "stop", "iterations", "evaluations"):
        assert one_json[key] == plain_json[key] == python_json[key], key


def test_simulate_takes_one_case_and_refuses_several_the_same_in_both(
    fmu_file: Path,
    tuner_binary: Path,
    three: Path,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    argv = ["simulate", "--fmu", str(fmu_file), "--config", str(three)]
    rust_code, _, rust_err = _rust(tuner_binary, argv)
    code, _, err = _python(argv, capsys)
    assert rust_code == code == 1
    assert (
        err
        == rust_err
        == (
            f"error: config {three} has 3 [[case]] tables: simulate runs one experiment (optimize"
            " tunes them all)\n"
        )
    )
    one = tmp_path / "one.toml"
    one.write_text(THREE.split('[[case]]\nname = "circle"')[0] + THREE.split("\n\n")[-1])
    argv = ["simulate", "--fmu", str(fmu_file), "--config", str(one), "--json"]
    rust_code, rust_out, rust_err = _rust(tuner_binary, argv)
    code, out, _ = _python(argv, capsys)
    assert rust_code == code == 0, rust_err
    # The lane case alone: its table, pose and start, to the table's last sample.
    assert json.loads(out)["metrics"] == json.loads(rust_out)["metrics"]
    assert json.loads(out)["end_time"] == 32.4
