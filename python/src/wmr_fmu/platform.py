"""Which of the FMU's binaries this machine loads.

fmpy picks `binaries/<platform>` for an FMI 2.0 FMU from its own table, which on a Linux ARM
board says `linux64`: the x86_64 library. Our FMUs carry the aarch64 one in `aarch64-linux`
(FMI 3.0's name; FMI 2.0 has none), so the driver chooses the folder itself and passes the
library to `FMU2Slave(libraryPath=...)` on every platform.
"""

from __future__ import annotations

import platform
import sys
from pathlib import Path

#: (sys.platform prefix, machine) → (folders to try in order, library suffix).
_FOLDERS: dict[tuple[str, str], tuple[tuple[str, ...], str]] = {
    ("linux", "x86_64"): (("linux64", "x86_64-linux"), ".so"),
    ("linux", "aarch64"): (("aarch64-linux",), ".so"),
    ("win", "x86_64"): (("win64", "x86_64-windows"), ".dll"),
    ("darwin", "x86_64"): (("darwin64", "x86_64-darwin"), ".dylib"),
    ("darwin", "aarch64"): (("darwin64", "aarch64-darwin"), ".dylib"),
}
_MACHINES = {"amd64": "x86_64", "x86_64": "x86_64", "arm64": "aarch64", "aarch64": "aarch64"}


def this_platform() -> tuple[str, str]:
    """(system, machine) of this interpreter, as the keys of the folder table."""
    system = next((s for s in ("linux", "win", "darwin") if sys.platform.startswith(s)), "")
    machine = _MACHINES.get(platform.machine().lower(), platform.machine().lower())
    return system, machine


def library_path(
    unzip_dir: str | Path, model_identifier: str, where: tuple[str, str] | None = None
) -> str:
    """The extracted FMU's library for this machine (or for `where`); a clear error naming
    the folders the FMU has when it carries none for it."""
    system, machine = where or this_platform()
    folders, suffix = _FOLDERS.get((system, machine), ((), ""))
    binaries = Path(unzip_dir) / "binaries"
    for folder in folders:
        candidate = binaries / folder / f"{model_identifier}{suffix}"
        if candidate.is_file():
            return str(candidate)
    carried = sorted(p.name for p in binaries.iterdir()) if binaries.is_dir() else []
    raise RuntimeError(
        f"{model_identifier} has no binary for {system or sys.platform} {machine} "
        f"(looked for {', '.join(folders) or 'nothing: unsupported platform'}; "
        f"it carries {', '.join(carried) or 'none'})"
    )
