"""WmrController.fmu co-simulated with any FMI 2.0 or 3.0 Co-Simulation plant FMU (`--plant`).

The twin of the Rust tuner's `fmu/cosim.rs`. The plant is checked against a mapping of our
names to its variable names (the `[plant_fmu]` table of a TOML file, the same table the Rust
tuner's config takes; a name left out maps to itself) before any run: FMI 2.0 or 3.0 with
CoSimulation, `tau1`, `tau2` Real (FMI 3.0: Float64) inputs, `x`, `y`, `theta`, `v`, `w` Real
outputs, each mapped parameter a settable parameter. The controller and the plant may differ in
version: each instance is driven through its own version's calls. A parameter goes to the
controller if it has it (`robot.*` is its model), else to the plant under its mapped name; one
mapped explicitly goes to the plant too. Our WmrPlant gets `WMR_PLANT_PARAMETERS` built in
(`plant.*` is its `robot.*`).

The master, at communication step = the controller's `step_size`: plant initialised → its
outputs to the controller's inputs → controller initialised; then at every step, plant outputs
→ controller inputs, controller torques → plant inputs, both step (the controller's direct
feedthrough respected, no delay). With our WmrPlant it reproduces WmrTracking.fmu bit for bit.
"""

from __future__ import annotations

import os
import shutil
import tomllib
from collections.abc import Callable, Mapping
from concurrent.futures import ProcessPoolExecutor
from ctypes import c_double, c_uint
from multiprocessing import get_context
from pathlib import Path
from typing import Any

import fmpy
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave, fmi2Discard, fmi2Terminated
from fmpy.fmi3 import FMU3Slave, fmi3Discard
from fmpy.model_description import ModelDescription, ModelVariable

from .archive import check_fmu, read_description
from .executors import Batch, _chunks
from .fmu import LogCapture, RunResult, WmrFmu
from .platform import library_path
from .reference import stop_time_of

#: Our WmrPlant's modelName: it gets `WMR_PLANT_PARAMETERS` on top of the mapping.
WMR_PLANT = "WmrPlant"
#: WmrTracking's simulated robot `plant.*` is WmrPlant's `robot.*`; both step at `step_size`.
WMR_PLANT_PARAMETERS: Mapping[str, str] = {
    "plant.m": "robot.m",
    "plant.J": "robot.J",
    "plant.l": "robot.l",
    "plant.r": "robot.r",
    "step_size": "step_size",
}
PLANT_INPUTS: tuple[str, ...] = ("tau1", "tau2")
PLANT_OUTPUTS: tuple[str, ...] = ("x", "y", "theta", "v", "w")
TABLE = "plant_fmu"


class PlantError(ValueError):
    """The plant FMU does not fit the mapping, or the parameters do not fit the FMUs."""


#: The command that preloads the host's libpython (the Rust tuner needs it for such plants).
PRELOAD_LIBPYTHON = (
    "LD_PRELOAD=$(python3 -c 'import sysconfig as s; "
    'print(s.get_config_var("LIBDIR") + "/" + s.get_config_var("LDLIBRARY"))\')'
)


def load_failure(message: str) -> str:
    """Why a plant's shared library did not load, from the loader's message: the missing
    symbol named, with how to preload libpython when it is one of Python's (the Rust tuner's
    `fmu/library.rs` says the same)."""
    _, found, rest = message.partition("undefined symbol: ")
    symbol = rest.replace(",", " ").split()[0] if found and rest.split() else None
    if symbol is None:
        return f"its library cannot be loaded: {message}"
    if symbol.startswith(("Py", "_Py")):
        return (
            f"its library needs libpython's symbol `{symbol}` ({message}): the FMU embeds Python"
            " (PythonFMU exports such FMUs) and expects the host to provide libpython; rerun with"
            f" it preloaded, e.g. {PRELOAD_LIBPYTHON} wmr-tuner …, and with the FMU's Python"
            " dependencies installed"
        )
    return (
        f"its library needs the symbol `{symbol}`, which no loaded library provides ({message});"
        " `ldd -r` on the library lists what it needs"
    )


def controller_next_to(monolithic: str | os.PathLike[str]) -> Path:
    """WmrController.fmu in the monolithic FMU's folder, where `cargo xtask bundle` puts it."""
    return Path(monolithic).with_name("WmrController.fmu")


