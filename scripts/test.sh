#!/usr/bin/env bash
# Runs every test of the project on a fresh machine: installs what is missing (libclang for
# the fmi crate's bindgen, the Python venv with fmpy), checks formatting, lints and docs,
# packages the FMU, then runs the Rust tests (model, in-process C API, packaged FMU through
# the fmi crate, tuner and study end to end), the Python interoperability suite (fmpy), the
# reliability suite (valgrind, fuzzing) and the all-platform FMUs (scripts/cross-test.sh:
# Windows under wine, Linux ARM under qemu, bit for bit against linux64; macOS checked). Each
# step prints how long it took.
#
# The all-platform work (the cross toolchain, four std builds, the wine and qemu runs) starts
# in the background once the FMU is packaged, at the lowest priority: it takes the core the
# single-threaded fmpy, valgrind and fuzzing steps leave idle, in its own target directory and
# output folder (target/cross, target/fmu/all-platforms), and the last step waits for it.
#
# The Rust tests build with `--release --config .cargo/tests-in-release.toml`: the release
# build's dependencies (compiled once, shared with the packaged FMU and the tuner), and debug
# assertions and overflow checks for the project's own crates.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
# shellcheck source=lib/steps.sh
source scripts/lib/steps.sh
# shellcheck source=lib/python-env-background.sh
source scripts/lib/python-env-background.sh
# shellcheck source=lib/cross-test-background.sh
source scripts/lib/cross-test-background.sh

step "system dependencies, and the test of their detection"
scripts/tests/libclang-detection.sh
scripts/install-system-deps.sh
python_env_start

step "package the FMU, build the release tuner"
cargo xtask bundle
cargo build --release --locked -p wmr-tuner
cross_test_start target/fmu/all-platforms

step "format, lints, docs"
cargo fmt --all -- --check
# --release: the build scripts and proc macros are the release build's, already built above.
cargo clippy --workspace --all-targets --locked --release -- -D warnings
RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps --locked --release --quiet

step "Rust tests"
scripts/tests/test-config-covers-members.sh
cargo test --workspace --locked --release --config .cargo/tests-in-release.toml

step "Python interoperability tests (fmpy)"
python_env_wait
"$PYTHON_ENV" -m ruff format --check python
"$PYTHON_ENV" -m ruff check python
"$PYTHON_ENV" -m pytest python/tests -q

step "reliability: fuzzing, valgrind, memory"
scripts/reliability.sh

step "all platforms (scripts/cross-test.sh, in the background since the FMU was packaged)"
cross_test_wait

steps_done "all tests passed"
