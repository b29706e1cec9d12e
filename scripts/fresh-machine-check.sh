#!/usr/bin/env bash
# Proves the README's promise the only way that counts (issue 10): both README commands pass
# on a machine that has only the base image. It REMOVES what the project's scripts install
# (the libclang packages, cargo-fuzz, the crate and pip download caches), clones this
# repository's HEAD into a new directory, and times `scripts/reproduce.sh` then
# `scripts/test.sh` there, as a newcomer runs them. Not part of CI: it changes the machine.
#
#   scripts/fresh-machine-check.sh --yes              # main command, then the test command
#   scripts/fresh-machine-check.sh --yes --test-only  # the test command alone (what CI does)
#
# Times and logs go to $FRESH_CHECK_LOGS (default /tmp/fresh-machine-check). With CARGO_HOME
# pointing at an empty directory, the check starts from an empty crate cache and leaves the
# machine's own (~/.cargo/registry) in place for other work.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
logs="${FRESH_CHECK_LOGS:-/tmp/fresh-machine-check}"
yes=false test_only=false
for arg in "$@"; do
    case "$arg" in
    --yes) yes=true ;;
    --test-only) test_only=true ;;
    *)
        echo "usage: scripts/fresh-machine-check.sh --yes [--test-only]" >&2
        exit 2
        ;;
    esac
done
if ! $yes; then
    echo "fresh-machine-check: this removes packages and caches from this machine; rerun with --yes" >&2
    exit 2
fi
[ "$(id -u)" -eq 0 ] || {
    echo "fresh-machine-check: run as root (it removes Debian packages)" >&2
    exit 2
}

# What install-system-deps.sh, python-env.sh, reliability.sh and install-cross.sh install,
# beyond the base image (which has libclang-cpp14, llvm-14, valgrind and python3-venv).
packages=(libclang-dev libclang-14-dev libclang1-14 libclang-common-14-dev libclang-rt-14-dev
    rustc-web cargo-web rust-web-src gcc-mingw-w64-x86-64 gcc-aarch64-linux-gnu
    libc6-dev-arm64-cross lld-22 wine64 qemu-user)
installed=()
for package in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q 'install ok installed' &&
        installed+=("$package")
done
echo "==> removing: ${installed[*]:-(no packages)}, cargo-fuzz, ~/.cargo/registry, ~/.cargo/git, ~/.cache/pip"
if [ ${#installed[@]} -gt 0 ]; then
    DEBIAN_FRONTEND=noninteractive apt-get remove -y -qq "${installed[@]}" >/dev/null
fi
cargo_home="${CARGO_HOME:-$HOME/.cargo}"
rm -f "$cargo_home/bin/cargo-fuzz"
while fuzz="$(command -v cargo-fuzz)"; do # e.g. ~/.cargo/bin when CARGO_HOME points elsewhere
    rm -f "$fuzz"
    hash -r
done
rm -rf "$cargo_home/registry" "$cargo_home/git" "$HOME/.cache/pip"

# The check must see the machine as a newcomer does.
# shellcheck source=lib/libclang.sh
source "$repo/scripts/lib/libclang.sh"
if libclang_ready >/dev/null 2>&1; then
    echo "fresh-machine-check: libclang is still usable after the removal; not a base-image machine" >&2
    exit 1
fi

clone="$(mktemp -d /tmp/wmr-fresh.XXXXXX)"
git clone -q "$repo" "$clone"
mkdir -p "$logs"
echo "==> fresh clone of $(git -C "$repo" rev-parse --short HEAD) at $clone; logs in $logs"

timed() { # timed NAME COMMAND...
    local name="$1" start end status=0
    shift
    start=$(date +%s)
    (cd "$clone" && "$@") >"$logs/$name.log" 2>&1 || status=$?
    end=$(date +%s)
    printf '%s: %s, %dm%02ds\n' "$name" "$([ $status -eq 0 ] && echo passed || echo "FAILED ($status)")" \
        $(((end - start) / 60)) $(((end - start) % 60)) | tee -a "$logs/times.txt"
    return $status
}

echo "--- $(date -u +%FT%TZ) $(nproc) cores, $(git -C "$repo" rev-parse --short HEAD)" >>"$logs/times.txt"
status=0
if ! $test_only; then
    timed main scripts/reproduce.sh || status=1
fi
timed test scripts/test.sh || status=1
[ $status -eq 0 ] || echo "fresh-machine-check: see $logs/*.log" >&2
exit $status