def _flatten(table: Mapping[str, Any], prefix: str = "") -> dict[str, str]:
    names: dict[str, str] = {}
    for key, value in table.items():
        name = f"{prefix}.{key}" if prefix else key
        if isinstance(value, Mapping):
            names.update(_flatten(value, name))
        elif isinstance(value, str) and value.strip():
            names[name] = value
        else:
            raise PlantError(
                f"{TABLE}.{name} = {value!r} must be the plant FMU's variable name, a non-empty "
                "string"
            )
    return names


def plant_map(table: Mapping[str, Any]) -> dict[str, str]:
    """Our name → the plant's, from a `[plant_fmu]` table (dotted names nest)."""
    names = _flatten(table)
    seen: dict[str, str] = {}
    for ours, theirs in names.items():
        if theirs in seen:
            raise PlantError(
                f"{TABLE}.{ours} = {theirs!r}: {seen[theirs]} maps to that variable already; "
                "each plant variable can stand for one name only"
            )
        seen[theirs] = ours
    return names


def load_plant_map(path: str | os.PathLike[str]) -> dict[str, str]:
    """The `[plant_fmu]` table of a TOML file (a Rust tuner config, say); empty if absent."""
    try:
        with open(path, "rb") as f:
            table = tomllib.load(f).get(TABLE, {})
    except (OSError, tomllib.TOMLDecodeError) as exc:
        raise PlantError(f"cannot read the plant mapping {path}: {exc}") from None
    if not isinstance(table, Mapping):
        raise PlantError(f"{path}: {TABLE} must be a table of variable names")
    return plant_map(table)


class Plant:
    """A plant FMU checked against `mapping`, extracted once (or reusing `unzip_dir`)."""

    def __init__(
        self,
        path: str | os.PathLike[str],
        mapping: Mapping[str, str] | None = None,
        unzip_dir: str | None = None,
    ) -> None:
        self.path = Path(path)
        if unzip_dir is None:
            check_fmu(self.path, "plant FMU")
        md = read_description(self.path, str(self.path), "plant FMU")
        builtin = WMR_PLANT_PARAMETERS if md.modelName == WMR_PLANT else {}
        self.mapping = {**builtin, **(mapping or {})}
        where = f"plant FMU {self.path}"
        if md.fmiVersion != "2.0" and not md.fmiVersion.startswith("3."):
            raise PlantError(f"{where} is FMI {md.fmiVersion}, must be FMI 2.0 or 3.0")
        #: Whether the plant is FMI 3.0 (driven through `FMU3Slave`).
        self.fmi3 = md.fmiVersion.startswith("3.")
        if md.coSimulation is None:
            only = " (it is Model Exchange only)" if md.modelExchange is not None else ""
            raise PlantError(
                f"{where} has no Co-Simulation interface{only}: the tuner co-simulates it, so "
                "it must be Co-Simulation"
            )
        self.model_description: ModelDescription = md
        self.variables: dict[str, ModelVariable] = {v.name: v for v in md.modelVariables}
        self.inputs = [self._signal(n, "input") for n in PLANT_INPUTS]
        self.outputs = [self._signal(n, "output") for n in PLANT_OUTPUTS]
        for ours in self.mapping:
            if ours not in PLANT_INPUTS + PLANT_OUTPUTS:
                self.parameter(ours)
        self._owns_dir = unzip_dir is None
        self.unzip_dir = str(fmpy.extract(str(self.path))) if unzip_dir is None else unzip_dir

    def name(self, ours: str) -> str:
        """The plant's name for `ours`: mapped, else the same."""
        return self.mapping.get(ours, ours)

    def _variable(self, ours: str) -> ModelVariable:
        name = self.name(ours)
        variable = self.variables.get(name)
        if variable is None:
            hint = (
                f'; map it in the [{TABLE}] table, e.g. {ours} = "its_name"' if name == ours else ""
            )
            raise PlantError(
                f'plant FMU {self.path}: no variable "{name}" (mapped from {ours}){hint}'
            )
        return variable

    def _causality(self, ours: str, variable: ModelVariable, expected: str) -> None:
        if variable.causality != expected:
            raise PlantError(
                f'plant FMU {self.path}: variable "{variable.name}" (mapped from {ours}) has '
                f"causality {variable.causality}, must be {expected}"
            )

    def _signal(self, ours: str, causality: str) -> int:
        variable = self._variable(ours)
        self._causality(ours, variable, causality)
        real = "Float64" if self.fmi3 else "Real"
        if variable.type != real:
            raise PlantError(
                f'plant FMU {self.path}: variable "{variable.name}" (mapped from {ours}) is '
                f"{variable.type}, must be {real}"
            )
        return variable.valueReference

    def parameter(self, ours: str) -> ModelVariable:
        """The settable parameter for our name `ours`."""
        variable = self._variable(ours)
        self._causality(ours, variable, "parameter")
        if variable.variability not in ("fixed", "tunable"):
            raise PlantError(
                f'plant FMU {self.path}: parameter "{variable.name}" (mapped from {ours}) has '
                f"variability {variable.variability}, must be fixed or tunable to be set"
            )
        return variable

    def has_parameter(self, ours: str) -> bool:
        variable = self.variables.get(self.name(ours))
        return variable is not None and variable.causality == "parameter"

    def new_slave(self) -> FMU2Slave | FMU3Slave:
        md = self.model_description
        cwd = os.getcwd()
        try:
            if self.fmi3:
                return FMU3Slave(
                    guid=md.instantiationToken,
                    unzipDirectory=self.unzip_dir,
                    modelIdentifier=md.coSimulation.modelIdentifier,
                    instanceName="plant",
                )
            return FMU2Slave(
                guid=md.guid,
                unzipDirectory=self.unzip_dir,
                modelIdentifier=md.coSimulation.modelIdentifier,
                instanceName="plant",
                libraryPath=library_path(self.unzip_dir, md.coSimulation.modelIdentifier),
            )
        except Exception as exc:  # fmpy wraps the loader's OSError in a bare Exception
            raise PlantError(
                f"cannot load plant FMU {self.path}: {load_failure(str(exc))}"
            ) from None
        finally:
            os.chdir(cwd)  # fmpy loads from the library's folder and stays there on failure

    def close(self) -> None:
        if self._owns_dir:
            shutil.rmtree(self.unzip_dir, ignore_errors=True)
            self._owns_dir = False


