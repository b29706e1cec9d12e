#!/usr/bin/env bash
# Runs every test of the project on a fresh machine: installs what is missing (libclang for
# the fmi crate's bindgen, the Python venv with fmpy), checks formatting, lints and docs,
# packages the FMU, then runs the Rust tests (model, in-process C API, packaged FMU through
# the fmi crate, tuner and study end to end) and the Python interoperability suite (fmpy).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

step() { printf '\n==> %s\n' "$*"; }

scripts/install-system-deps.sh

step "format, lints, docs"
cargo fmt --all -- --check
cargo clippy --workspace --all-targets --locked -- -D warnings
RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps --locked --quiet

step "package the FMU"
cargo xtask bundle

step "Rust tests"
cargo build --release --locked -p wmr-tuner
cargo test --workspace --locked

step "Python interoperability tests (fmpy)"
python="$(scripts/python-env.sh)"
"$python" -m ruff format --check python
"$python" -m ruff check python
"$python" -m pytest python/tests -q

step "reliability: fuzzing, valgrind, memory"
scripts/reliability.sh
