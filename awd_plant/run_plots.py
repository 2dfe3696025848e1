"""The PNG summary written beside a run's bag: speed, acceleration, wheel slips, yaw rate."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from .headless import RunSeries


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
    for ax in axes.flat:
        ax.grid(True, alpha=0.3)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
