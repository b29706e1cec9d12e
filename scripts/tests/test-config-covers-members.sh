#!/usr/bin/env bash
# Fails when a workspace member is missing from .cargo/tests-in-release.toml: its tests would
# then run without debug assertions and overflow checks.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/../.."
cargo metadata --no-deps --locked --format-version 1 | python3 -c '
import json, sys, tomllib
members = [p["name"] for p in json.load(sys.stdin)["packages"]]
with open(".cargo/tests-in-release.toml", "rb") as f:
    packages = tomllib.load(f)["profile"]["release"]["package"]
missing = [
    f"[profile.release.package.{m}] needs {s} = true"
    for m in members
    for s in ("debug-assertions", "overflow-checks")
    if packages.get(m, {}).get(s) is not True
]
for line in missing:
    print(f"FAIL .cargo/tests-in-release.toml: {line}", file=sys.stderr)
if missing:
    sys.exit(1)
print("tests-in-release.toml covers every workspace member")
'
