#!/usr/bin/env bash
# The reliability suite (docs/GUARANTEES.md): the reliability tests (parallel instances, also
# through the packaged FMU; saved states; flat memory; logging; lifecycle; the same for the
# controller and plant FMUs), the lifecycle and split-FMU tests under valgrind memcheck, and
# a bounded libFuzzer run of the FMI 2.0 and FMI 3.0 C APIs (all three FMUs) with AddressSanitizer. Installs valgrind and cargo-fuzz only when missing; safe to rerun.
#
#   FUZZ_SECONDS=600 scripts/reliability.sh   # a longer fuzzing run (default 60 s)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

FUZZ_SECONDS="${FUZZ_SECONDS:-60}"
TARGET=fmi_calls
LOGS=target/reliability
mkdir -p "$LOGS" "fuzz/corpus/$TARGET"

# shellcheck source=lib/steps.sh
source scripts/lib/steps.sh

step "reliability: tools (installed only when missing)"
if ! command -v valgrind >/dev/null 2>&1; then
    flock /var/lock/wmr-apt.lock apt-get update -qq
    DEBIAN_FRONTEND=noninteractive flock /var/lock/wmr-apt.lock apt-get install -y -qq valgrind
fi
if ! cargo fuzz --version >/dev/null 2>&1; then
    cargo install cargo-fuzz --locked
fi
valgrind --version
cargo fuzz --version

step "reliability: reliability tests (the packaged-library test needs a current bundle: cheap when it is)"
cargo xtask bundle
tests=(reliability_concurrency reliability_states reliability_memory reliability_logging reliability_lifecycle reliability_address_space reliability_split)
# --workspace (with --test) resolves the features as scripts/test.sh did: nothing rebuilds.
WMR_REQUIRE_FMU=1 cargo test --workspace --locked --release --config .cargo/tests-in-release.toml "${tests[@]/#/--test=}"

# memcheck TEST [TEST ARGS...]: one test binary of the workspace under valgrind memcheck; any
# error or definite/indirect leak fails the run, and the log is kept in $LOGS.
memcheck() {
    local test="$1" binary
    shift
    binary="$(cargo test --workspace --locked --release --config .cargo/tests-in-release.toml \
        --test "$test" --no-run --message-format=json 2>/dev/null |
        grep -o "\"executable\":\"[^\"]*$test-[^\"]*\"" | cut -d'"' -f4 | tail -n 1)"
    test -x "$binary"
    valgrind --leak-check=full --errors-for-leak-kinds=definite,indirect --error-exitcode=1 \
        "$binary" --test-threads=1 "$@" >"$LOGS/valgrind-$test.log" 2>&1 || {
        cat "$LOGS/valgrind-$test.log"
        exit 1
    }
    grep -E 'test result|definitely lost|indirectly lost|ERROR SUMMARY' "$LOGS/valgrind-$test.log"
}

step "reliability: valgrind memcheck: the lifecycle tests (FMI 2.0 and FMI 3.0)"
memcheck reliability_lifecycle

step "reliability: valgrind memcheck: a logger calling back into its instance, NULL state frees (c_api)"
memcheck c_api --exact a_logger_calling_back_into_its_instance_is_refused_without_aliasing \
    freeing_a_null_state_pointer_or_a_null_state_is_ignored

step "reliability: valgrind memcheck: the controller and plant FMUs (c_api_split)"
memcheck c_api_split

step "reliability: valgrind memcheck: the FMI 3.0 C API (c_api3, but the two 9-run comparisons)"
memcheck c_api3 --exact call_sequence_matrix_of_fmi3 \
    bad_input_is_an_error_naming_the_value_and_the_rule \
    instantiation_refuses_what_the_fmu_does_not_support \
    a_diverging_run_says_so_through_do_step_and_must_terminate \
    a_state_saved_in_fmi3_restores_bit_for_bit_also_serialised_into_another_instance \
    enumerations_and_booleans_read_back_through_int64_and_boolean

step "reliability: valgrind memcheck: the controller and plant FMUs' states and threads (reliability_split)"
memcheck reliability_split

step "reliability: fuzz crate: format and lints"
cargo fmt --manifest-path fuzz/Cargo.toml -- --check
cargo clippy --manifest-path fuzz/Cargo.toml --locked --quiet -- -D warnings

# cargo-fuzz passes -Zsanitizer and other nightly flags; RUSTC_BOOTSTRAP lets the stable
# toolchain accept them (the only toolchain there is).
export RUSTC_BOOTSTRAP=1
step "reliability: fuzz build with AddressSanitizer"
sanitizer=address
if ! (cd fuzz && cargo fuzz build "$TARGET" >"../$LOGS/fuzz-build.log" 2>&1); then
    tail -n 30 "$LOGS/fuzz-build.log"
    echo "WARNING: the AddressSanitizer build failed on this toolchain; fuzzing without a"
    echo "sanitizer (panics, hangs and the oracles still count; valgrind covered memory above)"
    sanitizer=none
    (cd fuzz && cargo fuzz build --sanitizer none "$TARGET")
fi

step "reliability: fuzz $TARGET for ${FUZZ_SECONDS}s (sanitizer: $sanitizer; seeds in fuzz/seeds/$TARGET)"
# libFuzzer's progress goes to a log; a crash, leak or hang (-timeout) fails the run.
if ! (cd fuzz && cargo fuzz run --sanitizer "$sanitizer" "$TARGET" \
    "corpus/$TARGET" "seeds/$TARGET" -- \
    -max_total_time="$FUZZ_SECONDS" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    >"../$LOGS/fuzz.log" 2>&1); then
    tail -n 80 "$LOGS/fuzz.log"
    echo "FUZZING FAILED: reproducer in fuzz/artifacts/$TARGET/ (full log $LOGS/fuzz.log);"
    echo "replay with: (cd fuzz && FMI_FUZZ_TRACE=1 RUSTC_BOOTSTRAP=1 cargo fuzz run $TARGET <file>)"
    exit 1
fi
grep -E '^(Done|stat::(number_of_executed_units|average_exec_per_sec|new_units_added|peak_rss_mb))' \
    "$LOGS/fuzz.log"
echo "corpus: $(find "fuzz/corpus/$TARGET" -type f | wc -l) inputs"

steps_done "reliability: all passed"
