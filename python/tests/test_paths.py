"""`python -m wmr_fmu reference` (wmr_fmu.paths), the twin of `wmr-tuner reference`: the
shared vectors of tuner/paths/vectors.toml regenerate byte for byte, every bad input gets its
one line and exit code 1 (docs/PATHS.md). No FMU needed."""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import pytest
from conftest import REPO_ROOT

from wmr_fmu import paths
from wmr_fmu.cli import main

FOLDER = REPO_ROOT / "tuner" / "paths"
VECTORS = tomllib.loads((FOLDER / "vectors.toml").read_text(encoding="utf-8"))


def options(case: dict) -> list[str]:
    flags = ["--speed", repr(case["speed"])]
    for key in ("accel", "turn_rate", "step_size"):
        if key in case:
            flags += [f"--{key.replace('_', '-')}", repr(case[key])]
    return flags


@pytest.mark.parametrize("case", VECTORS["case"], ids=lambda c: c["waypoints"])
def test_each_case_regenerates_its_committed_table_snippet_and_report(
    case: dict, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    committed = FOLDER / case["out"]
    out = tmp_path / committed.name
    argv = ["reference", "--waypoints", str(FOLDER / case["waypoints"]), "--out", str(out)]
    assert main(argv + options(case)) == 0
    assert out.read_bytes() == committed.read_bytes()
    assert out.with_suffix(".toml").read_bytes() == committed.with_suffix(".toml").read_bytes()
    printed = capsys.readouterr().out
    assert printed == (FOLDER / case["report"]).read_text(encoding="utf-8")
    # Every example and vector passes its waypoints within 2 cm (in fact within 1 mm).
    worst = float(printed.splitlines()[-1].split()[-2])
    assert worst <= 1.0


@pytest.mark.parametrize("case", VECTORS["error"], ids=lambda c: c["message"][:40])
def test_each_error_case_gets_its_one_line(case: dict) -> None:
    with pytest.raises(paths.PathError) as raised:
        paths.check_option("--speed", case["speed"])
        for flag, key in (
            ("--accel", "accel"),
            ("--turn-rate", "turn_rate"),
            ("--step-size", "step_size"),
        ):
            paths.check_option(flag, case.get(key, getattr(paths, f"DEFAULT_{key.upper()}")))
        points = paths.parse_waypoints(case["text"], "w.txt")
        paths.build(
            points,
            "w.txt",
            "t.csv",
            case["speed"],
            case.get("accel", paths.DEFAULT_ACCEL),
            case.get("turn_rate", paths.DEFAULT_TURN_RATE),
            case.get("step_size", paths.DEFAULT_STEP_SIZE),
        )
    assert str(raised.value) == case["message"]


def test_the_command_exits_1_with_one_line_naming_the_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    waypoints = tmp_path / "route.txt"
    waypoints.write_text("0 0\n1 0\n1 0\n", encoding="utf-8")
    out = tmp_path / "route.csv"
    argv = ["reference", "--waypoints", str(waypoints), "--speed", "0.3", "--out", str(out)]
    assert main(argv) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(f"error: {waypoints}: line 3: the same waypoint")
    assert not out.exists()
    assert main(["reference", "--waypoints", str(tmp_path / "none.txt"), *argv[3:]]) == 1
    assert "cannot read the waypoint file" in capsys.readouterr().err


def test_the_euler_check_is_the_fmus_integration_of_the_written_table() -> None:
    """The start pose and rows the check integrates are the text as written, read back; a
    ramp table of constant vd, wd gives the Euler circle of the model's kinematics."""
    rows = [(0.0, 0.2, 0.1, 0.0, 0.0), (1.0, 0.2, 0.1, 0.0, 0.0)]
    reference = paths.Reference("", "", (0.0, 0.0, -math.pi / 2), [0.0], rows)
    poses = paths.euler_poses(reference, 0.01)
    assert len(poses) == 101
    x, y, theta = 0.0, 0.0, -math.pi / 2
    for _ in range(100):
        x, y, theta = (
            x + 0.01 * (-0.2 * math.sin(theta)),
            y + 0.01 * (0.2 * math.cos(theta)),
            (theta + 0.01 * 0.1),
        )
    assert poses[-1] == (x, y, theta)


EXAMPLES = [case for case in VECTORS["case"] if "/" not in case["waypoints"]]


@pytest.mark.parametrize("case", EXAMPLES, ids=lambda c: c["waypoints"])
def test_the_fmu_passes_every_waypoint_within_2_cm_as_the_tool_says(
    case: dict, fmu_file: Path
) -> None:
    """Each example table through the packaged FMU (fmpy, reference.source = table, the start
    pose of the snippet): its own xd, yd outputs pass every waypoint within 2 cm, at the
    distances the tool computes from its own Euler integration (to 1e-9 m)."""
    fmpy = pytest.importorskip("fmpy")
    table = FOLDER / case["out"]
    snippet = tomllib.loads(table.with_suffix(".toml").read_text(encoding="utf-8"))["reference"]
    assert snippet["table"] == table.name
    text = table.read_text(encoding="utf-8")
    points = paths.read_waypoints(FOLDER / case["waypoints"])
    reference = paths.build(points, case["waypoints"], table.name, case["speed"])
    stop = reference.rows[-1][0]
    result = fmpy.simulate_fmu(
        str(fmu_file),
        stop_time=stop,
        output_interval=paths.DEFAULT_STEP_SIZE,
        start_values={
            "reference.source": 3,
            "reference.table": text,
            "reference.xd0": snippet["xd0"],
            "reference.yd0": snippet["yd0"],
            "reference.thetad0": snippet["thetad0"],
        },
        output=["xd", "yd"],
    )
    step = paths.DEFAULT_STEP_SIZE
    assert len(result) == math.floor(stop / step + 1e-6) + 1
    fmu = paths.waypoint_distances(
        points, reference.waypoint_times, list(result["xd"]), list(result["yd"]), step
    )
    poses = paths.euler_poses(reference, step)
    tool = paths.waypoint_distances(
        points, reference.waypoint_times, [p[0] for p in poses], [p[1] for p in poses], step
    )
    assert max(fmu) <= 0.02
    assert fmu == pytest.approx(tool, abs=1e-9)
    # And the report's printed figures (mm, six decimals) are the FMU's to their last digit.
    printed = (FOLDER / case["report"]).read_text(encoding="utf-8").splitlines()[3:-1]
    for line, distance in zip(printed, fmu):
        assert float(line.split()[-2]) == pytest.approx(distance * 1000.0, abs=5.1e-7)


def test_a_bad_option_is_one_line_and_exit_code_1(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = ["reference", "--waypoints", str(FOLDER / "lane-change.txt"), "--out"]
    assert main([*argv, str(tmp_path / "t.csv"), "--speed", "-1"]) == 1
    assert capsys.readouterr().err == "error: --speed -1: must be a finite number above 0\n"
    assert main([*argv, str(tmp_path / "t.toml"), "--speed", "1"]) == 1
    assert "--out must not end in .toml" in capsys.readouterr().err
    assert not any(tmp_path.iterdir())