def split_parameters(
    controller: WmrFmu, plant: Plant, parameters: Mapping[str, Any]
) -> tuple[dict[str, Any], dict[int, tuple[str, Any]]]:
    """The controller's parameters by name, the plant's by value reference (with its type)."""
    mine: dict[str, Any] = {}
    theirs: dict[int, tuple[str, Any]] = {}
    for name, value in parameters.items():
        in_controller = name in controller.variables and (
            controller.variables[name].causality == "parameter"
        )
        # The controller's parameters stay its own (robot.* is its model) unless mapped.
        in_plant = name in plant.mapping or (not in_controller and plant.has_parameter(name))
        if in_controller:
            mine[name] = value
        if in_plant:
            variable = plant.parameter(name)
            theirs[variable.valueReference] = (variable.type, value)
        if not in_controller and not in_plant:
            raise PlantError(
                f"unknown parameter {name!r}: neither the controller FMU {controller.path} nor "
                f"the plant FMU {plant.path} has a parameter of that name"
            )
    return mine, theirs


def _set_plant(slave: Any, values: Mapping[int, tuple[str, Any]], fmi3: bool) -> None:
    """Sets the plant's parameters, each through its type's setter: FMI 2.0 sets an
    Enumeration as an Integer, FMI 3.0 as an Int64."""
    by_type: dict[str, tuple[list[int], list[Any]]] = {}
    for vr, (kind, value) in values.items():
        if kind == "Enumeration":
            kind = "Int64" if fmi3 else "Integer"
        refs, vals = by_type.setdefault(kind, ([], []))
        refs.append(vr)
        vals.append(value)
    setters = {
        "Real": lambda r, v: slave.setReal(r, [float(x) for x in v]),
        "Integer": lambda r, v: slave.setInteger(r, [int(x) for x in v]),
        "Float64": lambda r, v: slave.setFloat64(r, [float(x) for x in v]),
        "Int32": lambda r, v: slave.setInt32(r, [int(x) for x in v]),
        "Int64": lambda r, v: slave.setInt64(r, [int(x) for x in v]),
        "Boolean": lambda r, v: slave.setBoolean(r, [bool(x) for x in v]),
    }
    for kind, (refs, vals) in by_type.items():
        if kind not in setters:
            raise PlantError(f"plant parameters of type {kind} cannot be set")
        setters[kind](refs, vals)


