"""Reading driveline layouts (``config/drivelines/*.yaml``) into :class:`Layout` data.

Every error names the file, the element and the field, and says what was expected. The schema
is documented in the README ("Layout files"); in short::

    name: open_real
    description: ...
    source: thesis §3.2.1
    shafts:   {NAME: {inertia: kg*m^2, damping: N*m*s/rad, speed: rad/s}, ...}
    elements: {NAME: {type: gear|chain|joint|differential|planetary|worm_gear|speed_source|
                             clutch|brake|viscous_coupling|torque_source|torque_actuator, ...}}
    ports:    {input: SHAFT, front: SHAFT, rear: SHAFT, ...}
    actuators: {NAME: {kind: pressure|force|torque, min: ..., max: ..., default: ...,
                       dead_time: s, time_constant: s, rate_limit: units/s,
                       release_time_constant: s (the lag while the output falls; τ if absent)}}
    modes:    {MODE: {ACTUATOR: value | on | off}}
    default_mode: MODE
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from awd_plant.physics.yaml_io import ConfigError, read_yaml

from . import units as u
from .elements import (
    Actuator,
    ActuatorPressure,
    BevelDifferential,
    Clutch,
    ClutchFriction,
    ConstantPressure,
    Element,
    GearPair,
    Layout,
    Planetary,
    PressureLaw,
    RigidJoint,
    Shaft,
    SpeedSource,
    TorqueActuator,
    TorqueSensingPressure,
    TorqueSource,
    TorsionalSpring,
    ViscousCoupling,
    WormGear,
)

GROUND = "ground"
_MISSING = object()


LayoutError = ConfigError  # the one configuration error (yaml_io.py)


class Fields:
    """Reads the fields of one mapping, converting units and checking ranges and names; every
    error names the file, the element (or section) and the field."""

    def __init__(self, data: object, source: str, element: str | None, context: str,
                 shafts: Mapping[str, Shaft] | None = None) -> None:
        self.source = source
        self.element = element
        self.context = context
        if not isinstance(data, Mapping):
            raise LayoutError(source, f"{context} must be a mapping, got {_kind(data)}", element)
        self.data = dict(data)
        self.shafts = shafts or {}
        self.used: set[str] = set()

    def error(self, key: str, message: str) -> LayoutError:
        return LayoutError(self.source, message, self.element, key)

    def has(self, key: str) -> bool:
        return key in self.data

    def raw(self, key: str, default: Any = _MISSING) -> Any:
        self.used.add(key)
        if key not in self.data:
            if default is _MISSING:
                raise self.error(key, f"missing (required by {self.context})")
            return default
        return self.data[key]

    def number(self, key: str, dim: u.Dimension, default: Any = _MISSING, *,
               lo: float | None = None, hi: float | None = None,
               lo_open: bool = False) -> float:
        value = self.raw(key, default)
        try:
            x = u.to_si(value, dim)
        except u.UnitError as exc:
            raise self.error(key, str(exc)) from None
        low_fail = lo is not None and (x <= lo if lo_open else x < lo)
        if low_fail or (hi is not None and x > hi):
            bracket = "(" if lo_open else "["
            lo_txt = "-inf" if lo is None else f"{lo:g}"
            hi_txt = "inf" if hi is None else f"{hi:g}"
            raise self.error(key, f"expected a value in {bracket}{lo_txt}, {hi_txt}]{dim.unit}, "
                                  f"got {u.short(value)}")
        return x

    def integer(self, key: str, default: Any = _MISSING, *, lo: int) -> int:
        value = self.raw(key, default)
        if isinstance(value, bool) or not isinstance(value, int) or value < lo:
            raise self.error(key, f"expected an integer ≥ {lo}, got {u.short(value)}")
        return value

    def text(self, key: str, default: Any = _MISSING, choices: tuple[str, ...] | None = None
             ) -> str:
        value = self.raw(key, default)
        if not isinstance(value, str):
            raise self.error(key, f"expected a text value, got {_kind(value)} {u.short(value)}")
        if choices is not None and value not in choices:
            raise self.error(key, f"expected one of {', '.join(choices)}, got {u.short(value)}")
        return value

    def flag(self, key: str, default: Any = _MISSING) -> bool:
        """A yes/no field: YAML's true or false only (never a truthy string or number)."""
        value = self.raw(key, default)
        if not isinstance(value, bool):
            raise self.error(key, f"expected true or false, got {_kind(value)} "
                                  f"{u.short(value)}")
        return value

    def section(self, key: str, context: str, default: Any = None) -> Fields:
        """The mapping under ``key`` (absent or empty: ``default``, or no fields) as Fields
        named ``<element>.<key>``."""
        value = self.raw(key, default)
        element = key if self.element is None else f"{self.element}.{key}"
        return Fields({} if value is None else value, self.source, element, context,
                      self.shafts)

    def names(self, key: str, context: str) -> dict[str, Any]:
        """The mapping under ``key`` (absent: empty) whose keys are names: text values."""
        value = self.raw(key, None)
        if value is None:
            return {}
        if not isinstance(value, Mapping):
            raise self.error(key, f"expected a mapping of {context}, got {_kind(value)} "
                                  f"{u.short(value)}")
        for name in value:
            if not isinstance(name, str) or not name:
                raise self.error(key, f"expected names (text) as the keys of {context}, got "
                                      f"{u.short(name)}")
        return dict(value)

    def shaft(self, key: str, *, ground: bool = False, default: Any = _MISSING) -> str | None:
        name = self.raw(key, default)
        if name is None and default is None:
            return None
        if ground and name == GROUND:
            return None
        if not isinstance(name, str) or name not in self.shafts:
            known = ", ".join(sorted(self.shafts))
            extra = f" or '{GROUND}'" if ground else ""
            raise self.error(key, f"unknown shaft {u.short(name)}: expected one of "
                                  f"{known}{extra}")
        return name

    def finish(self) -> None:
        unknown = sorted(set(self.data) - self.used)
        if unknown:
            raise self.error(unknown[0], f"unknown key in {self.context}; "
                                         f"expected one of {', '.join(sorted(self.used))}")


