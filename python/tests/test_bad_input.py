"""Bad input gets one line naming the file and what is wrong, exit code 1, never a traceback;
and the Rust tuner says the same in the same words (issue 24, item 6).

The bad FMUs are made here, in a temporary folder, from a small description; nothing binary is
committed. No FMU is loaded, so these tests take well under a second each.
"""

from __future__ import annotations

import subprocess
import zipfile
from collections.abc import Callable
from pathlib import Path

import pytest

from wmr_fmu.cli import main

GOOD_DESCRIPTION = (
    '<?xml version="1.0" encoding="UTF-8"?>\n'
    '<fmiModelDescription fmiVersion="2.0" modelName="M" guid="{g}">\n'
    '  <CoSimulation modelIdentifier="M"/>\n'
    "  <ModelVariables/>\n"
    "  <ModelStructure/>\n"
    "</fmiModelDescription>\n"
)


def _zip(path: Path, entries: dict[str, str | bytes]) -> None:
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as archive:
        for name, data in entries.items():
            # ZipInfo keeps the name as given (writestr(str, ...) would too, but say so).
            archive.writestr(zipfile.ZipInfo(name), data)


def _not_a_zip(path: Path) -> None:
    path.write_text("this is a text file, not an FMU\n")


def _truncated(path: Path) -> None:
    _zip(path, {"modelDescription.xml": GOOD_DESCRIPTION, "binaries/linux64/M.so": b"x" * 4000})
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])


def _not_well_formed(path: Path) -> None:
    _zip(path, {"modelDescription.xml": GOOD_DESCRIPTION.replace("</fmiModelDescription>", "")})


def _absolute(path: Path) -> None:
    _zip(path, {"modelDescription.xml": GOOD_DESCRIPTION, "/tmp/wmr-escaped.txt": "x"})


def _dot_dot(path: Path) -> None:
    _zip(path, {"modelDescription.xml": GOOD_DESCRIPTION, "resources/../../escaped.txt": "x"})


def _entities(path: Path) -> None:
    bomb = (
        '<?xml version="1.0"?>\n<!DOCTYPE fmiModelDescription [\n'
        '  <!ENTITY a "aaaaaaaaaa">\n  <!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;">\n]>\n'
    )
    _zip(path, {"modelDescription.xml": bomb + GOOD_DESCRIPTION.split("\n", 1)[1] + "<!-- &b; -->"})


def _fmi1(path: Path) -> None:
    _zip(path, {"modelDescription.xml": GOOD_DESCRIPTION.replace('"2.0"', '"1.0"')})


def _no_description(path: Path) -> None:
    _zip(path, {"binaries/linux64/M.so": b"x"})


#: kind → (how to make the file, what the line says after `cannot import FMU PATH: `).
KINDS: dict[str, tuple[Callable[[Path], None], str]] = {
    "not_a_zip": (_not_a_zip, "it is not a zip archive (an FMU is one)"),
    "truncated": (_truncated, "its zip archive is truncated or damaged"),
    "not_well_formed": (_not_well_formed, "modelDescription.xml is not well-formed XML: "),
    "absolute_path": (
        _absolute,
        'archive entry "/tmp/wmr-escaped.txt" has an absolute path: refused',
    ),
    "dot_dot": (
        _dot_dot,
        'archive entry "resources/../../escaped.txt" leaves the archive (".."): refused',
    ),
    "entities": (
        _entities,
        "modelDescription.xml has a document type declaration (<!DOCTYPE>, which can declare"
        " entities): refused, entities are never expanded",
    ),
    "no_description": (_no_description, "there is no modelDescription.xml in its archive"),
    "fmi1": (_fmi1, "it is FMI 1.0; the tuner imports FMI 2.0 and FMI 3.0"),
}


def _python(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    code = main(argv)
    captured = capsys.readouterr()
    return code, captured.err


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_a_bad_fmu_is_one_line_naming_it(
    kind: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    make, says = KINDS[kind]
    bad = tmp_path / f"{kind}.fmu"
    make(bad)
    code, err = _python(["simulate", "--fmu", str(bad), "--scenario", "circle"], capsys)
    assert code == 1
    assert err.count("\n") == 1, err
    assert err.startswith(f"error: cannot import FMU {bad}: {says}"), err
    assert not (tmp_path.parent / "escaped.txt").exists()


def test_a_bad_plant_fmu_is_one_line_naming_it(
    fmu_file: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bad = tmp_path / "plant.fmu"
    _truncated(bad)
    code, err = _python(
        ["simulate", "--fmu", str(fmu_file), "--scenario", "circle", "--plant", str(bad)], capsys
    )
    assert code == 1
    assert err == f"error: cannot import plant FMU {bad}: its zip archive is truncated or damaged\n"


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_the_rust_tuner_says_the_same(
    kind: str, tmp_path: Path, tuner_binary: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    make, says = KINDS[kind]
    bad = tmp_path / f"{kind}.fmu"
    make(bad)
    argv = ["simulate", "--fmu", str(bad), "--scenario", "circle"]
    rust = subprocess.run(
        [str(tuner_binary), *argv], capture_output=True, text=True, timeout=60, check=False
    )
    _, python = _python(argv, capsys)
    assert rust.returncode == 1
    assert rust.stderr.count("\n") == 1, rust.stderr
    if kind == "not_well_formed":
        # The parsers (quick-xml, expat) word their detail differently; the rest is the same.
        assert rust.stderr.startswith(f"error: cannot import FMU {bad}: {says}"), rust.stderr
    else:
        assert rust.stderr == python, (rust.stderr, python)


def test_an_fmu_that_is_not_a_tracking_fmu_says_what_it_lacks_as_the_rust_tuner(
    fmu_file: Path, tuner_binary: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    plant = fmu_file.parent / "WmrPlant.fmu"
    argv = ["simulate", "--fmu", str(plant), "--scenario", "circle"]
    code, err = _python(argv, capsys)
    assert code == 1
    assert err == f"error: FMU {plant} has no variable `metrics.xe_max`\n"
    rust = subprocess.run(
        [str(tuner_binary), *argv], capture_output=True, text=True, timeout=60, check=False
    )
    assert (rust.returncode, rust.stderr) == (1, err)
