#!/usr/bin/env bash
# The main job: build and package the FMU, validate it with fmpy, then reproduce the paper's
# study (Tables 1-3, Figures 2-10) through the packaged FMU into results/.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
out="${1:-results}"

scripts/install-system-deps.sh
echo "==> package the FMU"
cargo xtask bundle
echo "==> validate it with fmpy"
python="$(scripts/python-env.sh)"
"$python" - target/fmu/WmrTracking.fmu <<'PY'
import sys
from fmpy.validation import validate_fmu
problems = validate_fmu(sys.argv[1])
for problem in problems:
    print(f"fmpy validate: {problem}", file=sys.stderr)
sys.exit(1 if problems else 0)
PY
echo "fmpy validate: no problems"
echo "==> reproduce the paper's study through the FMU"
cargo run --release --locked -p wmr-study -- reproduce --out "$out"
echo "==> done: open $out/report.md (or $out/index.html in a browser)"
