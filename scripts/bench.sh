#!/usr/bin/env bash
# The benchmark command of BENCHMARKS.md (issues 5 and 14). Not part of scripts/test.sh:
# timings are not tests. In one run, on this machine, it measures one 80 s circle simulation
#   as the floor (the same arithmetic, one hand-inlined loop), (a) through the model loop, (b) the in-process C API, (c) the packaged FMU via the
#   tuner's own runner (the `fmi` crate), (d) fmpy as the Python driver calls it,
# and (e) a whole scheme-1 tuning of the circle scenario on one thread and on every core;
# then prints the summary table with the ratios and verdicts and writes it to
# target/bench/summary.md (and summary.json).
#
# Timings on a shared 2-core machine are noisy, so every ratio is also measured side by side:
# the floor and (a)/(b)/(c) interleaved evaluation by evaluation, in rounds alternating with fmpy rounds
# of (d), and tunings alternating 1 thread / all cores with plain model runs that show how
# many cores the machine actually delivered. Callgrind instruction counts (repeatable) back
# the ratios of (a)/(b)/(c) to each other and to the floor when valgrind is installed.
#
# Usage: scripts/bench.sh [--quick]   (--quick: shorter measurements, for trying it out)
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

quick=false
for arg in "$@"; do
    case "$arg" in
    --quick) quick=true ;;
    *)
        echo "usage: scripts/bench.sh [--quick]" >&2
        exit 2
        ;;
    esac
done
if $quick; then
    rounds=1 round_seconds=1 scaling_seconds=3 criterion_args=(--warm-up-time 1 --measurement-time 2)
else
    rounds=3 round_seconds=2 scaling_seconds=20 criterion_args=()
fi

step() { printf '\n==> %s\n' "$*" >&2; }

out=target/bench
run=target/release/wmr-bench-run

step "build: the FMU, the tuner, the bench drivers, the Python env"
scripts/install-system-deps.sh
cargo xtask bundle
cargo build --release --locked -p wmr-tuner -p wmr-bench --bins
python="$(scripts/python-env.sh)"
mkdir -p "$out"
rm -f "$out"/interleaved.jsonl "$out"/fmpy.jsonl "$out"/scaling.jsonl "$out"/callgrind.*.out

step "the floor, (a) (b) (c) with criterion"
cargo bench --locked -p wmr-bench --bench evaluation -- "${criterion_args[@]}"

step "the floor, (a) (b) (c) interleaved, alternating with (d) fmpy, $rounds rounds"
for _ in $(seq "$rounds"); do
    "$run" interleave "$round_seconds" "$out/interleaved.jsonl"
    "$python" bench/fmpy_bench.py --seconds "$round_seconds" --append "$out/fmpy.jsonl"
done

if command -v valgrind >/dev/null; then
    step "the floor, (a) (b) (c) instruction counts (callgrind)"
    # The exact name: a wildcard would also toggle on the model's own Sample::measured*.
    for path in floor a b c; do
        valgrind --tool=callgrind --toggle-collect=wmr_bench_run::measured \
            --callgrind-out-file="$out/callgrind.$path.out" \
            "$run" profile "$path" 3 2>&1 | grep -E '^(floor|a|b|c):|Collected' >&2
    done
else
    step "no valgrind: skipping instruction counts"
fi

step "(e) whole tuning, 1 thread and all cores, with criterion"
cargo bench --locked -p wmr-bench --bench tuning

step "(e) whole tuning, 1 thread and all cores, side by side"
"$run" scaling "$scaling_seconds" "$out/scaling.jsonl"

step "summary"
target/release/wmr-bench-summary
