"""The one gate: whether a :class:`~igprm.costs.request.Request` is planned or refused.

Used by every entry point (library, CLI, web) through a cost source's ``gate``; the rules,
in order:

1. **ambiguity**: a field said both ways ("take the narrow gaps, stay in wide corridors")
   is refused (:class:`~igprm.errors.AmbiguousInstructionError`) unless forced;
2. **places**: a place the regions file lacks, places named with no regions file, or one
   place both avoided and passed through is refused by name
   (:class:`~igprm.errors.RegionError`, never forced: there is nothing to plan by);
3. **irrelevance**: a source whose conditioning judges relevance (the paper's
   sentence-embedding models) runs the calibrated relevance check
   (:func:`igprm.understanding.relevance.check_relevance`) on sentences the reader finds
   no clear field in (:func:`read_clearly`) and that name no place; unrelated sentences are
   refused (:class:`~igprm.errors.IrrelevantInstructionError`) unless forced.

The :class:`Verdict` carries what the gate resolved (the places) and judged (the relevance
verdict), and notes about fields the map cannot honour.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

from igprm.costs.places import PlaceRequest, place_request
from igprm.costs.request import Request
from igprm.errors import AmbiguousInstructionError

#: A field read at least this confidently lets a paper model plan by the reading without the
#: embedding relevance check; weaker cues alone (a load noun: "tea", "the tray") are judged.
READ_CONFIDENCE = 0.85


@dataclass(frozen=True)
class Verdict:
    """What the gate let through.

    Attributes:
        places: the places the sentence names, resolved against the regions.
        relevance: the relevance verdict (:class:`igprm.understanding.relevance.Relevance`)
            where one was run, else None.
        notes: plain sentences about fields the map cannot honour.
    """

    places: PlaceRequest = PlaceRequest()
    relevance: Any = None
    notes: tuple[str, ...] = field(default_factory=tuple)


def read_clearly(reading: Any) -> bool:
    """Whether the structured reading sets some field with confidence >= :data:`READ_CONFIDENCE`."""
    if reading is None:
        return False
    conf = getattr(reading, "confidence", {}) or {}
    return any(v is not None and conf.get(f, 0.0) >= READ_CONFIDENCE for f, v in reading.fields().items())


def field_notes(request: Request) -> tuple[str, ...]:
    """Plain sentences about reading fields the map cannot honour (a robot type on a map
    without a ``step_height`` layer)."""
    notes = []
    robot = request.reading.robot
    if robot is not None and "step_height" not in request.layers:
        notes.append(f"robot {robot}: the map has no step_height layer, so the robot type "
                     "changes nothing (give --layer step_height=FILE)")
    return tuple(notes)


def gate(request: Request, judge: Callable[[Request], Any] | None = None) -> Verdict:
    """The gate of ``request`` (module docstring); ``judge`` runs the relevance check of a
    source that judges relevance (it raises unless relevant or forced), None for sources
    that plan by the reading alone.

    Raises:
        AmbiguousInstructionError, RegionError, IrrelevantInstructionError: refused.
    """
    reading = request.reading
    if reading.ambiguous and not request.force:
        fields = ", ".join(reading.ambiguous)
        raise AmbiguousInstructionError(f"instruction {request.text!r} asks for opposite things in {fields}; "
                                        "say one (or plan anyway with --force / force=True)")
    places = place_request(reading, request.regions, request.text)
    relevance = None
    if judge is not None and places.empty and not read_clearly(reading):
        relevance = judge(request)
    return Verdict(places, relevance, field_notes(request))
