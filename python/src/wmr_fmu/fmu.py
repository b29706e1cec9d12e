"""Loading the WmrTracking FMU once and running it through fmpy.

`WmrFmu` extracts the archive and reads modelDescription.xml once; every run then only needs
the extracted folder and the name → value-reference table. `Runner` keeps one `FMU2Slave`
(the shared library stays loaded) and makes one fresh FMU instance per run, exactly as
docs/OPTIMIZER.md §"One evaluation" prescribes: instantiate → setup experiment → set
parameters → initialise → one `fmi2DoStep(0, T)` → read metrics → terminate → free.

An FMI 3.0 FMU (target/fmu/fmi3/) is driven the same way through `FMU3Slave`: the experiment
is given to fmi3EnterInitializationMode, Enumerations go through fmi3SetInt64.
"""

from __future__ import annotations

import itertools
import os
import shutil
from collections.abc import Mapping, Sequence
from ctypes import byref
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import fmpy
import numpy as np
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    defaultCallbacks,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    fmi2Discard,
    fmi2Terminated,
)
from fmpy.fmi3 import FMU3Slave, fmi3Discard
from fmpy.logging import addLoggerProxy
from fmpy.model_description import ModelDescription, ModelVariable

from .archive import FmuFileError, check_fmu, read_description
from .platform import library_path
from .reference import stop_time_of
from .scenarios import GAIN_NAMES

#: python/src/wmr_fmu/fmu.py → the repository root.
REPO_ROOT = Path(__file__).resolve().parents[3]
DEFAULT_FMU = REPO_ROOT / "target" / "fmu" / "WmrTracking.fmu"

#: Real-valued metrics, in the order they are read.
REAL_METRICS: tuple[str, ...] = (
    "metrics.settling_time",
    "metrics.band_ratio",
    "metrics.tau1_max",
    "metrics.tau2_max",
    "metrics.xe_max",
    "metrics.ye_max",
    "metrics.thetae_max",
    "metrics.v_max",
    "metrics.w_max",
)
BOOLEAN_METRICS: tuple[str, ...] = ("metrics.settled", "metrics.torque_limit_exceeded")
INTEGER_METRICS: tuple[str, ...] = ("metrics.guard_steps",)

#: The time signals worth recording and plotting.
SIGNALS: tuple[str, ...] = (
    "x",
    "y",
    "theta",
    "xd",
    "yd",
    "thetad",
    "vd",
    "wd",
    "xe",
    "ye",
    "thetae",
    "v",
    "w",
    "tau1",
    "tau2",
)

#: What the drivers read of every run, in the order the Rust tuner resolves it at load.
_REQUIRED: tuple[str, ...] = (
    *("metrics.xe_max", "metrics.ye_max", "metrics.thetae_max", "metrics.v_max"),
    *("metrics.w_max", "metrics.tau1_max", "metrics.tau2_max", "metrics.settling_time"),
    *("metrics.band_ratio", *BOOLEAN_METRICS, *INTEGER_METRICS),
    *("x", "y", "theta", "xd", "yd", "thetad", "xe", "ye", "thetae", "v", "w", "tau1", "tau2"),
    "step_size",
)

_STATUS_LABELS = ("OK", "Warning", "Discard", "Error", "Fatal", "Pending")


def locate_fmu(path: str | os.PathLike[str] | None = None) -> Path:
    """The FMU to use: `path`, else $WMR_FMU, else target/fmu/WmrTracking.fmu of this repo.

    Raises FileNotFoundError naming the build command, because a missing FMU almost always
    means `cargo xtask bundle` has not been run yet.
    """
    chosen = Path(path or os.environ.get("WMR_FMU") or DEFAULT_FMU)
    if not chosen.is_file():
        raise FileNotFoundError(
            f"FMU not found at {chosen}: build it with `cargo xtask bundle` in {REPO_ROOT} "
            "or point WMR_FMU (or --fmu) at a WmrTracking.fmu"
        )
    return chosen


@dataclass(frozen=True)
class LogMessage:
    """One message the FMU sent through the fmi2CallbackLogger."""

    status: str
    category: str
    message: str

    def __str__(self) -> str:
        return f"[{self.status}] {self.category}: {self.message}"


