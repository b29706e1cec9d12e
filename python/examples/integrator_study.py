"""What the Euler step costs: every scheme with fixed gains of the three scenarios, run through
the Co-Simulation FMU (its explicit Euler at step_size) and through the Model Exchange FMU
under fmpy's CVODE (relative tolerance 1e-8, the controller still sampled at step_size), side
by side: settling time, peak torques, and whether each keeps the torque limit. Writes the
Markdown table of study/INTEGRATOR.md ("The integrator") to stdout.

    python python/examples/integrator_study.py > study/INTEGRATOR.md
"""

from __future__ import annotations

import sys

from wmr_fmu.fmu import WmrFmu, final_metrics, locate_fmu
from wmr_fmu.scenarios import PAPER_GAINS, SCENARIOS, gains_parameters
from wmr_fmu.tuner import scenario_parameters

# The paper's optimal scheme 1 gains (study/src/paper.rs, `scheme1_gains`).
SCHEME1 = {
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


def schemes(scenario: str) -> list[tuple[str, str, tuple[float, ...]]]:
    return [
        ("backstepping", "backstepping", PAPER_GAINS),
        ("sliding mode", "sliding_mode", PAPER_GAINS),
        ("model-based, default gains", "model_based", PAPER_GAINS),
        ("model-based, paper's scheme 1", "model_based", SCHEME1[scenario]),
    ]


def main() -> int:
    with WmrFmu(locate_fmu(None)) as fmu:
        print(
            "| scenario | scheme | t_s CS (s) | t_s CVODE (s) | Δt_s (s) "
            "| τ1 peak CS / CVODE (N·m) | τ2 peak CS / CVODE (N·m) | limit (N·m) "
            "| keeps it: CS / CVODE |"
        )
        print("|---|---|---|---|---|---|---|---|---|")
        for name, scenario in SCENARIOS.items():
            for label, controller, gains in schemes(name):
                parameters = {
                    **scenario_parameters(scenario, controller),
                    **gains_parameters(gains),
                }
                cs = final_metrics(fmu.simulate(parameters, fmu.step_size))
                me = final_metrics(fmu.simulate_model_exchange(parameters, "cvode"))
                keeps = [
                    "yes" if not m["metrics.torque_limit_exceeded"] else "no" for m in (cs, me)
                ]
                ts = (cs["metrics.settling_time"], me["metrics.settling_time"])
                print(
                    f"| {name} | {label} | {ts[0]:.3f} | {ts[1]:.3f} | {ts[1] - ts[0]:+.3f} "
                    f"| {cs['metrics.tau1_max']:.4f} / {me['metrics.tau1_max']:.4f} "
                    f"| {cs['metrics.tau2_max']:.4f} / {me['metrics.tau2_max']:.4f} "
                    f"| {scenario.tau_max:g} | {keeps[0]} / {keeps[1]} |",
                    flush=True,
                )
    return 0


if __name__ == "__main__":
    sys.exit(main())
