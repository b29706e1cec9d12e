#!/usr/bin/env bash
# Builds WmrPyPlant.fmu (wmr_py_plant.py, exported by PythonFMU) into target/fmu/: a plant from
# another exporter whose library embeds Python. PythonFMU goes into its own venv
# (target/pythonfmu-venv, pinned), apart from the test suite's, which does not need it.
# Prints the FMU's path on stdout.
set -euo pipefail

repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
here="$repo_root/examples/pythonfmu_plant"
venv="$repo_root/target/pythonfmu-venv"
out="$repo_root/target/fmu"

if ! "$venv/bin/python" -c 'import pythonfmu' >/dev/null 2>&1; then
    echo "pythonfmu-plant: installing pythonfmu==0.7.0 into $venv" >&2
    python3 -m venv "$venv" >&2
    "$venv/bin/python" -m pip install --disable-pip-version-check --quiet pythonfmu==0.7.0 >&2
fi
mkdir -p "$out"
(cd "$here" && "$venv/bin/pythonfmu" build -f wmr_py_plant.py -d "$out" >&2)
printf '%s\n' "$out/WmrPyPlant.fmu"
