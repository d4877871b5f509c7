"""The fields of a structured reading and their fixed vocabulary (DESIGN.md).

A sentence is read into ``passage`` ("wide" | "narrow" | None), ``pace`` ("careful" |
"rapid" | None), ``robot`` ("wheeled" | "legged" | None) and two lists of place names,
``avoid`` and ``via``. None means the sentence says nothing about that field.

This module is the one place that names the fields and their values; it depends on numpy
only, so any layer (cost models, environments, the planner) may import it.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import product
from typing import Any, Mapping

import numpy as np

from igprm.errors import InstructionError

#: The categorical fields and the values each may take (None = not said).
FIELD_VALUES: dict[str, tuple[str, ...]] = {
    "passage": ("wide", "narrow"),
    "pace": ("careful", "rapid"),
    "robot": ("wheeled", "legged"),
}
FIELDS: tuple[str, ...] = tuple(FIELD_VALUES)
#: The place fields (lists of names).
PLACE_FIELDS: tuple[str, ...] = ("avoid", "via")
#: Issue 23's constraint fields: the route's clearance, per-place margins, place-scoped manners.
CONSTRAINT_FIELDS: tuple[str, ...] = ("clearance_m", "margins", "zones")
#: Pace of a slowing zone said without a number, in percent of the robot's maximum speed.
CAREFUL_ZONE_SPEED: float = 50.0
#: Length of :func:`reading_code`: one slot per (field, value), plus one "not said" slot per field.
CODE_DIM: int = sum(len(v) + 1 for v in FIELD_VALUES.values())


def check_field(field: str, value: Any) -> str | None:
    """``value`` if it is a legal value of ``field`` (or None), else :class:`InstructionError`."""
    if field not in FIELD_VALUES:
        raise InstructionError(f"unknown reading field {field!r}; expected one of {', '.join(FIELDS)}")
    if value is None or value in FIELD_VALUES[field]:
        return value
    raise InstructionError(f"reading field {field!r} must be one of {', '.join(FIELD_VALUES[field])} or null, "
                           f"got {value!r}")


def reading_code(fields: Mapping[str, Any]) -> np.ndarray:
    """float32 (CODE_DIM,) one-hot code of the categorical fields of a reading.

    For each field in :data:`FIELDS` order: one slot per value, then a "not said" slot, so
    every field contributes exactly one 1. Missing keys count as not said.
    """
    code = np.zeros(CODE_DIM, dtype=np.float32)
    offset = 0
    for field, values in FIELD_VALUES.items():
        value = check_field(field, fields.get(field))
        code[offset + (values.index(value) if value is not None else len(values))] = 1.0
        offset += len(values) + 1
    return code


def reading_key(fields: Mapping[str, Any]) -> str:
    """A stable name for the categorical part of a reading: the said values joined by "+"
    in field order ("wide+careful+wheeled"), or "none" when nothing is said."""
    said = [check_field(f, fields.get(f)) for f in FIELDS]
    return "+".join(v for v in said if v is not None) or "none"


def parse_reading_key(key: str) -> dict[str, str | None]:
    """The fields of a :func:`reading_key` ("wide+careful" -> passage wide, pace careful)."""
    out: dict[str, str | None] = {f: None for f in FIELDS}
    if key == "none":
        return out
    lookup = {v: f for f, values in FIELD_VALUES.items() for v in values}
    for part in key.split("+"):
        field = lookup.get(part)
        if field is None or out[field] is not None:
            raise InstructionError(f"bad reading key {key!r}")
        out[field] = part
    return out


def all_reading_keys() -> tuple[str, ...]:
    """Every combination of the categorical fields (27 keys, "none" included)."""
    choices = [(None, *values) for values in FIELD_VALUES.values()]
    return tuple(reading_key(dict(zip(FIELDS, combo))) for combo in product(*choices))


#: The paper's intents as readings: the fields each intent sets (the others are None).
INTENT_READINGS: dict[str, dict[str, dict[str, str]]] = {
    "synthetic": {
        "narrow": {"passage": "narrow"},
        "wide": {"passage": "wide"},
        "shortest": {"pace": "rapid"},
    },
    "indoor": {
        "wheeled_careful": {"robot": "wheeled", "pace": "careful"},
        "wheeled_rapid": {"robot": "wheeled", "pace": "rapid"},
        "legged_careful": {"robot": "legged", "pace": "careful"},
        "legged_rapid": {"robot": "legged", "pace": "rapid"},
    },
}


@dataclass(frozen=True)
class Zone:
    """A manner scoped to one place ("slow down in the kitchen", "half speed near the dock"),
    or to the whole route when ``place`` is None ("no faster than 0.3 m/s").

    Attributes:
        place: canonical place name (a regions file's name), or None for the whole route.
        pace: "careful" | "rapid" | None.
        speed: the speed limit inside the zone in percent of the robot's maximum, in
            (0, 100]; None when no limit is said (a careful zone without a number is
            :data:`CAREFUL_ZONE_SPEED`).
    """

    place: str | None = None
    pace: str | None = None
    speed: float | None = None

    def __post_init__(self) -> None:
        check_field("pace", self.pace)
        if self.speed is not None and not 0.0 < float(self.speed) <= 100.0:
            raise InstructionError(f"a zone's speed is a percent of the maximum in (0, 100], got {self.speed!r}")

    def to_dict(self) -> dict[str, Any]:
        """``{"place", "pace", "speed"}``."""
        return {"place": self.place, "pace": self.pace, "speed": self.speed}
