"""`python -m wmr_fmu simulate --plant PATH.fmu` (the same series as `simulate`), a plant whose
library will not load (the missing symbol named), and `simulate --require` as a CI gate: exit
1 with a one-line reason for each broken requirement, 0 when all are met (the Rust tuner's
`tuner/tests/simulate.rs` twin)."""

from __future__ import annotations

import csv
import json
import shutil
import subprocess
import zipfile
from pathlib import Path

import pytest
from conftest import REPO_ROOT, fmu_file_path

from wmr_fmu.cli import main
from wmr_fmu.cosim import PRELOAD_LIBPYTHON, load_failure

FMU_DIR = fmu_file_path().parent
FOREIGN = REPO_ROOT / "tuner" / "tests" / "foreign_plant"
IDENTIFIER = "HeavyLagPlant"


def plant_needing(directory: Path, symbol: str) -> Path:
    """The foreign C plant built to need `symbol` from the host (as PythonFMU's need
    libpython's), zipped as an FMU."""
    if shutil.which("cc") is None:
        pytest.fail("the C compiler `cc` is needed to build the foreign plant", pytrace=False)
    library = directory / f"{IDENTIFIER}.so"
    flags = ["-shared", "-fPIC", "-O2", f"-DHOST_SYMBOL={symbol}", "-o", str(library)]
    subprocess.run(["cc", *flags, str(FOREIGN / "plant.c"), "-lm"], check=True)
    path = directory / "needy.fmu"
    with zipfile.ZipFile(path, "w") as z:
        z.write(FOREIGN / "modelDescription.xml", "modelDescription.xml")
        z.write(library, f"binaries/linux64/{IDENTIFIER}.so")
    return path


def report(capsys: pytest.CaptureFixture[str], args: list[str]) -> dict:
    assert main(["simulate", *args, "--json"]) == 0, capsys.readouterr().err
    return json.loads(capsys.readouterr().out)


def circle_config(directory: Path, name: str, limits: str, simulation: str = "") -> str:
    path = directory / f"{name}.toml"
    path.write_text(
        f'name = "{name}"\n[reference]\nvd0 = 0.2\nvd1 = 0.0\nwd0 = 0.1\nwd1 = 0.0\n'
        f"[limits]\n{limits}\n[simulation]\n{simulation}\n"
    )
    return str(path)


def test_with_wmr_plant_simulate_writes_the_monolithic_series(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    base = ["--scenario", "spiral", "--gains", "2.5,8,11,0.4,1.4"]
    mono, split = tmp_path / "mono.csv", tmp_path / "split.csv"
    a = report(capsys, [*base, "--out", str(mono)])
    b = report(capsys, [*base, "--out", str(split), "--plant", str(FMU_DIR / "WmrPlant.fmu")])
    assert a["metrics"] == b["metrics"] and a["samples"] == b["samples"] > 8000
    assert b["plant"] == str(FMU_DIR / "WmrPlant.fmu")
    with open(mono) as f, open(split) as g:
        rows_a, rows_b = list(csv.reader(f)), list(csv.reader(g))
    assert rows_a[0] == rows_b[0], "the same columns"
    assert rows_a == rows_b


def test_a_plant_whose_library_does_not_load_names_the_symbol(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    plant = plant_needing(tmp_path, "wmr_missing_host_symbol")
    mapping = tmp_path / "map.toml"
    mapping.write_text(
        '[plant_fmu]\ntau1 = "torque_left"\ntau2 = "torque_right"\nx = "pos_x"\ny = "pos_y"\n'
        'theta = "heading"\nv = "speed"\nw = "yaw_rate"\n'
    )
    args = ["--scenario", "circle", "--plant", str(plant), "--plant-map", str(mapping)]
    assert main(["simulate", *args]) == 1
    err = capsys.readouterr().err
    assert "cannot load plant FMU" in err and "`wmr_missing_host_symbol`" in err, err
    assert "LD_PRELOAD" not in err


def test_a_python_symbol_gets_the_preload_hint() -> None:
    # This process is Python, so a plant needing libpython loads here; the Rust tuner's hint
    # is the same text.
    text = load_failure("/x/binaries/linux64/p.so: undefined symbol: _Py_NoneStruct")
    assert "`_Py_NoneStruct`" in text and PRELOAD_LIBPYTHON in text and "libpython" in text
    assert "needs the symbol `dgesv_`" in load_failure("/p.so: undefined symbol: dgesv_")


def gate(args: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    code = main(["simulate", *args])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def assert_gate_fails(args: list[str], reason: str, capsys: pytest.CaptureFixture[str]) -> None:
    code, _, err = gate(args, capsys)
    lines = err.splitlines()
    assert code == 1 and len(lines) == 1, err
    assert lines[0].startswith("error: requirement not met: ") and reason in lines[0], err


def test_require_fails_on_each_broken_rule_and_passes_otherwise(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    roomy = circle_config(tmp_path, "roomy", "tau1_max = 50.0\ntau2_max = 50.0")
    run = report(capsys, ["--config", roomy])
    m = run["metrics"]
    ts, tau1 = m["settling_time"], m["tau1_max"]
    assert m["settled"] and tau1 < 50.0

    above, below = repr(ts * 1.001), repr(ts * 0.999)
    code, out, err = gate(
        ["--config", roomy, "--require", "limits,settled", "--max-settling-time", above], capsys
    )
    assert code == 0 and "requirements met: limits, settled" in out, err
    assert_gate_fails(
        ["--config", roomy, "--max-settling-time", below],
        f"metrics.settling_time = {ts!r} s exceeds --max-settling-time {below} s",
        capsys,
    )

    # One limit for both wheels here, just below the larger peak: the same run, now over it.
    bound = max(tau1, m["tau2_max"]) * 0.99
    tight = circle_config(tmp_path, "tight", f"tau1_max = {bound!r}\ntau2_max = {bound!r}")
    wheel = "tau1" if tau1 > bound else "tau2"
    assert_gate_fails(
        ["--config", tight, "--require", "limits"],
        f"metrics.{wheel}_max = {m[f'{wheel}_max']!r} exceeds limits.{wheel}_max = {bound!r}",
        capsys,
    )
    assert gate(["--config", tight, "--require", "settled"], capsys)[0] == 0

    # The Python driver covers the FMU's DefaultExperiment only: an unsettled run by gains
    # that settle far too slowly for it.
    assert_gate_fails(
        ["--scenario", "parabolic", "--require", "settled"],
        "the run does not settle: metrics.settled = false",
        capsys,
    )

    code, out, _ = gate(["--config", roomy, "--max-settling-time", below, "--json"], capsys)
    assert code == 1
    verdict = json.loads(out)["requirements"]
    assert verdict["required"] == ["settled"] and "settles too late" in verdict["failure"]


def test_a_bad_requirement_is_a_usage_error(capsys: pytest.CaptureFixture[str]) -> None:
    for args in (["--require", "fast"], ["--max-settling-time", "-1"]):
        with pytest.raises(SystemExit) as info:
            main(["simulate", "--scenario", "circle", *args])
        assert info.value.code == 2
        assert "invalid requirement" in capsys.readouterr().err or args[0] != "--require"
