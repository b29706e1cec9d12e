"""A tabulated reference in the Python driver, against the Rust `wmr-tuner` (issue 24, item 3):
`[reference] table = FILE` and `--reference PATH` set the FMU's String `reference.table` and
`reference.source = table`, the runs end at the table's last sample, and the two twins give
the same numbers bit for bit on two example paths (tuner/paths/), for `simulate` (FMI 2.0 and
3.0, and against a plant FMU), the gradient method with its scheme-2 grid, multi-start, robust
tuning and the `--require` gate. A bad table is one line naming it, the same line in both.

Short on purpose: few iterations and budgets, paths of 32 s and 38 s.
"""

from __future__ import annotations

import json
import re
import zipfile
from pathlib import Path

import pytest
from twins import both_json as _both
from twins import jsonl as _jsonl
from twins import run_python as _python
from twins import run_rust as _rust

REPO = Path(__file__).resolve().parents[2]
PATHS = REPO / "tuner" / "paths"
REFERENCES = [str(PATHS / "lane-change.toml"), str(PATHS / "figure-eight.toml")]
#: The robot starts near the paths' start, so every run on every sampled plant succeeds.
STUDY = (
    'name = "path"\n[limits]\ntau1_max = 3\ntau2_max = 3\n'
    "[initial]\nx0 = 0.05\ny0 = -0.05\ntheta0 = -1.5\n"
)


@pytest.fixture
def study(tmp_path: Path) -> Path:
    path = tmp_path / "path.toml"
    path.write_text(STUDY)
    return path


@pytest.mark.parametrize("version", ["fmi2", "fmi3"])
@pytest.mark.parametrize("reference", REFERENCES, ids=["lane-change", "figure-eight"])
def test_simulate_matches_the_rust_tuner(
    fmu_file: Path,
    tuner_binary: Path,
    study: Path,
    capsys: pytest.CaptureFixture[str],
    version: str,
    reference: str,
) -> None:
    fmu = fmu_file if version == "fmi2" else fmu_file.parent / "fmi3" / fmu_file.name
    argv = ["simulate", "--fmu", str(fmu), "--config", str(study), "--reference", reference]
    python, rust = _both(tuner_binary, argv, capsys, (0,))
    assert python["metrics"] == rust["metrics"]
    # The table's last sample is the stop time, on the FMU's 0.01 s grid.
    last = float(Path(reference).with_suffix(".csv").read_text().splitlines()[-1].split(",")[0])
    assert python["samples"] == rust["samples"] == round(last / 0.01) + 1
    assert python["end_time"] == last


@pytest.mark.parametrize("reference", REFERENCES, ids=["lane-change", "figure-eight"])
def test_gradient_tuning_matches_the_rust_tuner_bit_for_bit(
    fmu_file: Path,
    tuner_binary: Path,
    study: Path,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    reference: str,
) -> None:
    """The same iterates, schemes 1 and 2 and grid search, every number equal."""
    argv = ["optimize", "--fmu", str(fmu_file), "--config", str(study), "--reference", reference]
    argv += ["--max-iterations", "3", "--quiet"]
    rust_code, rust_out, rust_err = _rust(
        tuner_binary, [*argv, "--json", "--log", str(tmp_path / "rust.jsonl")]
    )
    code, out, _ = _python([*argv, "--json", "--log", str(tmp_path / "python.jsonl")], capsys)
    assert rust_code in (0, 3), rust_err
    assert code == rust_code
    python, rust = json.loads(out), json.loads(rust_out)
    assert _jsonl(tmp_path / "python.jsonl") == _jsonl(tmp_path / "rust.jsonl")
    for key in ("start", "scheme1", "scheme2", "scheme2_rounded", "scheme2_search"):
        assert python[key] == rust[key], key
    for key in ("stop", "iterations", "evaluations", "failed_runs"):
        assert python[key] == rust[key], key
    assert python["failed_runs"] == 0


