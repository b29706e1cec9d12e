#!/usr/bin/env bash
# The all-platform FMUs, built and run: installs the cross toolchain when missing
# (scripts/install-cross.sh, through the xtask), packages the three FMUs with binaries for
# linux64, aarch64-linux, win64 and darwin64 (each checked: exports, glibc 2.17, Mach-O) and
# their FMI 3.0 versions, validates all six with fmpy, then runs the win64 binary under wine
# and the aarch64-linux one under qemu-user through the same C host as linux64 and compares
# every output bit for bit.
#
#   scripts/cross-test.sh                             # the FMUs in target/fmu/
#   scripts/cross-test.sh --out target/fmu/all-platforms   # elsewhere (scripts/test.sh runs
#                                                     # it so, beside tests that read target/fmu/)
# The cross builds are cached in target/cross/, so a second run is quick.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
# shellcheck source=lib/steps.sh
source scripts/lib/steps.sh

out=target/fmu
case "${1:-}" in
"") ;;
--out) out="${2:?usage: scripts/cross-test.sh [--out DIR]}" ;;
*)
    echo "usage: scripts/cross-test.sh [--out DIR]" >&2
    exit 2
    ;;
esac

# $WMR_XTASK: an xtask binary to run instead of `cargo xtask` (scripts/test.sh's background
# job passes a copy, since `cargo xtask` would rebuild the release wmr-tracking library under
# the foreground's tests, which link it).
if [ -n "${WMR_XTASK:-}" ]; then
    xtask=("$WMR_XTASK")
else
    xtask=(cargo xtask)
fi

step "all platforms: package linux64, aarch64-linux, win64, darwin64 (cross builds cached)"
"${xtask[@]}" bundle --all-platforms --out "$out/WmrTracking.fmu"
step "all platforms: fmpy validate (FMI 2.0 and 3.0)"
python="$(scripts/python-env.sh)"
"$python" - "$out"/{,fmi3/}{WmrTracking,WmrController,WmrPlant}.fmu <<'PY'
import sys
from fmpy import supported_platforms
from fmpy.validation import validate_fmu
failed = False
for fmu in sys.argv[1:]:
    problems = validate_fmu(fmu)
    for problem in problems:
        print(f"fmpy validate {fmu}: {problem}", file=sys.stderr)
    failed |= bool(problems)
    print(f"fmpy validate {fmu}: {len(problems)} problems; platforms {supported_platforms(fmu)}")
sys.exit(1 if failed else 0)
PY
step "all platforms: win64 under wine, aarch64-linux under qemu, against linux64"
"${xtask[@]}" cross-test --fmu "$out/WmrTracking.fmu"
steps_done "all platforms checked"
