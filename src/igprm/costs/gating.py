"""The one gate: whether a :class:`~igprm.costs.request.Request` is planned or refused.

Used by every entry point (library, CLI, web, ROS node) through a cost source's ``gate``,
the same for every model: the verdict depends on the reading and the regions only. The
rules, in order:

1. **places**: a place the regions file lacks, a place named by its relation to another
   ("the room next to the lab"), places named with no regions file, or one place both
   avoided and passed through is refused by name (:class:`~igprm.errors.RegionError`, never
   forced: there is nothing to plan by);
2. **ambiguity**: a field said both ways ("take the narrow gaps, stay in wide corridors") is
   refused (:class:`~igprm.errors.AmbiguousInstructionError`);
3. **understanding**: a sentence with nothing about the route ("what's the weather like?",
   a question, only "thanks"), or with a clause about the route that the reader did not
   understand ("keep to the left side of the corridor"), or with a quantity that cannot be
   used (a negative or vague distance, one attached to nothing, an absolute speed without
   ``--max-speed``), is refused (:class:`~igprm.errors.NotUnderstoodError`) naming the clause.

Rules 2 and 3 give way to ``force`` (``--force``): the sentence is planned by what was read,
and the reason goes into the verdict's notes. :func:`refusal` gives the one-line reason
without raising, for the ``refusal`` key shown beside the reading everywhere.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from igprm.costs.places import PlaceRequest, place_request
from igprm.costs.request import Request
from igprm.errors import AmbiguousInstructionError, IgprmError, NotUnderstoodError, RefusedInstructionError

#: A field read at least this confidently counts as read clearly (:func:`read_clearly`).
READ_CONFIDENCE = 0.85


@dataclass(frozen=True)
class Verdict:
    """What the gate let through.

    Attributes:
        places: the places the sentence names, resolved against the regions.
        notes: plain sentences about fields the map cannot honour.
    """

    places: PlaceRequest = PlaceRequest()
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


def _understanding(request: Request) -> None:
    """Raise :class:`NotUnderstoodError` when the sentence says nothing about the route, or
    has a clause about the route the reader did not understand."""
    reading = request.reading
    problems = tuple(getattr(reading, "problems", ()) or ())
    if problems:
        raise NotUnderstoodError("; ".join(problems) + " (or plan anyway with --force / force=True)",
                                 tuple(getattr(reading, "not_understood", ()) or ()))
    missed = tuple(getattr(reading, "not_understood", ()) or ())
    off = set(getattr(reading, "off_route", ()) or ())
    if not getattr(reading, "about_route", True):
        what = f": {_quote(missed)}" if missed else ""
        raise NotUnderstoodError(f"the sentence says nothing about the route{what}; say where to go or how "
                                 "(or plan anyway with --force / force=True)", missed)
    relevant = tuple(c for c in missed if c not in off)
    if relevant:
        raise NotUnderstoodError(f"could not understand {_quote(relevant)}; say it another way "
                                 "(or plan anyway with --force / force=True)", relevant)


def _quote(clauses: tuple[str, ...]) -> str:
    return ", ".join(repr(c) for c in clauses)


def _ambiguity(request: Request) -> None:
    reading = request.reading
    if reading.ambiguous:
        fields = ", ".join(reading.ambiguous)
        raise AmbiguousInstructionError(f"instruction {request.text!r} asks for opposite things in {fields}; "
                                        "say one (or plan anyway with --force / force=True)")


def gate(request: Request) -> Verdict:
    """The gate of ``request`` (module docstring).

    Raises:
        RegionError, AmbiguousInstructionError, NotUnderstoodError: refused.
    """
    places = place_request(request.reading, request.regions, request.text)
    notes: list[str] = []
    for rule in (_ambiguity, _understanding):
        try:
            rule(request)
        except RefusedInstructionError as exc:
            if not request.force:
                raise
            notes.append(f"planned although {exc} (forced)".replace(" (or plan anyway with --force / force=True)", ""))
    return Verdict(places, (*field_notes(request), *notes))


def refusal(request: Request) -> str | None:
    """None when ``request`` is planned, else the one-line reason the gate refuses it (the
    same message the error carries); a forced request is never refused for ambiguity or
    understanding."""
    try:
        gate(request)
    except IgprmError as exc:
        return str(exc)
    return None
