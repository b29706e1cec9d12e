#!/usr/bin/env bash
# Fails when a workspace member is missing from .cargo/tests-in-release.toml: its tests would
# then run without debug assertions and overflow checks.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/../.."
missing=0
for member in $(cargo metadata --no-deps --locked --format-version 1 |
    python3 -c 'import json, sys; print("\n".join(p["name"] for p in json.load(sys.stdin)["packages"]))'); do
    for setting in debug-assertions overflow-checks; do
        if ! python3 - "$member" "$setting" <<'PY'; then
import sys, tomllib
member, setting = sys.argv[1:]
with open(".cargo/tests-in-release.toml", "rb") as f:
    profile = tomllib.load(f)["profile"]["release"]["package"].get(member, {})
sys.exit(0 if profile.get(setting) is True else 1)
PY
            echo "FAIL .cargo/tests-in-release.toml: [profile.release.package.$member] needs $setting = true" >&2
            missing=$((missing + 1))
        fi
    done
done
[ "$missing" -eq 0 ] && echo "tests-in-release.toml covers every workspace member"
