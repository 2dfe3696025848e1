"""The differential test rig of thesis Fig. 3-16, built from any layout.

The layout's ``input`` port is driven by a torque T_in (N·m) that ramps up and then holds; its
``front`` and ``rear`` ports are held at ω_m ± Δω/2 (Δω = ω_F − ω_R, rad/s). Everything is data
added to the layout (one torque source, two speed sources): the rig uses the same engine as
the vehicle. In steady state the multiplier of each speed source is the torque the coupling
delivers into that output.

Outputs (thesis §3.3): T_F, T_R; the split T_F : T_R in percent of T_F + T_R; the locking
coefficient b = |T_F − T_R| / (T_F + T_R), i.e. referred to the total axle torque (the torque
entering the differential after its input gear, thesis §3.3 "referred to the total axle torque";
it is what makes the thesis's OPDR b = 0.09 with ΔT = 23 N·m); TBR = max / min.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, replace

import numpy as np

from .elements import Layout, SpeedSource, TorqueSource
from .layout import LayoutError
from .network import Network

INPUT, FRONT, REAR = "rig_input", "rig_front", "rig_rear"


@dataclass(frozen=True)
class RigSettings:
    """How the rig runs: mean output speed ω_m (rad/s), step dt (s), torque ramp time and hold
    time (s); the torques are averaged over the last ``average`` seconds of the hold."""

    mean_speed: float = 50.0
    dt: float = 1e-3
    ramp: float = 0.1
    hold: float = 0.2
    average: float = 0.05


@dataclass(frozen=True)
class RigResult:
    layout: str
    input_torque: float
    dw: float
    torque_front: float
    torque_rear: float
    split_front_pct: float
    split_rear_pct: float
    b: float
    tbr: float | None
    mode: str | None
    commands: dict[str, float] = field(default_factory=dict)
    energy_residual: float = 0.0

    def as_dict(self) -> dict[str, object]:
        return asdict(self)


def rig_layout(layout: Layout) -> Layout:
    """The layout with the rig's torque source on ``input`` and speed sources on the outputs."""
    ports = layout.ports
    if "input" not in ports or not ({"front", "rear"} & set(ports)):
        raise LayoutError(layout.file,
                          "the rig needs the ports 'input' and at least one of 'front', 'rear'",
                          field="ports")
    extra: list[TorqueSource | SpeedSource] = [TorqueSource(INPUT, ports["input"], INPUT)]
    if "front" in ports:
        extra.append(SpeedSource(FRONT, ports["front"], FRONT))
    if "rear" in ports:
        extra.append(SpeedSource(REAR, ports["rear"], REAR))
    return replace(layout, elements=layout.elements + tuple(extra))


def prepare_rig(layout: Layout, dw: float, *, mode: str | None = None,
                commands: dict[str, float] | None = None,
                settings: RigSettings = RigSettings()) -> Network:
    """The rig's network with its outputs held at ω_m ± Δω/2 and the layout's mode and
    actuator commands applied; set ``rig_input`` and step it."""
    net = Network(rig_layout(layout))
    if mode is not None:
        net.set_mode(mode)
    for name, value in (commands or {}).items():
        net.set_command(name, value)
    held = {"front": settings.mean_speed + 0.5 * dw, "rear": settings.mean_speed - 0.5 * dw}
    start = {}
    for port, speed in held.items():
        if port in layout.ports:
            net.set_input(FRONT if port == "front" else REAR, speed)
            start[layout.ports[port]] = speed
    net.set_speeds(start)
    return net


def run_rig(layout: Layout, input_torque: float, dw: float, *, mode: str | None = None,
            commands: dict[str, float] | None = None,
            settings: RigSettings = RigSettings()) -> RigResult:
    """Run the rig to steady state and measure the split."""
    net = prepare_rig(layout, dw, mode=mode, commands=commands, settings=settings)
    has_front, has_rear = "front" in layout.ports, "rear" in layout.ports
    n_ramp = round(settings.ramp / settings.dt)
    n_hold = round(settings.hold / settings.dt)
    n_avg = max(1, round(settings.average / settings.dt))
    front, rear = [], []
    for k in range(n_ramp + n_hold):
        net.set_input(INPUT, input_torque * min(1.0, (k + 1) / max(n_ramp, 1)))
        net.step(settings.dt)
        if k >= n_ramp + n_hold - n_avg:
            front.append(net.multiplier(FRONT) if has_front else 0.0)
            rear.append(net.multiplier(REAR) if has_rear else 0.0)
    t_f, t_r = float(np.mean(front)), float(np.mean(rear))
    return _result(layout.name, input_torque, dw, t_f, t_r, mode, dict(net.commands),
                   net.ledger.relative_residual)


def _result(name: str, t_in: float, dw: float, t_f: float, t_r: float, mode: str | None,
            commands: dict[str, float], residual: float) -> RigResult:
    total = t_f + t_r
    split_f = 100.0 * t_f / total if total else math.nan
    b = abs(t_f - t_r) / abs(total) if total else math.nan
    lo, hi = sorted((abs(t_f), abs(t_r)))
    tbr = hi / lo if lo > 1e-9 and t_f * t_r > 0.0 else None
    return RigResult(name, t_in, dw, t_f, t_r, split_f, 100.0 - split_f, b, tbr, mode,
                     commands, residual)


def sweep(start: float, stop: float, count: int) -> list[float]:
    """``count`` evenly spaced values from start to stop inclusive."""
    if count < 1:
        raise ValueError(f"a sweep needs at least 1 point, got {count}")
    return [float(x) for x in np.linspace(start, stop, count)]
