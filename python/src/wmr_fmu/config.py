"""A study config for the Python driver: the Rust tuner's TOML format (tuner/configs/).

`[section] key = v` sets the FMU parameter `section.key` (tables nest with dots, and
`[simulation]` holds the top-level ones), `[optimizer]` the optimiser's settings, `name` the
study's name and `[uncertainty]` the set `--robust` samples (`wmr_fmu.uncertainty`);
everything left out keeps the FMU's start value. The names and value types are checked
against the FMU's modelDescription, and the FMU checks the values when a run initialises.

`[reference] table = "FILE"` (relative to the config) reads a table reference into the FMU's
String `reference.table`, with `reference.source = table` (`wmr_fmu.reference`).

`[[case]]` tables (docs/TUNING.md, "Several cases") make the config several cases tuned at
once, each the config with its own reference (a scenario or a table), pose and limits; the
messages about them are the Rust tuner's, word for word.

What the Python driver cannot take is refused, naming it: a stop time other than the FMU's
(every run here covers the DefaultExperiment, or a table's last sample), the controller (the
optimiser tunes the model-based one).
"""

from __future__ import annotations

import tomllib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .bounds import DEFAULT_LOWER, DEFAULT_UPPERS, parse_bounds
from .fmu import WmrFmu
from .optimizer import Settings
from .reference import (
    SOURCE_TABLE,
    SOURCE_VARIABLE,
    TABLE_VARIABLE,
    ReferenceError,
    Table,
    beside,
    read_reference,
    read_table,
    stop_time_of,
    table_parameters,
)
from .run_set import OBJECTIVES
from .scenarios import GAIN_NAMES, SCENARIOS
from .uncertainty import DEFAULT_UNCERTAINTY, Uncertainty, parse_uncertainty

#: The `[optimizer]` keys, those of the Rust tuner's settings (the gain box is fixed).
OPTIMIZER_KEYS = (
    "fd_step",
    "active_margin",
    "line_search_points",
    "armijo",
    "s0",
    "s_max",
    "s_min",
    "max_iterations",
)
TORQUE_LIMITS = ("limits.tau1_max", "limits.tau2_max")


class ConfigError(ValueError):
    """A config the Python driver cannot use; the message names the file, key and rule."""


@dataclass(frozen=True)
class ConfigScenario:
    """A config's experiment, in the shape of a `Scenario`: its name, its torque limits
    (`tau_max` the first wheel's) and the FMU parameters it sets; with `[[case]]`, its cases
    (the first one's name aside, it is then the first case)."""

    name: str
    tau_max: float
    values: tuple[tuple[str, Any], ...]
    #: The table of a tabulated reference (its text is in `values`).
    table: Table | None = None
    #: limits.tau2_max (None: the same as tau_max).
    tau2_max: float | None = None
    #: The cases of a config with `[[case]]`, each a ConfigScenario of its own.
    cases: tuple[ConfigScenario, ...] = ()
    #: How the cases × sampled plants reduce: "worst" or "mean".
    objective: str = "worst"

    @property
    def torque_limits(self) -> tuple[float, float]:
        """(limits.tau1_max, limits.tau2_max)."""
        return (self.tau_max, self.tau_max if self.tau2_max is None else self.tau2_max)

    def parameters(self) -> dict[str, Any]:
        return dict(self.values)


@dataclass(frozen=True)
class Config:
    """A loaded config."""

    origin: str
    scenario: ConfigScenario
    #: The optimiser settings the config sets (the rest keep their defaults).
    optimizer: tuple[tuple[str, Any], ...]
    #: The start gains: the config's `gains.*`, else the FMU's start values.
    start: tuple[float, ...]
    #: The `[uncertainty]` set, else the default one.
    uncertainty: Uncertainty
    #: The gains' box: `[bounds]` over the default one (wmr_fmu.bounds).
    bounds: tuple[tuple[float, ...], tuple[float, ...]] = (DEFAULT_LOWER, DEFAULT_UPPERS)

    def settings(self, max_iterations: int | None = None) -> Settings:
        """The optimiser's settings, `max_iterations` (the command line's) overriding."""
        chosen = dict(self.optimizer)
        if max_iterations is not None:
            chosen["max_iterations"] = max_iterations
        chosen["lower"], chosen["upper"] = self.bounds
        try:
            return Settings(**chosen)
        except ValueError as exc:
            raise ConfigError(f"config {self.origin}: [optimizer] {exc}") from None


