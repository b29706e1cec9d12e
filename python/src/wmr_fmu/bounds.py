"""The box every method keeps the gains in (docs/OPTIMIZER.md, "Decision vector and box"):
a config's `[bounds]` table (`k1 = [lo, hi]` per gain) over the default box, inside the hard
box [1e-3, 1e3] (k2 >= 1). The Rust twin (`tuner/src/bounds.rs`) gives the same errors."""

from __future__ import annotations

from typing import Any

#: The gains' names in `[bounds]`, in the order of ζ.
NAMES = ("k1", "k2", "k3", "rho1", "rho2")
#: The hard box: no table may leave it.
HARD_LOWER = (1e-3, 1.0, 1e-3, 1e-3, 1e-3)
HARD_UPPER = (1e3, 1e3, 1e3, 1e3, 1e3)
#: The default upper bound of every gain (docs/OPTIMIZER.md says why).
DEFAULT_UPPER = 100.0
DEFAULT_LOWER = HARD_LOWER
DEFAULT_UPPERS = (DEFAULT_UPPER,) * 5


def _text(value: Any) -> str:
    """A TOML value as the Rust twin's messages write it."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, list):
        return "[" + ", ".join(_text(v) for v in value) + "]"
    return repr(value)


def _number(value: Any) -> float | None:
    if isinstance(value, bool) or not isinstance(value, int | float):
        return None
    return float(value)


def parse_bounds(table: Any) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """(lower, upper) of the default box with the table's gains replaced; a ValueError
    with one line naming the gain, its value and the rule otherwise."""
    if not isinstance(table, dict):
        raise ValueError(f"bounds = {_text(table)} must be a table")
    lower, upper = list(DEFAULT_LOWER), list(DEFAULT_UPPERS)
    for key, value in table.items():
        if key not in NAMES:
            raise ValueError(
                f"[bounds] has an unknown gain `{key}`: expected k1, k2, k3, rho1 or rho2"
            )
        i = NAMES.index(key)
        pair = value if isinstance(value, list) and len(value) == 2 else None
        numbers = None if pair is None else [_number(x) for x in pair]
        if numbers is None or None in numbers:
            raise ValueError(f"[bounds] {key} = {_text(value)} must be [lo, hi], two numbers")
        assert pair is not None and numbers[0] is not None and numbers[1] is not None
        lo, hi = numbers[0], numbers[1]
        lo_text, hi_text = _text(pair[0]), _text(pair[1])
        head = f"[bounds] {key} = {_text(value)}: "
        if not lo >= HARD_LOWER[i]:
            if i == 1:
                raise ValueError(
                    head + f"lo = {lo_text} must be at least 1 (the model needs k2 >= 1)"
                )
            raise ValueError(head + f"lo = {lo_text} must be at least 0.001")
        if not hi <= HARD_UPPER[i]:
            raise ValueError(head + f"hi = {hi_text} must be at most 1000 (the hard cap)")
        if not lo < hi:
            raise ValueError(head + f"lo = {lo_text} must be below hi = {hi_text}")
        lower[i], upper[i] = lo, hi
    return tuple(lower), tuple(upper)
