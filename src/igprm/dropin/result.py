"""The answer of one drop-in query: :class:`MapPlanResult`."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from igprm.grid import Grid
from igprm.planning.result import PlanResult

if TYPE_CHECKING:
    from igprm.dropin.prepared import MapRoadmap


def reading_words(reading: dict[str, Any] | None) -> str:
    """A structured reading in a few words: "wide passages, careful pace, legged robot,
    avoid kitchen, via lobby then lab"; "nothing about the route" when it sets no field."""
    if not reading:
        return "nothing about the route"
    parts = [f"{reading[k]} {word}" for k, word in (("passage", "passages"), ("pace", "pace"), ("robot", "robot"))
             if reading.get(k)]
    if reading.get("clearance_m"):
        parts.append(f"clearance {reading['clearance_m']:g} m")
    for place, metres in (reading.get("margins") or {}).items():
        parts.append(f"{metres:g} m from {place}")
    for zone in reading.get("zones") or ():
        manner = f"{zone['speed']:g} % speed" if zone.get("speed") is not None else (zone.get("pace") or "zone")
        parts.append(f"{manner} in {zone['place']}" if zone.get("place") else manner)
    if reading.get("avoid"):
        parts.append("avoid " + ", ".join(reading["avoid"]))
    if reading.get("via"):
        parts.append("via " + " then ".join(reading["via"]))
    return ", ".join(parts) or "nothing about the route"


@dataclass(eq=False)
class MapPlanResult:
    """One query on a real map.

    Attributes:
        success: True when a path was found and checked on the original map.
        message: a plain sentence (why not, when no path).
        path_world: float64 (N, 2) metres in the map frame; (0, 2) on failure.
        path_pixels: float64 (N, 2) pixel points (x, y) of the original map.
        length_m: path length in metres (inf on failure).
        cost: ``sum (floor + c) ds`` along the path over the original-resolution cost
            map, in metres (the length for planner "prm"); inf on failure.
        start, goal: the end points as pixel points (x, y) of the original map.
        coordinates: "world" or "pixels", the frame the caller's points were given in.
        plan: the working-map :class:`~igprm.planning.result.PlanResult`.
        roadmap: the :class:`MapRoadmap` (map, cost map, roadmap) that answered.
        repaired: segments re-planned on the original map after a collision check failed.
        timings: milliseconds per stage (load, resample, model, predict, build, query, ...).
        interpretation: what the model read from the instruction, with its "relevance"
            verdict (None without a model); ``interpretation["reading"]`` is the structured
            reading (passage, pace, robot, avoid, via).
        places: what the plan did with named places (``avoid``, ``via``, ``mode``
            "impassable" or "penalised", ``entered`` per region, ``avoided``, ``visited``),
            or None when the sentence names none.
        notes: plain sentences about the request (a field the map cannot honour, a
            fallback taken).
        constraints: what the path did with the sentence's clearance, margins and zones
            (:func:`igprm.dropin.constraints.measure`: ``clearance_kept_m``, ``closest_m``
            and one entry per constraint with ``honoured``), or None when it says none.
    """

    success: bool
    message: str
    path_world: np.ndarray
    path_pixels: np.ndarray
    length_m: float
    cost: float
    start: np.ndarray
    goal: np.ndarray
    coordinates: str
    plan: PlanResult
    roadmap: "MapRoadmap"
    repaired: int = 0
    timings: dict[str, float] = field(default_factory=dict)
    interpretation: Any = None
    places: dict[str, Any] | None = None
    notes: list[str] = field(default_factory=list)
    constraints: dict[str, Any] | None = None

    def __post_init__(self) -> None:
        self.notes = [*self.roadmap.notes, *self.notes]

    @property
    def grid(self) -> Grid:
        """The original map (as loaded, without blocked regions)."""
        return self.roadmap.loaded_grid

    @property
    def clearance_kept_m(self) -> float | None:
        """The path's least clearance from obstacles in metres (samples every quarter cell,
        the end stretches inside the band exempt), where the sentence says a clearance."""
        return (self.constraints or {}).get("clearance_kept_m")

    @property
    def closest_m(self) -> dict[str, float]:
        """{place: the path's closest approach in metres} for the places given a margin."""
        return dict((self.constraints or {}).get("closest_m") or {})

    @property
    def cost_map(self) -> np.ndarray | None:
        """float32 (H, W) cost map at the original resolution (None without one)."""
        return self.roadmap.cost_map()

    def reading_words(self) -> str:
        """What the plan followed, in a few words (:func:`reading_words`; "the given cost map"
        or "no sentence" without one)."""
        rm = self.roadmap
        if rm.instruction is None:
            return "the given cost map" if rm.cost_source == "cost map" else "no sentence (shortest path)"
        return reading_words((self.interpretation or {}).get("reading"))

    def summary(self) -> dict[str, Any]:
        """A JSON-ready dict: success, message, path (world and pixels), lengths (``length``
        in original-map pixels, ``length_m`` in metres), roadmap size, working scale,
        timings; ``clearance_kept_m`` (None unless a clearance is said), ``closest_m``
        ({place: metres} for places with a margin) and ``constraints`` (each said
        clearance, margin and zone with whether it was honoured)."""
        rm = self.roadmap
        return {
            "success": bool(self.success),
            "message": self.message,
            "planner": rm.planner,
            "coordinates": self.coordinates,
            "path": {"world": self.path_world.tolist(), "pixels": self.path_pixels.tolist()},
            "length": self.length_m / rm.grid.resolution if self.success else None,
            "length_m": self.length_m if self.success else None,
            "cost": self.cost if self.success else None,
            "repaired_segments": int(self.repaired),
            "grid_fallback": bool(self.success and rm.roadmap is not None and self.plan.planner == "astar"),
            "map": {"width": rm.grid.width, "height": rm.grid.height, "resolution": rm.grid.resolution,
                    "origin": list(rm.grid.origin), "hash": rm.map_hash},
            "working": {"width": rm.working.width, "height": rm.working.height,
                        "resolution": rm.working.resolution, "down": rm.resampling.down,
                        "up": rm.resampling.up},
            "roadmap": {"nodes": rm.roadmap.n_nodes if rm.roadmap else 0,
                        "edges": rm.roadmap.n_edges if rm.roadmap else 0},
            "instruction": rm.instruction,
            "model": rm.model_name,
            "interpretation": self.interpretation,
            "reading": (self.interpretation or {}).get("reading"),
            "refusal": None,
            "places": self.places,
            "clearance_kept_m": self.clearance_kept_m,
            "closest_m": self.closest_m,
            "constraints": list((self.constraints or {}).get("constraints") or []),
            "notes": list(self.notes),
            "cost_source": rm.cost_source,
            "timings": {k: round(float(v), 3) for k, v in self.timings.items()},
        }
