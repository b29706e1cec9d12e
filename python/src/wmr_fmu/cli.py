"""`python -m wmr_fmu {simulate,optimize,reference}`: the FMU driven from the command line.

`simulate` and `optimize` go through fmpy; `reference` lays a reference table through waypoints
(docs/PATHS.md). Progress goes to stderr and results to stdout (`--json` makes stdout one JSON
document), so the output can be piped while a long tuning run still shows where it is.
`optimize --method multistart|cmaes` runs a global method on top of the gradient method
(docs/OPTIMIZER.md).
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import json
import math
import sys
from collections.abc import Callable, Iterable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import fmpy.util
import numpy as np
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from fmpy.simulation import Recorder

from . import paths
from .config import ConfigError, load_config, with_reference
from .cosim import (
    CoSimExecutor,
    CoSimRunner,
    Plant,
    PlantError,
    check,
    controller_next_to,
    load_plant_map,
)
from .executors import (
    DASK_FORMS,
    DEFAULT_DASK_TIMEOUT,
    DaskTarget,
    Executor,
    dask_executor,
    local_executor,
    parse_dask_target,
)
from .fmu import (
    BOOLEAN_METRICS,
    INTEGER_METRICS,
    REAL_METRICS,
    SIGNALS,
    LogMessage,
    RunResult,
    WmrFmu,
    final_metrics,
    locate_fmu,
)
from .global_search import GlobalSettings, Progress
from .optimizer import IterationRecord, Settings
from .paths import PathError
from .plotting import plot_runs, plot_tuning
from .reference import TABLE_VARIABLE, rejection, stop_time_of
from .scenarios import CONTROLLERS, GAIN_NAMES, SCENARIOS, gains_parameters
from .tuner import (
    GlobalReport,
    Scheme,
    TuningReport,
    global_report_json,
    progress_json,
    record_json,
    reference_progress,
    report_json,
    scenario_parameters,
    tune,
    tune_global,
)
from .uncertainty import DEFAULT_UNCERTAINTY, Uncertainty, UncertaintyError

#: `--method` spellings, the Rust tuner's aliases included.
_METHODS = {
    "gradient": "gradient",
    "multistart": "multistart",
    "multi-start": "multistart",
    "cmaes": "cmaes",
    "cma-es": "cmaes",
}


def _finite_or_none(value: Any) -> Any:
    """JSON has no infinity: a failed evaluation's +∞ becomes null."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _finite_or_none(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_finite_or_none(v) for v in value]
    return value


def _print_json(data: Any) -> None:
    json.dump(_finite_or_none(data), sys.stdout, indent=2, allow_nan=False)
    sys.stdout.write("\n")


def _parse_assignment(text: str) -> tuple[str, float]:
    name, sep, value = text.partition("=")
    if not sep:
        raise argparse.ArgumentTypeError(f"expected NAME=VALUE, got {text!r}")
    return name.strip(), float(value)


def _parse_gains(text: str) -> tuple[float, ...]:
    """`k1,k2,k3,rho1,rho2`, as the Rust tuner takes them."""
    try:
        values = tuple(float(part) for part in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: the gains must be numbers") from None
    if len(values) != len(GAIN_NAMES):
        raise argparse.ArgumentTypeError(
            f"expected 5 comma-separated gains k1,k2,k3,rho1,rho2, got {len(values)}"
        )
    return values


def _parse_budget(text: str) -> int:
    """`--budget`: a whole number of simulations, at least 1 (the Rust tuner's rule)."""
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"`{text}` is not a whole number of simulations") from None
    if n < 1:
        raise argparse.ArgumentTypeError("the budget must be at least 1 simulation")
    return n


def _parse_seed(text: str) -> int:
    """`--seed`: an unsigned 64-bit integer, as the Rust tuner takes it."""
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"`{text}` is not a whole number") from None
    if not 0 <= n < 2**64:
        raise argparse.ArgumentTypeError("the seed must be in 0..2^64")
    return n


def _parse_workers(text: str) -> int:
    """`--workers`: a whole number of local processes, at least 1."""
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"`{text}` is not a whole number of processes") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"--workers {n}: at least 1 process is needed")
    return n


def _parse_dask(text: str) -> DaskTarget:
    try:
        return parse_dask_target(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _parse_timeout(text: str) -> float:
    """`--dask-timeout`: positive, finite seconds."""
    try:
        t = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"`{text}` is not a number of seconds") from None
    if not (t > 0.0 and math.isfinite(t)):
        raise argparse.ArgumentTypeError(f"--dask-timeout {text}: must be positive and finite")
    return t


#: What `simulate --require` can check.
REQUIREMENTS = ("limits", "settled")


def _parse_requirements(text: str) -> tuple[str, ...]:
    """`--require limits,settled`: a comma-separated list, as the Rust tuner takes it."""
    names = tuple(part.strip() for part in text.split(","))
    for name in names:
        if name not in REQUIREMENTS:
            raise argparse.ArgumentTypeError(
                f"invalid requirement {name!r} (choose from {', '.join(REQUIREMENTS)})"
            )
    return names


