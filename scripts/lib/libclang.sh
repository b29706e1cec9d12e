# shellcheck shell=bash
# Finds libclang the way bindgen's loader (clang-sys 1.x with its `runtime` feature) does on
# Linux, so that a machine is called ready only when the build will really find it:
#   - LIBCLANG_PATH, when set, is the only place searched (a directory, or a file's path);
#   - otherwise `llvm-config --prefix` (LLVM_CONFIG_PATH honoured) /bin, /lib, /lib64, then
#     LD_LIBRARY_PATH, LIBRARY_PATH, then clang-sys's fixed directory globs;
#   - file names libclang.so, libclang-*.so, libclang.so.*, libclang-*.so.*, never a name
#     containing "-cpp." (libclang-cpp is LLVM's C++ API, not the C API bindgen loads);
#   - only a 64-bit ELF counts (clang-sys rejects the rest).
# bindgen also needs clang's own headers (stddef.h), which Debian ships apart from the
# library (libclang-common-*-dev), so those are checked too.
#
# LIBCLANG_SEARCH_ROOT prefixes the fixed directories, for tests on a fake tree.

_libclang_names=(libclang.so 'libclang-*.so' 'libclang.so.*' 'libclang-*.so.*')

# A 64-bit ELF file: magic 7f 45 4c 46, then class 2.
_libclang_is_elf64() {
    [ -f "$1" ] && [ "$(od -An -tx1 -N5 "$1" 2>/dev/null | tr -d ' \n')" = "7f454c4602" ]
}

# Prints every valid libclang in directory $1.
_libclang_search_dir() {
    local dir="$1" name path
    [ -d "$dir" ] || return 0
    for name in "${_libclang_names[@]}"; do
        for path in "$dir"/$name; do
            [ -e "$path" ] || continue
            case "${path##*/}" in *-cpp.*) continue ;; esac
            _libclang_is_elf64 "$path" && printf '%s\n' "$path"
        done
    done
    return 0
}

# Prints every libclang clang-sys would consider, in its search order.
libclang_candidates() {
    local root="${LIBCLANG_SEARCH_ROOT:-}" dir prefix pattern found
    if [ -n "${LIBCLANG_PATH:-}" ]; then
        # A file's path counts when that file itself is a valid candidate.
        if [ -f "$LIBCLANG_PATH" ]; then
            found="$(_libclang_search_dir "$(dirname "$LIBCLANG_PATH")" |
                grep -Fx -- "$(dirname "$LIBCLANG_PATH")/$(basename "$LIBCLANG_PATH")" || true)"
            if [ -n "$found" ]; then
                printf '%s\n' "$found"
                return 0
            fi
        fi
        _libclang_search_dir "$LIBCLANG_PATH"
        return 0
    fi
    if prefix="$("${LLVM_CONFIG_PATH:-llvm-config}" --prefix 2>/dev/null)"; then
        prefix="$(printf '%s\n' "$prefix" | head -n 1)"
        for dir in "$prefix/bin" "$prefix/lib" "$prefix/lib64"; do
            _libclang_search_dir "$dir"
        done
    fi
    local IFS=:
    for dir in ${LD_LIBRARY_PATH:-} ${LIBRARY_PATH:-}; do
        [ -n "$dir" ] && _libclang_search_dir "$dir"
    done
    unset IFS
    for pattern in /usr/local/llvm*/lib* /usr/local/lib*/*/* /usr/local/lib*/* /usr/local/lib* \
        /usr/lib*/*/* /usr/lib*/* /usr/lib*; do
        for dir in $root$pattern; do
            [ -d "$dir" ] && _libclang_search_dir "$dir"
        done
    done
    return 0
}

# True when clang's builtin headers are installed next to some LLVM.
libclang_headers_present() {
    local root="${LIBCLANG_SEARCH_ROOT:-}" header
    for header in "$root"/usr/lib/llvm-*/lib/clang/*/include/stddef.h \
        "$root"/usr/lib/clang/*/include/stddef.h "$root"/usr/local/lib/clang/*/include/stddef.h \
        "$root"/usr/local/llvm*/lib/clang/*/include/stddef.h; do
        [ -f "$header" ] && return 0
    done
    # A LIBCLANG_PATH install (e.g. an LLVM release tarball) keeps them beside the library.
    if [ -n "${LIBCLANG_PATH:-}" ]; then
        local dir="$LIBCLANG_PATH"
        [ -f "$dir" ] && dir="$(dirname "$dir")"
        for header in "$dir"/clang/*/include/stddef.h; do
            [ -f "$header" ] && return 0
        done
    fi
    return 1
}

# Prints the first libclang bindgen would load and returns 0 when the build can use it;
# prints why not on stderr and returns 1 otherwise.
libclang_ready() {
    local first
    first="$(libclang_candidates | head -n 1)"
    if [ -z "$first" ]; then
        echo "no loadable libclang (libclang.so, libclang-*.so[.*], libclang.so.*; libclang-cpp does not count)${LIBCLANG_PATH:+ in LIBCLANG_PATH=$LIBCLANG_PATH}" >&2
        return 1
    fi
    if ! libclang_headers_present; then
        echo "libclang found ($first) but not clang's builtin headers (stddef.h)" >&2
        return 1
    fi
    printf '%s\n' "$first"
}