# fmpy formats the FMU's printf-style messages in a native proxy that forwards to ONE
# process-wide Python callback: whoever called addLoggerProxy last. A callback owned by a
# short-lived object would leave that pointer dangling once collected, so every instance made
# here logs through this single permanent router, which files each message under the
# componentEnvironment key of the LogCapture that instantiated it.
_sinks: dict[int, list[LogMessage]] = {}
_keys = itertools.count(1)


def _route(env: int | None, _name: bytes, status: int, category: bytes, message: bytes) -> None:
    label = _STATUS_LABELS[status] if 0 <= status < len(_STATUS_LABELS) else str(status)
    entry = LogMessage(
        label,
        (category or b"").decode(errors="replace"),
        (message or b"").decode(errors="replace"),
    )
    sink = _sinks.get(env) if env else None
    if sink is None:
        # Not one of ours (e.g. fmpy's default callbacks): print, as fmpy itself would.
        print(f"[{entry.status}] {entry.message}")
    else:
        sink.append(entry)


_ROUTER = fmi2CallbackLoggerTYPE(_route)


class LogCapture:
    """fmi2 callbacks that collect the messages of the instances they are given to.

    Error-status messages arrive whether or not logging is on, which is how a rejected
    parameter explains itself.
    """

    def __init__(self) -> None:
        self.messages: list[LogMessage] = []
        self._key = next(_keys)
        _sinks[self._key] = self.messages
        self._callbacks = fmi2CallbackFunctions()
        self._callbacks.allocateMemory = defaultCallbacks.allocateMemory
        self._callbacks.freeMemory = defaultCallbacks.freeMemory
        self._callbacks.componentEnvironment = self._key

    def callbacks(self) -> fmi2CallbackFunctions:
        """The callbacks for the next fmi2Instantiate, with fmpy's proxy aimed at the router.

        Re-aiming on every call undoes any addLoggerProxy made elsewhere in the meantime.
        """
        self._callbacks.logger = _ROUTER
        addLoggerProxy(byref(self._callbacks))
        return self._callbacks

    def log3(self, _env: object, status: int, category: bytes, message: bytes) -> None:
        """The fmi3LogMessageCallback of an FMI 3.0 instance (not printf-style, per instance)."""
        label = _STATUS_LABELS[status] if 0 <= status < len(_STATUS_LABELS) else str(status)
        self.messages.append(
            LogMessage(
                label,
                (category or b"").decode(errors="replace"),
                (message or b"").decode(errors="replace"),
            )
        )

    def close(self) -> None:
        """Stop collecting (messages of still-living instances are then printed)."""
        _sinks.pop(self._key, None)


@dataclass(frozen=True)
class RunResult:
    """Outcome of one full simulation: the final metrics, or why there are none.

    `failed` is true when an FMI call failed or `fmi2DoStep` returned fmi2Discard
    (divergence); `metrics` is then empty and `error` says which call failed.
    """

    failed: bool
    metrics: Mapping[str, float | bool | int]
    error: str | None
    log: tuple[LogMessage, ...]