def _kind(value: object) -> str:
    return "nothing" if value is None else type(value).__name__


# --- element readers ----------------------------------------------------------------------

def _efficiency(f: Fields, key: str = "efficiency") -> float:
    return f.number(key, u.DIMENSIONLESS, 1.0, lo=0.0, hi=1.0, lo_open=True)


def _ratio(f: Fields, *, teeth_key: str = "teeth", ratio_key: str = "ratio") -> float:
    """ω_a/ω_b from ``teeth: [z_a, z_b]`` (ratio z_b/z_a) or directly from ``ratio``."""
    if f.has(teeth_key) == f.has(ratio_key):
        raise f.error(ratio_key, f"give exactly one of '{teeth_key}' and '{ratio_key}'")
    if f.has(ratio_key):
        return f.number(ratio_key, u.DIMENSIONLESS, lo=0.0, lo_open=True)
    teeth = f.raw(teeth_key)
    if (not isinstance(teeth, list) or len(teeth) != 2
            or not all(isinstance(z, int | float) and not isinstance(z, bool) and z > 0
                       for z in teeth)):
        raise f.error(teeth_key, f"expected two positive tooth counts [z_a, z_b], got {teeth!r}")
    return float(teeth[1]) / float(teeth[0])


def _distinct(f: Fields, *keys: str) -> None:
    names = [f.data.get(k) for k in keys if f.data.get(k) not in (None, GROUND)]
    if len(set(names)) != len(names):
        raise f.error(keys[-1], f"the shafts {', '.join(keys)} must be different, got {names}")


def _gear(name: str, f: Fields) -> GearPair:
    a, b = f.shaft("a"), f.shaft("b")
    _distinct(f, "a", "b")
    mesh = f.text("mesh", "external", ("external", "internal", "bevel"))
    ratio = _ratio(f)
    return GearPair(name, a, b, ratio, mesh == "external", _efficiency(f))


def _chain(name: str, f: Fields) -> GearPair:
    a, b = f.shaft("a"), f.shaft("b")
    _distinct(f, "a", "b")
    return GearPair(name, a, b, _ratio(f), False, _efficiency(f))


def _joint(name: str, f: Fields) -> RigidJoint:
    a, b = f.shaft("a"), f.shaft("b")
    _distinct(f, "a", "b")
    return RigidJoint(name, a, b)


def _differential(name: str, f: Fields) -> BevelDifferential:
    c, a, b = f.shaft("carrier"), f.shaft("a"), f.shaft("b")
    _distinct(f, "carrier", "a", "b")
    return BevelDifferential(name, c, a, b, _efficiency(f))


