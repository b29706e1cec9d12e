# shellcheck shell=bash
# Runs scripts/cross-test.sh in the background at the lowest priority (nice 19), so that it
# uses only the CPU the foreground steps leave idle; its output goes to a log, printed when
# waited for.
#   cross_test_start OUT_DIR    # once the host FMU is packaged (the xtask is built)
#   cross_test_wait             # prints the log; fails if the cross-test failed

cross_test_start() {
    _cross_test_log="target/cross-test.log"
    mkdir -p target
    # Its own process group (setsid does not fork here: a background job of a script is no
    # group leader), so that the trap below stops cargo and rustc with it.
    # The new session is also a new autogroup where the kernel has them (Linux's default),
    # and CPU is shared between autogroups by the group's nice, not the processes': the job
    # lowers its own group's from inside, once setsid has made it.
    # shellcheck disable=SC2016 # $1 is the inner shell's
    # The xtask the foreground just built, copied: `cargo xtask` here would rebuild the release
    # wmr-tracking library (its rlib has no hash in its name) while the foreground's tests,
    # built with another profile, link against it.
    mkdir -p target/cross
    cp target/release/xtask target/cross/xtask
    nice -n 19 setsid bash -c 'echo 19 >/proc/self/autogroup 2>/dev/null || true
        WMR_XTASK=target/cross/xtask exec scripts/cross-test.sh --out "$1"' cross-test "$1" \
        >"$_cross_test_log" 2>&1 &
    _cross_test_pid=$!
    # A failing foreground step must not leave the cross builds running behind it.
    _cross_test_trap="$(trap -p EXIT | sed -E "s/^trap -- '(.*)' EXIT$/\\1/")"
    # shellcheck disable=SC2064 # the pid and the earlier trap are expanded now, on purpose
    trap "kill -- -$_cross_test_pid 2>/dev/null || true; ${_cross_test_trap:-true}" EXIT
}

cross_test_wait() {
    local status=0
    wait "$_cross_test_pid" || status=$?
    cat "$_cross_test_log"
    if [ $status -ne 0 ]; then
        echo "cross-test: failed ($status); log in $_cross_test_log" >&2
        return 1
    fi
}