class _Reals:
    """Raw Real (FMI 3.0: Float64) access to one instance's variables at fixed value
    references, on preallocated buffers: the exchange at every step."""

    def __init__(self, slave: Any, fmi3: bool, vrs: list[int]) -> None:
        self._slave = slave
        self._n = len(vrs)
        self._vrs = (c_uint * self._n)(*vrs)
        self._get = slave.fmi3GetFloat64 if fmi3 else slave.fmi2GetReal
        self._set = slave.fmi3SetFloat64 if fmi3 else slave.fmi2SetReal
        self._fmi3 = fmi3

    def get(self, values: Any) -> None:
        if self._fmi3:
            self._get(self._slave.component, self._vrs, self._n, values, self._n)
        else:
            self._get(self._slave.component, self._vrs, self._n, values)

    def set(self, values: Any) -> None:
        if self._fmi3:
            self._set(self._slave.component, self._vrs, self._n, values, self._n)
        else:
            self._set(self._slave.component, self._vrs, self._n, values)


class CoSimRunner:
    """Runs the closed loop, one instance of each FMU per run, on libraries loaded once."""

    def __init__(self, controller: WmrFmu, plant: Plant) -> None:
        self.controller = controller
        self.plant = plant
        self._c = controller.new_slave("controller")
        self._p = plant.new_slave()
        self._capture = LogCapture()
        c3, p3 = controller.fmi3, plant.fmi3
        self._c_state = _Reals(self._c, c3, [controller.vr(n) for n in PLANT_OUTPUTS])
        self._c_torques = _Reals(self._c, c3, [controller.vr(n) for n in PLANT_INPUTS])
        self._p_state = _Reals(self._p, p3, list(plant.outputs))
        self._p_torques = _Reals(self._p, p3, list(plant.inputs))
        self._state = (c_double * len(PLANT_OUTPUTS))()
        self._torques = (c_double * len(PLANT_INPUTS))()

    def _exchange(self) -> None:
        self._p_state.get(self._state)
        self._c_state.set(self._state)
        self._c_torques.get(self._torques)
        self._p_torques.set(self._torques)

    def _instantiate(self, slave: Any, fmi3: bool, stop: float) -> None:
        """Instantiates `slave`; FMI 2.0 also sets up the experiment (FMI 3.0 takes it at
        fmi3EnterInitializationMode)."""
        if fmi3:
            slave.instantiate(logMessage=self._capture.log3)
        else:
            slave.instantiate(callbacks=self._capture.callbacks())
            slave.setupExperiment(tolerance=None, startTime=0.0, stopTime=stop)

    @staticmethod
    def _enter_initialization(slave: Any, fmi3: bool, stop: float) -> None:
        if fmi3:
            slave.enterInitializationMode(startTime=0.0, stopTime=stop)
        else:
            slave.enterInitializationMode()

    def run(
        self,
        parameters: Mapping[str, Any],
        stop_time: float | None = None,
        observe: Callable[[FMU2Slave | FMU3Slave, float], None] | None = None,
    ) -> RunResult:
        """One full closed-loop run to `stop_time` (default: the controller's DefaultExperiment).

        `observe(controller, t)` sees the controller after every exchange, the first at t = 0
        (`simulate --plant` records its outputs there)."""
        stop = (
            stop_time_of(parameters, self.controller.stop_time) if stop_time is None else stop_time
        )
        mine, theirs = split_parameters(self.controller, self.plant, parameters)
        c, p = self._c, self._p
        c3, p3 = self.controller.fmi3, self.plant.fmi3
        messages = self._capture.messages
        messages.clear()
        try:
            self._instantiate(c, c3, stop)
            self._instantiate(p, p3, stop)
            self.controller.set_values(c, mine)
            _set_plant(p, theirs, p3)
            self._enter_initialization(c, c3, stop)
            self._enter_initialization(p, p3, stop)
            p.exitInitializationMode()
            # The controller's settling bands come from the initial state.
            self._p_state.get(self._state)
            self._c_state.set(self._state)
            c.exitInitializationMode()
            get_real = c.getFloat64 if c3 else c.getReal
            dt = get_real([self.controller.vr("step_size")])[0]
            self._exchange()
            if observe is not None:
                observe(c, 0.0)
            steps = round(stop / dt)
            for j in range(steps):
                t = j * dt
                after = stop if j + 1 == steps else (j + 1) * dt
                for slave in (c, p):
                    try:
                        slave.doStep(currentCommunicationPoint=t, communicationStepSize=after - t)
                    except FMICallException as exc:
                        which = "controller" if slave is c else "plant"
                        if (c3 if slave is c else p3) and exc.status == fmi3Discard:
                            error = (
                                f"fmi3DoStep ({which}) returned fmi3Discard (terminateSimulation)"
                            )
                        elif exc.status == fmi2Discard:
                            terminated = slave.getBooleanStatus(fmi2Terminated)
                            error = (
                                f"fmi2DoStep ({which}) returned fmi2Discard "
                                f"(terminated={terminated})"
                            )
                        else:
                            raise
                        return RunResult(failed=True, metrics={}, error=error, log=tuple(messages))
                self._exchange()
                if observe is not None:
                    observe(c, after)
            metrics = self.controller.read_metrics(c)
            c.terminate()
            p.terminate()
            return RunResult(failed=False, metrics=metrics, error=None, log=tuple(messages))
        except FMICallException as exc:
            return RunResult(failed=True, metrics={}, error=str(exc), log=tuple(messages))
        finally:
            for slave, fmi3 in ((c, c3), (p, p3)):
                if slave.component is not None:
                    free = slave.fmi3FreeInstance if fmi3 else slave.fmi2FreeInstance
                    free(slave.component)
                    slave.component = None

    def close(self) -> None:
        self._c.freeLibrary()
        self._p.freeLibrary()
        self._capture.close()