def _planetary(name: str, f: Fields) -> Planetary:
    s, r, c = f.shaft("sun"), f.shaft("ring"), f.shaft("carrier")
    _distinct(f, "sun", "ring", "carrier")
    sigma = _ratio(f, ratio_key="sigma")
    if sigma <= 1.0:
        raise f.error("sigma" if f.has("sigma") else "teeth",
                      "the ring must have more teeth than the sun (σ = z_r/z_s > 1), "
                      f"got {sigma:g}")
    return Planetary(name, s, r, c, sigma, _efficiency(f))


def _worm(name: str, f: Fields) -> WormGear:
    worm, gear = f.shaft("worm"), f.shaft("gear")
    carrier = f.shaft("carrier", default=None)
    _distinct(f, "worm", "gear", "carrier")
    hand = f.text("hand", "right", ("right", "left"))
    return WormGear(
        name, worm, gear, carrier,
        f.number("ratio", u.DIMENSIONLESS, lo=0.0, lo_open=True),
        1 if hand == "right" else -1,
        _efficiency(f, "efficiency_direct"),
        f.number("efficiency_inverse", u.DIMENSIONLESS, 1.0, lo=-1.0, hi=1.0),
    )


def _speed_source(name: str, f: Fields) -> SpeedSource:
    return SpeedSource(name, f.shaft("shaft"), f.text("input", name),
                       f.number("value", u.SPEED, 0.0))


def _torque_source(name: str, f: Fields) -> TorqueSource:
    return TorqueSource(name, f.shaft("shaft"), f.text("input", name),
                        f.number("value", u.TORQUE, 0.0))


def _torque_actuator(name: str, f: Fields) -> TorqueActuator:
    a, b = f.shaft("a"), f.shaft("b", ground=True, default=None)
    _distinct(f, "a", "b")
    return TorqueActuator(name, a, b, f.number("gain", u.DIMENSIONLESS, 1.0, lo=0.0,
                                                 lo_open=True), f.text("actuator"))


def _spring(name: str, f: Fields) -> TorsionalSpring:
    a, b = f.shaft("a"), f.shaft("b", ground=True, default=None)
    _distinct(f, "a", "b")
    return TorsionalSpring(name, a, b,
                           f.number("stiffness", u.ANGULAR_STIFFNESS, lo=0.0, lo_open=True),
                           f.number("damping", u.DAMPING, 0.0, lo=0.0))


def _viscous(name: str, f: Fields) -> ViscousCoupling:
    a, b = f.shaft("a"), f.shaft("b")
    _distinct(f, "a", "b")
    coeffs = f.raw("coefficients")
    if (not isinstance(coeffs, list) or not 1 <= len(coeffs) <= 5
            or not all(isinstance(c, int | float) and not isinstance(c, bool) and c >= 0
                       for c in coeffs)):
        raise f.error("coefficients", "expected 1 to 5 non-negative numbers [b1, ..., b5] "
                                      f"in N*m/(rad/s)^k, got {coeffs!r}")
    padded = [float(c) for c in coeffs] + [0.0] * (5 - len(coeffs))
    return ViscousCoupling(name, a, b, tuple(padded))  # type: ignore[arg-type]


def _friction(f: Fields) -> ClutchFriction:
    if f.has("outer_diameter") or f.has("inner_diameter"):
        ro = f.number("outer_diameter", u.LENGTH, lo=0.0, lo_open=True) / 2.0
        ri = f.number("inner_diameter", u.LENGTH, lo=0.0) / 2.0
        outer_key = "outer_diameter"
    else:
        ro = f.number("outer_radius", u.LENGTH, lo=0.0, lo_open=True)
        ri = f.number("inner_radius", u.LENGTH, lo=0.0)
        outer_key = "outer_radius"
    if ri >= ro:
        raise f.error(outer_key, f"the outer size must exceed the inner one, got r_o = {ro:g} m, "
                                 f"r_i = {ri:g} m")
    mu_k = f.number("mu_kinetic", u.DIMENSIONLESS, lo=0.0, lo_open=True, hi=2.0)
    mu_s = f.number("mu_static", u.DIMENSIONLESS, lo=0.0, lo_open=True, hi=2.0)
    if mu_s < mu_k:
        raise f.error("mu_static", f"static friction must be ≥ kinetic ({mu_k:g}), got {mu_s:g}")
    return ClutchFriction(
        outer_radius=ro, inner_radius=ri, surfaces=f.integer("surfaces", lo=1),
        piston_area=f.number("piston_area", u.AREA, lo=0.0, lo_open=True),
        mu_kinetic=mu_k, mu_static=mu_s,
        threshold_pressure=f.number("threshold_pressure", u.PRESSURE, 0.0, lo=0.0),
        derating=f.number("derating", u.DIMENSIONLESS, 1.0, lo=0.0, lo_open=True, hi=1.0),
        viscous_drag=f.number("viscous_drag", u.DAMPING, 0.0, lo=0.0),
    )


