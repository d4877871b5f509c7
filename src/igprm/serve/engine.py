"""The work behind ``POST /api/plan``: check the request, prepare or reuse the roadmap of
(map, instruction, model, nodes, seed, regions) through the drop-in planner, whose one gate
(:mod:`igprm.costs.gating`) reads each instruction once and refuses it or reports what it
was understood as, query it, and turn the result into JSON for the page.

Everything here is blocking (torch, numpy, scipy); the app runs it in worker threads.
"""

from __future__ import annotations

import hashlib
import json
import logging
import threading
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from igprm.envs import ENVS, INTENTS
from igprm.errors import IgprmError, InstructionError, RefusedInstructionError
from igprm.serve.http_errors import ApiError, from_library_error, not_found
from igprm.serve.lru import BuildCache, LRUStore
from igprm.serve.maps import MapEntry, MapStore
from igprm.serve.results import ResultStore, StoredResult
from igprm.serve.settings import Settings

logger = logging.getLogger(__name__)

#: Seen sentences per intent offered as examples on the page.
EXAMPLES_PER_INTENT = 3
#: Digits kept in drawn coordinates (pixels).
DRAW_DIGITS = 2
#: Hex digits of a drawing id (of its JSON's SHA-256).
DRAWING_ID_HEX = 20


def dumps(value: Any) -> str:
    """``value`` as compact JSON text, as Starlette's ``JSONResponse`` renders it (UTF-8,
    no NaN or infinity)."""
    return json.dumps(value, ensure_ascii=False, allow_nan=False, indent=None, separators=(",", ":"))


@dataclass(frozen=True)
class Prepared:
    """A cached roadmap (:class:`~igprm.dropin.MapRoadmap`) and its drawing (:func:`roadmap_json`).

    The drawing is most of what a roadmap weighs in JSON (about 80 kB at 300 nodes) and the
    same for every query of the roadmap, so answers carry only a reference to it
    (``reference``: ``id``, ``url`` and the counts) and ``GET /api/roadmaps/{id}/drawing``
    serves ``drawing_text`` once per roadmap. The id is a hash of the drawing's JSON, so the
    same id always names the same bytes (the endpoint may be cached as immutable).
    """

    roadmap: Any
    drawing: dict[str, Any]
    drawing_id: str = field(init=False, compare=False)
    drawing_text: bytes = field(init=False, compare=False, repr=False)
    reference: dict[str, Any] = field(init=False, compare=False, repr=False)

    def __post_init__(self) -> None:
        body = dumps(self.drawing)
        ident = "rm-" + hashlib.sha256(body.encode("utf-8")).hexdigest()[:DRAWING_ID_HEX]
        object.__setattr__(self, "drawing_id", ident)
        object.__setattr__(self, "drawing_text", ('{"id":' + dumps(ident) + "," + body[1:]).encode("utf-8"))
        object.__setattr__(self, "reference", {
            "id": ident, "url": drawing_url(ident),
            **{k: self.drawing[k] for k in ("total_nodes", "total_edges", "thinned")}})


def drawing_url(drawing_id: str) -> str:
    """Where ``GET`` serves the roadmap drawing ``drawing_id``."""
    return f"/api/roadmaps/{drawing_id}/drawing"


@dataclass(frozen=True)
class PlanQuery:
    """A checked plan request.

    Attributes:
        map_id: the map; start, goal: (x, y) in pixels of the map image (``pixels``) or
            world metres of the map frame (``pixels`` False).
        instructions: one or more sentences (several: compare mode).
        nodes: roadmap nodes (None: sized by free area); model: bundled model name (None:
            the model that suits the map, the building model for map files);
        seed: roadmap seed; force: plan even when the gate refuses the sentence (not about the
            route, partly not understood, ambiguous), with the reason in the notes.
        regions: the map's named places (:class:`igprm.regions.Regions`) the sentences may
            name, or None; regions_id: their region-set id (content-derived,
            :mod:`igprm.serve.regions`), which keys the roadmap cache.
        max_speed: the robot's maximum speed in m/s, which turns speeds said in m/s into
            percents (None: such a sentence is refused).
    """

    map_id: str
    start: tuple[float, float]
    goal: tuple[float, float]
    instructions: tuple[str, ...]
    pixels: bool = True
    nodes: int | None = None
    model: str | None = None
    seed: int = 0
    force: bool = False
    regions: Any = None
    regions_id: str | None = None
    max_speed: float | None = None


