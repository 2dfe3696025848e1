"""Composing layouts in code: an engine and gearbox in front of a layout's input.

The vehicle (and the benchmark) need the whole driveline as one network; this adds the parts as
data, so the solver sees an ordinary layout.
"""

from __future__ import annotations

from dataclasses import replace

from .elements import GearPair, Layout, Shaft, TorqueSource


def with_powertrain(layout: Layout, *, engine_inertia: float = 0.2, gearbox_ratio: float = 2.0,
                    gearbox_efficiency: float = 0.99) -> Layout:
    """Prepend an engine shaft and a fixed-ratio gearbox to the layout's ``input`` port.

    Adds the shaft ``engine`` (crankshaft + flywheel), the gear pair ``gearbox`` (ratio =
    ω_engine/ω_input, same sense) and the torque source ``engine_torque`` on the crankshaft.
    Defaults: thesis §3.1 engine inertia 0.2 kg·m², Table 4.1.1 gearbox 2 at 99 %.
    """
    if "input" not in layout.ports:
        raise ValueError(f"layout {layout.name!r} has no 'input' port to drive")
    engine = Shaft("engine", engine_inertia)
    gearbox = GearPair("gearbox", "engine", layout.ports["input"], gearbox_ratio, False,
                       gearbox_efficiency)
    source = TorqueSource("engine_torque", "engine", "engine_torque")
    return replace(layout, shafts=(engine, *layout.shafts),
                   elements=(gearbox, *layout.elements, source),
                   ports={**layout.ports, "engine": "engine"})


def with_wheel_loads(layout: Layout) -> Layout:
    """Add a torque source ``load_<wheel>`` on every wheel port (tyre reaction torques)."""
    wheels = [p for p in layout.ports if p.startswith("wheel_")]
    loads = tuple(TorqueSource(f"load_{w[6:]}", layout.ports[w], f"load_{w[6:]}")
                  for w in wheels)
    return replace(layout, elements=layout.elements + loads)
