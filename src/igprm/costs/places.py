"""The places a sentence names, resolved against a regions file: :class:`PlaceRequest`.

Part of the gate (:mod:`igprm.costs.gating`): a sentence naming a place the regions file
lacks, naming places with no regions file, or asking both to avoid and to pass through one
place is refused here, by name, before any work.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any

from igprm.errors import RegionError

#: Words that make the sentence's order of via places binding.
ORDER_WORDS = re.compile(r"\b(then|first|after(wards)?|before|next|finally|last(ly)?|followed by|"
                         r"and then|on the way to|in that order|in order)\b", re.IGNORECASE)


@dataclass(frozen=True)
class PlaceRequest:
    """The places a sentence names, resolved against a regions file.

    Attributes:
        avoid: canonical names of the regions to stay out of.
        via: canonical names of the regions to pass through, in the sentence's order.
        ordered: whether that order is binding (the sentence says one).
    """

    avoid: tuple[str, ...] = ()
    via: tuple[str, ...] = ()
    ordered: bool = False

    @property
    def empty(self) -> bool:
        return not self.avoid and not self.via


def place_request(reading: Any, regions: Any, text: str = "") -> PlaceRequest:
    """The :class:`PlaceRequest` of a structured ``reading`` (its ``avoid``, ``via``,
    ``unknown_places`` and ``place_spans``) against ``regions`` (an
    :class:`igprm.regions.Regions` or None).

    Raises:
        RegionError: the sentence names a place the regions file lacks (the message names
            it and lists the known names), or names places and no regions file was given.
    """
    avoid = tuple(getattr(reading, "avoid", ()) or ())
    via = tuple(getattr(reading, "via", ()) or ())
    unknown = tuple(getattr(reading, "unknown_places", ()) or ())
    if regions is None:
        named = avoid + via + unknown + tuple(getattr(reading, "place_spans", ()) or ())
        if named:
            raise RegionError(f"the sentence names places ({', '.join(dict.fromkeys(named))}); "
                              "give a regions file (--regions FILE, regions=...) that defines them")
        return PlaceRequest()
    relative = tuple(getattr(reading, "relative_places", ()) or ())
    if relative and regions is not None:
        raise RegionError(f"{', '.join(map(repr, relative))} names a place by its relation to another; the regions "
                          f"file has no such place (it names {', '.join(regions.names)})")
    if unknown:
        raise RegionError(f"unknown place{'s' if len(unknown) > 1 else ''} {', '.join(map(repr, unknown))}; "
                          f"the regions file names {', '.join(regions.names)}")
    avoid = tuple(regions.get(n).name for n in avoid)
    via = tuple(regions.get(n).name for n in via)
    both = sorted(set(avoid) & set(via))
    if both:
        raise RegionError(f"the sentence asks both to avoid and to pass through {', '.join(both)}")
    return PlaceRequest(avoid, via, bool(ORDER_WORDS.search(text)) and len(via) > 1)