class WmrFmu:
    """An extracted FMU and its model description, read once and shared by every run."""

    def __init__(self, path: str | os.PathLike[str], unzip_dir: str | None = None) -> None:
        """Open `path`: extract it into a temporary folder owned by this object, or, when
        `unzip_dir` is given, reuse a folder another `WmrFmu` already extracted (worker
        processes do this, so the archive is extracted once)."""
        self.path = Path(path)
        if unzip_dir is None:
            check_fmu(self.path)
        self._owns_dir = unzip_dir is None
        self.unzip_dir = str(fmpy.extract(str(self.path))) if unzip_dir is None else unzip_dir
        self.model_description: ModelDescription = read_description(self.path, self.unzip_dir)
        self.variables: dict[str, ModelVariable] = {
            v.name: v for v in self.model_description.modelVariables
        }
        #: Whether this is an FMI 3.0 FMU (driven through `FMU3Slave`).
        self.fmi3 = self.model_description.fmiVersion.startswith("3.")
        experiment = self.model_description.defaultExperiment
        if experiment is None or experiment.stopTime is None or experiment.stepSize is None:
            raise FmuFileError(
                f"FMU {self.path} has no DefaultExperiment stopTime and stepSize: the Python"
                " driver takes them from it"
            )
        self.stop_time = float(experiment.stopTime)
        self.step_size = float(experiment.stepSize)

    def check_outputs(self) -> None:
        """FmuFileError naming the first output a tuner reads that this FMU lacks (an FMU
        that is not a tracking FMU, e.g. a plant), in the Rust tuner's words and order
        (tuner/src/fmu/mod.rs, Fmu::load)."""
        for name in _REQUIRED:
            if name not in self.variables:
                raise FmuFileError(f"FMU {self.path} has no variable `{name}`")

    def close(self) -> None:
        """Delete the extracted folder if this object created it."""
        if self._owns_dir:
            shutil.rmtree(self.unzip_dir, ignore_errors=True)
            self._owns_dir = False

    def __enter__(self) -> WmrFmu:
        return self

    def __exit__(self, *_exc: object) -> None:
        self.close()

    def variable(self, name: str) -> ModelVariable:
        """The model variable `name`, with a KeyError that names it when there is none."""
        try:
            return self.variables[name]
        except KeyError:
            raise KeyError(f"the FMU has no variable named {name!r}") from None

    def vr(self, name: str) -> int:
        """Value reference of the variable `name`."""
        return self.variable(name).valueReference

    def start_value(self, name: str) -> float:
        """The start value of the Real variable `name`, as the modelDescription declares it."""
        start = self.variable(name).start
        if start is None:
            raise ValueError(f"the FMU's variable {name!r} has no start value")
        return float(start)

    def start_gains(self) -> tuple[float, ...]:
        """The FMU's start values of the gains ζ: the optimiser's default start."""
        return tuple(self.start_value(name) for name in GAIN_NAMES)

    def new_slave(self, instance_name: str = "wmr") -> FMU2Slave | FMU3Slave:
        """A fresh `FMU2Slave` or `FMU3Slave` (loads the shared library; not instantiated)."""
        md = self.model_description
        if self.fmi3:
            return FMU3Slave(
                guid=md.instantiationToken,
                unzipDirectory=self.unzip_dir,
                modelIdentifier=md.coSimulation.modelIdentifier,
                instanceName=instance_name,
            )
        return FMU2Slave(
            guid=md.guid,
            unzipDirectory=self.unzip_dir,
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName=instance_name,
            libraryPath=library_path(self.unzip_dir, md.coSimulation.modelIdentifier),
        )

    def initialise_once(
        self, slave: Any, capture: LogCapture, values: Mapping[str, Any], stop: float
    ) -> None:
        """Instantiate `slave` with `capture` as its logger, set `values`, initialise to `stop`
        (no step) and terminate, as the FMU validates its parameters; the instance is freed
        either way. A refusal propagates as fmpy's FMICallException (its rule in `capture`)."""
        if self.fmi3:
            slave.instantiate(logMessage=capture.log3)
        else:
            slave.instantiate(callbacks=capture.callbacks())
        try:
            if self.fmi3:
                self.set_values(slave, values)
                slave.enterInitializationMode(startTime=0.0, stopTime=stop)
            else:
                slave.setupExperiment(tolerance=None, startTime=0.0, stopTime=stop)
                self.set_values(slave, values)
                slave.enterInitializationMode()
            slave.exitInitializationMode()
            slave.terminate()
        finally:
            free = slave.fmi3FreeInstance if self.fmi3 else slave.fmi2FreeInstance
            free(slave.component)
            slave.component = None

    def set_values(self, slave: Any, values: Mapping[str, Any]) -> None:
        """Set variables by name, each through the setter of its FMI type.

        Enumerations (e.g. `controller`) go through fmi2SetInteger, as FMI 2.0 requires, or
        fmi3SetInt64, as FMI 3.0 does.
        """
        enumerations = "Int64" if self.fmi3 else "Integer"
        by_type: dict[str, tuple[list[int], list[Any]]] = {}
        for name, value in values.items():
            variable = self.variable(name)
            kind = enumerations if variable.type == "Enumeration" else variable.type
            refs, vals = by_type.setdefault(kind, ([], []))
            refs.append(variable.valueReference)
            vals.append(value)
        setters = {
            "Real": lambda r, v: slave.setReal(r, [float(x) for x in v]),
            "Integer": lambda r, v: slave.setInteger(r, [int(x) for x in v]),
            "Boolean": lambda r, v: slave.setBoolean(r, [bool(x) for x in v]),
            "Float64": lambda r, v: slave.setFloat64(r, [float(x) for x in v]),
            "Int64": lambda r, v: slave.setInt64(r, [int(x) for x in v]),
            "String": lambda r, v: slave.setString(r, [str(x) for x in v]),
        }
        for kind, (refs, vals) in by_type.items():
            setters[kind](refs, vals)

    def read_metrics(self, slave: Any) -> dict[str, float | bool | int]:
        """All metrics of the instance now (after the run: the figures of merit)."""
        metrics: dict[str, float | bool | int] = {}
        get_real = slave.getFloat64 if self.fmi3 else slave.getReal
        get_integer = slave.getInt32 if self.fmi3 else slave.getInteger
        reals = get_real([self.vr(n) for n in REAL_METRICS])
        metrics.update(zip(REAL_METRICS, reals))
        bools = slave.getBoolean([self.vr(n) for n in BOOLEAN_METRICS])
        metrics.update(zip(BOOLEAN_METRICS, (bool(b) for b in bools)))
        ints = get_integer([self.vr(n) for n in INTEGER_METRICS])
        metrics.update(zip(INTEGER_METRICS, ints))
        return metrics

    def simulate_model_exchange(
        self,
        parameters: Mapping[str, Any],
        solver: str = "cvode",
        output_interval: float | None = None,
        output: Sequence[str] = SIGNALS + REAL_METRICS + BOOLEAN_METRICS + INTEGER_METRICS,
    ) -> np.ndarray:
        """Record a run through the Model Exchange interface (docs/MODEL_EXCHANGE.md) under
        fmpy's own integrator: `cvode` (relative tolerance 1e-8) or `euler` (at the FMU's
        step_size). The controller stays sampled at step_size (a time event at every
        sample). fmpy's exceptions propagate; fmpy makes the instance, so the FMU's messages
        go to fmpy's logger."""
        if solver not in ("cvode", "euler"):
            raise ValueError(f"solver {solver!r} is neither cvode nor euler")
        step = float(parameters.get("step_size", self.step_size))
        return fmpy.simulate_fmu(
            self.unzip_dir,
            model_description=self.model_description,
            fmi_type="ModelExchange",
            solver="CVode" if solver == "cvode" else "Euler",
            relative_tolerance=1e-8,
            step_size=step,
            start_values=dict(parameters),
            output_interval=output_interval or step,
            output=list(output),
        )

    def simulate(
        self,
        parameters: Mapping[str, Any],
        output_interval: float | None = None,
        output: Sequence[str] = SIGNALS + REAL_METRICS + BOOLEAN_METRICS + INTEGER_METRICS,
        messages: list[LogMessage] | None = None,
    ) -> np.ndarray:
        """Record a run with `fmpy.simulate_fmu` over the DefaultExperiment.

        `output_interval` None is fmpy's choice (the step size, doubled until at most 1000
        samples); metrics do not depend on it, only the recorded signals' resolution does.
        fmpy's exceptions propagate (e.g. a rejected parameter); the FMU's log messages are
        appended to `messages` either way. The instance is made here and handed to
        simulate_fmu, so its messages go through `LogCapture` rather than fmpy's `logger`
        argument (see the note above `_route`).
        """
        capture = LogCapture()
        slave = self.new_slave()
        if self.fmi3:
            slave.instantiate(logMessage=capture.log3)
        else:
            slave.instantiate(callbacks=capture.callbacks())
        try:
            return fmpy.simulate_fmu(
                self.unzip_dir,
                stop_time=stop_time_of(parameters, self.stop_time),
                model_description=self.model_description,
                fmu_instance=slave,
                start_values=dict(parameters),
                output_interval=output_interval,
                output=list(output),
            )
        finally:
            slave.freeInstance()
            capture.close()
            if messages is not None:
                messages.extend(capture.messages)


