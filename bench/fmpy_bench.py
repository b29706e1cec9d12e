"""Times path (d) of BENCHMARKS.md: one 80 s circle simulation through fmpy, per evaluation.

(d)  as the Python driver makes it: `FmuEvaluator([gains])` with the circle scenario's
     parameters, i.e. `Runner.run` (instantiate, setup, set 12 values, initialise, one
     doStep(0, 80), read the metrics, terminate, free) plus building its outcome;
(d0) the bare call sequence of the Rust path (c) on an `FMU2Slave` (no parameters set), so
     (d0)/(c) isolates what fmpy's ctypes calls cost and (d)/(d0) what the driver adds.

The FMU is extracted and its library loaded once, outside the timing, as in the Rust paths.
Evaluations of (d) and (d0) alternate, so both see the same machine load; scripts/bench.sh
alternates whole rounds of this script with rounds of the Rust paths (`wmr-bench-run
interleave`) for the same reason. Each round appends one JSON line of raw per-evaluation
times to target/bench/fmpy.jsonl (read by `wmr-bench-summary`); `--profile` instead prints
cProfile's view of (d).

Run with the project's venv: `"$(scripts/python-env.sh)" bench/fmpy_bench.py`.
"""

from __future__ import annotations

import argparse
import cProfile
import json
import platform
import pstats
import statistics
import struct
import sys
import time
from pathlib import Path

import fmpy
from wmr_fmu.fmu import (
    BOOLEAN_METRICS,
    INTEGER_METRICS,
    REAL_METRICS,
    WmrFmu,
    locate_fmu,
)
from wmr_fmu.scenarios import PAPER_GAINS, SCENARIOS
from wmr_fmu.tuner import FmuEvaluator, scenario_parameters

ROOT = Path(__file__).resolve().parents[1]
STOP_TIME = 80.0


def bare_evaluation(fmu: WmrFmu):
    """A function running (d0) once on one loaded library; returns the settling time."""
    slave = fmu.new_slave("wmr-bench")
    reals = [fmu.vr(n) for n in REAL_METRICS]
    booleans = [fmu.vr(n) for n in BOOLEAN_METRICS]
    integers = [fmu.vr(n) for n in INTEGER_METRICS]
    settling = REAL_METRICS.index("metrics.settling_time")

    def run() -> float:
        slave.instantiate()
        slave.setupExperiment(startTime=0.0, stopTime=STOP_TIME)
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        slave.doStep(currentCommunicationPoint=0.0, communicationStepSize=STOP_TIME)
        values = slave.getReal(reals)
        slave.getBoolean(booleans)
        slave.getInteger(integers)
        slave.terminate()
        # fmi2FreeInstance only: FMU2Slave.freeInstance would also unload the library.
        slave.fmi2FreeInstance(slave.component)
        slave.component = None
        return values[settling]

    return run


def driver_evaluation(evaluator: FmuEvaluator):
    """A function running (d) once; returns the settling time."""

    def run() -> float:
        (outcome,) = evaluator([PAPER_GAINS])
        assert not outcome.failed, "the circle run with the paper's gains does not fail"
        return outcome.settling_time

    return run


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fmu", help="the FMU (default: $WMR_FMU or target/fmu/WmrTracking.fmu)")
    parser.add_argument("--seconds", type=float, default=2.0, help="measuring time budget")
    parser.add_argument("--warm-up", type=int, default=20, help="untimed runs of each path")
    parser.add_argument(
        "--append",
        default=str(ROOT / "target" / "bench" / "fmpy.jsonl"),
        help="the JSON-lines file this round is appended to",
    )
    parser.add_argument("--profile", action="store_true", help="cProfile (d) instead")
    args = parser.parse_args()

    with WmrFmu(locate_fmu(args.fmu)) as fmu:
        circle = scenario_parameters(SCENARIOS["circle"])
        with FmuEvaluator(fmu, circle, workers=1) as evaluator:
            driver = driver_evaluation(evaluator)
            bare = bare_evaluation(fmu)
            if args.profile:
                profile = cProfile.Profile()
                profile.runcall(lambda: [driver() for _ in range(300)])
                pstats.Stats(profile).sort_stats("tottime").print_stats(20)
                return 0
            settling = {driver(), bare()}
            assert len(settling) == 1, f"(d) and (d0) disagree: {settling}"
            for _ in range(args.warm_up):
                driver()
                bare()
            samples: dict[str, list[int]] = {"driver": [], "bare": []}
            deadline = time.perf_counter() + args.seconds
            while time.perf_counter() < deadline or len(samples["driver"]) < 30:
                for name, run in (("driver", driver), ("bare", bare)):
                    started = time.perf_counter_ns()
                    run()
                    samples[name].append(time.perf_counter_ns() - started)

    report = {
        "fmpy": fmpy.__version__,
        "python": platform.python_version(),
        # As IEEE bits, an integer JSON parses exactly, so the summary can compare it with
        # the Rust paths' settling time bit for bit.
        "settling_time_bits": struct.unpack("<Q", struct.pack("<d", settling.pop()))[0],
        "driver_ns": samples["driver"],
        "bare_ns": samples["bare"],
    }
    out = Path(args.append)
    out.parent.mkdir(parents=True, exist_ok=True)
    with out.open("a") as f:
        f.write(json.dumps(report) + "\n")
    medians = {name: statistics.median(samples[name]) / 1e3 for name in samples}
    print(
        f"fmpy, {len(samples['driver'])} rounds: median (d) {medians['driver']:.1f} µs, "
        f"(d0) {medians['bare']:.1f} µs"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
