"""The figure set of an analysed bag, after the thesis's Figs. 4-3…4-23 (seed 001 §4).

One PNG per quantity group, all against sim time t (s):

* ``powertrain.png``: engine speed (rpm) and engine brake torque (N·m);
* ``axles.png``: axle speeds (mean of the axle's wheel speeds, rad/s), axle drive torques
  (sum of the axle's hub torques, N·m) and the front share of the total drive torque;
* ``slips.png``: the slip ratio of each wheel, front and rear axle apart;
* ``vehicle.png``: vehicle speed (km/h) and longitudinal acceleration (m/s²);
* ``clutches.png`` (when the layout has clutches): each clutch's transmitted torque (N·m),
  slip speed Δω = ω_a − ω_b (rad/s) and friction power |T·Δω| (kW).

``plot_compare_driveline`` overlays several bags' driveline figures in one file: engine
speed, front and rear axle torques, and the front share of the drive torque.

Every file is new: the caller checks that none exists before any is written.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes

from . import save_new

FIGURES = ("powertrain.png", "axles.png", "slips.png", "vehicle.png", "clutches.png")
RPM_PER_RAD_S = 30.0 / np.pi


def figure_paths(directory: str | Path, columns: dict[str, np.ndarray]) -> list[Path]:
    """The files :func:`plot_analysis` writes for these columns."""
    names = [f for f in FIGURES if f != "clutches.png" or _clutches(columns)]
    return [Path(directory) / name for name in names]


def plot_analysis(columns: dict[str, np.ndarray], directory: str | Path,
                  title: str) -> list[Path]:
    """Write the figure set for the columns of :func:`awd_tools.bags.analysis.analyze`."""
    paths = figure_paths(directory, columns)
    t = columns["t"]
    for path in paths:
        draw = _DRAW[path.name]
        rows = 3 if path.name in ("axles.png", "clutches.png") else 2
        fig, axes = plt.subplots(rows, 1, figsize=(9, 2.4 * rows + 0.8), sharex=True)
        draw(axes, t, columns)
        for ax in axes:
            ax.grid(True, alpha=0.3)
        axes[-1].set(xlabel="t [s]")
        fig.suptitle(title)
        fig.tight_layout()
        save_new(fig, path, dpi=100)
    return paths


def _clutches(columns: dict[str, np.ndarray]) -> list[str]:
    return [name[len("clutch_"): -len("_torque")] for name in columns
            if name.startswith("clutch_") and name.endswith("_torque")]


def _powertrain(axes: list[Axes], t: np.ndarray, c: dict[str, np.ndarray]) -> None:
    nan = np.full_like(t, np.nan)  # a foreign bag without the engine entry: empty axes
    axes[0].plot(t, c.get("engine_speed", nan) * RPM_PER_RAD_S)
    axes[0].set(ylabel="engine speed [rpm]")
    axes[1].plot(t, c.get("engine_torque", nan))
    axes[1].set(ylabel="engine torque [N·m]")


def _axles(axes: list[Axes], t: np.ndarray, c: dict[str, np.ndarray]) -> None:
    front = c["torque_fl"] + c["torque_fr"]
    rear = c["torque_rl"] + c["torque_rr"]
    axes[0].plot(t, 0.5 * (c["omega_fl"] + c["omega_fr"]), label="front")
    axes[0].plot(t, 0.5 * (c["omega_rl"] + c["omega_rr"]), label="rear")
    axes[0].set(ylabel="axle speed [rad/s]")
    axes[0].legend(fontsize=8)
    axes[1].plot(t, front, label="front")
    axes[1].plot(t, rear, label="rear")
    axes[1].set(ylabel="axle torque [N·m]")
    axes[1].legend(fontsize=8)
    total = front + rear
    with np.errstate(invalid="ignore", divide="ignore"):
        share = np.where(np.abs(total) > 1.0, front / total, np.nan)  # undefined without drive
    axes[2].plot(t, share * 100.0)
    axes[2].set(ylabel="front share [%]", ylim=(-5, 105))


def _slips(axes: list[Axes], t: np.ndarray, c: dict[str, np.ndarray]) -> None:
    for ax, axle in zip(axes, ("front", "rear"), strict=True):
        for side in ("l", "r"):
            wheel = f"{axle[0]}{side}"
            ax.plot(t, c[f"slip_{wheel}"], label=wheel.upper())
        ax.set(ylabel=f"{axle} slip ratio [-]")
        peak = max(np.nanmax(np.abs(c[f"slip_{axle[0]}{side}"]), initial=0.0) for side in "lr")
        if peak > 2.0:
            ax.set_yscale("symlog", linthresh=0.1)  # spinning wheels: κ ≫ 1 beside κ ≈ 0.1
        ax.legend(fontsize=8)


def _vehicle(axes: list[Axes], t: np.ndarray, c: dict[str, np.ndarray]) -> None:
    axes[0].plot(t, np.hypot(c["vx"], c["vy"]) * 3.6)
    axes[0].set(ylabel="speed [km/h]")
    axes[1].plot(t, c["ax"])
    axes[1].set(ylabel="a_x [m/s²]")


def _clutch_axes(axes: list[Axes], t: np.ndarray, c: dict[str, np.ndarray]) -> None:
    for name in _clutches(c):
        torque, slip = c[f"clutch_{name}_torque"], c[f"clutch_{name}_slip"]
        axes[0].plot(t, torque, label=name)
        axes[1].plot(t, slip, label=name)
        axes[2].plot(t, np.abs(torque * slip) * 1e-3, label=name)
    axes[0].set(ylabel="clutch torque [N·m]")
    axes[1].set(ylabel="slip Δω [rad/s]")
    axes[2].set(ylabel="friction power [kW]")
    axes[0].legend(fontsize=8)


def plot_compare_driveline(runs: list[dict[str, np.ndarray]], labels: list[str],
                           path: str | Path) -> None:
    """Several runs' columns overlaid: engine speed, axle torques, front share of the drive."""
    fig, axes = plt.subplots(2, 2, figsize=(11, 6.5), sharex=True)
    for c, label in zip(runs, labels, strict=True):
        t = c["t"]
        front = c["torque_fl"] + c["torque_fr"]
        rear = c["torque_rl"] + c["torque_rr"]
        axes[0, 0].plot(t, c.get("engine_speed", np.full_like(t, np.nan)) * RPM_PER_RAD_S,
                        label=label)
        axes[0, 1].plot(t, front, label=label)
        axes[1, 0].plot(t, rear, label=label)
        total = front + rear
        with np.errstate(invalid="ignore", divide="ignore"):
            share = np.where(np.abs(total) > 1.0, front / total, np.nan)
        axes[1, 1].plot(t, share * 100.0, label=label)
    axes[0, 0].set(ylabel="engine speed [rpm]")
    axes[0, 1].set(ylabel="front axle torque [N·m]")
    axes[1, 0].set(ylabel="rear axle torque [N·m]", xlabel="t [s]")
    axes[1, 1].set(ylabel="front share [%]", xlabel="t [s]", ylim=(-5, 105))
    for ax in axes.flat:
        ax.grid(True, alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    fig.tight_layout()
    save_new(fig, path, dpi=100)


_DRAW = {"powertrain.png": _powertrain, "axles.png": _axles, "slips.png": _slips,
         "vehicle.png": _vehicle, "clutches.png": _clutch_axes}
