"""Checks an FMU file before fmpy extracts or parses it, so a bad one is one line that names it.

fmpy's own failures are Python tracebacks (zipfile's, lxml's), and lxml expands entities a
model description declares. Here the archive is opened, every entry's name is checked (no
absolute path, nothing leaving the folder through `..`), every entry is read (a damaged one
fails its CRC now, not halfway through an extraction) and modelDescription.xml is parsed for
well-formedness by expat, refusing a document type declaration before any entity could be
expanded. The messages are the Rust tuner's (tuner/src/fmu/archive.rs), word for word.
"""

from __future__ import annotations

import os
import re
import zipfile
from pathlib import Path
from xml.parsers import expat

import fmpy
from fmpy.model_description import ModelDescription

DESCRIPTION = "modelDescription.xml"
# A local file header: a zip archive whose end (its central directory) is missing or broken.
_ZIP_MAGIC = b"PK\x03\x04"
_DRIVE = re.compile(r"^[A-Za-z]:")


class FmuFileError(RuntimeError):
    """An FMU file that cannot be imported; the message names the file and what is wrong."""


class _DocType(Exception):
    pass


def entry_problem(name: str) -> str | None:
    """What is wrong with an archive entry's name, if anything."""
    if name.startswith(("/", "\\")) or _DRIVE.match(name):
        return f'archive entry "{name}" has an absolute path: refused'
    if ".." in re.split(r"[/\\]", name):
        return f'archive entry "{name}" leaves the archive (".."): refused'
    return None


def _description_problem(data: bytes) -> str | None:
    try:
        data.decode("utf-8")
    except UnicodeDecodeError:
        return f"{DESCRIPTION} is not UTF-8 text"
    parser = expat.ParserCreate()

    def refuse(*_args: object) -> None:
        raise _DocType

    # Called at `<!DOCTYPE`, before any declaration in it is read: nothing is ever expanded.
    parser.StartDoctypeDeclHandler = refuse
    versions: list[str] = []

    def element(_name: str, attributes: dict[str, str]) -> None:
        if not versions:
            versions.append(attributes.get("fmiVersion", ""))

    parser.StartElementHandler = element
    try:
        parser.Parse(data, True)
    except _DocType:
        return (
            f"{DESCRIPTION} has a document type declaration (<!DOCTYPE>, which can declare"
            " entities): refused, entities are never expanded"
        )
    except expat.ExpatError as exc:
        return f"{DESCRIPTION} is not well-formed XML: {exc}"
    version = versions[0].strip() if versions else ""
    if version != "2.0" and not version.startswith("3."):
        # The Rust tuner's words (tuner/src/fmu/import.rs).
        return f"it is FMI {version}; the tuner imports FMI 2.0 and FMI 3.0"
    return None


def problem(path: str | os.PathLike[str]) -> str | None:
    """What is wrong with the FMU file at `path` as an archive, if anything (without the path)."""
    try:
        with open(path, "rb") as f:
            head = f.read(4)
    except OSError as exc:
        return f"cannot read it: {exc.strerror or exc}"
    try:
        archive = zipfile.ZipFile(path)
    except (zipfile.BadZipFile, EOFError, OSError, ValueError):
        if head == _ZIP_MAGIC:
            return "its zip archive is truncated or damaged"
        return "it is not a zip archive (an FMU is one)"
    with archive:
        names = archive.namelist()
        for name in names:
            if (why := entry_problem(name)) is not None:
                return why
        if DESCRIPTION not in names:
            return f"there is no {DESCRIPTION} in its archive"
        description = b""
        for info in archive.infolist():
            try:
                with archive.open(info) as entry:
                    while chunk := entry.read(1 << 20):
                        if info.filename == DESCRIPTION:
                            description += chunk
            except (zipfile.BadZipFile, EOFError, OSError, ValueError, NotImplementedError):
                return f'its zip archive is truncated or damaged (entry "{info.filename}")'
    return _description_problem(description)


def check_fmu(path: str | os.PathLike[str], what: str = "FMU") -> None:
    """Raise `FmuFileError` (`cannot import FMU PATH: why`) unless `path` is a sound archive;
    `what` names the role, e.g. `plant FMU`."""
    why = problem(path)
    if why is not None:
        raise FmuFileError(f"cannot import {what} {Path(path)}: {why}")


def read_description(
    path: str | os.PathLike[str], source: str, what: str = "FMU"
) -> ModelDescription:
    """fmpy's reading of the description in `source` (the FMU or its extracted folder), any
    failure of it one `FmuFileError` naming `path` (fmpy raises bare Exceptions, e.g. for an
    unsupported fmiVersion)."""
    try:
        return fmpy.read_model_description(source, validate=False)
    except Exception as exc:  # fmpy's failures have no common type
        raise FmuFileError(f"cannot import {what} {Path(path)}: {DESCRIPTION}: {exc}") from None
