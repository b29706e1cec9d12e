#!/usr/bin/env bash
# Installs the Debian packages the build needs when they are missing: libclang (bindgen in
# the fmi crate's fmi-sys). Does nothing when they are present.
set -euo pipefail

have_libclang() {
    ldconfig -p 2>/dev/null | grep -q 'libclang[-.0-9]*\.so' ||
        compgen -G '/usr/lib/llvm-*/lib/libclang*.so*' >/dev/null
}

if ! have_libclang; then
    echo "install-system-deps: installing libclang-dev (needed by bindgen)" >&2
    sudo=""
    [ "$(id -u)" -eq 0 ] || sudo="sudo"
    $sudo apt-get update >&2
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y libclang-dev >&2
fi
