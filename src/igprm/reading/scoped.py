"""Distances and place-scoped manners in one clause (issue 23): ``clearance_m``, ``margins``
and ``zones``.

:mod:`igprm.reading.quantities` finds the numbers; this module attaches each to what the
clause says it is about:

* a **distance** with a known place and a word of keeping away ("from", "away", "clear of",
  "berth") is a **margin** around that place (which is also avoided); a distance with walls,
  obstacles or "everything" (or "clearance" with no place) is the route's **clearance**;
  any other distance cannot be attached and the clause is reported as not understood;
* a **manner scoped to a place**: a slowing word or a speed said with a known place after a
  preposition of being somewhere ("in", "through", "near", "past", ...) is a zone
  ``Zone(place, pace, speed)`` and does not set the route's pace ("hurry, but slow down in
  the kitchen": pace rapid, kitchen careful); a careful zone without a number is
  :data:`~igprm.reading.fields.CAREFUL_ZONE_SPEED` percent, a zone said only as a number
  has no pace, a slowing word with a number is careful with that number;
* a **speed with no place** is a route-wide zone (``place`` None), with the clause's pace
  word if it has one; an absolute speed ("0.3 m/s") needs the robot's maximum
  (``max_speed``, the CLI's ``--max-speed``) and is a problem without it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Sequence

from igprm.reading.clauses import clause_words
from igprm.reading.fields import CAREFUL_ZONE_SPEED, Zone
from igprm.reading.quantities import MAX_CLEARANCE_M, Quantity, QuantityError, to_percent

#: Prepositions that put a manner inside a place ("slow down in the kitchen", "carefully through
#: the lobby", "half speed near the dock"). Passing a place ("carefully past the office", "by
#: the lab") is the route's manner on the way there, not a zone.
ZONE_PREPS = frozenset("in inside within through thru near around at throughout across among".split())
#: Words of keeping a distance from a place ("two metres from the server room", "within 3 m of").
AWAY_WORDS = frozenset("from away clear berth off distance around within between".split())
#: Nouns of a speed, consumed with the number they go with ("40 percent speed").
SPEED_NOUNS = frozenset("speed pace velocity".split())
#: Things a clearance is kept from.
CLEARANCE_OBJECTS = frozenset("""wall walls obstacle obstacles everything anything things stuff
furniture shelf shelves rack racks edge edges side sides object objects people person
equipment machines machinery boxes pillars pillar columns column corner corners clearance
surroundings all""".split())


@dataclass
class ScopedResult:
    """What one clause says in numbers and zones.

    Attributes:
        zones: zones of the clause.
        margins: place -> metres.
        clearance_m: the route's clearance, or None.
        avoid: places to avoid because a margin is kept from them.
        zoned: places that got a zone (a "through" stays a via point: the route still passes).
        drop_pace: whether the clause's pace votes belong to its zones, not to the route.
        problems: one-line messages of what cannot be used (the clause is not understood).
        consumed: character spans of the quantities (votes inside them are not field words).
    """

    zones: list[Zone] = field(default_factory=list)
    margins: dict[str, float] = field(default_factory=dict)
    clearance_m: float | None = None
    avoid: list[str] = field(default_factory=list)
    zoned: list[str] = field(default_factory=list)
    drop_pace: bool = False
    problems: list[str] = field(default_factory=list)
    consumed: list[tuple[int, int]] = field(default_factory=list)


def kept_from(items: Sequence[Any], hits: Sequence[Any]) -> tuple[str, str | None] | None:
    """What a clause keeps away from, for a distance said in the next clause ("stay well
    clear of the walls, a metre at least"): ("walls", None), ("place", name) or None."""
    words = clause_words(items)
    if not any(w in AWAY_WORDS or w in ("avoid", "keep", "stay") for w in words):
        return None
    avoided = [h.name for h in hits if getattr(h, "kind", "") == "avoid"]
    if avoided:
        return ("place", avoided[-1])
    if any(w in CLEARANCE_OBJECTS for w in words):
        return ("walls", None)
    return None


def _target(items: Sequence[Any], starts: Sequence[int], q: Quantity, avoided: set[str]
            ) -> tuple[str, str | None] | None:
    """What distance ``q`` is kept from: the nearest place or clearance object after it in the
    clause, else before it ("keep a metre from the walls and slow down in the lab": the walls)."""
    after = [k for k, at in enumerate(starts) if at >= q.end]
    before = [k for k, at in enumerate(starts) if at < q.start][::-1]
    for order in (after, before):
        for k in order:
            it = items[k]
            if it.kind == "place" and it.place:
                return ("place", it.place)
            words = it.norm.split()
            if any(w in CLEARANCE_OBJECTS for w in words):
                return ("walls", None)
            if it.norm in avoided:
                return ("place", it.norm)
    if avoided:
        return ("place", sorted(avoided)[0])
    return None


def scoped(items: Sequence[Any], quantities: Sequence[Quantity], pace: str | None,
           avoided: set[str], max_speed: float | None, starts: Sequence[int] | None = None,
           kept: tuple[str, str | None] | None = None) -> ScopedResult:
    """The zones, margins and clearance of one clause.

    Args:
        items: the clause's items (:class:`igprm.reading.clauses.Item`).
        quantities: the quantities said inside the clause.
        pace: the pace the clause's own words say ("careful", "rapid" or None).
        avoided: names of the places (or unknown place spans) the clause already avoids by a
            cue; a distance with them is their margin.
        max_speed: the robot's maximum speed in m/s, or None.
        starts: the character offset of each item (to attach a distance to the nearest thing).
        kept: what the previous clause kept away from (:func:`kept_from`), for a distance said
            alone ("..., a metre at least").
    """
    out = ScopedResult(consumed=[(q.start, q.end) for q in quantities])
    places = [(k, it.place) for k, it in enumerate(items) if it.kind == "place" and it.place]
    known = {name for _, name in places}
    places += [(len(items), name) for name in sorted(avoided - known)]  # spans avoided by a cue ("clear of X")
    words = clause_words(items)
    distances = [q for q in quantities if not q.is_speed]
    speeds = [q for q in quantities if q.is_speed]
    starts = list(starts) if starts is not None else [0] * len(items)
    for q in distances:
        target = _target(items, starts, q, avoided) if any(w in AWAY_WORDS or w in CLEARANCE_OBJECTS
                                                          for w in words) else None
        if target is None and not places and any(w in AWAY_WORDS for w in words):
            target = ("walls", None)  # "keep two metres away"
        if target is None and kept is not None and len(words) <= 6:
            target = kept  # "stay well clear of the walls, a metre at least"
        if target is not None and target[0] == "place":
            name = str(target[1])
            out.margins[name] = round(q.value, 4)
            if name not in out.avoid:
                out.avoid.append(name)
        elif target is not None:
            if q.value > MAX_CLEARANCE_M:
                out.problems.append(f'"{q.text}": a clearance from obstacles of more than {MAX_CLEARANCE_M:g} m '
                                    "leaves no room to move; say a smaller distance")
            else:
                out.clearance_m = round(q.value, 4)
        else:
            out.problems.append(f'"{q.text}": a distance the sentence does not attach to walls or to a place')
    percent: float | None = None
    for q in speeds[:1]:
        try:
            percent = round(to_percent(q, max_speed), 4)
        except QuantityError as exc:
            out.problems.append(str(exc))
    zone_places = [name for k, name in places if name not in avoided and name not in out.margins
                   and any(w in ZONE_PREPS for it in items[max(0, k - 3):k] for w in it.norm.split())]
    said_speed = bool(speeds) and percent is not None
    if zone_places and (pace == "careful" or said_speed):
        zone_pace = pace if pace is not None else None
        speed = percent if said_speed else (CAREFUL_ZONE_SPEED if pace == "careful" else None)
        for name in zone_places:
            out.zones.append(Zone(name, zone_pace, speed))
            out.zoned.append(name)
        out.drop_pace = True
    elif said_speed:
        out.zones.append(Zone(None, pace, percent))
    return out
