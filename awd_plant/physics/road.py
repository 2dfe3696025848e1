"""The road: which surface each wheel stands on.

A road has a default surface, segments along the track (x ranges, optionally for one side only:
``side: left`` is y > 0, REP-103) and rectangular patches; later entries win. Positions are in
the ``odom`` frame (m). A surface named ``snow*0.8`` is snow with μ × 0.8 (a scenario's
``mu_scale``, tyre.scaled_name): the road only names it, the vehicle is given its law.
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class Segment:
    """x_start ≤ x < x_end (and y in [y_min, y_max]) is ``surface``."""

    surface: str
    x_start: float = float("-inf")
    x_end: float = float("inf")
    y_min: float = float("-inf")
    y_max: float = float("inf")

    def contains(self, x: float, y: float) -> bool:
        return self.x_start <= x < self.x_end and self.y_min <= y <= self.y_max


@dataclass(frozen=True)
class Road:
    default: str = "dry"
    segments: tuple[Segment, ...] = field(default_factory=tuple)
    grade: float = 0.0  # rad, > 0 uphill along +x

    def surface_at(self, x: float, y: float) -> str:
        found = self.default
        for seg in self.segments:
            if seg.contains(x, y):
                found = seg.surface
        return found

    @property
    def surfaces(self) -> set[str]:
        return {self.default, *(s.surface for s in self.segments)}
