"""The driver loads the binary for the machine it runs on, not fmpy's FMI 2.0 guess."""

from pathlib import Path

import pytest

from wmr_fmu.platform import library_path, this_platform


def _fmu(tmp_path: Path, *entries: str) -> Path:
    for entry in entries:
        path = tmp_path / "binaries" / entry
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(b"")
    return tmp_path


def test_linux_arm_loads_the_aarch64_binary_not_linux64(tmp_path):
    unzip = _fmu(tmp_path, "linux64/WmrTracking.so", "aarch64-linux/WmrTracking.so")
    chosen = Path(library_path(unzip, "WmrTracking", where=("linux", "aarch64")))
    assert chosen.parent.name == "aarch64-linux"
    chosen = Path(library_path(unzip, "WmrTracking", where=("linux", "x86_64")))
    assert chosen.parent.name == "linux64"


def test_windows_and_macos_take_their_folders(tmp_path):
    unzip = _fmu(tmp_path, "win64/WmrPlant.dll", "darwin64/WmrPlant.dylib")
    assert library_path(unzip, "WmrPlant", where=("win", "x86_64")).endswith("WmrPlant.dll")
    mac = library_path(unzip, "WmrPlant", where=("darwin", "aarch64"))
    assert Path(mac).parent.name == "darwin64"


def test_a_missing_platform_names_what_the_fmu_carries(tmp_path):
    unzip = _fmu(tmp_path, "linux64/WmrTracking.so")
    with pytest.raises(RuntimeError, match=r"no binary for win x86_64.*carries linux64"):
        library_path(unzip, "WmrTracking", where=("win", "x86_64"))


def test_this_machine_is_in_the_table():
    assert this_platform() in {("linux", "x86_64"), ("linux", "aarch64")} | {
        ("win", "x86_64"),
        ("darwin", "x86_64"),
        ("darwin", "aarch64"),
    }
