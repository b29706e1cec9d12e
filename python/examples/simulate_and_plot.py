"""Simulate the WmrTracking FMU on one of the paper's scenarios and plot errors and torques.

Needs only fmpy and matplotlib, so it can be copied anywhere:

    python simulate_and_plot.py path/to/WmrTracking.fmu --scenario spiral --out spiral.png

The FMU's start values are the circle scenario with the paper's model-based controller;
a scenario changes only the reference velocities vd = vd0 + vd1·t, ωd = ωd0 + ωd1·t and
the torque limits.
"""

import argparse

from fmpy import read_model_description, simulate_fmu
from matplotlib.figure import Figure

SCENARIOS = {
    # name: (vd0, vd1, wd0, wd1, torque limit)
    "circle": (0.2, 0.0, 0.1, 0.0, 2.0),
    "spiral": (0.2, 0.001, 0.1, 0.008, 3.0),
    "parabolic": (0.2, 0.0, 0.01, 0.0, 56.0),
}
CONTROLLERS = {"backstepping": 1, "sliding_mode": 2, "model_based": 3}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("fmu", help="WmrTracking.fmu")
    parser.add_argument("--scenario", choices=SCENARIOS, default="circle")
    parser.add_argument("--controller", choices=CONTROLLERS, default="model_based")
    parser.add_argument("--out", default="run.png", help="PNG to write")
    args = parser.parse_args()

    vd0, vd1, wd0, wd1, tau_max = SCENARIOS[args.scenario]
    start_values = {
        "controller": CONTROLLERS[args.controller],  # an Enumeration: set as an integer
        "reference.vd0": vd0,
        "reference.vd1": vd1,
        "reference.wd0": wd0,
        "reference.wd1": wd1,
        "limits.tau1_max": tau_max,
        "limits.tau2_max": tau_max,
    }

    # The DefaultExperiment is 0..80 s; record every internal step (0.01 s).
    step = float(read_model_description(args.fmu).defaultExperiment.stepSize)
    result = simulate_fmu(
        args.fmu,
        start_values=start_values,
        output_interval=step,
        output=[
            "xe",
            "ye",
            "thetae",
            "tau1",
            "tau2",
            "metrics.settling_time",
            "metrics.tau1_max",
            "metrics.tau2_max",
        ],
    )

    # Metrics are running values: the last sample holds the figures of merit of the run.
    last = result[-1]
    print(
        f"settling time {last['metrics.settling_time']:.3f} s, peak torques "
        f"{last['metrics.tau1_max']:.3f} / {last['metrics.tau2_max']:.3f} N·m "
        f"(limit {tau_max} N·m)"
    )

    fig = Figure(figsize=(10, 7), layout="constrained")
    errors, torques = fig.subplots(2, 1, sharex=True)
    t = result["time"]
    for name in ("xe", "ye", "thetae"):
        errors.plot(t, result[name], label=name)
    errors.set(ylabel="tracking error [m, rad]", title=f"{args.scenario}, {args.controller}")
    for name in ("tau1", "tau2"):
        torques.plot(t, result[name], label=name)
    for limit in (tau_max, -tau_max):
        torques.axhline(limit, color="r", lw=0.8, ls="--")
    torques.set(xlabel="t [s]", ylabel="wheel torque [N·m]")
    for ax in (errors, torques):
        ax.grid(True, alpha=0.3)
        ax.legend()
    fig.savefig(args.out, dpi=110)  # Figure.savefig renders with Agg: no display needed
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
