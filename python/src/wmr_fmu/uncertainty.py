"""The uncertainty set of a robust tuning (docs/OPTIMIZER.md, "Robust tuning"): the
`[uncertainty]` table of a TOML config (read by `wmr_fmu.config`), its default, and the
sampled plants.

The samples are specified operation for operation (the Rust tuner draws the same ones, bit
for bit): sample 0 is the nominal plant, then the `2^n` corners of the box, then `random`
points from one SplitMix64 seeded with the table's `seed`, the parameters always in
ascending byte order of their names.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from .fmu import WmrFmu
from .global_search import SplitMix64
from .scenarios import GAIN_NAMES

#: At most this many uncertain parameters (2^8 = 256 corners).
MAX_PARAMETERS = 8
DEFAULT_SEED = 1
DEFAULT_RANDOM = 8
#: At most this many random plants (the Rust twin's bound).
MAX_RANDOM = 100_000


@dataclass(frozen=True)
class Range:
    """One uncertain parameter: `relative` f (nominal·(1 ∓ f)) or an absolute [low, high]."""

    name: str
    relative: float | None = None
    low: float | None = None
    high: float | None = None

    def bounds(self, nominal: float) -> tuple[float, float]:
        """[lo, hi] around `nominal` (the value the experiment sets)."""
        if self.relative is not None:
            return nominal * (1.0 - self.relative), nominal * (1.0 + self.relative)
        assert self.low is not None and self.high is not None
        return self.low, self.high


@dataclass(frozen=True)
class Uncertainty:
    """An uncertainty set: the ranges (sorted by name), the random points and their seed."""

    ranges: tuple[Range, ...]
    random: int = DEFAULT_RANDOM
    seed: int = DEFAULT_SEED
    #: Where it came from, for messages.
    origin: str = field(default="the default set", compare=False)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(r.name for r in self.ranges)

    @property
    def size(self) -> int:
        """Samples per evaluation: the nominal plant, the corners and the random points."""
        return 1 + 2 ** len(self.ranges) + self.random

    def samples(self, nominal: Mapping[str, float]) -> list[dict[str, float]]:
        """The plants, in the specified order, as parameter values to set on top of the
        experiment; `nominal` maps every uncertain parameter to the experiment's value."""
        values = [float(nominal[r.name]) for r in self.ranges]
        bounds = [r.bounds(v) for r, v in zip(self.ranges, values)]
        names = self.names
        plants = [dict(zip(names, values))]
        for corner in range(2 ** len(names)):
            plants.append(
                {
                    name: hi if corner >> i & 1 else lo
                    for i, (name, (lo, hi)) in enumerate(zip(names, bounds))
                }
            )
        rng = SplitMix64(self.seed)
        for _ in range(self.random):
            plants.append(
                {name: lo + rng.next_float() * (hi - lo) for name, (lo, hi) in zip(names, bounds)}
            )
        return plants


#: The set used when a config has no `[uncertainty]` table: mass and inertia ±10 %, the
#: measured heading's resolution up to 0.002 rad and the position's up to 5 mm
#: (docs/OPTIMIZER.md says why).
DEFAULT_UNCERTAINTY = Uncertainty(
    ranges=(
        Range("plant.J", relative=0.1),
        Range("plant.m", relative=0.1),
        Range("sensors.heading_resolution", low=0.0, high=0.002),
        Range("sensors.position_resolution", low=0.0, high=0.005),
    ),
)


class UncertaintyError(ValueError):
    """A bad `[uncertainty]` table; the message names the config, the key, value and rule."""


def _number(value: Any) -> float | None:
    """A TOML number as a float (integers accepted), None for anything else."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        return None
    return float(value)


def _real_parameters(fmu: WmrFmu) -> set[str]:
    return {
        name
        for name, v in fmu.variables.items()
        if v.causality == "parameter" and v.type in ("Real", "Float64")
    }


def parse_uncertainty(table: Any, origin: str, fmu: WmrFmu) -> Uncertainty:
    """The set an `[uncertainty]` table describes; `origin` (the config's path) prefixes
    every error. The parameter names are checked against `fmu`'s modelDescription."""

    def bad(key: str, value: Any, rule: str) -> UncertaintyError:
        return UncertaintyError(f"config {origin}: [uncertainty] {key} = {value!r} {rule}")

    if not isinstance(table, dict):
        raise UncertaintyError(f"config {origin}: uncertainty = {table!r} must be a table")
    seed, random = DEFAULT_SEED, DEFAULT_RANDOM
    ranges: list[Range] = []
    reals = _real_parameters(fmu)
    for key, value in table.items():
        if key == "seed":
            if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value < 2**64:
                raise bad("seed", value, "must be a whole number in 0..2^64")
            seed = value
        elif key == "random":
            if (
                isinstance(value, bool)
                or not isinstance(value, int)
                or not 0 <= value <= MAX_RANDOM
            ):
                raise bad("random", value, f"must be a whole number in 0..={MAX_RANDOM}")
            random = value
        else:
            ranges.append(_parse_range(key, value, reals, bad))
    if not ranges:
        raise UncertaintyError(
            f"config {origin}: [uncertainty] names no parameter; it needs at least 1 (at most"
            f' {MAX_PARAMETERS}), e.g. "plant.m" = {{ relative = 0.1 }}'
        )
    if len(ranges) > MAX_PARAMETERS:
        raise UncertaintyError(
            f"config {origin}: [uncertainty] names {len(ranges)} parameters"
            f" ({', '.join(sorted(r.name for r in ranges))}); at most {MAX_PARAMETERS} are allowed"
        )
    ranges.sort(key=lambda r: r.name.encode())
    return Uncertainty(tuple(ranges), random, seed, f"config {origin}")


def _parse_range(key: str, value: Any, reals: set[str], bad: Any) -> Range:
    quoted = f'"{key}"'
    if key not in reals:
        if isinstance(value, dict) and not set(value) & {"relative", "min", "max"}:
            # `plant.m = {...}` unquoted is the table plant = { m = {...} } in TOML.
            raise bad(
                quoted,
                value,
                'is not a Real parameter of the FMU; quote a dotted name: "plant.m" = { ... }',
            )
        raise bad(quoted, value, "is not a Real parameter of the FMU (see its modelDescription)")
    if key in GAIN_NAMES:
        raise bad(quoted, value, "is a gain the optimiser sets; it cannot be uncertain")
    if not isinstance(value, dict):
        raise bad(quoted, value, "must be { relative = f } or { min = a, max = b }")
    fields = set(value)
    if fields == {"relative"}:
        f = _number(value["relative"])
        if f is None or not 0.0 <= f < 1.0:
            raise bad(f"{quoted} relative", value["relative"], "must be in [0, 1)")
        return Range(key, relative=f)
    if fields == {"min", "max"}:
        low, high = _number(value["min"]), _number(value["max"])
        for bound, number in (("min", low), ("max", high)):
            if number is None or not math.isfinite(number):
                raise bad(f"{quoted} {bound}", value[bound], "must be a finite number")
        assert low is not None and high is not None
        if low > high:
            raise bad(f"{quoted} min", value["min"], f"must be at most max = {value['max']!r}")
        return Range(key, low=low, high=high)
    raise bad(
        quoted,
        value,
        "must have exactly the key relative, or exactly the keys min and max",
    )
