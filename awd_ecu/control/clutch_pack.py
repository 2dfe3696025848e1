"""The ECU's model of the clutch pack it commands, read from the driveline layout file the
plant is built from, so ECU and plant share one kiss point and one capacity (pure).

The pack follows the plant's law (thesis eq. 3-6/3-7, awd_plant ClutchFriction):

    r_eff = 2/3·(r_o³ − r_i³)/(r_o² − r_i²),   T_k = D·μ_k·N·r_eff·A·P  for P ≥ P_kiss, else 0

so the inverse the strategies use is P(T) = max(T/(μ_k·N·r_eff·A), P_kiss) + ΔP for T > 0,
else 0 (ΔP = 5 kPa, 2 N·m on the haldex pack, so the lagging actuator crosses the kiss point):
below the kiss point's own torque T_kiss = μ_k·N·r_eff·A·P_kiss the pack gives 0 or T_kiss,
nothing between (D the layout's de-rating, 1 unless it says otherwise; radii or diameters as
the layout gives them). A calibration names it as ``{layout: <file, relative to the calibration>,
element: <the clutch's name>}``: the pack's reference layout, whose actuator driving the element
is kept with the pack (the ECU refuses to command another one: hang_on.py); lengths (m, cm,
mm), areas (m^2, cm^2, mm^2) and pressures (Pa, kPa, bar, MPa) are read as the layout writes
them.
"""

from __future__ import annotations

import contextlib
import copy
import functools
import math
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any

import yaml

# Pa above the pressure the law asks for: the actuator's first-order lag only approaches its
# command, so a command at the kiss point itself would leave the pack just short of it
KISS_MARGIN = 5000.0

_UNITS = {"length": {"m": 1.0, "cm": 1e-2, "mm": 1e-3},
          "area": {"m^2": 1.0, "cm^2": 1e-4, "mm^2": 1e-6},
          "pressure": {"Pa": 1.0, "kPa": 1e3, "bar": 1e5, "MPa": 1e6},
          "number": {"": 1.0}}


@dataclass(frozen=True)
class ClutchPack:
    mu_kinetic: float
    surfaces: float
    effective_radius: float  # m
    piston_area: float  # m²
    kiss_pressure: float  # Pa
    source: str = ""  # the layout file and element it was read from
    # the actuator that commands this pack in that layout (None: its pressure is not an
    # actuator's, e.g. a torque-sensing law), so that an ECU commanding another actuator knows
    # its calibration was made for another layout
    actuator: str | None = None

    @cached_property  # frozen: the product once (the inverse model divides by it every frame)
    def torque_per_pascal(self) -> float:
        """μ_k·N·r_eff·A, N·m/Pa."""
        return self.mu_kinetic * self.surfaces * self.effective_radius * self.piston_area

    @property
    def kiss_torque(self) -> float:
        """The torque at the kiss point, N·m (the least the engaged pack transmits)."""
        return self.torque_per_pascal * self.kiss_pressure

    def pressure(self, torque: float) -> float:
        """The apply pressure (Pa) for a clutch torque (N·m): module docstring."""
        if torque <= 0.0:
            return 0.0
        pressure, kiss = torque / self.torque_per_pascal, self.kiss_pressure
        # max(pressure, kiss) as a test (every frame: the builtin call costs more)
        return (kiss if kiss > pressure else pressure) + KISS_MARGIN


class ClutchPackError(ValueError):
    pass


MAX_BYTES = 1_000_000  # a calibration (or the layout it names) larger than this is not one


MAX_NODES = 100_000  # YAML nodes once aliases are expanded


class _Loader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):  # type: ignore[misc]
    """The safe subset, parsed and composed by libyaml's C parser when PyYAML has it (a
    layout in a millisecond or two instead of tens: the ECU reads one at every start, and a
    study starts thousands); a repeated key is refused."""

    def construct_mapping(self, node: Any, deep: bool = False) -> Any:
        """A mapping; a repeated key is refused (YAML forbids it; PyYAML keeps the last)."""
        seen: set[Any] = set()
        for key_node, _ in node.value:
            key = key_node.value if isinstance(key_node, yaml.ScalarNode) else None
            if key is not None and key != "<<":
                if key in seen:
                    raise yaml.MarkedYAMLError(problem=f"the key {key!r} is repeated",
                                               problem_mark=key_node.start_mark)
                seen.add(key)
        return super().construct_mapping(node, deep)


def expanded_size(root: yaml.Node) -> int:
    """The nodes under ``root`` with every alias expanded, without expanding them: the
    composer makes an alias the very node its anchor names, so each node's size is counted
    once and reused (linear in the document, however far its aliases would expand). An
    alias met inside its own anchor (a recursive document) counts 1, as it is built once.
    Stops at the first node past :data:`MAX_NODES` and returns its size."""
    sizes: dict[int, int] = {}
    ancestors: set[int] = set()  # open on the walk's path: an alias to one is a cycle
    stack: list[tuple[yaml.Node, bool]] = [(root, False)]
    while stack:
        node, closing = stack.pop()
        key = id(node)
        if isinstance(node, yaml.ScalarNode):
            sizes[key] = 1
        elif closing:
            ancestors.discard(key)
            sizes[key] = 1 + sum(sizes.get(id(c), 1) for c in _children(node))
            if sizes[key] > MAX_NODES:
                return sizes[key]
        elif key not in sizes and key not in ancestors:
            ancestors.add(key)
            stack.append((node, True))
            stack.extend((c, False) for c in _children(node))
    return sizes[id(root)]