def _flatten(prefix: str, value: Any, out: dict[str, Any]) -> None:
    if isinstance(value, dict):
        for key, inner in value.items():
            _flatten(f"{prefix}.{key}" if prefix else key, inner, out)
    else:
        out[prefix] = value


def _check_value(origin: str, fmu: WmrFmu, name: str, value: Any) -> None:
    variable = fmu.variables.get(name)
    if variable is None or variable.causality != "parameter":
        raise ConfigError(
            f"config {origin}: {name} = {value!r} is not a parameter of the FMU {fmu.path}"
        )
    kind = variable.type
    if name == "controller":
        raise ConfigError(
            f"config {origin}: controller = {value!r} is chosen by the command, not by a config"
        )
    # FMI 2.0 and FMI 3.0 spell the types differently (Real/Float64, Integer/Int32).
    if kind == "String":
        ok = isinstance(value, str)
    elif kind in ("Real", "Float64"):
        ok = isinstance(value, int | float) and not isinstance(value, bool)
    elif kind in ("Integer", "Int32", "Enumeration"):
        ok = isinstance(value, int) and not isinstance(value, bool)
    else:
        ok = isinstance(value, bool)
    if not ok:
        raise ConfigError(
            f"config {origin}: {name} = {value!r} does not fit the FMU's {kind} variable"
        )


def with_reference(scenario: Any, path: str | Path) -> ConfigScenario:
    """`--reference PATH` on a scenario or config: its table (and a snippet's start pose)
    instead of the scenario's reference; the command line wins over its reference.source."""
    try:
        table, pose = read_reference(path)
    except ReferenceError as exc:
        raise ConfigError(str(exc)) from None
    values = {
        name: value
        for name, value in scenario.parameters().items()
        if name not in (SOURCE_VARIABLE, TABLE_VARIABLE)
    }
    values.update(pose)
    values.update(table_parameters(table))
    return ConfigScenario(
        scenario.name,
        scenario.tau_max,
        tuple(values.items()),
        table,
        getattr(scenario, "tau2_max", None),
    )


