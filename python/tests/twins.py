"""Running the same command through both tuners: the Python driver in-process and the Rust
binary as a subprocess, for the tests that hold them to the same output."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path
from typing import Any

import pytest

from wmr_fmu.cli import main


def run_python(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    """The Python driver's exit code, stdout and stderr for `argv`."""
    code = main(argv)
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def run_rust(binary: Path, argv: list[str]) -> tuple[int, str, str]:
    """`wmr-tuner`'s exit code, stdout and stderr for `argv`."""
    done = subprocess.run(
        [str(binary), *argv], capture_output=True, text=True, timeout=300, check=False
    )
    return done.returncode, done.stdout, done.stderr


def jsonl(path: Path) -> list[dict[str, Any]]:
    """An iteration log, a JSON object a line."""
    return [json.loads(line) for line in path.read_text().splitlines()]


def both_json(
    binary: Path,
    argv: list[str],
    capsys: pytest.CaptureFixture[str],
    codes: tuple[int, ...],
    rust_only: tuple[str, ...] = (),
    python_only: tuple[str, ...] = (),
) -> tuple[dict[str, Any], dict[str, Any]]:
    """Both tuners' `--json` reports of `argv` (Python's, Rust's), each exiting with the same
    one of `codes`; `rust_only` and `python_only` are added to one tuner's arguments (e.g. its
    own log file)."""
    rust_code, rust_out, rust_err = run_rust(binary, [*argv, "--json", *rust_only])
    code, out, err = run_python([*argv, "--json", *python_only], capsys)
    assert rust_code in codes, rust_err
    assert code == rust_code, err
    return json.loads(out), json.loads(rust_out)


def both_refuse_config(
    fmu: Path,
    binary: Path,
    directory: Path,
    capsys: pytest.CaptureFixture[str],
    text: str,
    rule: str,
) -> None:
    """`optimize` on a config of `text` is the same one line in both tuners, naming `rule`."""
    config = directory / "bad.toml"
    config.write_text('name = "bad"\n' + text)
    argv = ["optimize", "--fmu", str(fmu), "--config", str(config), "--quiet"]
    rust_code, _, rust_err = run_rust(binary, argv)
    code, _, err = run_python(argv, capsys)
    assert rust_code == code == 1
    assert err == rust_err == f"error: config {config} is not valid TOML for this tool: {rule}\n"