def _parse_seconds(text: str) -> float:
    """`--max-settling-time`: positive, finite seconds."""
    try:
        t = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"`{text}` is not a number of seconds") from None
    if not (t > 0.0 and math.isfinite(t)):
        raise argparse.ArgumentTypeError(f"{text} s: must be positive and finite")
    return t


def _parse_method(text: str) -> str:
    try:
        return _METHODS[text]
    except KeyError:
        raise argparse.ArgumentTypeError(
            f"invalid method {text!r} (choose from gradient, multistart, cmaes)"
        ) from None


def _add_common(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--scenario", choices=sorted(SCENARIOS), help="a scenario of the paper (default circle)"
    )
    parser.add_argument("--fmu", help="the FMU (default: $WMR_FMU or target/fmu/WmrTracking.fmu)")
    parser.add_argument(
        "--reference",
        metavar="PATH",
        help="follow this tabulated reference instead of the study's: a table (rows t vd wd"
        " [vd_dot wd_dot]; the start pose stays the study's) or a .toml snippet naming one and"
        " the start pose ([reference] table = FILE, xd0, yd0, thetad0); the runs end at the"
        " table's last sample",
    )
    parser.add_argument("--json", action="store_true", help="print the result as JSON on stdout")
    parser.add_argument("--plot", metavar="PNG", help="write a figure to this file")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser (exposed for tests and --help)."""
    parser = argparse.ArgumentParser(prog="python -m wmr_fmu", description=__doc__)
    commands = parser.add_subparsers(dest="command", required=True)

    sim = commands.add_parser("simulate", help="run one scenario with fmpy.simulate_fmu")
    _add_common(sim)
    sim.add_argument(
        "--controller",
        # Also the Rust tuner's spelling (model-based).
        type=lambda name: name.replace("-", "_"),
        choices=sorted(CONTROLLERS),
        default="model_based",
    )
    sim.add_argument(
        "--gains",
        type=_parse_gains,
        metavar="K1,K2,K3,RHO1,RHO2",
        help="model-based gains (default: the FMU's start values, the paper's)",
    )
    sim.add_argument(
        "--set",
        type=_parse_assignment,
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="any other real parameter, e.g. limits.v_cm1=1.2",
    )
    sim.add_argument(
        "--output-interval", type=float, help="recording interval (default: the FMU step, 0.01 s)"
    )
    sim.add_argument("--out", metavar="CSV", help="write the recorded signals to this file")
    sim.add_argument(
        "--config",
        metavar="TOML",
        help="a study config in the Rust tuner's format (tuner/configs/) instead of --scenario",
    )
    sim.add_argument(
        "--require",
        type=_parse_requirements,
        default=(),
        metavar="limits,settled",
        help="exit 1 with a one-line reason when the run breaks one: limits (the torque limits"
        " and the velocity limits v_cm1, w_cm1), settled (settles within the run); for CI jobs",
    )
    sim.add_argument(
        "--max-settling-time",
        type=_parse_seconds,
        metavar="S",
        help="exit 1 when the run settles later than S seconds (implies --require settled)",
    )
    sim.add_argument(
        "--interface",
        choices=("co-simulation", "model-exchange"),
        default="co-simulation",
        help="co-simulation (the FMU's fixed Euler step, the paper's numbers) or"
        " model-exchange (fmpy integrates the robot, the controller sampled at step_size;"
        " docs/MODEL_EXCHANGE.md)",
    )
    sim.add_argument(
        "--solver",
        choices=("cvode", "euler"),
        help="with --interface model-exchange: fmpy's CVODE (relative tolerance 1e-8, the"
        " default) or its explicit Euler at step_size",
    )
    sim.add_argument(
        "--plant",
        metavar="FMU",
        help="simulate against this FMI 2.0 or 3.0 Co-Simulation plant (inputs tau1, tau2,"
        " outputs x, y, theta, v, w, or the names --plant-map maps), co-simulated with the"
        " controller FMU",
    )
    sim.add_argument(
        "--plant-map",
        metavar="TOML",
        help="a TOML file whose [plant_fmu] table maps our names to the plant's (default: the"
        " --config file's)",
    )
    sim.add_argument(
        "--controller-fmu",
        metavar="FMU",
        help="the controller FMU for --plant (default: WmrController.fmu next to the FMU)",
    )

    opt = commands.add_parser("optimize", help="tune the model-based gains (Algorithm 1)")
    _add_common(opt)
    opt.add_argument(
        "--gains",
        type=_parse_gains,
        metavar="K1,K2,K3,RHO1,RHO2",
        help="start gains (default: the FMU's start values, the paper's)",
    )
    opt.add_argument(
        "--max-iterations",
        type=int,
        help=f"iteration budget (default: the config's, else {Settings.max_iterations})",
    )
    opt.add_argument(
        "--method",
        type=_parse_method,
        default="gradient",
        metavar="{gradient,multistart,cmaes}",
        help="the paper's gradient descent (default), or a global method on top of it",
    )
    opt.add_argument(
        "--budget",
        type=_parse_budget,
        metavar="N",
        help=f"simulations a global method may run beyond the gradient run "
        f"(default {GlobalSettings.budget})",
    )
    opt.add_argument(
        "--seed",
        type=_parse_seed,
        metavar="S",
        help=f"seed of a global method's random choices (default {GlobalSettings.seed})",
    )
    opt.add_argument(
        "--workers",
        type=_parse_workers,
        metavar="N",
        help="local processes for the batch evaluations (default 1; results do not depend on it)",
    )
    opt.add_argument(
        "--dask",
        type=_parse_dask,
        metavar="ADDRESS|local[:N]",
        help=f"run the batch evaluations on a Dask cluster: {DASK_FORMS}; the FMU is sent to"
        " the workers, results do not depend on it",
    )
    opt.add_argument(
        "--dask-timeout",
        type=_parse_timeout,
        metavar="SECONDS",
        help="with --dask, fail when the cluster has had no worker for this long"
        f" (default {DEFAULT_DASK_TIMEOUT:g})",
    )
    opt.add_argument(
        "--robust",
        action="store_true",
        help="minimise the worst case over an uncertainty set of plants (docs/OPTIMIZER.md):"
        " the config's [uncertainty] table, else plant.m and plant.J +-10 %%",
    )
    opt.add_argument(
        "--config",
        metavar="TOML",
        help="a study config in the Rust tuner's format (tuner/configs/) instead of --scenario",
    )
    opt.add_argument(
        "--plant",
        metavar="FMU",
        help="tune against this FMI 2.0 or 3.0 Co-Simulation plant (inputs tau1, tau2, outputs"
        " x, y, theta, v, w, or the names --plant-map maps), co-simulated with the controller"
        " FMU",
    )
    opt.add_argument(
        "--plant-map",
        metavar="TOML",
        help="a TOML file whose [plant_fmu] table maps our names to the plant's (as the Rust"
        " tuner's config)",
    )
    opt.add_argument(
        "--controller-fmu",
        metavar="FMU",
        help="the controller FMU for --plant (default: WmrController.fmu next to the FMU)",
    )
    opt.add_argument("--quiet", action="store_true", help="no progress output")
    opt.add_argument(
        "--log",
        metavar="FILE",
        help="write the iteration log (a global method: its search log): CSV, or JSON Lines "
        "if FILE ends in .jsonl",
    )
    _add_reference(commands)
    return parser


def _add_reference(commands: Any) -> None:
    """`reference`: the twin of `wmr-tuner reference` (docs/PATHS.md), same flags."""
    ref = commands.add_parser(
        "reference",
        help="lay a reference table and its start-pose snippet through waypoints",
        description="Write TABLE.csv and TABLE.toml (for [reference] table) from a waypoint"
        " file and print how far the reference pose, as the FMU integrates it, passes from each"
        " waypoint (docs/PATHS.md).",
    )
    ref.add_argument("--waypoints", required=True, metavar="FILE", help="x y rows (m), # comments")
    ref.add_argument("--speed", required=True, type=float, metavar="V", help="cruising speed (m/s)")
    ref.add_argument(
        "--accel",
        type=float,
        default=paths.DEFAULT_ACCEL,
        metavar="A",
        help=f"largest acceleration and deceleration (m/s², default {paths.DEFAULT_ACCEL})",
    )
    ref.add_argument(
        "--turn-rate",
        type=float,
        default=paths.DEFAULT_TURN_RATE,
        metavar="W",
        help=f"largest turn rate (rad/s, default {paths.DEFAULT_TURN_RATE})",
    )
    ref.add_argument(
        "--step-size",
        type=float,
        default=paths.DEFAULT_STEP_SIZE,
        metavar="S",
        help=f"the FMU step the table is laid out for (s, default {paths.DEFAULT_STEP_SIZE})",
    )
    ref.add_argument(
        "--out", required=True, metavar="TABLE.csv", help="the table; the snippet goes beside it"
    )


def _reference(args: argparse.Namespace) -> int:
    lines = paths.run(
        Path(args.waypoints),
        Path(args.out),
        speed=args.speed,
        accel=args.accel,
        turn_rate=args.turn_rate,
        step_size=args.step_size,
    )
    print("\n".join(lines))
    return 0


def _simulation_study(
    fmu: WmrFmu, args: argparse.Namespace, plant: Plant | None
) -> tuple[Any, tuple[float, ...]]:
    """The scenario (or config) to simulate and its gains: --gains, else the config's, else
    the FMU's start values. With a plant, the config's parameters of the plant go to it."""
    if args.config is None:
        scenario = _referenced(fmu, args, SCENARIOS[args.scenario or "circle"])
        return scenario, args.gains or fmu.start_gains()
    takes = (lambda n: n in plant.mapping or plant.has_parameter(n)) if plant else (lambda _: False)
    config = load_config(args.config, fmu, elsewhere=takes)
    return _referenced(fmu, args, config.scenario), args.gains or config.start


def _referenced(fmu: WmrFmu, args: argparse.Namespace, scenario: Any) -> Any:
    """The scenario with `--reference` applied; a table the FMU refuses is one line naming
    the file (the FMU names the line and the rule), before any run."""
    if args.reference is not None:
        scenario = with_reference(scenario, args.reference)
    table = getattr(scenario, "table", None)
    if table is not None:
        if TABLE_VARIABLE not in fmu.variables:
            # An FMU from before tabulated references; the Rust tuner's words.
            raise ConfigError(f"FMU {fmu.path} has no variable `{TABLE_VARIABLE}`")
        rule = rejection(fmu, scenario_parameters(scenario))
        if rule is not None and rule.startswith(TABLE_VARIABLE):
            raise ConfigError(f"table {table.path}: {rule}")
    return scenario


def _open_plant(args: argparse.Namespace) -> Plant:
    """`--plant`, checked against --plant-map's mapping, else the --config file's."""
    map_file = args.plant_map or args.config
    mapping = load_plant_map(map_file) if map_file else {}
    if not Path(args.plant).is_file():
        raise FileNotFoundError(f"plant FMU not found at {args.plant}")
    return Plant(args.plant, mapping)


def _record_plant_run(
    fmu: WmrFmu, plant: Plant, parameters: dict[str, Any]
) -> tuple[np.ndarray, RunResult]:
    """The controller FMU against the plant, recorded at every communication point: the same
    columns as `WmrFmu.simulate`'s (the signals, then the metrics)."""
    check(fmu, plant, parameters)
    runner = CoSimRunner(fmu, plant)
    names = list(SIGNALS + REAL_METRICS + BOOLEAN_METRICS + INTEGER_METRICS)
    recorders: list[Recorder] = []

    def observe(slave: FMU2Slave, t: float) -> None:
        # fmpy's own recorder, so the columns and types are simulate_fmu's.
        if not recorders:
            recorders.append(Recorder(slave, fmu.model_description, names, interval=0.0))
        recorders[0].sample(t, force=True)

    try:
        run = runner.run(parameters, observe=observe)
    finally:
        runner.close()
    if not recorders:
        return np.array([], dtype=[("time", np.float64)]), run
    return recorders[0].result(), run