def available_models() -> tuple[str, ...]:
    """Bundled cost models the page offers (the building model and the paper's models)."""
    from igprm.model.costmodel import CostModel

    return CostModel.available_pretrained()


#: Example sentences the page offers for a model conditioned on the reading's fields (the
#: building model), one group per field.
FIELD_EXAMPLES: dict[str, list[str]] = {
    "passage wide": ["Keep to the wide corridors.", "No squeezing through tight spots."],
    "passage narrow": ["Take the narrow shortcut between the shelves."],
    "pace careful": ["Drive carefully, the tray is full.", "Keep a safe distance from the walls."],
    "pace rapid": ["We're late, go direct.", "Take the shortest route."],
    "robot": ["Wheeled robot, carefully, and avoid every step."],
    "places": ["Stay out of the kitchen.", "Go through the lobby, then through the lab."],
}


def examples(env: str | None, per_intent: int = EXAMPLES_PER_INTENT) -> dict[str, list[str]]:
    """A few example sentences per intent of a paper environment ``env`` (paper corpus
    first), or per reading field for any other (the building model)."""
    from igprm.instructions.corpus import load_corpus

    if env not in ENVS:
        return {k: list(v) for k, v in FIELD_EXAMPLES.items()}
    out: dict[str, list[str]] = {intent: [] for intent in INTENTS[env]}
    for corpus in ("paper", "extended"):
        for intent, texts in load_corpus(env, corpus).by_intent("seen").items():
            for text in texts:
                if len(out[intent]) < per_intent and text not in out[intent]:
                    out[intent].append(text)
    return out


