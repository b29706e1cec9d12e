"""Matplotlib figures of runs and tuning histories, written to image files.

Figures are built as bare `matplotlib.figure.Figure`s, never through pyplot, so no GUI
backend or global figure state is involved: `savefig` renders with Agg, which works headless
and inside worker processes.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from .optimizer import IterationRecord


def _errors_and_torques(
    axes: Sequence[Axes], runs: Mapping[str, np.ndarray], tau_limits: tuple[float, float] | None
) -> None:
    """Fill three axes: path, tracking errors, wheel torques of each labelled run."""
    path_ax, error_ax, torque_ax = axes
    for i, (label, run) in enumerate(runs.items()):
        colour = f"C{i}"
        if i == 0:
            path_ax.plot(run["xd"], run["yd"], "k--", lw=1, label="reference")
        path_ax.plot(run["x"], run["y"], color=colour, label=label)
        t = run["time"]
        for name, style in (("xe", "-"), ("ye", "--"), ("thetae", ":")):
            error_ax.plot(t, run[name], style, color=colour, label=f"{name} ({label})")
        torque_ax.plot(t, run["tau1"], "-", color=colour, label=f"tau1 ({label})")
        torque_ax.plot(t, run["tau2"], "--", color=colour, label=f"tau2 ({label})")
    if tau_limits is not None:
        for limit in sorted(set(tau_limits)):
            torque_ax.axhline(limit, color="r", lw=0.8)
            torque_ax.axhline(-limit, color="r", lw=0.8)
        # Deadbeat baselines command hundreds of N·m at t = 0; keep the limit band readable.
        torque_ax.set_ylim(-3 * max(tau_limits), 3 * max(tau_limits))
    path_ax.set(xlabel="x [m]", ylabel="y [m]", title="Path", aspect="equal")
    error_ax.set(xlabel="t [s]", ylabel="error [m, rad]", title="Tracking errors")
    torque_ax.set(xlabel="t [s]", ylabel="torque [N·m]", title="Wheel torques")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize="x-small")


def plot_runs(
    runs: Mapping[str, np.ndarray],
    out: str | Path,
    title: str,
    tau_limits: tuple[float, float] | None = None,
) -> None:
    """Path, errors and torques of one or more recorded runs (fmpy result arrays)."""
    fig = Figure(figsize=(15, 4.5), layout="constrained")
    axes = fig.subplots(1, 3)
    _errors_and_torques(axes, runs, tau_limits)
    fig.suptitle(title)
    fig.savefig(out, dpi=110)


def plot_tuning(
    log: Sequence[IterationRecord],
    runs: Mapping[str, np.ndarray],
    out: str | Path,
    title: str,
    tau_limits: tuple[float, float],
) -> None:
    """Convergence (J, t_s, torque ratios per iteration) above the runs before and after."""
    fig = Figure(figsize=(15, 8.5), layout="constrained")
    axes = fig.subplots(2, 3)
    it = [r.iteration for r in log]
    cost_ax, ratio_ax, gain_ax = axes[0]
    cost_ax.plot(it, [r.objective for r in log], "o-", ms=3, label="J")
    cost_ax.plot(it, [r.settling_time for r in log], "s--", ms=3, label="t_s")
    cost_ax.set(xlabel="iteration", ylabel="[s]", title="Objective")
    ratio_ax.plot(it, [r.r1 for r in log], "o-", ms=3, label="r1 = tau1_max / tau1m")
    ratio_ax.plot(it, [r.r2 for r in log], "s-", ms=3, label="r2 = tau2_max / tau2m")
    ratio_ax.axhline(1.0, color="r", lw=0.8)
    ratio_ax.set(xlabel="iteration", ylabel="ratio", title="Torque constraint")
    for j, name in enumerate(("k1", "k2", "k3", "rho1", "rho2")):
        gain_ax.semilogy(it, [r.zeta[j] for r in log], ".-", label=name)
    gain_ax.set(xlabel="iteration", ylabel="gain", title="Gains")
    for ax in axes[0]:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize="x-small")
    _errors_and_torques(axes[1], runs, tau_limits)
    fig.suptitle(title)
    fig.savefig(out, dpi=110)
