#!/usr/bin/env bash
# Tests scripts/lib/libclang.sh against fake directory trees: the detection must accept only
# what bindgen's loader (clang-sys) would load, so that install-system-deps.sh installs
# libclang on a base image that has libclang-cpp but no libclang (issue 10).
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
# shellcheck source=../lib/libclang.sh
source "$here/../lib/libclang.sh"

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
passed=0 failed=0

# A fake tree: nothing from the real machine is searched.
fresh_root() {
    root="$work/$1"
    mkdir -p "$root"
    export LIBCLANG_SEARCH_ROOT="$root" LLVM_CONFIG_PATH="$root/no-llvm-config"
    unset LIBCLANG_PATH LD_LIBRARY_PATH LIBRARY_PATH
}
elf64() { mkdir -p "$(dirname "$1")" && cp /bin/true "$1"; }
headers() { mkdir -p "$root/usr/lib/llvm-14/lib/clang/14.0.6/include" && : >"$root/usr/lib/llvm-14/lib/clang/14.0.6/include/stddef.h"; }

expect() { # expect ready|missing DESCRIPTION
    local want="$1" what="$2" got=missing
    libclang_ready >/dev/null 2>&1 && got=ready
    if [ "$got" = "$want" ]; then
        passed=$((passed + 1))
        echo "ok   $what"
    else
        failed=$((failed + 1))
        echo "FAIL $what: detection said $got, expected $want"
    fi
}

fresh_root cpp-only
elf64 "$root/usr/lib/x86_64-linux-gnu/libclang-cpp.so.14"
elf64 "$root/usr/lib/llvm-14/lib/libclang-cpp.so.14"
headers
expect missing "libclang-cpp.so.14 alone (the base image) is not libclang"

fresh_root debian-libclang1
elf64 "$root/usr/lib/x86_64-linux-gnu/libclang-cpp.so.14"
elf64 "$root/usr/lib/x86_64-linux-gnu/libclang-14.so.1"
expect missing "libclang-14.so.1 without clang's headers (libclang-common) is not enough"
headers
expect ready "libclang-14.so.1 with clang's headers"

fresh_root dev-symlink
elf64 "$root/usr/lib/llvm-14/lib/libclang.so"
headers
expect ready "libclang.so under /usr/lib/llvm-14/lib"

fresh_root usr-local
elf64 "$root/usr/local/lib/libclang.so.18.1"
mkdir -p "$root/usr/local/lib/clang/18/include" && : >"$root/usr/local/lib/clang/18/include/stddef.h"
expect ready "libclang.so.18.1 under /usr/local/lib"

fresh_root not-elf
mkdir -p "$root/usr/lib" && echo "INPUT(-lclang)" >"$root/usr/lib/libclang.so"
headers
expect missing "a linker script named libclang.so is not a library"

fresh_root elf32
mkdir -p "$root/usr/lib" && printf '\x7fELF\x01' >"$root/usr/lib/libclang.so"
headers
expect missing "a 32-bit ELF libclang.so is rejected, as clang-sys does"

fresh_root libclang-path-dir
elf64 "$root/opt/llvm/lib/libclang-17.so"
mkdir -p "$root/opt/llvm/lib/clang/17/include" && : >"$root/opt/llvm/lib/clang/17/include/stddef.h"
export LIBCLANG_PATH="$root/opt/llvm/lib"
expect ready "LIBCLANG_PATH naming a directory with libclang-17.so"

fresh_root libclang-path-file
elf64 "$root/opt/llvm/lib/libclang.so.17"
headers
export LIBCLANG_PATH="$root/opt/llvm/lib/libclang.so.17"
expect ready "LIBCLANG_PATH naming the library file"

fresh_root libclang-path-only
elf64 "$root/usr/lib/llvm-14/lib/libclang.so"
headers
mkdir -p "$root/opt/empty"
export LIBCLANG_PATH="$root/opt/empty"
expect missing "LIBCLANG_PATH set: nothing else is searched, as clang-sys does"

fresh_root ld-library-path
elf64 "$root/custom/libclang.so"
headers
export LD_LIBRARY_PATH="$root/elsewhere:$root/custom"
expect ready "libclang.so on LD_LIBRARY_PATH"

fresh_root llvm-config
elf64 "$root/llvm/lib/libclang.so.1"
headers
printf '#!/bin/sh\necho %s\n' "$root/llvm" >"$root/llvm-config" && chmod +x "$root/llvm-config"
export LLVM_CONFIG_PATH="$root/llvm-config"
expect ready "libclang under llvm-config --prefix"

echo "detection: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