def _pressure_law(f: Fields) -> PressureLaw:
    p = Fields(f.raw("pressure"), f.source, f.element, "pressure", f.shafts)
    law = p.text("law", choices=("actuator", "constant", "torque_sensing"))
    result: PressureLaw
    if law == "actuator":
        result = ActuatorPressure(p.text("actuator"))
    elif law == "constant":
        result = ConstantPressure(p.number("value", u.PRESSURE, lo=0.0))
    else:
        result = TorqueSensingPressure(
            preload=p.number("preload", u.PRESSURE, lo=0.0),
            gain=p.number("gain", u.PRESSURE_PER_TORQUE, lo=0.0),
            element=p.text("element"),
            shaft=p.shaft("shaft"),
            lag=p.number("lag", u.TIME, 0.0, lo=0.0),
        )
    try:
        p.finish()
    except LayoutError as exc:
        raise LayoutError(f.source, exc.message, f.element, f"pressure.{exc.field}") from None
    return result


def _clutch(name: str, f: Fields) -> Clutch:
    a, b = f.shaft("a"), f.shaft("b", ground=True)
    _distinct(f, "a", "b")
    return Clutch(name, a, b, _friction(f), _pressure_law(f))


def _brake(name: str, f: Fields) -> Clutch:
    return Clutch(name, f.shaft("shaft"), None, _friction(f), _pressure_law(f))


_READERS: dict[str, Callable[[str, Fields], Element]] = {
    "gear": _gear,
    "chain": _chain,
    "joint": _joint,
    "differential": _differential,
    "planetary": _planetary,
    "worm_gear": _worm,
    "speed_source": _speed_source,
    "torque_source": _torque_source,
    "torque_actuator": _torque_actuator,
    "spring": _spring,
    "viscous_coupling": _viscous,
    "clutch": _clutch,
    "brake": _brake,
}

_ACTUATOR_DIMS = {"pressure": u.PRESSURE, "force": u.FORCE, "torque": u.TORQUE}
_TOP_KEYS = ("name", "description", "source", "shafts", "elements", "axles", "ports",
             "actuators", "modes", "default_mode", "meta")
_WHEELS = {"front": ("wheel_fl", "wheel_fr"), "rear": ("wheel_rl", "wheel_rr")}


def _expand_axles(top: Fields) -> tuple[dict, dict, dict]:
    """Expand ``axles: {front|rear: {...}}`` into shafts, elements and wheel ports.

    Each axle is a final drive (bevel pinion/crown, ``ratio`` = ω_input/ω_carrier, efficiency)
    and a differential (open bevel, or ``locked``: a spool) driving the two wheel shafts
    ``wheel_<axle><l|r>``; ``driven: false`` gives the free-rolling wheel shafts alone. The
    expansion is data: the generated parts are ordinary elements.
    """
    raw = top.names("axles", "axles (front and/or rear)")
    shafts: dict[str, dict] = {}
    elements: dict[str, dict] = {}
    ports: dict[str, str] = {}
    for axle, spec in raw.items():
        if axle not in _WHEELS:
            raise top.error(f"axles.{axle}", "unknown axle: expected front or rear")
        f = Fields(spec, top.source, f"axles.{axle}", "an axle")
        left, right = _WHEELS[axle]
        carrier = f"{axle}_axle"
        wheel_j = f.raw("wheel_inertia", 1.0)
        shafts[left] = {"inertia": wheel_j}
        shafts[right] = {"inertia": wheel_j}
        ports[left], ports[right] = left, right
        if not f.flag("driven", True):  # free-rolling wheels, no final drive
            f.finish()
            continue
        shafts[carrier] = {"inertia": f.raw("carrier_inertia", 0.05)}
        elements[f"{axle}_final_drive"] = {
            "type": "gear", "mesh": "bevel", "a": f.text("input"), "b": carrier,
            "ratio": f.raw("ratio"), "efficiency": f.raw("efficiency", 1.0)}
        kind = f.text("differential", "open", ("open", "locked"))
        if kind == "open":
            elements[f"{axle}_diff"] = {
                "type": "differential", "carrier": carrier, "a": left, "b": right,
                "efficiency": f.raw("diff_efficiency", 1.0)}
        else:
            elements[f"{axle}_spool_l"] = {"type": "joint", "a": carrier, "b": left}
            elements[f"{axle}_spool_r"] = {"type": "joint", "a": carrier, "b": right}
        f.finish()
    return shafts, elements, ports


