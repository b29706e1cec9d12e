#!/usr/bin/env bash
# Creates the Python environment of python/ (the wmr_fmu package and its tests) at
# target/venv, installs the exact pins of python/requirements.txt and the package (editable),
# and prints the venv's python path on stdout, so callers can do
#     PY="$(scripts/python-env.sh)" && "$PY" -m pytest python/tests
# Everything else goes to stderr. Idempotent: a stamp of the requirement files' hash makes a
# second run a no-op; changing the pins reinstalls. Works on a fresh Debian machine that has
# only python3 (python3-venv is installed through apt-get only when it is missing).
set -euo pipefail

repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="$repo_root/target/venv"
requirements="$repo_root/python/requirements.txt"
pyproject="$repo_root/python/pyproject.toml"
python="${PYTHON:-python3}"
stamp="$venv/.wmr-fmu-stamp"

log() { printf 'python-env: %s\n' "$*" >&2; }

# Debian splits ensurepip (needed by `python3 -m venv`) into python3-venv.
ensure_venv_module() {
    if "$python" -c 'import ensurepip, venv' >/dev/null 2>&1; then
        return
    fi
    log "the venv module is unavailable; installing python3-venv"
    local sudo=""
    if [ "$(id -u)" -ne 0 ]; then
        sudo="sudo"
    fi
    $sudo flock /var/lock/wmr-apt.lock apt-get update >&2
    DEBIAN_FRONTEND=noninteractive $sudo flock /var/lock/wmr-apt.lock apt-get install -y python3-venv >&2
}

# scripts/test.sh's background cross-test asks for the venv while it may still be in the
# making: one maker at a time, the others wait and then find it ready.
mkdir -p "$(dirname "$venv")"
exec 9>"$venv.lock"
flock 9

wanted_stamp="$(cat "$requirements" "$pyproject" | sha256sum | cut -d' ' -f1)"

# A venv whose interpreter no longer runs (e.g. the system python was upgraded) is rebuilt.
if [ -d "$venv" ] && ! "$venv/bin/python" -c 'import sys' >/dev/null 2>&1; then
    log "removing broken venv at $venv"
    rm -rf "$venv"
fi

if [ ! -x "$venv/bin/python" ]; then
    ensure_venv_module
    log "creating venv at $venv"
    mkdir -p "$(dirname "$venv")"
    "$python" -m venv "$venv" >&2
fi

if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$wanted_stamp" ]; then
    log "installing pinned requirements"
    "$venv/bin/python" -m pip install --disable-pip-version-check --quiet \
        --requirement "$requirements" >&2
    log "installing wmr_fmu (editable)"
    "$venv/bin/python" -m pip install --disable-pip-version-check --quiet \
        --no-deps --no-build-isolation --editable "$repo_root/python" >&2
    printf '%s\n' "$wanted_stamp" >"$stamp"
fi

printf '%s\n' "$venv/bin/python"