def load_config(
    path: str | Path, fmu: WmrFmu, elsewhere: Callable[[str], bool] = lambda _: False
) -> Config:
    """Read, parse and check the config `path` against `fmu`; a parameter `elsewhere` accepts
    goes to another FMU (a co-simulated plant's), which checks it."""
    origin = str(path)
    try:
        table = tomllib.loads(Path(path).read_text())
    except OSError as exc:
        raise ConfigError(f"cannot read config {origin}: {exc}") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"config {origin} is not valid TOML: {exc}") from None
    name = "custom"
    stop_times: list[Any] = []
    reference_table: Table | None = None
    optimizer: dict[str, Any] = {}
    uncertainty = DEFAULT_UNCERTAINTY
    bounds = (DEFAULT_LOWER, DEFAULT_UPPERS)
    parameters: dict[str, Any] = {}
    cases: list[tuple[str, Any, dict[str, Any]]] = []
    objective = "worst"
    for key, value in table.items():
        if key == "case":
            cases = _parse_cases(origin, path, value)
        elif key == "objective":
            if value not in OBJECTIVES:
                raise ConfigError(
                    _invalid(origin, f'objective = {_toml(value)} must be "worst" or "mean"')
                )
            objective = value
        elif key == "name":
            if not isinstance(value, str):
                raise ConfigError(f"config {origin}: name = {value!r} must be a string")
            name = value
        elif key == "optimizer":
            if not isinstance(value, dict):
                raise ConfigError(f"config {origin}: optimizer = {value!r} must be a table")
            for field, setting in value.items():
                if field not in OPTIMIZER_KEYS:
                    raise ConfigError(
                        f"config {origin}: [optimizer] has an unknown field `{field}`;"
                        f" expected one of {', '.join(OPTIMIZER_KEYS)}"
                    )
                whole = field in ("line_search_points", "max_iterations")
                kinds = int if whole else int | float
                if isinstance(setting, bool) or not isinstance(setting, kinds):
                    raise ConfigError(
                        f"config {origin}: [optimizer] {field} = {setting!r} must be"
                        f" {'a whole number' if whole else 'a number'}"
                    )
                optimizer[field] = float(setting) if not whole else setting
        elif key == "uncertainty":
            uncertainty = parse_uncertainty(value, origin, fmu)
        elif key == "bounds":
            try:
                bounds = parse_bounds(value)
            except ValueError as exc:
                raise ConfigError(_invalid(origin, str(exc))) from None
        elif key == "plant_fmu":
            continue  # the plant FMU's names, which --plant reads (wmr_fmu.cosim)
        elif key == "simulation" and isinstance(value, dict):
            for inner, setting in value.items():
                if inner == "stop_time":
                    stop_times.append(setting)
                else:
                    _flatten(inner, setting, parameters)
        elif key == "reference" and isinstance(value, dict) and "table" in value:
            entries = dict(value)
            file = entries.pop("table")
            if not isinstance(file, str):
                raise ConfigError(
                    f"config {origin}: reference.table = {file!r} must be a file name (a string)"
                )
            try:
                reference_table = read_table(beside(path, file))
            except ReferenceError as exc:
                raise ConfigError(str(exc)) from None
            _flatten(key, entries, parameters)
        else:
            _flatten(key, value, parameters)
    if reference_table is not None:
        if TABLE_VARIABLE not in fmu.variables:
            # An FMU from before tabulated references; the Rust tuner's words.
            raise ConfigError(f"FMU {fmu.path} has no variable `{TABLE_VARIABLE}`")
        source = parameters.get(SOURCE_VARIABLE, SOURCE_TABLE)
        if source != SOURCE_TABLE or isinstance(source, bool):
            raise ConfigError(
                f"config {origin}: {SOURCE_VARIABLE} = {source!r} contradicts {TABLE_VARIABLE}:"
                f" a table is source {SOURCE_TABLE} (table)"
            )
        parameters.update(table_parameters(reference_table))
    start = tuple(float(parameters.get(n, fmu.start_value(n))) for n in GAIN_NAMES)
    base = _experiment(origin, fmu, elsewhere, name, parameters, reference_table, stop_times)
    if cases:
        scenarios = tuple(
            _experiment(
                f'{origin} [[case]] "{case}"',
                fmu,
                elsewhere,
                case,
                _case_parameters(parameters, reference_table is not None, ref, overrides),
                ref if isinstance(ref, Table) else None,
                stop_times,
            )
            for case, ref, overrides in cases
        )
        first = scenarios[0]
        base = ConfigScenario(
            name,
            first.tau_max,
            first.values,
            first.table,
            first.tau2_max,
            scenarios,
            objective,
        )
    return Config(origin, base, tuple(optimizer.items()), start, uncertainty, bounds)


def _experiment(
    origin: str,
    fmu: WmrFmu,
    elsewhere: Callable[[str], bool],
    name: str,
    parameters: dict[str, Any],
    reference_table: Table | None,
    stop_times: list[Any],
) -> ConfigScenario:
    """One experiment's parameters checked against `fmu` (and its stop time)."""
    runs_to = stop_time_of(parameters, fmu.stop_time)
    for setting in stop_times:
        if setting != runs_to:
            what = (
                f"to its table's last sample, t = {runs_to:g} s"
                if reference_table is not None
                else f"the FMU's DefaultExperiment, stop time {fmu.stop_time:g} s"
            )
            raise ConfigError(
                f"config {origin}: simulation.stop_time = {setting!r}: the Python driver runs"
                f" {what}"
            )
    for parameter, value in parameters.items():
        if not (elsewhere(parameter) and parameter not in fmu.variables):
            _check_value(origin, fmu, parameter, value)
    tau1, tau2 = (float(parameters.get(n, fmu.start_value(n))) for n in TORQUE_LIMITS)
    return ConfigScenario(name, tau1, tuple(parameters.items()), reference_table, tau2)