def check(controller: WmrFmu, plant: Plant, parameters: Mapping[str, Any]) -> None:
    """Both FMUs initialised once with `parameters`, no step: PlantError naming the problem."""
    split_parameters(controller, plant, parameters)
    runner = CoSimRunner(controller, plant)
    try:
        result = runner.run(parameters, stop_time=controller.step_size)
    finally:
        runner.close()
    if result.failed:
        detail = "; ".join(m.message for m in result.log)
        raise PlantError(
            f"the FMUs refused the parameters: {result.error}" + (f": {detail}" if detail else "")
        )


_pool_runner: CoSimRunner | None = None


def _init_worker(paths: tuple[str, str, str, str], mapping: dict[str, str]) -> None:
    global _pool_runner
    c_path, c_dir, p_path, p_dir = paths
    _pool_runner = CoSimRunner(
        WmrFmu(c_path, unzip_dir=c_dir), Plant(p_path, mapping, unzip_dir=p_dir)
    )


def _run_chunk(batch: list[dict[str, Any]]) -> list[RunResult]:
    assert _pool_runner is not None, "worker not initialised"
    return [_pool_runner.run(p) for p in batch]


class CoSimExecutor:
    """An `Executor` for the co-simulated loop: here for one worker, else a local pool of
    spawned processes sharing the extracted FMUs."""

    def __init__(self, controller: WmrFmu, plant: Plant, workers: int = 1) -> None:
        if workers < 1:
            raise ValueError(f"the co-simulation needs at least 1 worker process, got {workers}")
        self.workers = workers
        self._runner = CoSimRunner(controller, plant) if workers == 1 else None
        self._pool = (
            None
            if workers == 1
            else ProcessPoolExecutor(
                max_workers=workers,
                mp_context=get_context("spawn"),
                initializer=_init_worker,
                initargs=(
                    (str(controller.path), controller.unzip_dir, str(plant.path), plant.unzip_dir),
                    plant.mapping,
                ),
            )
        )

    def run(self, batch: Batch) -> list[RunResult]:
        if self._runner is not None:
            return [self._runner.run(p) for p in batch]
        assert self._pool is not None
        chunks = _chunks(batch, self.workers)
        return [r for chunk in self._pool.map(_run_chunk, chunks) for r in chunk]

    def close(self) -> None:
        if self._runner is not None:
            self._runner.close()
        if self._pool is not None:
            self._pool.shutdown()
