"""What the ``awd`` commands print: KPI tables (with a baseline's change in %), JSON without
non-finite numbers, and an error's text."""

from __future__ import annotations

import json
import math

_RUN_ONLY = ("wall_time", "real_time_factor", "bag", "plot", "refused_commands", "transport",
             "processes", "namespace", "frames", "published", "recorded", "energy")


def error_text(exc: Exception) -> str:
    """The error's text (a KeyError's without the quotes its str() adds)."""
    if isinstance(exc, KeyError) and exc.args:
        return str(exc.args[0])
    return str(exc)


def _flat(kpis: dict[str, object]) -> dict[str, object]:
    """A nested block (the energy ledger) as ``block.key`` lines."""
    out: dict[str, object] = {}
    for key, value in kpis.items():
        if isinstance(value, dict) and key not in {"published", "recorded"}:
            out.update({f"{key}.{k}": v for k, v in value.items()})
        else:
            out[key] = value
    return out


def kpi_table(kpis: dict[str, object], base: dict[str, object] | None) -> str:
    """One KPI per line; with a baseline, its value and the run's change against it in %."""
    kpis = _flat(kpis)
    base = None if base is None else _flat(base)
    width = max(len(k) for k in kpis)
    if base is None:
        return "\n".join(f"{key:<{width}}  {cell_text(value)}" for key, value in kpis.items())
    lines = [f"{'':<{width}}  {'run':>14}  {'baseline':>14}  {'change':>8}"]
    for key, value in kpis.items():
        other = base.get(key)
        if key in _RUN_ONLY or key.startswith("energy."):
            lines.append(f"{key:<{width}}  {value}")
            continue
        change = percent_change(value, other)
        lines.append(f"{key:<{width}}  {cell_text(value):>14}  {cell_text(other):>14}  {change:>8}")
    return "\n".join(lines)


def to_json(value: object, indent: int = 2) -> str:
    """JSON of ``value`` with every non-finite number as ``null`` (NaN and Infinity are not
    JSON)."""
    def clean(v: object) -> object:
        if isinstance(v, float) and not math.isfinite(v):
            return None
        if isinstance(v, dict):
            return {k: clean(x) for k, x in v.items()}
        if isinstance(v, list | tuple):
            return [clean(x) for x in v]
        return v

    return json.dumps(clean(value), indent=indent, allow_nan=False)


def percent_change(value: object, base: object) -> str:
    """The run's change against the baseline in %, where that means something: both numbers,
    and the baseline not near zero (at least 1 % of the run's magnitude; a KPI that the
    baseline car hardly has, like the slip of an undriven axle, shows ``n/a``)."""
    numbers = all(isinstance(x, int | float) and not isinstance(x, bool)
                  and math.isfinite(x) for x in (value, base))
    if not numbers:
        return ""
    if value == base:
        return "+0.0 %"
    if abs(base) < 0.01 * abs(value):  # type: ignore[arg-type]
        return "n/a"
    return f"{100.0 * (value - base) / abs(base):+.1f} %"  # type: ignore[operator]


def cell_text(value: object) -> str:
    if isinstance(value, list):
        return ",".join(map(str, value)) or "-"
    return "-" if value is None else str(value)
