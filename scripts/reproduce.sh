#!/usr/bin/env bash
# The main job: build and package the FMU, validate it with fmpy, then reproduce the paper's
# study (Tables 1-3, Figures 2-10) through the packaged FMU into results/.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
# shellcheck source=lib/steps.sh
source scripts/lib/steps.sh
# shellcheck source=lib/python-env-background.sh
source scripts/lib/python-env-background.sh
out="${1:-results}"

step "system dependencies"
scripts/install-system-deps.sh
python_env_start
step "package the FMU, build the study (the Python venv is made meanwhile)"
cargo xtask bundle
cargo build --release --locked -p wmr-study
step "validate it with fmpy"
python_env_wait
"$PYTHON_ENV" - target/fmu/WmrTracking.fmu <<'PY'
import sys
from fmpy.validation import validate_fmu
problems = validate_fmu(sys.argv[1])
for problem in problems:
    print(f"fmpy validate: {problem}", file=sys.stderr)
sys.exit(1 if problems else 0)
PY
echo "fmpy validate: no problems"
step "reproduce the paper's study through the FMU"
cargo run --release --locked -p wmr-study -- reproduce --out "$out" --python "$PYTHON_ENV"
steps_done "done"
echo "open $out/report.md (or $out/index.html in a browser)"
