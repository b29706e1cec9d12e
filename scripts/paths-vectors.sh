#!/usr/bin/env bash
# Regenerates the committed outputs of tuner/paths/vectors.toml (the example tables, their
# snippets and printed reports, and the extra test vectors) with `wmr-tuner reference`.
# Run it only after a deliberate change to docs/PATHS.md's algorithm, then review the diff:
# both twins' tests compare their output with these files byte for byte.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
cargo build --release --locked -p wmr-tuner
python3 - <<'PY'
import subprocess, tomllib
from pathlib import Path

folder = Path("tuner/paths")
vectors = tomllib.loads((folder / "vectors.toml").read_text(encoding="utf-8"))
for case in vectors["case"]:
    flags = ["--speed", repr(case["speed"])]
    for key in ("accel", "turn_rate", "step_size"):
        if key in case:
            flags += ["--" + key.replace("_", "-"), repr(case[key])]
    command = ["target/release/wmr-tuner", "reference", "--waypoints",
               str(folder / case["waypoints"]), "--out", str(folder / case["out"]), *flags]
    report = subprocess.run(command, check=True, capture_output=True, text=True).stdout
    (folder / case["report"]).write_text(report, encoding="utf-8")
    print(f"{case['out']}: {report.splitlines()[-1]}")
PY
