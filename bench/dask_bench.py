"""Simulations per second of the Python driver's executors, side by side (BENCHMARKS.md,
"Dask sweeps"): this process, the local process pool, and a Dask LocalCluster of 1 and of 2
worker processes (loopback only, no dashboard).

Each batch is what the tuners hand an executor: full 80 s circle runs, one per gain vector
(the paper's gains scaled by distinct factors, so no two runs are the same task). Rounds
alternate the executors, each for `--seconds`, so all of them see the same machine load;
the medians over rounds are reported. Before timing, every executor's results for one batch
are checked to be identical to this process's, bit for bit.

Run with the project's venv: `"$(scripts/python-env.sh)" bench/dask_bench.py`.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import time
from collections.abc import Callable

from wmr_fmu.executors import DaskTarget, Executor, InProcess, LocalPool, dask_executor
from wmr_fmu.fmu import WmrFmu, locate_fmu
from wmr_fmu.scenarios import PAPER_GAINS, SCENARIOS, gains_parameters
from wmr_fmu.tuner import scenario_parameters


def batch_of(size: int, offset: int) -> list[dict]:
    """`size` distinct parameter sets for the circle scenario."""
    base = scenario_parameters(SCENARIOS["circle"])
    return [
        {
            **base,
            **gains_parameters(tuple(g * (1.0 + 1e-3 * ((offset + i) % 997)) for g in PAPER_GAINS)),
        }
        for i in range(size)
    ]


def throughput(executor: Executor, size: int, seconds: float) -> float:
    """Simulations per second over whole batches for at least `seconds`."""
    done, batches = 0, 0
    started = time.perf_counter()
    while True:
        results = executor.run(batch_of(size, batches * size))
        done += len(results)
        batches += 1
        elapsed = time.perf_counter() - started
        if elapsed >= seconds:
            return done / elapsed


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--fmu", help="the FMU (default: $WMR_FMU or target/fmu/WmrTracking.fmu)")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--seconds", type=float, default=2.0, help="per executor per round")
    parser.add_argument(
        "--batch", default="14,128", help="batch sizes, comma-separated (default 14,128)"
    )
    parser.add_argument("--json", metavar="FILE", help="also write the figures as JSON")
    args = parser.parse_args()
    sizes = [int(s) for s in args.batch.split(",")]

    with WmrFmu(locate_fmu(args.fmu)) as fmu:
        makers: dict[str, Callable[[], Executor]] = {
            "this process": lambda: InProcess(fmu),
            "local pool, 2 processes": lambda: LocalPool(fmu, 2),
            "Dask, 1 worker": lambda: dask_executor(fmu, DaskTarget(local_workers=1)),
            "Dask, 2 workers": lambda: dask_executor(fmu, DaskTarget(local_workers=2)),
        }
        executors = {name: make() for name, make in makers.items()}
        try:
            reference = executors["this process"].run(batch_of(max(sizes), 0))
            for name, executor in executors.items():
                if executor.run(batch_of(max(sizes), 0)) != reference:
                    raise SystemExit(f"{name}: results differ from this process's")
            figures: dict[int, dict[str, list[float]]] = {
                s: {name: [] for name in executors} for s in sizes
            }
            for round_no in range(args.rounds):
                for size in sizes:
                    for name, executor in executors.items():
                        rate = throughput(executor, size, args.seconds)
                        figures[size][name].append(rate)
                        print(
                            f"round {round_no + 1} batch {size:4d} {name:<24} {rate:8.0f} sims/s",
                            file=sys.stderr,
                            flush=True,
                        )
        finally:
            for executor in executors.values():
                executor.close()

    load = os.getloadavg()
    print(
        f"\n{platform.python_implementation()} {platform.python_version()}, {os.cpu_count()} cores,"
        f" load average {load[0]:.2f} / {load[1]:.2f} / {load[2]:.2f} after the run;"
        f" {args.rounds} rounds of {args.seconds:g} s per executor and batch size\n"
    )
    names = list(makers)
    print("| batch | " + " | ".join(names) + " |")
    print("|---:|" + "---:|" * len(names))
    for size in sizes:
        medians = [statistics.median(figures[size][n]) for n in names]
        print(f"| {size} | " + " | ".join(f"{m:,.0f}" for m in medians) + " |")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({str(s): figures[s] for s in sizes}, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