def test_multistart_matches_the_rust_tuner(
    fmu_file: Path, tuner_binary: Path, study: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = ["optimize", "--fmu", str(fmu_file), "--config", str(study)]
    argv += ["--reference", REFERENCES[0], "--method", "multistart", "--budget", "30"]
    argv += ["--seed", "2", "--max-iterations", "3", "--quiet"]
    python, rust = _both(tuner_binary, argv, capsys, (0, 3))
    for key in ("runs", "candidates", "scheme", "evaluations", "total_evaluations"):
        assert python["global"][key] == rust["global"][key], key


def test_robust_tuning_matches_the_rust_tuner(
    fmu_file: Path, tuner_binary: Path, study: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = ["optimize", "--fmu", str(fmu_file), "--config", str(study)]
    argv += ["--reference", REFERENCES[0], "--robust", "--max-iterations", "1", "--quiet"]
    python, rust = _both(tuner_binary, argv, capsys, (0, 3))
    assert python["failed_runs"] == rust["failed_runs"] == 0
    for key in ("scheme1", "scheme2_search", "stop", "evaluations"):
        assert python[key] == rust[key], key
    assert python["start"]["metrics"] == rust["start"]["metrics"]


def test_a_plant_fmu_follows_the_table_as_in_the_rust_tuner(
    fmu_file: Path, tuner_binary: Path, study: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """--plant: the table goes to the controller FMU (WmrController has the parameter)."""
    plant = fmu_file.parent / "WmrPlant.fmu"
    argv = ["simulate", "--fmu", str(fmu_file), "--config", str(study)]
    argv += ["--reference", REFERENCES[0], "--plant", str(plant)]
    python, rust = _both(tuner_binary, argv, capsys, (0,))
    assert python["metrics"] == rust["metrics"]
    alone, _ = _both(tuner_binary, argv[:-2], capsys, (0,))
    assert alone["metrics"] == python["metrics"], "WmrPlant is the monolithic FMU's robot"


def test_tuning_against_a_plant_fmu_matches_the_rust_tuner(
    fmu_file: Path, tuner_binary: Path, study: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """optimize --plant: the study's initial.* go to the plant, the table to the controller."""
    argv = ["optimize", "--fmu", str(fmu_file), "--config", str(study)]
    argv += ["--reference", REFERENCES[0], "--plant", str(fmu_file.parent / "WmrPlant.fmu")]
    argv += ["--max-iterations", "2", "--quiet"]
    python, rust = _both(tuner_binary, argv, capsys, (0, 3))
    for key in ("start", "scheme1", "scheme2", "scheme2_search", "stop", "evaluations"):
        assert python[key] == rust[key], key
    assert python["failed_runs"] == rust["failed_runs"] == 0


def test_the_ci_gate_on_a_table_says_the_same(
    fmu_file: Path, tuner_binary: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = ["simulate", "--fmu", str(fmu_file), "--config", str(REPO / "examples/ci/gains.toml")]
    argv += ["--reference", REFERENCES[0], "--require", "limits,settled"]
    rust_code, _, rust_err = _rust(tuner_binary, argv)
    code, _, err = _python(argv, capsys)
    assert rust_code == code == 1
    assert err == rust_err
    assert err.startswith("error: requirement not met: ") and err.count("\n") == 1


def test_a_config_names_its_table_relative_to_itself(
    fmu_file: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (tmp_path / "tables").mkdir()
    rows = "".join(f"{i * 0.5}, 0.2, 0.1\n" for i in range(21))
    (tmp_path / "tables" / "circle.csv").write_text("# the circle\nt,vd,wd\n" + rows)
    config = tmp_path / "tabled.toml"
    config.write_text('name = "tabled"\n[reference]\ntable = "tables/circle.csv"\n')
    code, out, err = _python(
        ["simulate", "--fmu", str(fmu_file), "--config", str(config), "--json"], capsys
    )
    assert code == 0, err
    report = json.loads(out)
    assert (report["samples"], report["end_time"]) == (1001, 10.0)


#: Each kind of bad table or snippet: its file name, its bytes, the end of the one line.
BAD_TABLES: list[tuple[str, bytes, str]] = [
    (
        "decreasing.csv",
        b"t vd wd\n0 0.2 0.1\n2 0.2 0.1\n1 0.2 0.1\n",
        "reference.table line 4: times must increase strictly, but t = 1 follows t = 2",
    ),
    ("one-row.csv", b"0 0.2 0.1\n", "reference.table has 1 row; it needs at least two"),
    (
        "columns.csv",
        b"0 0.2\n1 0.2 0.1\n",
        "reference.table line 1: 2 columns; a row is t vd wd (3 columns) or t vd wd vd_dot"
        " wd_dot (5)",
    ),
    ("nan.csv", b"0 0.2 0.1\n1 nan 0.1\n", "reference.table line 2: nan is not a finite number"),
    (
        "late.csv",
        b"1 0.2 0.1\n3 0.2 0.1\n",
        "reference.table starts at t = 1, after startTime = 0: the table must cover the whole run",
    ),
    ("latin1.csv", b"t vd wd\n0 0.2 0.1 # \xe9\n", "is not UTF-8 text"),
    (
        "nul.csv",
        b"0 0.2 0.1\n1 0.2\x000.1\n",
        "contains a NUL character, which a String parameter cannot hold",
    ),
    ("missing.csv", b"", "missing.csv: No such file or directory"),
    ("no-table.toml", b"[reference]\nxd0 = 0\n", 'no [reference] table = "FILE"'),
    (
        "unknown.toml",
        b'[reference]\ntable = "late.csv"\nvd0 = 1\n',
        "unknown field `reference.vd0`: expected table, xd0, yd0, thetad0",
    ),
]


@pytest.mark.parametrize(("name", "data", "says"), BAD_TABLES, ids=[b[0] for b in BAD_TABLES])
def test_a_bad_table_is_one_line_naming_it(
    fmu_file: Path,
    tuner_binary: Path,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    name: str,
    data: bytes,
    says: str,
) -> None:
    path = tmp_path / name
    if name != "missing.csv":
        path.write_bytes(data)
    argv = ["simulate", "--fmu", str(fmu_file), "--scenario", "circle", "--reference", str(path)]
    code, out, err = _python(argv, capsys)
    assert code == 1 and not out
    assert err.count("\n") == 1 and str(path) in err and err.rstrip("\n").endswith(says), err
    rust_code, _, rust_err = _rust(tuner_binary, argv)
    assert rust_code == 1
    assert rust_err == err


def test_an_fmu_without_the_table_parameter_says_so_as_the_rust_tuner(
    fmu_file: Path, tuner_binary: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """An FMU from before tabulated references: its description without `reference.table`."""

    old = tmp_path / "Old.fmu"
    with zipfile.ZipFile(fmu_file) as source, zipfile.ZipFile(old, "w") as target:
        for info in source.infolist():
            data = source.read(info)
            if info.filename == "modelDescription.xml":
                # Renamed, not removed: the ModelStructure's indices stay right.
                text, renamed = re.subn(
                    r'name="reference\.table"', 'name="reference.legacy"', data.decode()
                )
                assert renamed == 1
                data = text.encode()
            target.writestr(info, data)
    argv = ["simulate", "--fmu", str(old), "--scenario", "circle", "--reference", REFERENCES[0]]
    code, _, err = _python(argv, capsys)
    assert (code, err) == (1, f"error: FMU {old} has no variable `reference.table`\n")
    assert _rust(tuner_binary, argv)[0::2] == (1, err)