class PlanEngine:
    """Plans requests on the maps of ``maps`` and keeps their results in ``results``."""

    def __init__(self, settings: Settings, maps: MapStore, results: ResultStore) -> None:
        self.settings = settings
        self.maps = maps
        self.results = results
        self.models = available_models()
        self.roadmaps: BuildCache[tuple[Any, ...], Any] = BuildCache(settings.roadmap_cache)
        #: Roadmap drawings (JSON bytes) by id, as many as results are kept (each stored
        #: result's drawing stays available while the result does).
        self.drawings: LRUStore[str, bytes] = LRUStore(settings.result_cache)
        self._model_lock = threading.Lock()
        #: Held by every query and its result JSON. Queries fill their roadmap's lazy lookup
        #: tables, and they are short, GIL-bound numpy work: run side by side in worker
        #: threads they only take turns with the interpreter lock, at a cost (4 threads on
        #: the load test's queries: 7.7-8.0 ms of CPU per query side by side, 6.4-6.8 ms one
        #: at a time). Roadmap builds (model inference, sampling) run outside it.
        self._query_lock = threading.Lock()
        self._warm: set[str] = set()

    # ------------------------------------------------------------------ models
    def check_model(self, name: str) -> str:
        if name not in self.models:
            raise ApiError(422, "invalid_model", f"unknown model {name!r}; available: {', '.join(self.models)}")
        return name

    def model(self, name: str) -> Any:
        """The bundled cost model ``name``, loaded once (its embedder too)."""
        from igprm.model.resolve import resolve_model

        with self._model_lock:
            model, _ = resolve_model(self.check_model(name))
            if name not in self._warm:
                model.embed("warm up")  # loads the sentence embedder once, here, under the lock
                self._warm.add(name)
        return model

    def model_info(self) -> list[dict[str, Any]]:
        """Each offered model: its environment, whether it reads the reading's fields or
        intents (its conditioning type), its intents and example sentences."""
        from igprm.costs import ReadingCode
        from igprm.model.resolve import resolve_model

        out = []
        for name in self.models:
            model, _ = resolve_model(name)
            fields = isinstance(model.conditioning(), ReadingCode)
            out.append({"name": name, "env": model.env, "intents": [] if fields else list(INTENTS.get(model.env, ())),
                        "reads": "fields" if fields else "intents", "examples": examples(model.env)})
        return out

    def model_for(self, query: "PlanQuery", entry: MapEntry) -> str:
        """The model a request names, else the one that suits its map."""
        return self.check_model(query.model if query.model is not None else entry.model)

    # ------------------------------------------------------------------ refusals
    def _refusal(self, exc: InstructionError, text: str, index: int) -> ApiError:
        """422 ``instruction_refused`` for a sentence the gate refused: ``refusal`` is the
        one-line reason (the same text as ``detail``), ``clauses`` the clauses not understood."""
        return ApiError(422, "instruction_refused", str(exc), refusal=str(exc),
                        clauses=list(getattr(exc, "clauses", ()) or ()), instruction=text, index=index)

    # ------------------------------------------------------------------ planning
    def prepare(self, entry: MapEntry, text: str, model_name: str, nodes: int | None, seed: int,
                force: bool, regions: Any = None, regions_id: str | None = None,
                max_speed: float | None = None) -> tuple[Prepared, bool, float]:
        """(prepared roadmap, cache hit, ms) for the map, instruction and regions (built once
        per key)."""
        from igprm.dropin import build_map_roadmap

        t = time.perf_counter()
        key = (entry.id, text, model_name, nodes, seed, force, regions_id, max_speed)

        def build() -> Prepared:
            model = self.model(model_name)
            roadmap = build_map_roadmap(entry.grid(), text, model=model, regions=regions, nodes=nodes, seed=seed,
                                        force=force, max_speed=max_speed)
            return Prepared(roadmap, roadmap_json(roadmap, self.settings.max_draw_edges))

        prepared, hit = self.roadmaps.get_or_build(key, build)
        return prepared, hit, (time.perf_counter() - t) * 1e3

    def plan(self, query: PlanQuery) -> dict[str, Any]:
        """Plan every instruction of ``query``; the JSON response of ``POST /api/plan`` as a
        dict (:meth:`plan_json` gives it as the bytes the app sends). Each result's
        ``roadmap`` is the reference to its drawing (:attr:`Prepared.reference`).

        Raises:
            ApiError: 404 unknown map, 413 map above the cap, 422 bad points, instructions,
                parameters or a refused instruction.
        """
        head, results = self._plan(query)
        server_ms = head.pop("server_ms")
        return {**head, "results": [{**out, "roadmap": prepared.reference} for out, prepared in results],
                "server_ms": server_ms}

    def plan_json(self, query: PlanQuery) -> bytes:
        """:meth:`plan` rendered as UTF-8 JSON (in the caller's thread: the app's worker)."""
        return dumps(self.plan(query)).encode("utf-8")

    def drawing(self, drawing_id: str) -> bytes:
        """The JSON bytes of the roadmap drawing ``drawing_id`` (``{"id", "nodes",
        "segments", "total_nodes", "total_edges", "thinned"}``, :func:`roadmap_json`).

        Raises:
            ApiError: 404 ``unknown_roadmap`` for an id this server has not answered with
                or no longer keeps.
        """
        text = self.drawings.get(drawing_id)
        if text is None:
            raise not_found("roadmap", f"unknown roadmap id {drawing_id!r} (drawings are kept for the "
                                       f"{self.drawings.capacity} most recent; plan again to get a current id)")
        return text

    def _plan(self, query: PlanQuery) -> tuple[dict[str, Any], list[tuple[dict[str, Any], Prepared]]]:
        """(the answer without its results, with ``server_ms`` last; per instruction its
        result JSON without the roadmap reference, and its prepared roadmap)."""
        t0 = time.perf_counter()
        s = self.settings
        entry = self.maps.get(query.map_id)
        model_name = self.model_for(query, entry)
        if not 1 <= len(query.instructions) <= s.max_instructions:
            raise ApiError(422, "invalid_instruction", f"give 1 to {s.max_instructions} instructions, "
                                                       f"got {len(query.instructions)}")
        if query.nodes is not None and not 2 <= query.nodes <= s.max_nodes:
            raise ApiError(422, "invalid_parameter", f"nodes must lie in 2..{s.max_nodes}, got {query.nodes}")
        try:
            from igprm.embed import check_instruction
            from igprm.dropin import map_point

            grid = entry.grid()
            start = map_point(grid, query.start, "start", pixels=query.pixels)
            goal = map_point(grid, query.goal, "goal", pixels=query.pixels)
            texts = []
            for i, raw in enumerate(query.instructions):
                try:
                    texts.append(check_instruction(raw))
                except InstructionError as exc:
                    where = f"instruction {i + 1}: " if len(query.instructions) > 1 else ""
                    raise from_library_error(InstructionError(f"{where}{exc}"), index=i) from None
            out = [self._plan_one(entry, text, model_name, query, start, goal, i) for i, text in enumerate(texts)]
        except IgprmError as exc:
            raise from_library_error(exc) from None
        return {"map": entry.to_dict(), "model": model_name, "seed": query.seed, "nodes": query.nodes,
                "coordinates": "pixels" if query.pixels else "world",
                "start": {"pixels": start.tolist(), "world": grid.pixel_to_world(start).tolist()},
                "goal": {"pixels": goal.tolist(), "world": grid.pixel_to_world(goal).tolist()},
                "server_ms": round((time.perf_counter() - t0) * 1e3, 3)}, out

    def _plan_one(self, entry: MapEntry, text: str, model_name: str, query: PlanQuery,
                  start: np.ndarray, goal: np.ndarray, index: int) -> tuple[dict[str, Any], Prepared]:
        try:
            prepared, hit, prep_ms = self.prepare(entry, text, model_name, query.nodes, query.seed, query.force,
                                                  query.regions, query.regions_id, query.max_speed)
        except RefusedInstructionError as exc:  # the gate's refusal
            raise self._refusal(exc, text, index) from None
        with self._query_lock:
            result = prepared.roadmap.query(start, goal, pixels=True)
            stored = self.results.add(entry.id, text, model_name, result)
            out = result_json(stored, hit=hit, prepare_ms=prep_ms)
        self.drawings.put(prepared.drawing_id, prepared.drawing_text)
        return out, prepared