def _children(node: yaml.Node) -> list[yaml.Node]:
    if isinstance(node, yaml.MappingNode):
        return [x for pair in node.value for x in pair]
    return list(node.value)


def read_yaml(path: Path) -> Any:
    """The document in the file ``path``: safe subset, aliases bounded, UTF-8, at most
    :data:`MAX_BYTES`; every failure a ValueError of one line naming the file."""
    try:
        with path.open("rb") as f:  # never more than the limit: /dev/zero has no size
            raw = f.read(MAX_BYTES + 1)
    except OSError as exc:
        raise ClutchPackError(f"{path}: cannot read: {exc.strerror}") from None
    if len(raw) > MAX_BYTES:
        raise ClutchPackError(f"{path}: expected a YAML file of at most {MAX_BYTES} bytes")
    try:
        return copy.deepcopy(_parsed(raw))  # a copy: the caller may change what it gets
    except UnicodeDecodeError as exc:
        raise ClutchPackError(f"{path}: expected UTF-8 text, got byte 0x{raw[exc.start]:02x} "
                              f"at offset {exc.start} (a binary file?)") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or str(exc)
        raise ClutchPackError(f"{path}: not valid YAML{where}: {problem}") from None
    except RecursionError:
        raise ClutchPackError(f"{path}: not a usable YAML file: nested too deeply") from None


@functools.lru_cache(maxsize=32)
def _parsed(raw: bytes) -> Any:
    """The document in a file's bytes, parsed once per content (a run reads its calibration and
    its layout's pack at every start: a study's worker thousands of times); keyed on the bytes
    themselves, so an edited file is read anew, and a refused one is refused again."""
    loader = _Loader(raw.decode("utf-8"))
    try:
        root = loader.get_single_node()
        if root is not None and expanded_size(root) > MAX_NODES:
            raise yaml.YAMLError(f"more than {MAX_NODES} nodes once its aliases are "
                                 "expanded (an alias bomb?)")
        return None if root is None else loader.construct_document(root)
    finally:
        loader.dispose()


def _quantity(value: Any, kind: str, where: str, lo: float, hi: float,
              lo_open: bool = False) -> float:
    """A finite quantity in SI, in [lo, hi] (``(lo, hi]`` with ``lo_open``)."""
    units = _UNITS[kind]
    text = repr(value)[:40]
    x = math.nan
    if isinstance(value, int | float) and not isinstance(value, bool):
        with contextlib.suppress(OverflowError):  # an int too large for a float: refused
            x = float(value)
    elif isinstance(value, str):
        number, _, unit = value.strip().partition(" ")
        if unit.strip() not in units:
            raise ClutchPackError(f"{where}: expected a {kind} in "
                                  f"{', '.join(u for u in units if u)}, got {text}")
        with contextlib.suppress(ValueError):  # not a number: x stays NaN, refused below
            x = float(number) * units[unit.strip()]
    if not (math.isfinite(x) and (x > lo if lo_open else x >= lo) and x <= hi):
        bracket = "(" if lo_open else "["
        raise ClutchPackError(f"{where}: expected a finite {kind} in {bracket}{lo:g}, {hi:g}] "
                              f"(SI), got {text}")
    return x


def read_clutch_pack(layout: Path, element: str) -> ClutchPack:
    """The pack of clutch ``element`` in the layout file ``layout``."""
    data = read_yaml(layout)
    elements = data.get("elements") if isinstance(data, dict) else None
    spec = elements.get(element) if isinstance(elements, dict) else None
    if not isinstance(spec, dict) or spec.get("type") != "clutch":
        raise ClutchPackError(f"{layout}: no clutch element {element[:40]!r}")
    where = f"{layout}: elements.{element}"
    if "outer_diameter" in spec or "inner_diameter" in spec:  # as the layout reader allows
        ro = _quantity(spec.get("outer_diameter"), "length", f"{where}.outer_diameter",
                       0.0, 2.0, lo_open=True) / 2.0
        ri = _quantity(spec.get("inner_diameter"), "length", f"{where}.inner_diameter",
                       0.0, 2.0) / 2.0
    else:
        ro = _quantity(spec.get("outer_radius"), "length", f"{where}.outer_radius", 0.0, 1.0,
                       lo_open=True)
        ri = _quantity(spec.get("inner_radius"), "length", f"{where}.inner_radius", 0.0, 1.0)
    if not ri < ro:
        raise ClutchPackError(f"{where}: expected 0 <= inner_radius < outer_radius")
    derating = _quantity(spec.get("derating", 1.0), "number", f"{where}.derating", 0.0, 1.0,
                         lo_open=True)
    law = spec.get("pressure")
    actuator = law.get("actuator") if isinstance(law, dict) and law.get("law") == "actuator" \
        else None
    return ClutchPack(
        # the worn-disc de-rating D scales the capacity as the plant's does
        mu_kinetic=derating * _quantity(spec.get("mu_kinetic"), "number",
                                        f"{where}.mu_kinetic", 0.0, 2.0, lo_open=True),
        surfaces=_quantity(spec.get("surfaces"), "number", f"{where}.surfaces", 1.0, 1000.0),
        effective_radius=2.0 / 3.0 * (ro**3 - ri**3) / (ro**2 - ri**2),
        piston_area=_quantity(spec.get("piston_area"), "area", f"{where}.piston_area", 1e-6,
                              1.0),
        kiss_pressure=_quantity(spec.get("threshold_pressure", 0.0), "pressure",
                                f"{where}.threshold_pressure", 0.0, 1e9),
        source=f"{layout}#{element}",
        actuator=str(actuator) if actuator is not None else None)
