"""Reading a sensor_msgs/JointState by joint name, and refusing a malformed one (pure).

A JointState's ``name[i]`` labels ``position[i]``, ``velocity[i]`` and ``effort[i]``; the order
of the joints carries no meaning, and a field the publisher does not use may be left empty
(ROS). So every consumer maps the joints by name (:meth:`JointSpec.read`), and a message is
malformed (:class:`JointStateError`, one line saying what is wrong) when

* a joint name is repeated (which of the values is meant?),
* a joint the reader needs is missing,
* a joint is neither needed nor allowed (unknown: a message for someone else, or a renamed
  joint — never ignored, as a silently ignored name is how front and rear get swapped),
* a non-empty array's length differs from the number of names,
* an array the reader needs (``need``) is empty.

Values are returned as given (NaN and ±inf included: the plausibility checks judge values,
this reader judges the message's form). Any object with the message's fields will do: rclpy's
messages, rosbags' and mcap_ros2's decoded ones, a SimpleNamespace.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Collection
from dataclasses import dataclass
from typing import Any

FIELDS = ("position", "velocity", "effort")


class JointStateError(ValueError):
    """A malformed JointState; the message says which joints or which array, and why."""


@dataclass(frozen=True)
class Joints:
    """One message's values by joint name, per field ({} for a field the message leaves
    empty)."""

    position: dict[str, float]
    velocity: dict[str, float]
    effort: dict[str, float]


@dataclass(frozen=True)
class JointSpec:
    """What a reader expects of a JointState: the joints it needs (``required``), the others
    it accepts (``allowed``; None: any other name), and the arrays it needs filled."""

    required: tuple[str, ...]
    allowed: tuple[str, ...] | None = ()
    need: tuple[str, ...] = ("position",)

    def read(self, msg: Any) -> Joints:
        """The message's values by name; :class:`JointStateError` if it is malformed."""
        names = [str(n) for n in msg.name]
        repeated = sorted(n for n, k in Counter(names).items() if k > 1)
        if repeated:
            raise JointStateError(f"repeated joints {repeated}")
        present = set(names)
        missing = [n for n in self.required if n not in present]
        if missing:
            raise JointStateError(f"missing joints {missing} (got {names})")
        if self.allowed is not None:
            known = {*self.required, *self.allowed}
            unknown = [n for n in names if n not in known]
            if unknown:
                raise JointStateError(f"unknown joints {unknown} (expected "
                                      f"{_listed(self.required, self.allowed)})")
        values = {}
        for field in FIELDS:
            array = getattr(msg, field, None)
            size = 0 if array is None else len(array)
            if size == 0 and field in self.need:
                raise JointStateError(f"{field} is empty: expected {len(names)} values, one "
                                      f"per joint")
            if size not in (0, len(names)):
                raise JointStateError(f"{field} has {size} values for {len(names)} joints")
            values[field] = dict(zip(names, map(float, array), strict=True)) if size else {}
        return Joints(**values)


def _listed(required: Collection[str], allowed: Collection[str]) -> str:
    text = ", ".join(required)
    return f"{text}; optional {', '.join(allowed)}" if allowed else text
