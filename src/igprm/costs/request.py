"""The one reading of a sentence per plan: :class:`Request`.

Every entry point (the drop-in planner, the CLI, the web engine, ``CostModel.predict`` and
``interpret``, evaluation) turns a sentence into a :class:`Request` with
:func:`make_request` and hands that object on; the cost, the gate, the places and the
result all see the same :class:`~igprm.reading.reader.Reading`. Nothing below reads the
sentence again.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from igprm.reading.reader import Reading


@dataclass(frozen=True)
class Request:
    """A sentence read once, with what it was read against.

    Attributes:
        text: the sentence (checked, surrounding whitespace removed).
        reading: its structured reading, made with the place names of ``regions``.
        regions: the named places (:class:`igprm.regions.Regions`) the sentence may name,
            or None.
        layers: names of the map layers present (``step_height``, ...), for notes about
            fields the map cannot honour; empty when unknown.
        force: plan even when the gate would refuse (ambiguity, a clause not understood).
        max_speed: the robot's maximum speed in m/s (``--max-speed``) the sentence's absolute
            speeds were converted with, or None.
    """

    text: str
    reading: Reading
    regions: Any = None
    layers: tuple[str, ...] = ()
    force: bool = False
    max_speed: float | None = None


def make_request(text: str, *, regions: Any = None, layers: Any = (), force: bool = False,
                 max_speed: float | None = None) -> Request:
    """Read ``text`` once (with the place names of ``regions``, an
    :class:`igprm.regions.Regions` or None) into a :class:`Request`.

    ``max_speed`` (m/s) converts absolute speeds said in the sentence into percents of it.

    Raises:
        InstructionError: an empty, whitespace-only, over-long or non-string sentence.
        ParameterError: ``max_speed`` not a positive finite number.
    """
    from igprm.instructions.text import check_instruction
    from igprm.reading import read

    checked = check_instruction(text)
    speed = check_max_speed(max_speed)
    reading = read(checked, places=regions.place_names() if regions is not None else None, max_speed=speed)
    return Request(checked, reading, regions, tuple(sorted(str(n) for n in layers)), bool(force), speed)


def check_max_speed(value: Any) -> float | None:
    """``value`` as a float of m/s (None stays None); :class:`ParameterError` unless it is a
    positive finite number."""
    import math

    from igprm.errors import ParameterError

    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
        raise ParameterError(f"max_speed (--max-speed) must be a positive number of m/s, got {value!r}")
    return float(value)