def _number(value: float) -> str:
    """A float as the Rust tuner prints it: shortest round trip, no `.0` on whole numbers."""
    value = float(value)
    return str(int(value)) if value.is_integer() else repr(value)


def _violation(
    fmu: WmrFmu, args: argparse.Namespace, parameters: dict[str, Any], metrics: dict[str, Any]
) -> str | None:
    """The first requirement of --require / --max-settling-time the run breaks, as one line
    (the Rust tuner's `requirements.rs` wording); None when it meets them all."""
    required = set(args.require)
    if args.max_settling_time is not None:
        required.add("settled")

    def limit(name: str) -> float:
        return float(parameters.get(name, fmu.start_value(name)))

    if "limits" in required:
        if metrics["torque_limit_exceeded"]:
            for wheel in ("tau1", "tau2"):
                value, bound = metrics[f"{wheel}_max"], limit(f"limits.{wheel}_max")
                if value > bound:
                    return (
                        f"metrics.{wheel}_max = {_number(value)} exceeds"
                        f" limits.{wheel}_max = {_number(bound)}"
                    )
            return "metrics.torque_limit_exceeded = true (the FMU's verdict on the torque limits)"
        for figure, name in (("v_max", "limits.v_cm1"), ("w_max", "limits.w_cm1")):
            if metrics[figure] >= limit(name):
                value, bound = _number(metrics[figure]), _number(limit(name))
                return f"metrics.{figure} = {value} reaches {name} = {bound}"
    if "settled" in required:
        if not metrics["settled"]:
            return (
                "the run does not settle: metrics.settled = false (metrics.band_ratio ="
                f" {_number(metrics['band_ratio'])} at the end, must be <= 1)"
            )
        bound = args.max_settling_time
        if bound is not None and metrics["settling_time"] > bound:
            return (
                "the run settles too late: metrics.settling_time ="
                f" {_number(metrics['settling_time'])} s exceeds --max-settling-time"
                f" {_number(bound)} s"
            )
    return None