#: The keys a `[[case]]` table may have (the Rust tuner's list).
CASE_KEYS = ("scenario", "table", "reference", "initial", "limits")
#: What a scenario case takes from its preset: the reference, not the limits.
SCENARIO_REFERENCE = ("reference.vd0", "reference.vd1", "reference.wd0", "reference.wd1")
POSE_KEYS = ("xd0", "yd0", "thetad0")


def _invalid(origin: str, message: str) -> str:
    """The Rust tuner's line for a config it cannot parse."""
    return f"config {origin} is not valid TOML for this tool: {message}"


def _toml(value: Any) -> str:
    """A value as TOML (and the Rust tuner's messages) write it."""
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, bool):
        return "true" if value else "false"
    return repr(value)


def _parse_cases(
    origin: str, path: str | Path, value: Any
) -> list[tuple[str, Any, dict[str, Any]]]:
    """The `[[case]]` array: (name, Scenario or Table, parameter overrides) per case."""

    def bad(message: str) -> ConfigError:
        return ConfigError(_invalid(origin, message))

    if not isinstance(value, list):
        raise bad(f"case = {_toml(value)} must be an array of tables ([[case]])")
    cases: list[tuple[str, Any, dict[str, Any]]] = []
    for number, item in enumerate(value, start=1):
        if not isinstance(item, dict):
            raise bad(f"[[case]] {number} must be a table")
        entries = dict(item)
        name = entries.pop("name", None)
        if name is None:
            raise bad(f"[[case]] {number} has no name")
        if not isinstance(name, str) or not name.strip():
            raise bad(f"[[case]] {number} name = {_toml(name)} must be a non-empty string")
        if any(c[0] == name for c in cases):
            raise bad(f'[[case]] "{name}" is named twice')
        who = f'[[case]] "{name}"'
        for key in entries:
            if key not in CASE_KEYS:
                raise bad(
                    f"{who} has an unknown key `{key}`: expected name, scenario, table,"
                    " reference, initial or limits"
                )
        scenario, file = entries.pop("scenario", None), entries.pop("table", None)
        if scenario is not None and file is not None:
            raise bad(f"{who} sets both scenario and table: choose one")
        if scenario is None and file is None:
            raise bad(f"{who} sets neither scenario nor table: it needs one")
        reference: Any
        if scenario is not None:
            if scenario not in SCENARIOS:
                raise bad(
                    f'{who} scenario = {_toml(scenario)} must be "circle", "spiral" or "parabolic"'
                )
            reference = SCENARIOS[scenario]
        elif not isinstance(file, str):
            raise bad(f"{who} table = {_toml(file)} must be a file name (a string)")
        else:
            try:
                reference = read_table(beside(path, file))
            except ReferenceError as exc:
                raise bad(str(exc)) from None
        overrides: dict[str, Any] = {}
        for section, inner in entries.items():
            if not isinstance(inner, dict):
                raise bad(f"{who} {section} = {_toml(inner)} must be a table")
            for key, setting in inner.items():
                if section == "reference" and key not in POSE_KEYS:
                    raise bad(
                        f"{who} [case.reference] has an unknown key `{key}`: expected xd0, yd0"
                        " or thetad0"
                    )
                if isinstance(setting, bool) or not isinstance(setting, int | float):
                    raise bad(f"{who} {section}.{key} = {_toml(setting)} must be a number")
                overrides[f"{section}.{key}"] = setting
        cases.append((name, reference, overrides))
    if not cases:
        raise bad("case = [] lists no case: leave it out for one case")
    return cases


def _case_parameters(
    parameters: dict[str, Any], has_table: bool, reference: Any, overrides: dict[str, Any]
) -> dict[str, Any]:
    """The config's parameters with a case's reference (a scenario's reference.vd0 … wd1, or
    a table) and its overrides."""
    values = dict(parameters)
    if isinstance(reference, Table):
        values.pop(SOURCE_VARIABLE, None)
        values.pop(TABLE_VARIABLE, None)
        values.update(table_parameters(reference))
    else:
        if has_table:
            values.pop(SOURCE_VARIABLE, None)
            values.pop(TABLE_VARIABLE, None)
        preset = reference.parameters()
        for name in SCENARIO_REFERENCE:
            values[name] = preset[name]
    values.update(overrides)
    return values
