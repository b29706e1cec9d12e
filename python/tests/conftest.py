"""Shared fixtures: the FMU under test, a runner on it, and the Rust tuner binary.

The FMU is $WMR_FMU or target/fmu/WmrTracking.fmu of this repository. A missing FMU fails
the tests that need it (never skips them): a green run must mean the FMU was exercised.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from pathlib import Path

import pytest

from wmr_fmu.fmu import Runner, WmrFmu

#: python/tests/conftest.py → the repository root.
REPO_ROOT = Path(__file__).resolve().parents[2]


def fmu_file_path() -> Path:
    """Where the FMU under test is expected."""
    return Path(os.environ.get("WMR_FMU") or REPO_ROOT / "target" / "fmu" / "WmrTracking.fmu")


def tuner_binary_path() -> Path:
    """Where the Rust tuner binary is expected ($WMR_TUNER or target/release/wmr-tuner)."""
    return Path(os.environ.get("WMR_TUNER") or REPO_ROOT / "target" / "release" / "wmr-tuner")


@pytest.fixture(scope="session")
def fmu_file() -> Path:
    path = fmu_file_path()
    if not path.is_file():
        pytest.fail(
            f"FMU not found at {path}. Build it with `cargo xtask bundle` in {REPO_ROOT}, "
            "or set WMR_FMU to a WmrTracking.fmu.",
            pytrace=False,
        )
    return path


@pytest.fixture(scope="session")
def fmu(fmu_file: Path) -> Iterator[WmrFmu]:
    with WmrFmu(fmu_file) as opened:
        yield opened


@pytest.fixture(scope="session")
def runner(fmu: WmrFmu) -> Iterator[Runner]:
    run = Runner(fmu)
    yield run
    run.close()


@pytest.fixture(scope="session")
def tuner_binary() -> Path:
    path = tuner_binary_path()
    if not path.is_file():
        pytest.skip(
            f"Rust tuner not built at {path} (cargo build --release -p wmr-tuner, or set "
            "WMR_TUNER); the cross-check against it did not run"
        )
    return path