def _simulate(args: argparse.Namespace) -> int:
    with _tuned_fmu(args) as fmu, contextlib.ExitStack() as cleanup:
        plant = None if args.plant is None else _open_plant(args)
        if plant is not None:
            cleanup.callback(plant.close)
        scenario, gains = _simulation_study(fmu, args, plant)
        parameters = {
            **scenario_parameters(scenario, args.controller),
            **gains_parameters(gains),
            **dict(args.set),
        }
        messages: list[LogMessage] = []
        if plant is not None:
            result, run = _record_plant_run(fmu, plant, parameters)
            messages.extend(run.log)
            if run.failed and len(result) == 0:
                print(f"simulation failed: {run.error}", file=sys.stderr)
                for m in messages:
                    print(f"  {m}", file=sys.stderr)
                return 1
        else:
            try:
                if args.interface == "model-exchange":
                    result = fmu.simulate_model_exchange(
                        parameters, args.solver or "cvode", args.output_interval
                    )
                else:
                    result = fmu.simulate(
                        parameters, args.output_interval or fmu.step_size, messages=messages
                    )
            except FMICallException as exc:
                print(f"simulation failed: {exc}", file=sys.stderr)
                for m in messages:
                    print(f"  {m}", file=sys.stderr)
                return 1
        stop_time = stop_time_of(parameters, fmu.stop_time)
        if args.out:
            fmpy.util.write_csv(args.out, result)
        if args.plot:
            plot_runs(
                {args.controller: result},
                args.plot,
                f"{scenario.name}, {args.controller}",
                (scenario.tau_max, scenario.tau_max),
            )
        metrics = {k.removeprefix("metrics."): v for k, v in final_metrics(result).items()}
        failure = _violation(fmu, args, parameters, metrics)
    end_time = float(result["time"][-1])
    keeps = not metrics["torque_limit_exceeded"]
    required = sorted(set(args.require) | ({"settled"} if args.max_settling_time else set()))
    if args.json:
        # The Rust tuner's `simulate --json` fields, plus where a diverged run stopped.
        report = {
            "scenario": scenario.name,
            "controller": args.controller,
            "gains": list(gains),
            "torque_limits": [scenario.tau_max, scenario.tau_max],
            "keeps_limits": keeps,
            "samples": len(result),
            "metrics": metrics,
            "end_time": end_time,
            "diverged": end_time < stop_time,
        }
        if args.plant is not None:
            report["plant"] = args.plant
        if args.interface == "model-exchange":
            report["interface"] = {"model-exchange": args.solver or "cvode"}
        if required:
            report["requirements"] = {
                "required": required,
                "max_settling_time": args.max_settling_time,
                "failure": failure,
            }
        _print_json(report)
    else:
        for name, value in metrics.items():
            print(f"{name:>22} = {value}")
        print(f"{'keeps_limits':>22} = {keeps} (limit {scenario.tau_max:g} N·m)")
        if required and failure is None:
            bound = f" (t_s <= {args.max_settling_time:g} s)" if args.max_settling_time else ""
            print(f"requirements met: {', '.join(required)}{bound}")
    if end_time < stop_time:
        # fmi2Discard: the samples end at the last successful step.
        print(f"the run diverged: the FMU stopped it at t = {end_time:g} s", file=sys.stderr)
        for m in messages:
            print(f"  {m}", file=sys.stderr)
        return 1
    if failure is not None:
        print(f"error: requirement not met: {failure}", file=sys.stderr)
        return 1
    return 0


