#!/usr/bin/env bash
# Installs the Debian packages the build needs when they are missing: libclang and clang's
# builtin headers, for bindgen in the fmi crate's fmi-sys. Does nothing when the build can
# already use them. The check is the loader's own search (scripts/lib/libclang.sh), not a
# loose pattern: libclang-cpp, which base images often carry, is not what bindgen loads.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
# shellcheck source=lib/libclang.sh
source "$here/lib/libclang.sh"

# On success libclang_ready prints the library, on failure the reason.
if found="$(libclang_ready 2>&1)"; then
    echo "install-system-deps: libclang ready ($found)" >&2
else
    echo "install-system-deps: $found; installing libclang-dev" >&2
    if [ -n "${LIBCLANG_PATH:-}" ]; then
        echo "install-system-deps: note: LIBCLANG_PATH=$LIBCLANG_PATH is set, so bindgen will search only there" >&2
    fi
    sudo=""
    [ "$(id -u)" -eq 0 ] || sudo="sudo"
    $sudo flock /var/lock/wmr-apt.lock apt-get update -qq >&2
    DEBIAN_FRONTEND=noninteractive $sudo flock /var/lock/wmr-apt.lock apt-get install -y -qq --no-install-recommends \
        libclang-dev >&2
    if ! found="$(libclang_ready)"; then
        echo "install-system-deps: libclang-dev is installed but bindgen still cannot use it" >&2
        exit 1
    fi
    echo "install-system-deps: libclang ready ($found)" >&2
fi
