#!/usr/bin/env bash
# Installs, when missing, what the all-platform FMUs need to be built and run here (Debian 12):
#   - Debian's second Rust toolchain (rustc-web, cargo-web 1.96) with its library sources
#     (rust-web-src), to build std for the cross targets with `-Z build-std`: rustup's
#     toolchain here carries only x86_64-unknown-linux-gnu and cannot fetch more;
#   - the linkers: mingw-w64 gcc (Windows), aarch64 gcc and its libc (Linux ARM, and the
#     qemu sysroot), lld-22 (ld64.lld for macOS);
#   - the runners of the tests: wine64 (Windows DLL), qemu-user (aarch64 .so);
#   - zig and cargo-zigbuild from PyPI, in their own venv at target/cross-tools, for the Linux
#     binaries' glibc 2.17 floor and zig's libSystem.tbd stub (macOS).
# Prints where the tools are on stdout, one `name=path` a line (cargo, rustc, zigbuild, zig,
# macos-sdk: the directory holding zig's libSystem.tbd); everything else goes to stderr.
# Idempotent: a second run only checks.
set -euo pipefail
repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
tools="${WMR_CROSS_TOOLS:-$repo_root/target/cross-tools}"
# Pinned like python/requirements.txt pins the driver's dependencies.
zig_pins=(ziglang==0.15.2 cargo-zigbuild==0.24.1)

log() { printf 'install-cross: %s\n' "$*" >&2; }

# Each Debian package with the file that proves it is installed.
declare -A wanted=(
    [rustc-web]=/usr/bin/rustc
    [cargo-web]=/usr/bin/cargo
    [rust-web-src]=/usr/lib/rustlib/src/rust/library/Cargo.lock
    [gcc-mingw-w64-x86-64]=/usr/bin/x86_64-w64-mingw32-gcc
    [gcc-aarch64-linux-gnu]=/usr/bin/aarch64-linux-gnu-gcc
    [libc6-dev-arm64-cross]=/usr/aarch64-linux-gnu/include/stdio.h
    [lld-22]=/usr/bin/ld64.lld-22
    [wine64]=/usr/lib/wine/wine64
    [qemu-user]=/usr/bin/qemu-aarch64
)
missing=()
# Installed means dpkg says so and its file is there (rustup's own rustc lives elsewhere).
for package in "${!wanted[@]}"; do
    if [ "$(dpkg-query -W -f='${Status}' "$package" 2>/dev/null)" != "install ok installed" ] ||
        [ ! -e "${wanted[$package]}" ]; then
        missing+=("$package")
    fi
done
if [ "${#missing[@]}" -gt 0 ]; then
    log "installing ${missing[*]}"
    sudo=""
    [ "$(id -u)" -eq 0 ] || sudo="sudo"
    # scripts/test.sh runs this in the background: our apt calls take turns (/var/lock/wmr-apt.lock).
    $sudo flock /var/lock/wmr-apt.lock apt-get update -qq >&2
    DEBIAN_FRONTEND=noninteractive $sudo flock /var/lock/wmr-apt.lock apt-get install -y -qq --no-install-recommends \
        "${missing[@]}" >&2
    for package in "${missing[@]}"; do
        if [ ! -e "${wanted[$package]}" ]; then
            log "$package is installed but ${wanted[$package]} is not there"
            exit 1
        fi
    done
else
    log "Debian cross packages ready"
fi

stamp="$tools/.pins"
if [ ! -x "$tools/bin/cargo-zigbuild" ] || [ "$(cat "$stamp" 2>/dev/null)" != "${zig_pins[*]}" ]; then
    log "installing ${zig_pins[*]} into $tools"
    python3 -c 'import ensurepip, venv' >/dev/null 2>&1 || {
        sudo=""
        [ "$(id -u)" -eq 0 ] || sudo="sudo"
        DEBIAN_FRONTEND=noninteractive $sudo flock /var/lock/wmr-apt.lock apt-get install -y -qq python3-venv >&2
    }
    python3 -m venv "$tools" >&2
    "$tools/bin/python" -m pip install --quiet --disable-pip-version-check "${zig_pins[@]}" >&2
    printf '%s' "${zig_pins[*]}" >"$stamp"
else
    log "zig and cargo-zigbuild ready"
fi
zig_dir="$("$tools/bin/python" -c 'import os, ziglang; print(os.path.dirname(ziglang.__file__))')"
printf 'cargo=/usr/bin/cargo\nrustc=/usr/bin/rustc\n'
printf 'zigbuild=%s\nzig=%s\nmacos-sdk=%s\n' "$tools/bin/cargo-zigbuild" "$zig_dir/zig" \
    "$zig_dir/lib/libc/darwin"
