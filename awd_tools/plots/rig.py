"""Figures of the differential rig, as thesis Figs. 3-17…3-26 (matplotlib, no display)."""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from awd_plant.physics.driveline.rig import RigResult

from . import save_new


def plot_rig(results: list[RigResult], path: str | Path, by: str) -> None:
    """``by``: "torque" → b and TBR vs input torque; "dw" → ΔT vs Δω; "split" → bars."""
    groups: dict[str, list[RigResult]] = defaultdict(list)
    for r in results:
        groups[r.layout].append(r)
    if by == "torque":
        fig, (ax_b, ax_t) = plt.subplots(1, 2, figsize=(11, 4.2))
        for name, group in groups.items():
            rs = sorted(group, key=lambda r: r.input_torque)
            x = [r.input_torque for r in rs]
            ax_b.plot(x, [r.b for r in rs], marker=".", label=name)
            ax_t.plot(x, [r.tbr if r.tbr is not None else float("nan") for r in rs],
                      marker=".", label=name)
        ax_b.set(xlabel="input torque [N·m]", ylabel="locking coefficient b [-]",
                 title=f"b vs input torque (Δω = {results[0].dw:g} rad/s)")
        ax_t.set(xlabel="input torque [N·m]", ylabel="TBR [-]", title="TBR vs input torque")
        for ax in (ax_b, ax_t):
            ax.grid(True, alpha=0.3)
            ax.legend()
    elif by == "dw":
        fig, ax = plt.subplots(figsize=(6.5, 4.2))
        for name, group in groups.items():
            rs = sorted(group, key=lambda r: r.dw)
            ax.plot([r.dw for r in rs], [r.torque_front - r.torque_rear for r in rs],
                    marker=".", label=name)
        ax.set(xlabel="Δω = ω_F − ω_R [rad/s]", ylabel="ΔT = T_F − T_R [N·m]",
               title=f"ΔT vs Δω (input torque {results[0].input_torque:g} N·m)")
        ax.grid(True, alpha=0.3)
        ax.legend()
    else:
        fig, ax = plt.subplots(figsize=(max(6.0, 0.7 * len(results)), 4.2))
        names = [r.layout for r in results]
        ax.bar(names, [r.torque_front for r in results], label="T_F")
        ax.bar(names, [r.torque_rear for r in results], bottom=[r.torque_front for r in results],
               label="T_R")
        ax.set(ylabel="torque [N·m]", title="front/rear torque on the rig")
        ax.tick_params(axis="x", rotation=45)
        ax.legend()
    fig.tight_layout()
    save_new(fig, path, dpi=110)