def _progress(record: IterationRecord) -> None:
    gains = ", ".join(f"{g:.6g}" for g in record.zeta)
    print(
        f"it {record.iteration:3d} {record.event:<6} phase {record.phase}"
        f"  J = {record.objective:9.5f}  t_s = {record.settling_time:8.4f}"
        f"  r1 = {record.r1:.4f}  r2 = {record.r2:.4f}  s = {record.step:<8.3g}"
        f"  evals = {record.evaluations:4d}  zeta = [{gains}]",
        file=sys.stderr,
        flush=True,
    )


def _write_rows(
    path: str, json_rows: Iterable[dict], header: list[str], csv_rows: Iterable[list]
) -> None:
    """A log in the Rust tuner's formats: JSON Lines for `.jsonl`/`.ndjson`, else CSV."""
    with open(path, "w", newline="") as f:
        if path.endswith((".jsonl", ".ndjson")):
            for row in json_rows:
                f.write(json.dumps(_finite_or_none(row)) + "\n")
            return
        writer = csv.writer(f)
        writer.writerow(header)
        writer.writerows(csv_rows)


def _write_log(path: str, log: Sequence[IterationRecord]) -> None:
    """The iteration log, in the Rust tuner's columns."""
    header = [
        "iteration",
        "phase",
        "event",
        "k1",
        "k2",
        "k3",
        "rho1",
        "rho2",
        "objective",
        "settling_time",
        "r1",
        "r2",
        "step",
        "evaluations",
    ]
    rows = (
        [
            r.iteration,
            r.phase,
            r.event,
            *map(repr, r.zeta),
            *map(repr, (r.objective, r.settling_time, r.r1, r.r2, r.step)),
            r.evaluations,
        ]
        for r in log
    )
    _write_rows(path, (record_json(r) for r in log), header, rows)


