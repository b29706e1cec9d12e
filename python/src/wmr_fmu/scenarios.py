"""The paper's three reference trajectories and controller choices, as FMU parameter values.

Only what differs from the FMU's start values is listed (MODEL.md §2): the reference
velocity polynomials and the torque limits. Everything else (robot, initial state, velocity
limits, paper gains) is the FMU's default, so this table cannot drift from the Rust side.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

#: FMU enumeration values of the `controller` parameter (ControllerKind).
CONTROLLERS: Mapping[str, int] = MappingProxyType(
    {"backstepping": 1, "sliding_mode": 2, "model_based": 3}
)

#: Names of the decision vector ζ = [k1, k2, k3, ρ1, ρ2] as FMU variables.
GAIN_NAMES: tuple[str, ...] = (
    "gains.k1",
    "gains.k2",
    "gains.k3",
    "gains.rho1",
    "gains.rho2",
)

#: The paper's default gains (MODEL.md §4), for checks: the drivers start from the FMU's own
#: start values (`WmrFmu.start_gains`), which are these.
PAPER_GAINS: tuple[float, ...] = (2.0, 8.0, 10.0, 1.0, 1.0)


@dataclass(frozen=True)
class Scenario:
    """A reference trajectory vd = vd0 + vd1·t, ωd = ωd0 + ωd1·t and its torque limit."""

    name: str
    vd0: float
    vd1: float
    wd0: float
    wd1: float
    tau_max: float

    @property
    def torque_limits(self) -> tuple[float, float]:
        """(limits.tau1_max, limits.tau2_max)."""
        return (self.tau_max, self.tau_max)

    def parameters(self) -> dict[str, float]:
        """The FMU parameter values that select this scenario."""
        return {
            "reference.vd0": self.vd0,
            "reference.vd1": self.vd1,
            "reference.wd0": self.wd0,
            "reference.wd1": self.wd1,
            "limits.tau1_max": self.tau_max,
            "limits.tau2_max": self.tau_max,
        }


SCENARIOS: Mapping[str, Scenario] = MappingProxyType(
    {
        "circle": Scenario("circle", 0.2, 0.0, 0.1, 0.0, 2.0),
        "spiral": Scenario("spiral", 0.2, 0.001, 0.1, 0.008, 3.0),
        "parabolic": Scenario("parabolic", 0.2, 0.0, 0.01, 0.0, 56.0),
    }
)


def gains_parameters(gains: tuple[float, ...] | list[float]) -> dict[str, float]:
    """Map a decision vector ζ onto the FMU's gain variables."""
    if len(gains) != len(GAIN_NAMES):
        raise ValueError(f"expected {len(GAIN_NAMES)} gains, got {len(gains)}")
    return dict(zip(GAIN_NAMES, (float(g) for g in gains)))