def _merged(top: Fields, key: str, extra: dict) -> None:
    """Add generated entries to ``top.data[key]``, refusing name clashes."""
    base = top.data.get(key)
    if not extra:
        return
    if base is not None and not isinstance(base, Mapping):
        return  # the reader of ``key`` reports the type error
    merged = dict(base or {})
    for name, spec in extra.items():
        if name in merged:
            raise top.error(f"{key}.{name}", "clashes with a name generated by 'axles'")
        merged[name] = spec
    top.data[key] = merged


# --- the layout ---------------------------------------------------------------------------

def load_layout(path: str | Path) -> Layout:
    """Read and validate a layout file."""
    path = Path(path)
    data = read_yaml(path)
    return layout_from_dict(data, source=str(path), default_name=path.stem)


def layout_from_dict(data: object, source: str = "<dict>", default_name: str = "layout"
                     ) -> Layout:
    """Build and validate a layout from a mapping of the file schema."""
    top = Fields(data, source, None, "a layout")
    unknown = sorted(set(top.data) - set(_TOP_KEYS))
    if unknown:
        raise top.error(unknown[0], f"unknown top-level key; expected one of "
                                    f"{', '.join(_TOP_KEYS)}")
    axle_shafts, axle_elements, axle_ports = _expand_axles(top)
    _merged(top, "shafts", axle_shafts)
    _merged(top, "elements", axle_elements)
    _merged(top, "ports", axle_ports)
    shafts = _read_shafts(top)
    elements = _read_elements(top, shafts)
    actuators = _read_actuators(top)
    _check_references(top, elements, actuators)
    ports = _read_ports(top, shafts)
    modes = _read_modes(top, actuators)
    default_mode = top.text("default_mode") if top.has("default_mode") else None
    if default_mode is not None and default_mode not in modes:
        raise top.error("default_mode", f"unknown mode {u.short(default_mode)}: expected one "
                                        f"of {', '.join(modes) or '(no modes defined)'}")
    meta = top.names("meta", "notes")
    layout = Layout(
        name=top.text("name", default_name),
        description=top.text("description", ""),
        reference=top.text("source", ""),
        file=source,
        shafts=tuple(shafts.values()),
        elements=tuple(elements),
        ports=ports,
        actuators=actuators,
        modes=modes,
        default_mode=default_mode,
        meta=meta,
    )
    return layout


def _read_shafts(top: Fields) -> dict[str, Shaft]:
    top.raw("shafts")  # required
    raw = top.names("shafts", "shaft names to parameters")
    if not raw:
        raise top.error("shafts", "expected a non-empty mapping of shaft names to parameters")
    shafts: dict[str, Shaft] = {}
    for name, spec in raw.items():
        if name == GROUND:
            raise LayoutError(top.source, f"'{GROUND}' is reserved for the housing", str(name))
        f = Fields(spec, top.source, str(name), "a shaft")
        shafts[str(name)] = Shaft(
            str(name),
            inertia=f.number("inertia", u.INERTIA, lo=0.0, lo_open=True),
            damping=f.number("damping", u.DAMPING, 0.0, lo=0.0),
            speed=f.number("speed", u.SPEED, 0.0),
        )
        f.finish()
    return shafts


def _read_elements(top: Fields, shafts: dict[str, Shaft]) -> list[Element]:
    top.raw("elements")  # required
    raw = top.names("elements", "element names to parameters")
    if not raw:
        raise top.error("elements", "expected a non-empty mapping of element names to parameters")
    elements: list[Element] = []
    for key, spec in raw.items():
        name = str(key)
        if name in shafts:
            raise LayoutError(top.source, "an element may not share a shaft's name", name)
        f = Fields(spec, top.source, name, "an element", shafts)
        kind = f.text("type", choices=tuple(_READERS))
        f.context = f"a {kind} element"
        elements.append(_READERS[kind](name, f))
        f.finish()
    return elements