def _print_nominal(scheme: Scheme) -> None:
    """A robust scheme's nominal run (sample 0), beside its worst case."""
    nominal = getattr(scheme.run, "nominal", None)
    if nominal is None:
        return
    if nominal.failed:
        print(f"{'':>11}nominal plant: failed: {nominal.error}")
        return
    m = nominal.metrics
    print(
        f"{'':>11}nominal plant: t_s = {m['metrics.settling_time']:.4f} s, tau1_max = "
        f"{m['metrics.tau1_max']:.4f}, tau2_max = {m['metrics.tau2_max']:.4f} N·m"
    )


def _print_summary(report: TuningReport) -> None:
    result = report.result
    print(
        f"scenario {report.scenario.name}: {result.stop} after {result.iterations} iterations,"
        f" {result.evaluations} evaluations in {report.elapsed:.1f} s"
        f" ({result.evaluations / report.elapsed:.0f} evaluations/s, {report.workers} workers)"
    )
    if report.uncertainty is not None:
        u = report.uncertainty
        print(
            f"robust: the worst case over {u.size} plants ({', '.join(u.names)}; {u.random}"
            f" random, seed {u.seed}), {report.simulations} simulations"
        )
    if report.failed_runs:
        print(f"{report.failed_runs} runs failed (J = +inf); first: {report.first_failure}")
    search = report.scheme2_search
    for label, scheme in (
        ("start", report.start),
        ("scheme 1", report.scheme1),
        ("scheme 2", report.scheme2),
        ("rounded", report.scheme2_rounded),
    ):
        if scheme is None:
            if label == "scheme 2" and search is not None:
                print(
                    f"{label:>9}: none (no point of the 0.1 grid around scheme 1 keeps the limits)"
                )
            elif label != "rounded":
                print(f"{label:>9}: none (no feasible point found)")
            continue
        m = scheme.run.metrics
        gains = ", ".join(repr(g) for g in scheme.gains)
        print(f"{label:>9}: gains [{gains}]")
        if scheme.run.failed:
            print(f"{'':>11}failed: {scheme.run.error}")
            _print_nominal(scheme)
            continue
        print(
            f"{'':>11}t_s = {m['metrics.settling_time']:.4f} s, tau1_max = "
            f"{m['metrics.tau1_max']:.4f}, tau2_max = {m['metrics.tau2_max']:.4f} N·m"
            f" (limit {report.scenario.tau_max:g}), keeps limits: {scheme.keeps_limits}"
            + (" (worst case)" if report.uncertainty is not None else "")
        )
        _print_nominal(scheme)
        if label == "scheme 2" and search is not None:
            print(
                f"{'':>11}best 0.1 grid point keeping the limits: {search.feasible_corners} of"
                f" {search.corners} corners kept them, {search.moves} moves,"
                f" {search.evaluations} {'evaluations' if report.uncertainty else 'simulations'}"
            )
        elif label == "rounded":
            print(f"{'':>11}scheme 1 rounded to 0.1, as the paper")


class _SearchPrinter:
    """Global-search progress on stderr: a line when a run starts or the best improves."""

    def __init__(self, method: str) -> None:
        self._method = method
        self._last: tuple[str, int] | None = None
        self._best = float("inf")

    def __call__(self, p: Progress) -> None:
        if (p.stage, p.run) == self._last and not p.best_objective < self._best:
            return
        self._last = (p.stage, p.run)
        self._best = min(self._best, p.best_objective)
        best = (
            f"best t_s = {p.best_settling_time:.4f} s"
            if math.isfinite(p.best_settling_time)
            else "nothing feasible yet"
        )
        print(
            f"{self._method} {p.stage:<8} run {p.run:3d} step {p.step:4d}"
            f"  evals {p.evaluations:5d}/{p.budget}  {best}",
            file=sys.stderr,
            flush=True,
        )


def _write_search_log(path: str, records: Sequence[Progress]) -> None:
    """A global search's log, in the Rust tuner's columns."""
    header = [
        "stage",
        "run",
        "step",
        "evaluations",
        "budget",
        "current",
        "best_objective",
        "best_settling_time",
        "k1",
        "k2",
        "k3",
        "rho1",
        "rho2",
    ]
    rows = (
        [
            p.stage,
            p.run,
            p.step,
            p.evaluations,
            p.budget,
            *map(repr, (p.current, p.best_objective, p.best_settling_time)),
            *(["" for _ in GAIN_NAMES] if p.best_gains is None else map(repr, p.best_gains)),
        ]
        for p in records
    )
    _write_rows(path, (progress_json(p) for p in records), header, rows)


