"""A tabulated reference: a table file read into the text of the FMU's String parameter
`reference.table`, with `reference.source = table` (docs/MODEL.md §2).

A config names it as `[reference] table = "FILE"` (relative to the config), the command line
as `--reference FILE`, where FILE is a table, or a `.toml` snippet (as `reference` writes one
beside its table) naming the table and the start pose `xd0`, `yd0`, `thetad0`. The FMU checks
the rows when it initialises (`rejection` asks it once, before any run); the driver only reads
the last sample's time, the stop time of every run. The Rust twin is tuner/src/reference.rs,
with the same messages.
"""

from __future__ import annotations

import functools
import os
import re
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from fmpy.fmi1 import FMICallException

TABLE_VARIABLE = "reference.table"
SOURCE_VARIABLE = "reference.source"
#: The `table` item of `reference.source`.
SOURCE_TABLE = 3
#: The start pose's parameters, as a snippet names them without the `reference.` prefix.
POSE = ("xd0", "yd0", "thetad0")
_SEPARATORS = re.compile(r"[ ,\t\r]+")


class ReferenceError(ValueError):
    """A table or snippet that cannot be used; the message names the file."""


@dataclass(frozen=True)
class Table:
    """A table file, read: where from (as resolved) and its text, as the FMU takes it."""

    path: Path
    text: str


def read_table(path: str | os.PathLike[str]) -> Table:
    """The table file at `path`, as text."""
    where = Path(path)
    try:
        data = where.read_bytes()
    except OSError as exc:
        raise ReferenceError(f"cannot read table {where}: {exc.strerror or exc}") from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        raise ReferenceError(f"table {where} is not UTF-8 text") from None
    if "\0" in text:
        raise ReferenceError(
            f"table {where} contains a NUL character, which a String parameter cannot hold"
        )
    return Table(where, text)


@functools.lru_cache(maxsize=16)
def last_time(text: str) -> float | None:
    """The first number of the last row that starts with one: rows are lines, `#` starts a
    comment, numbers are separated by spaces, commas or tabs (the FMU's own reading)."""
    last = None
    for line in text.split("\n"):
        fields = [f for f in _SEPARATORS.split(line.split("#", 1)[0]) if f]
        if not fields:
            continue
        try:
            t = float(fields[0])
        except ValueError:
            continue
        # Rust's f64 parser takes what float() takes here but for "infinity"/"nan" spellings,
        # which are not finite either way.
        if t == t and abs(t) != float("inf"):
            last = t
    return last


def beside(origin: str | os.PathLike[str], file: str) -> Path:
    """`file` relative to the folder of `origin` (a config or a snippet); absolute as is."""
    return Path(origin).parent / file


def read_reference(path: str | os.PathLike[str]) -> tuple[Table, dict[str, float]]:
    """`--reference PATH`: the table, and the start pose a `.toml` snippet sets (a bare table
    sets none)."""
    where = Path(path)
    if where.suffix != ".toml":
        return read_table(where), {}

    def bad(why: str) -> ReferenceError:
        return ReferenceError(f"reference snippet {where}: {why}")

    try:
        text = where.read_text()
    except OSError as exc:
        raise ReferenceError(
            f"cannot read reference snippet {where}: {exc.strerror or exc}"
        ) from None
    try:
        document = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise bad(f"not valid TOML: {exc}") from None
    table_file = None
    pose: dict[str, float] = {}
    for key, value in document.items():
        if not isinstance(value, dict):
            raise bad(f"unknown key `{key}`: a snippet has only a [reference] table")
        if key != "reference":
            raise bad(f"unknown table [{key}]: a snippet has only a [reference] table")
        for field, setting in value.items():
            if field == "table":
                if not isinstance(setting, str):
                    raise bad(f"reference.table = {setting!r} must be a file name (a string)")
                table_file = setting
            elif field in POSE:
                if isinstance(setting, bool) or not isinstance(setting, int | float):
                    raise bad(f"reference.{field} = {setting!r} must be a number")
                pose[f"reference.{field}"] = float(setting)
            else:
                raise bad(f"unknown field `reference.{field}`: expected table, xd0, yd0, thetad0")
    if table_file is None:
        raise bad('no [reference] table = "FILE"')
    ordered = {f"reference.{p}": pose[f"reference.{p}"] for p in POSE if f"reference.{p}" in pose}
    return read_table(beside(where, table_file)), ordered


def table_parameters(table: Table) -> dict[str, Any]:
    """The FMU parameters of a table reference."""
    return {TABLE_VARIABLE: table.text, SOURCE_VARIABLE: SOURCE_TABLE}


def stop_time_of(parameters: Mapping[str, Any], default: float) -> float:
    """The stop time of a run with `parameters`: a table's last sample, else `default`."""
    text = parameters.get(TABLE_VARIABLE)
    if isinstance(text, str) and text:
        end = last_time(text)
        if end is not None:
            return end
    return default


def rule_of(messages: list[Any]) -> str | None:
    """The FMU's reason for a refused initialisation: its last error message without the
    function name and the "invalid parameter" preamble (the Rust tuner's `messages::rule`)."""
    errors = [m.message for m in messages if m.status == "Error"]
    if not errors:
        return None
    text = errors[-1]
    function, found, rest = text.partition(": ")
    if found and function.startswith(("fmi2", "fmi3")):
        text = rest
    for preamble in ("invalid parameters: ", "invalid parameter: "):
        text = text.removeprefix(preamble)
    return text


def rejection(fmu: Any, parameters: Mapping[str, Any]) -> str | None:
    """Initialise one instance with those of `parameters` it has (a co-simulated plant takes
    the others) to its stop time (no step), as the FMU checks them: its rule when it refuses
    them, else None."""
    from .fmu import LogCapture  # fmu imports this module

    parameters = {n: v for n, v in parameters.items() if n in fmu.variables}
    capture = LogCapture()
    slave = fmu.new_slave("wmr-check")
    stop = stop_time_of(parameters, fmu.stop_time)
    try:
        fmu.initialise_once(slave, capture, parameters, stop)
    except FMICallException as exc:
        return rule_of(capture.messages) or str(exc)
    finally:
        slave.freeLibrary()
        capture.close()
    return None
