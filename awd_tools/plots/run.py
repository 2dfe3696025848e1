"""The PNG summary written beside a run's bag: speed, acceleration, wheel slips, yaw rate."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes

from awd_plant.runner.series import RunSeries

from . import save_new

# the smallest y span each panel shows, in its own unit: a straight run's yaw rate of 1e-14
# rad/s is drawn as the zero it is, not magnified into rounding noise
MIN_SPAN = {"speed": 2.0, "accel": 0.5, "yaw_rate": 0.05, "slip": 0.02, "torque": 10.0}


def physical_scale(ax: Axes, quantity: str) -> None:
    """Widen the axis's y range to at least MIN_SPAN[quantity] about its data's middle."""
    low, high = ax.dataLim.y0, ax.dataLim.y1
    span = MIN_SPAN[quantity]
    if np.isfinite(low) and np.isfinite(high) and high - low < span:
        middle = 0.5 * (low + high)
        ax.set_ylim(middle - 0.5 * span, middle + 0.5 * span)


def plot_run(series: RunSeries, path: str | Path, title: str) -> None:
    t = np.array(series.t)
    slip = np.array(series.slip).reshape(-1, 4)
    fig, axes = plt.subplots(2, 2, figsize=(11, 6.5), sharex=True)
    axes[0, 0].plot(t, np.array(series.v) * 3.6)
    axes[0, 0].set(ylabel="speed [km/h]")
    axes[0, 1].plot(t, series.ax)
    axes[0, 1].set(ylabel="a_x (filtered) [m/s²]")
    for k, name in enumerate(("FL", "FR", "RL", "RR")):
        axes[1, 0].plot(t, slip[:, k], label=name)
    axes[1, 0].set(ylabel="slip ratio κ [-]", xlabel="t [s]", yscale="symlog")
    axes[1, 0].legend(ncol=4, fontsize=8)
    axes[1, 1].plot(t, series.yaw_rate)
    axes[1, 1].set(ylabel="yaw rate [rad/s]", xlabel="t [s]")
    for ax, quantity in zip(axes.flat, ("speed", "accel", "slip", "yaw_rate"), strict=True):
        ax.grid(True, alpha=0.3)
        if ax.get_yscale() == "linear":
            physical_scale(ax, quantity)
    fig.suptitle(title)
    fig.tight_layout()
    save_new(fig, path, dpi=100)


def plot_compare(runs: list[RunSeries], labels: list[str], path: str | Path) -> None:
    """Several runs overlaid: speed, front and rear mean slip, yaw rate, coupling torque."""
    fig, axes = plt.subplots(2, 2, figsize=(11, 6.5), sharex=True)
    for series, label in zip(runs, labels, strict=True):
        t = np.array(series.t)
        slip = np.array(series.slip).reshape(-1, 4)
        axes[0, 0].plot(t, np.array(series.v) * 3.6, label=label)
        axes[0, 1].plot(t, slip[:, :2].mean(axis=1), label=f"{label} front")
        axes[0, 1].plot(t, slip[:, 2:].mean(axis=1), "--", label=f"{label} rear")
        axes[1, 0].plot(t, series.yaw_rate, label=label)
        axes[1, 1].plot(t, series.coupling_torque, label=label)
    axes[0, 0].set(ylabel="speed [km/h]")
    axes[0, 1].set(ylabel="mean axle slip ratio [-]")
    axes[1, 0].set(ylabel="yaw rate [rad/s]", xlabel="time [s]")
    axes[1, 1].set(ylabel="coupling torque [N·m]", xlabel="time [s]")
    for ax, quantity in zip(axes.flat, ("speed", "slip", "yaw_rate", "torque"), strict=True):
        ax.grid(True, alpha=0.3)
        physical_scale(ax, quantity)
    axes[0, 0].legend(fontsize=8)
    axes[0, 1].legend(fontsize=7)
    fig.tight_layout()
    save_new(fig, path, dpi=100)