def _print_global(report: GlobalReport) -> None:
    result = report.result
    print(
        f"{result.method}: {result.evaluations} evaluations (budget {result.settings.budget},"
        f" seed {result.settings.seed}) on top of the gradient run's"
        f" {result.reference_evaluations}, {result.total_evaluations} in all,"
        f" in {report.elapsed:.1f} s"
    )
    if report.failed_runs:
        print(f"{report.failed_runs} runs failed (J = +inf); first: {report.first_failure}")
    scheme = report.scheme
    if scheme is None or result.best is None:
        print("   global: none (no feasible point found)")
        return
    m = scheme.run.metrics
    gains = ", ".join(repr(g) for g in scheme.gains)
    print(f"   global: gains [{gains}] (found by {result.best.source})")
    print(
        f"{'':>11}t_s = {m['metrics.settling_time']:.4f} s, tau1_max = "
        f"{m['metrics.tau1_max']:.4f}, tau2_max = {m['metrics.tau2_max']:.4f} N·m"
        f" (limit {report.gradient.scenario.tau_max:g}), keeps limits: {scheme.keeps_limits}"
        + (" (worst case)" if report.gradient.uncertainty is not None else "")
    )
    _print_nominal(scheme)


def _tuned_fmu(args: argparse.Namespace) -> WmrFmu:
    """The monolithic FMU, or with --plant the controller FMU co-simulated with it, checked
    to have the outputs the drivers read."""
    if getattr(args, "plant", None) is None:
        return _checked(WmrFmu(locate_fmu(args.fmu)))
    path = Path(args.controller_fmu or controller_next_to(locate_fmu(args.fmu)))
    if not path.is_file():
        raise FileNotFoundError(
            f"controller FMU not found at {path}: build it with `cargo xtask bundle` or pass"
            " --controller-fmu"
        )
    return _checked(WmrFmu(path))


def _checked(fmu: WmrFmu) -> WmrFmu:
    try:
        fmu.check_outputs()
    except Exception:
        fmu.close()
        raise
    return fmu


@contextmanager
def _executor(
    fmu: WmrFmu, args: argparse.Namespace, study: _Study | None = None
) -> Iterator[Executor]:
    """The executor `--workers`/`--dask`/`--plant` ask for, closed afterwards."""
    if getattr(args, "plant", None) is not None:
        # Both FMUs and the parameters are checked before any run; the mapping is
        # --plant-map's, else the --config file's [plant_fmu] table.
        map_file = args.plant_map or args.config
        mapping = load_plant_map(map_file) if map_file else {}
        if not Path(args.plant).is_file():
            raise FileNotFoundError(f"plant FMU not found at {args.plant}")
        plant = Plant(args.plant, mapping)
        try:
            scenario = study.scenario if study is not None else SCENARIOS[args.scenario or "circle"]
            check(fmu, plant, scenario_parameters(scenario))
            cosim = CoSimExecutor(fmu, plant, args.workers or 1)
            try:
                yield cosim
            finally:
                cosim.close()
        finally:
            plant.close()
        return
    if args.dask is not None:
        executor = dask_executor(fmu, args.dask, timeout=args.dask_timeout or DEFAULT_DASK_TIMEOUT)
    else:
        executor = local_executor(fmu, args.workers or 1)
    try:
        yield executor
    finally:
        executor.close()


@dataclass(frozen=True)
class _Study:
    """What `optimize` runs: from `--config`, else from `--scenario`, with the flags on top."""

    scenario: Any
    settings: Settings
    start: tuple[float, ...] | None
    uncertainty: Uncertainty | None


def _study(fmu: WmrFmu, args: argparse.Namespace) -> _Study:
    if args.config is None:
        return _Study(
            _referenced(fmu, args, SCENARIOS[args.scenario or "circle"]),
            Settings(
                max_iterations=Settings.max_iterations
                if args.max_iterations is None
                else args.max_iterations
            ),
            args.gains,
            DEFAULT_UNCERTAINTY if args.robust else None,
        )
    config = load_config(args.config, fmu, elsewhere=_plant_takes(args))
    return _Study(
        _referenced(fmu, args, config.scenario),
        config.settings(args.max_iterations),
        args.gains or config.start,
        config.uncertainty if args.robust else None,
    )


def _plant_takes(args: argparse.Namespace) -> Callable[[str], bool]:
    """Which of a config's parameters `--plant` takes (initial.x0, …), as `simulate` does;
    without a plant, none."""
    if args.plant is None:
        return lambda _: False
    plant = _open_plant(args)
    plant.close()  # only its description is needed here
    return lambda n: n in plant.mapping or plant.has_parameter(n)


