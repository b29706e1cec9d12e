"""What the Euler step costs: schemes run through the Co-Simulation FMU (its explicit Euler at
step_size) and through the Model Exchange FMU under fmpy's CVODE (relative tolerance 1e-8,
the controller still sampled at step_size), side by side: settling time, peak torques, and
whether each keeps the torque limit (docs/MODEL_EXCHANGE.md, study/INTEGRATOR.md).

The schemes are the fixed-gain ones of the three scenarios (the baselines, the default gains
and the paper's scheme 1 gains), or every row of a `wmr-study reproduce` summary
(`tables/summary.csv`: the tuned schemes with their gains), whose Co-Simulation figures the
run here must reproduce exactly.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

from .fmu import WmrFmu, final_metrics
from .scenarios import PAPER_GAINS, SCENARIOS, gains_parameters
from .tuner import scenario_parameters

#: The paper's optimal scheme 1 gains (MODEL.md §8; study/src/paper.rs).
PAPER_SCHEME1: dict[str, tuple[float, ...]] = {
    "circle": (
        2.662004181965706,
        8.846506030156295,
        11.49758173762747,
        0.329043268812957,
        1.551636615967679,
    ),
    "spiral": (
        3.686967461306886,
        7.96746438723441,
        9.931440380829557,
        0.491122644557975,
        2.044105956253549,
    ),
    "parabolic": (
        16.664718729426582,
        12.347534665360824,
        25.05424491961028,
        13.378510292167398,
        20.41544569504766,
    ),
}

#: The columns of the CSV `wmr-study reproduce` reads back ("The integrator" of its report).
COLUMNS = (
    "scenario",
    "scheme",
    "controller",
    "t_s_cs",
    "t_s_cvode",
    "settled_cs",
    "settled_cvode",
    "tau1_max_cs",
    "tau1_max_cvode",
    "tau2_max_cs",
    "tau2_max_cvode",
    "limit",
    "keeps_limit_cs",
    "keeps_limit_cvode",
)


@dataclass(frozen=True)
class Scheme:
    """One scheme of one scenario: its controller and, for the model-based one, its gains."""

    scenario: str
    name: str
    controller: str
    gains: tuple[float, ...] | None
    #: The settling time a Co-Simulation run of it must give (from a study's summary).
    expected_t_s: float | None = None


@dataclass(frozen=True)
class Comparison:
    scheme: Scheme
    limit: float
    cs: dict
    cvode: dict

    def row(self) -> dict[str, str]:
        def keeps(m: dict) -> str:
            return "false" if m["metrics.torque_limit_exceeded"] else "true"

        return {
            "scenario": self.scheme.scenario,
            "scheme": self.scheme.name,
            "controller": self.scheme.controller,
            "t_s_cs": repr(self.cs["metrics.settling_time"]),
            "t_s_cvode": repr(self.cvode["metrics.settling_time"]),
            "settled_cs": str(self.cs["metrics.settled"]).lower(),
            "settled_cvode": str(self.cvode["metrics.settled"]).lower(),
            "tau1_max_cs": repr(self.cs["metrics.tau1_max"]),
            "tau1_max_cvode": repr(self.cvode["metrics.tau1_max"]),
            "tau2_max_cs": repr(self.cs["metrics.tau2_max"]),
            "tau2_max_cvode": repr(self.cvode["metrics.tau2_max"]),
            "limit": repr(self.limit),
            "keeps_limit_cs": keeps(self.cs),
            "keeps_limit_cvode": keeps(self.cvode),
        }


def fixed_schemes() -> list[Scheme]:
    """The fixed-gain schemes of the three scenarios (study/INTEGRATOR.md's table)."""
    return [
        Scheme(scenario, name, controller, gains)
        for scenario in SCENARIOS
        for name, controller, gains in (
            ("backstepping", "backstepping", None),
            ("sliding_mode", "sliding_mode", None),
            ("model_based", "model_based", PAPER_GAINS),
            ("paper_scheme1_gains", "model_based", PAPER_SCHEME1[scenario]),
        )
    ]


class SummaryError(ValueError):
    """A study summary that cannot be read as schemes."""


def read_summary(path: Path) -> list[Scheme]:
    """Every row of a `wmr-study reproduce` summary (`tables/summary.csv`) as a scheme."""
    try:
        with path.open(newline="", encoding="utf-8") as file:
            rows = list(csv.DictReader(file))
    except OSError as exc:
        raise SummaryError(f"{path}: cannot read it ({exc.strerror or exc})") from None
    schemes = []
    for line, row in enumerate(rows, start=2):
        try:
            gains = tuple(float(row[k]) for k in ("k1", "k2", "k3", "rho1", "rho2"))
        except (KeyError, TypeError, ValueError):
            gains = None
        if row.get("scenario") not in SCENARIOS or not row.get("controller"):
            raise SummaryError(f"{path} line {line}: no scenario and controller of the study")
        if row["controller"] == "model_based" and gains is None:
            raise SummaryError(f"{path} line {line}: a model-based scheme without its gains")
        try:
            expected = float(row["t_s"])
        except (KeyError, TypeError, ValueError):
            raise SummaryError(f"{path} line {line}: no settling time t_s") from None
        schemes.append(Scheme(row["scenario"], row["scheme"], row["controller"], gains, expected))
    return schemes


def compare(fmu: WmrFmu, schemes: Iterable[Scheme]) -> list[Comparison]:
    """Each scheme through Co-Simulation and through Model Exchange under CVODE."""
    comparisons = []
    for scheme in schemes:
        scenario = SCENARIOS[scheme.scenario]
        parameters = scenario_parameters(scenario, scheme.controller)
        if scheme.gains is not None:
            parameters.update(gains_parameters(scheme.gains))
        cs = final_metrics(fmu.simulate(parameters, fmu.step_size))
        if scheme.expected_t_s is not None and cs["metrics.settling_time"] != scheme.expected_t_s:
            raise SummaryError(
                f"{scheme.scenario} {scheme.name}: this FMU's Co-Simulation run settles at "
                f"{cs['metrics.settling_time']!r} s, the summary says {scheme.expected_t_s!r} s"
            )
        cvode = final_metrics(fmu.simulate_model_exchange(parameters, "cvode"))
        comparisons.append(Comparison(scheme, scenario.tau_max, cs, cvode))
    return comparisons


def write_csv(comparisons: Sequence[Comparison], path: Path) -> None:
    with path.open("w", newline="", encoding="utf-8") as file:
        writer = csv.DictWriter(file, fieldnames=COLUMNS, lineterminator="\n")
        writer.writeheader()
        for comparison in comparisons:
            writer.writerow(comparison.row())


def markdown(comparisons: Sequence[Comparison]) -> list[str]:
    """The table as study/INTEGRATOR.md shows it."""
    lines = [
        "| scenario | scheme | t_s CS (s) | t_s CVODE (s) | Δt_s (s) | τ1 peak CS / CVODE (N·m) "
        "| τ2 peak CS / CVODE (N·m) | limit (N·m) | keeps it: CS / CVODE |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for c in comparisons:
        ts = (c.cs["metrics.settling_time"], c.cvode["metrics.settling_time"])
        keeps = ["no" if m["metrics.torque_limit_exceeded"] else "yes" for m in (c.cs, c.cvode)]
        lines.append(
            f"| {c.scheme.scenario} | {c.scheme.name} | {ts[0]:.3f} | {ts[1]:.3f} "
            f"| {ts[1] - ts[0]:+.3f} | {c.cs['metrics.tau1_max']:.4f} / "
            f"{c.cvode['metrics.tau1_max']:.4f} | {c.cs['metrics.tau2_max']:.4f} / "
            f"{c.cvode['metrics.tau2_max']:.4f} | {c.limit:g} | {keeps[0]} / {keeps[1]} |"
        )
    return lines


def headline(comparisons: Sequence[Comparison]) -> str:
    """How far the figures move and whether any verdict changes, in one sentence."""
    changed = [
        f"{c.scheme.scenario} {c.scheme.name}"
        for c in comparisons
        if c.cs["metrics.torque_limit_exceeded"] != c.cvode["metrics.torque_limit_exceeded"]
    ]
    moves = [c.cvode["metrics.settling_time"] - c.cs["metrics.settling_time"] for c in comparisons]
    torque = max(
        abs(c.cvode[k] / c.cs[k] - 1.0)
        for c in comparisons
        for k in ("metrics.tau1_max", "metrics.tau2_max")
        if c.cs[k] > 0 and math.isfinite(c.cs[k])
    )
    verdict = (
        "no scheme's torque-limit verdict changes"
        if not changed
        else "the torque-limit verdict changes for " + ", ".join(changed)
    )
    return (
        f"Under CVODE {verdict}; settling times move by {min(moves):+.3f} to {max(moves):+.3f} s "
        f"and peak torques by at most {100 * torque:.2f} %."
    )