def _read_actuators(top: Fields) -> dict[str, Actuator]:
    raw = top.names("actuators", "actuator names to parameters")
    out: dict[str, Actuator] = {}
    for name, spec in raw.items():
        f = Fields(spec, top.source, f"actuator {name}", "an actuator")
        kind = f.text("kind", choices=tuple(_ACTUATOR_DIMS))
        dim = _ACTUATOR_DIMS[kind]
        lo = f.number("min", dim, 0.0)
        hi = f.number("max", dim, lo=lo, lo_open=True)
        default = f.number("default", dim, max(lo, 0.0) if lo <= 0.0 <= hi else lo, lo=lo, hi=hi)
        if kind != "torque" and lo < 0.0:
            raise f.error("min", f"a {kind} cannot be negative, got {lo:g} {dim.si}")
        out[str(name)] = Actuator(
            str(name), kind, lo, hi, default,
            dead_time=f.number("dead_time", u.TIME, 0.0, lo=0.0, hi=1.0),
            time_constant=f.number("time_constant", u.TIME, 0.0, lo=0.0, hi=10.0),
            rate_limit=f.number("rate_limit", u.DIMENSIONLESS, 0.0, lo=0.0),
            release_time_constant=(f.number("release_time_constant", u.TIME, lo=0.0, hi=10.0)
                                   if f.has("release_time_constant") else None))
        f.finish()
    return out


def _check_references(top: Fields, elements: list[Element],
                      actuators: dict[str, Actuator]) -> None:
    names = {e.name: e for e in elements}
    used: set[str] = set()
    for e in elements:
        wanted: tuple[str, tuple[str, ...]] | None = None
        if isinstance(e, Clutch) and isinstance(e.pressure, ActuatorPressure):
            wanted, field = (e.pressure.actuator, ("pressure", "force")), "pressure.actuator"
        elif isinstance(e, TorqueActuator):
            wanted, field = (e.actuator, ("torque",)), "actuator"
        if isinstance(e, Clutch) and isinstance(e.pressure, TorqueSensingPressure):
            law = e.pressure
            sensed = names.get(law.element)
            if sensed is None or not hasattr(sensed, "rows"):
                raise LayoutError(top.source, f"unknown constraint element {law.element!r} to "
                                  "sense the torque of", e.name, "pressure.element")
            shafts_of = {s for row in sensed.rows() for s in (*row.port_a, *row.port_b)}
            if law.shaft not in shafts_of:
                raise LayoutError(top.source, f"element {law.element!r} does not act on shaft "
                                  f"{law.shaft!r} (it acts on {', '.join(sorted(shafts_of))})",
                                  e.name, "pressure.shaft")
        if wanted is None:
            continue
        act = actuators.get(wanted[0])
        if act is None:
            raise LayoutError(top.source, f"unknown actuator {wanted[0]!r}: declare it under "
                              f"'actuators' (known: {', '.join(actuators) or 'none'})",
                              e.name, field)
        if act.kind not in wanted[1]:
            raise LayoutError(top.source, f"actuator {wanted[0]!r} is a {act.kind} actuator, "
                              f"this element needs a {' or '.join(wanted[1])} one", e.name, field)
        used.add(act.name)
    unused = sorted(set(actuators) - used)
    if unused:
        raise LayoutError(top.source, "declared but not used by any element",
                          f"actuator {unused[0]}")


def _read_ports(top: Fields, shafts: dict[str, Shaft]) -> dict[str, str]:
    ports = Fields(top.names("ports", "port names to shaft names"), top.source, "ports",
                   "the ports", shafts)
    out = {port: str(ports.shaft(port)) for port in ports.data}
    ports.finish()
    return out


def _read_modes(top: Fields, actuators: dict[str, Actuator]) -> dict[str, dict[str, float]]:
    modes: dict[str, dict[str, float]] = {}
    for mode, commands in top.names("modes", "mode names to actuator commands").items():
        f = Fields({} if commands is None else commands, top.source, f"mode {mode}", "a mode")
        values: dict[str, float] = {}
        for act_name in list(f.data):
            act = actuators.get(act_name)
            if act is None:
                raise f.error(act_name, f"unknown actuator: expected one of "
                                        f"{', '.join(actuators) or '(none declared)'}")
            value = f.raw(act_name)
            if value is True or value == "on":
                values[act_name] = act.maximum
            elif value is False or value == "off":
                values[act_name] = act.minimum
            else:
                values[act_name] = f.number(act_name, _ACTUATOR_DIMS[act.kind], lo=act.minimum,
                                            hi=act.maximum)
        modes[str(mode)] = values
    return modes