def _thin(n: int, limit: int, seed: int = 0) -> np.ndarray:
    """Sorted indices of at most ``limit`` of ``n`` items (all when n <= limit; a fixed
    random subset otherwise)."""
    if n <= limit:
        return np.arange(n)
    return np.sort(np.random.default_rng(seed).choice(n, size=limit, replace=False))


def roadmap_json(map_roadmap: Any, max_edges: int) -> dict[str, Any]:
    """Roadmap nodes and edges in original-map pixels for drawing, at most ``max_edges``
    of each (a fixed subset, flagged ``thinned``)."""
    rm = map_roadmap.roadmap
    if rm is None:
        return {"nodes": [], "segments": [], "total_nodes": 0, "total_edges": 0, "thinned": False}
    pts = map_roadmap.resampling.to_original(rm.points)
    node_idx = _thin(len(pts), max_edges)
    edge_idx = _thin(len(rm.edges), max_edges)
    e = rm.edges[edge_idx]
    segments = np.concatenate([pts[e[:, 0]], pts[e[:, 1]]], axis=1) if len(e) else np.zeros((0, 4))
    return {"nodes": np.round(pts[node_idx], DRAW_DIGITS).tolist(),
            "segments": np.round(segments, DRAW_DIGITS).tolist(),
            "total_nodes": int(len(pts)), "total_edges": int(len(rm.edges)),
            "thinned": bool(len(node_idx) < len(pts) or len(edge_idx) < len(rm.edges))}


def result_json(stored: StoredResult, *, hit: bool, prepare_ms: float) -> dict[str, Any]:
    """The JSON of one planned instruction without its ``roadmap`` reference (see
    docs/web.md; :meth:`PlanEngine.plan` adds it); ``relevance`` is the gate's verdict where
    it ran one (the interpretation's)."""
    from igprm.support import to_jsonable

    result = stored.result
    summary = result.summary()
    interpretation = dict(summary.get("interpretation") or {}) or None
    rel = (interpretation or {}).get("relevance")
    timings = dict(summary["timings"])
    timings["prepare_ms"] = round(prepare_ms, 3)
    return to_jsonable({
        "id": stored.id,
        "instruction": stored.instruction,
        "model": stored.model,
        "success": summary["success"],
        "message": summary["message"],
        "path": summary["path"],
        "metrics": {"success": summary["success"], "length_px": summary["length"],
                    "length_m": summary["length_m"], "cost": summary["cost"],
                    "points": int(len(result.path_pixels)), "repaired_segments": summary["repaired_segments"],
                    "grid_fallback": summary["grid_fallback"], "nodes": summary["roadmap"]["nodes"],
                    "edges": summary["roadmap"]["edges"]},
        "interpretation": interpretation,
        "reading": summary.get("reading"),
        "refusal": summary.get("refusal"),
        "places": summary.get("places"),
        "clearance_kept_m": summary.get("clearance_kept_m"),
        "closest_m": summary.get("closest_m"),
        "constraints": summary.get("constraints", []),
        "notes": summary.get("notes", []),
        "relevance": rel,
        "working": summary["working"],
        "cost_map": {"url": stored.downloads()["cost_png"], "width": result.grid.width,
                     "height": result.grid.height},
        "downloads": stored.downloads(),
        "cached": bool(hit),
        "timings": timings,
    })