def final_metrics(result: np.ndarray) -> dict[str, float | bool | int]:
    """The metrics in the last row of a `simulate_fmu` result, as plain Python values.

    Metrics are running values, so the last sample holds the run's figures of merit; the
    result must have recorded them (`WmrFmu.simulate`'s default output does).
    """
    last = result[-1]
    return {name: last[name].item() for name in REAL_METRICS + BOOLEAN_METRICS + INTEGER_METRICS}


class Runner:
    """Runs full simulations, one FMU instance each, on one loaded shared library."""

    def __init__(self, fmu: WmrFmu) -> None:
        self.fmu = fmu
        self._slave = fmu.new_slave()
        self._capture = LogCapture()

    def run(self, parameters: Mapping[str, Any], stop_time: float | None = None) -> RunResult:
        """One full run with `parameters` over [0, stop_time] (default: a table reference's
        last sample, else the DefaultExperiment)."""
        if self.fmu.fmi3:
            return self._run3(parameters, stop_time)
        stop = stop_time_of(parameters, self.fmu.stop_time) if stop_time is None else stop_time
        slave = self._slave
        messages = self._capture.messages
        messages.clear()
        slave.instantiate(callbacks=self._capture.callbacks())
        try:
            slave.setupExperiment(tolerance=None, startTime=0.0, stopTime=stop)
            self.fmu.set_values(slave, parameters)
            slave.enterInitializationMode()
            slave.exitInitializationMode()
            try:
                slave.doStep(currentCommunicationPoint=0.0, communicationStepSize=stop)
            except FMICallException as exc:
                if exc.status != fmi2Discard:
                    raise
                terminated = slave.getBooleanStatus(fmi2Terminated)
                return RunResult(
                    failed=True,
                    metrics={},
                    error=f"fmi2DoStep returned fmi2Discard (terminated={terminated})",
                    log=tuple(messages),
                )
            metrics = self.fmu.read_metrics(slave)
            slave.terminate()
            return RunResult(failed=False, metrics=metrics, error=None, log=tuple(messages))
        except FMICallException as exc:
            return RunResult(failed=True, metrics={}, error=str(exc), log=tuple(messages))
        finally:
            # Only the instance: the library stays loaded for the next run.
            slave.fmi2FreeInstance(slave.component)
            slave.component = None

    def _run3(self, parameters: Mapping[str, Any], stop_time: float | None) -> RunResult:
        """`run` of an FMI 3.0 FMU: the same sequence, the experiment given at
        fmi3EnterInitializationMode, a diverging run a discarded fmi3DoStep."""
        stop = stop_time_of(parameters, self.fmu.stop_time) if stop_time is None else stop_time
        slave = self._slave
        messages = self._capture.messages
        messages.clear()
        slave.instantiate(logMessage=self._capture.log3)
        try:
            self.fmu.set_values(slave, parameters)
            slave.enterInitializationMode(startTime=0.0, stopTime=stop)
            slave.exitInitializationMode()
            try:
                slave.doStep(currentCommunicationPoint=0.0, communicationStepSize=stop)
            except FMICallException as exc:
                if exc.status != fmi3Discard:
                    raise
                return RunResult(
                    failed=True,
                    metrics={},
                    error="fmi3DoStep returned fmi3Discard (terminateSimulation)",
                    log=tuple(messages),
                )
            metrics = self.fmu.read_metrics(slave)
            slave.terminate()
            return RunResult(failed=False, metrics=metrics, error=None, log=tuple(messages))
        except FMICallException as exc:
            return RunResult(failed=True, metrics={}, error=str(exc), log=tuple(messages))
        finally:
            # Only the instance: the library stays loaded for the next run.
            slave.fmi3FreeInstance(slave.component)
            slave.component = None

    def close(self) -> None:
        """Unload the shared library and stop collecting messages."""
        self._slave.freeLibrary()
        self._capture.close()