def _optimize_global(args: argparse.Namespace) -> int:
    defaults = GlobalSettings()
    global_settings = GlobalSettings(
        budget=defaults.budget if args.budget is None else args.budget,
        seed=defaults.seed if args.seed is None else args.seed,
    )
    printer = None if args.quiet else _SearchPrinter(args.method)
    records: list[Progress] = []

    def on_iteration(record: IterationRecord) -> None:
        p = reference_progress(record, global_settings.budget)
        records.append(p)
        if printer is not None:
            printer(p)

    def on_progress(p: Progress) -> None:
        records.append(p)
        if printer is not None:
            printer(p)

    with _tuned_fmu(args) as fmu:
        study = _study(fmu, args)
        with _executor(fmu, args, study) as executor:
            report = tune_global(
                fmu,
                study.scenario,
                args.method,
                global_settings,
                study.settings,
                on_iteration=on_iteration,
                on_progress=on_progress,
                start=study.start,
                executor=executor,
                uncertainty=study.uncertainty,
            )
    if args.log:
        _write_search_log(args.log, records)
    if args.json:
        _print_json(global_report_json(report))
    else:
        _print_summary(report.gradient)
        _print_global(report)
    if report.scheme is None:
        print(
            f"no gains keeping the torque limits were found by the gradient method or"
            f" {args.method}",
            file=sys.stderr,
        )
        return 3
    return 0


def _optimize(args: argparse.Namespace) -> int:
    if args.method != "gradient":
        return _optimize_global(args)
    with _tuned_fmu(args) as fmu:
        study = _study(fmu, args)
        scenario = study.scenario
        with _executor(fmu, args, study) as executor:
            report = tune(
                fmu,
                scenario,
                study.settings,
                on_iteration=None if args.quiet else _progress,
                start=study.start,
                executor=executor,
                uncertainty=study.uncertainty,
            )
        if args.plot:
            schemes = {"start": report.start, "scheme 1": report.scheme1}
            runs = {
                label: fmu.simulate(
                    {**scenario_parameters(scenario), **gains_parameters(s.gains)},
                    fmu.step_size,
                    output=("x", "y", "xd", "yd", "xe", "ye", "thetae", "tau1", "tau2"),
                )
                for label, s in schemes.items()
                if s is not None and not s.run.failed
            }
            plot_tuning(
                report.result.log,
                runs,
                args.plot,
                f"Algorithm 1 on {scenario.name}: {report.result.stop}",
                (scenario.tau_max, scenario.tau_max),
            )
    if args.log:
        _write_log(args.log, report.result.log)
    if args.json:
        _print_json(report_json(report))
    else:
        _print_summary(report)
    if report.scheme1 is None:
        print(
            f"no gains keeping the torque limits were found ({report.result.stop})", file=sys.stderr
        )
        return 3
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the exit code, as the Rust tuner's: 1 error, 2 bad usage (argparse),
    3 no gains keeping the torque limits were found."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command == "reference":
        try:
            return _reference(args)
        except PathError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 1
    if args.command == "optimize" and args.method == "gradient":
        for flag in ("budget", "seed"):
            if getattr(args, flag) is not None:
                # argparse exits with 2, the Rust tuner's code for bad usage.
                parser.error(
                    f"--{flag} applies to the global methods only: add --method multistart"
                    " or --method cmaes"
                )
    if args.command == "optimize" and args.config is not None and args.scenario is not None:
        parser.error(
            f"--config {args.config} and --scenario {args.scenario}: choose one (a scenario is"
            " a built-in config)"
        )
    if args.command == "optimize" and args.dask is None and args.dask_timeout is not None:
        parser.error("--dask-timeout applies to --dask only")
    if args.command == "simulate" and args.config is not None and args.scenario is not None:
        parser.error(
            f"--config {args.config} and --scenario {args.scenario}: choose one (a scenario is"
            " a built-in config)"
        )
    if args.command == "simulate" and args.plant is not None and args.interface != "co-simulation":
        parser.error("--interface model-exchange is not available with --plant")
    if args.command == "simulate" and args.interface == "co-simulation" and args.solver:
        parser.error("--solver goes with --interface model-exchange")
    if args.command == "simulate" and args.plant is not None and args.output_interval:
        parser.error("--output-interval is not available with --plant: it records every step")
    if args.plant is None:
        for flag in ("plant_map", "controller_fmu"):
            if getattr(args, flag) is not None:
                parser.error(f"--{flag.replace('_', '-')} goes with --plant")
    if args.command == "optimize" and args.plant is not None:
        for flag, given in (("--dask", args.dask is not None), ("--plot", args.plot is not None)):
            if given:
                parser.error(f"{flag} is not available with --plant")
    if args.command == "optimize" and args.plant is not None and args.robust:
        parser.error(
            "--robust is not available with --plant: the sampled plants are parameter sets of"
            " our own plant model"
        )
    if args.command == "optimize" and args.dask is not None and args.workers is not None:
        parser.error(
            f"--workers {args.workers} sets the local process pool; with --dask the cluster's"
            " workers run the evaluations (size a local cluster with --dask local:N)"
        )
    try:
        return _simulate(args) if args.command == "simulate" else _optimize(args)
    except (FileNotFoundError, RuntimeError, UncertaintyError, ConfigError, PlantError) as exc:
        # One line, as the Rust tuner's `error: …`.
        print(f"error: {exc}", file=sys.stderr)
        return 1
