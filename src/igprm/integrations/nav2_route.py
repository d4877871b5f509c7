"""The instruction-shaped roadmap as a Nav2 Route Server graph (``nav2_route``, GeoJSON).

:func:`export_route_graph` writes a prepared map's roadmap (:class:`igprm.dropin.MapRoadmap`)
as the GeoJSON FeatureCollection that Nav2's ``GeoJsonGraphFileLoader`` reads
(nav2_route ``src/plugins/graph_file_loaders/geojson_graph_file_loader.cpp``):

* nodes are ``Point`` features, ``properties: {id, frame: "map", metadata: {class}}``,
  coordinates ``[x, y]`` in map-frame metres;
* every edge is directed, so each kept roadmap edge is two ``LineString`` features,
  ``properties: {id, startid, endid, cost, overridable: false, metadata: {class}}``;
* ids are unique across nodes and edges (nodes 0..N-1, then the edges) and at most
  :data:`MAX_ID` = 65,535, because ``ComputeRoute`` and ``DynamicEdges`` carry them as uint16;
* ``cost`` is the edge's cost under the sentence in metres, ``∫ (floor + cost) ds`` (the
  roadmap's edge rule, :mod:`igprm.planning.edgecost`, times the working resolution), and
  ``overridable: false`` makes Nav2 plan with it even when scorer plugins are loaded
  (``RoutePlanner::getTraversalCost``);
* ``metadata.class`` is the region a node lies in, or an edge's midpoint (SemanticScorer's
  default ``semantic_key``); absent outside every region. ``speed_limit`` is not written
  yet: it waits for the reading's speed zones.

The roadmap is made a graph worth driving on first (:func:`route_graph`): avoided places
stay out, the edges are thinned to a cost spanner (:func:`igprm.planning.spanner.cost_spanner`,
every pair's cheapest cost within ``stretch`` of the roadmap's), dead ends the sentence's
cost avoids are pruned (a node with one edge whose mean cost is at least ``dead_end_cost``,
repeatedly), a via place keeps the node nearest its via point, and nodes left without an
edge are dropped. The report (:class:`RouteGraphReport`) says the sizes and the stretch
measured on sampled node pairs; the file carries it under the foreign member ``"igprm"``,
pairs included, so :func:`check_route_graph` can re-check them.

:func:`load_route_graph` reads any Nav2 route graph (Point nodes, LineString or
MultiLineString edges, ``cost``, ``overridable``, ``metadata``) and refuses, with one
:class:`igprm.RouteGraphError` line each, what Nav2's loader refuses (no nodes, no edges, a
missing id, an edge naming a missing node) and what it does not check but should
(duplicate ids, non-finite coordinates, ids over 65,535, a cost Nav2 cannot plan with).
"""

from __future__ import annotations

import json
import logging
import math
import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components, dijkstra

from igprm.errors import ParameterError, RouteGraphError
from igprm.planning.spanner import cost_spanner, symmetric_graph
from igprm.support import atomic_write, to_jsonable

logger = logging.getLogger(__name__)

PathLike = str | os.PathLike[str]

#: Largest node or edge id: Nav2's ComputeRoute goal and DynamicEdges requests hold uint16.
MAX_ID = 65_535
#: Default stretch of the cost spanner.
DEFAULT_STRETCH = 1.05
#: Default mean cost (on the [0, 1] cost scale) from which a dead end is pruned.
DEFAULT_DEAD_END_COST = 0.5
#: Node pairs sampled to measure the stretch (and written for re-checking).
DEFAULT_PAIRS = 50
#: The TF frame written on every node.
FRAME = "map"
#: Largest route graph file read (bytes).
MAX_FILE_BYTES = 256 * 1024 * 1024
#: Relative tolerance of :func:`check_route_graph`'s pair costs (the file holds float64 reprs).
PAIR_RTOL = 1e-9
#: Sampling step (original px) of the avoided-region test along edges.
_AVOID_STEP = 0.5


# ----------------------------------------------------------------------------- the graph
@dataclass(frozen=True, eq=False)
class RouteGraph:
    """A directed route graph as Nav2's Route Server holds it.

    Attributes:
        node_ids: int64 (N,) node ids, file order.
        xy: float64 (N, 2) node coordinates (x, y), metres in ``frame``.
        edge_ids: int64 (E,) edge ids.
        start, end: intp (E,) indices into the nodes (not ids) of each edge's ends.
        cost: float64 (E,) the file's ``cost`` (NaN where absent).
        overridable: bool (E,) the file's ``overridable`` (Nav2's default True where absent).
        node_class, edge_class: ``metadata.class`` per node / edge (None where absent).
        frames: the node frames named (``frame`` properties), sorted.
    """

    node_ids: np.ndarray
    xy: np.ndarray
    edge_ids: np.ndarray
    start: np.ndarray
    end: np.ndarray
    cost: np.ndarray
    overridable: np.ndarray
    node_class: tuple[str | None, ...]
    edge_class: tuple[str | None, ...]
    frames: tuple[str, ...] = ()
    _index: dict[int, int] = field(default_factory=dict, init=False, repr=False)

    def __post_init__(self) -> None:
        self._index.update({int(i): k for k, i in enumerate(self.node_ids)})

    @property
    def n_nodes(self) -> int:
        return int(len(self.node_ids))

    @property
    def n_edges(self) -> int:
        return int(len(self.edge_ids))

    def node_index(self, node_id: int) -> int:
        """Index of the node with id ``node_id`` (RouteGraphError when there is none)."""
        try:
            return self._index[int(node_id)]
        except (KeyError, TypeError, ValueError):
            raise RouteGraphError(f"the route graph has no node {node_id!r}") from None

    def traversal_costs(self) -> np.ndarray:
        """float64 (E,): what Nav2 plans with when no scorer overrides: the file's ``cost``,
        and the edge's length (DistanceScorer) where the file gives none."""
        d = self.xy[self.end] - self.xy[self.start]
        return np.where(np.isnan(self.cost), np.hypot(d[:, 0], d[:, 1]), self.cost)

    def matrix(self) -> csr_matrix:
        """(N, N) directed CSR matrix of :meth:`traversal_costs` (parallel edges: the cheapest)."""
        w = self.traversal_costs()
        order = np.lexsort((w, self.end, self.start))
        s, e, w = self.start[order], self.end[order], w[order]
        first = np.ones(len(s), dtype=bool)
        first[1:] = (s[1:] != s[:-1]) | (e[1:] != e[:-1])
        return csr_matrix((w[first], (s[first], e[first])), shape=(self.n_nodes, self.n_nodes))

    def costs_between(self, sources: Any, targets: Any) -> np.ndarray:
        """float64 (K,): the cheapest directed cost from each source node id to the target
        node id beside it (scipy Dijkstra over :meth:`traversal_costs`; inf when unjoined)."""
        a = np.array([self.node_index(i) for i in np.asarray(sources).ravel()], dtype=np.intp)
        b = np.array([self.node_index(i) for i in np.asarray(targets).ravel()], dtype=np.intp)
        if len(a) != len(b):
            raise ParameterError(f"{len(a)} sources but {len(b)} targets")
        if not len(a):
            return np.zeros(0)
        uniq, row = np.unique(a, return_inverse=True)
        return dijkstra(self.matrix(), directed=True, indices=uniq)[row, b]

    def classes(self) -> dict[str, int]:
        """{class: number of nodes and edges carrying it}."""
        out: dict[str, int] = {}
        for c in (*self.node_class, *self.edge_class):
            if c is not None:
                out[c] = out.get(c, 0) + 1
        return out

    def to_geojson(self, extra: dict[str, Any] | None = None) -> dict[str, Any]:
        """The FeatureCollection Nav2 reads (``extra`` goes under the foreign member "igprm")."""
        features: list[dict[str, Any]] = []
        frame = self.frames[0] if len(self.frames) == 1 else FRAME
        for i, (x, y), cls in zip(self.node_ids.tolist(), np.round(self.xy, 4).tolist(), self.node_class):
            props: dict[str, Any] = {"id": i, "frame": frame}
            if cls is not None:
                props["metadata"] = {"class": cls}
            features.append({"type": "Feature", "properties": props,
                             "geometry": {"type": "Point", "coordinates": [x, y]}})
        xy = np.round(self.xy, 4).tolist()
        ids = self.node_ids.tolist()
        for k, s, e, c, o, cls in zip(self.edge_ids.tolist(), self.start.tolist(), self.end.tolist(),
                                      self.cost.tolist(), self.overridable.tolist(), self.edge_class):
            props = {"id": k, "startid": ids[s], "endid": ids[e]}
            if not math.isnan(c):
                props["cost"] = c
            props["overridable"] = bool(o)
            if cls is not None:
                props["metadata"] = {"class": cls}
            features.append({"type": "Feature", "properties": props,
                             "geometry": {"type": "LineString", "coordinates": [xy[s], xy[e]]}})
        doc: dict[str, Any] = {"type": "FeatureCollection", "name": "igprm_route_graph"}
        if extra is not None:
            doc["igprm"] = to_jsonable(extra)
        doc["features"] = features
        return doc


# ----------------------------------------------------------------------------- reading
def _fail(where: str, message: str) -> RouteGraphError:
    return RouteGraphError(f"{where}: {message}")


def _uint_id(value: Any, what: str, where: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise _fail(where, f"{what} must be an unsigned integer, got {value!r}"[:200])
    if value < 0:
        raise _fail(where, f"{what} {value} is negative; Nav2 ids are unsigned")
    if value > MAX_ID:
        raise _fail(where, f"{what} {value} is over {MAX_ID:,} (Nav2's route actions and services carry ids "
                           "as uint16)")
    return value


def _metadata_class(props: dict[str, Any], where: str) -> str | None:
    meta = props.get("metadata")
    if meta is None:
        return None
    if not isinstance(meta, dict):
        raise _fail(where, f"metadata must be an object, got {type(meta).__name__}")
    cls = meta.get("class")
    if cls is not None and not isinstance(cls, str):
        raise _fail(where, f"metadata.class must be a string (SemanticScorer reads one), got {cls!r}"[:200])
    return cls


def _number(value: Any) -> float | None:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    v = float(value)
    return v if math.isfinite(v) else None


def route_graph_from_geojson(doc: Any, where: str = "route graph") -> RouteGraph:
    """The :class:`RouteGraph` of a parsed GeoJSON document (see :func:`load_route_graph`)."""
    if not isinstance(doc, dict):
        raise _fail(where, f"not a GeoJSON object (got {type(doc).__name__})")
    features = doc.get("features")
    if not isinstance(features, list):
        raise _fail(where, "no 'features' list (a route graph is a GeoJSON FeatureCollection)")
    nodes: list[tuple[int, float, float, str | None, str | None]] = []
    edges: list[tuple[int, int, int, float, bool, str | None]] = []
    seen: dict[int, str] = {}
    for k, feature in enumerate(features):
        at = f"{where}: feature {k}"
        if not isinstance(feature, dict):
            raise RouteGraphError(f"{at} is not an object")
        geometry, props = feature.get("geometry"), feature.get("properties")
        if not isinstance(geometry, dict) or not isinstance(geometry.get("type"), str):
            raise RouteGraphError(f"{at} has no geometry type")
        kind = geometry["type"]
        if kind not in ("Point", "LineString", "MultiLineString"):
            continue  # Nav2's loader skips other geometries
        if not isinstance(props, dict):
            raise RouteGraphError(f"{at} ({kind}) has no properties object")
        if "id" not in props:
            raise RouteGraphError(f"{at} ({kind}) has no 'id'")
        ident = _uint_id(props["id"], "id", at)
        role = "node" if kind == "Point" else "edge"
        if ident in seen:
            both = "two edges" if seen[ident] == role == "edge" else "two nodes" if seen[ident] == role \
                else "a node and an edge"
            raise RouteGraphError(f"{at}: id {ident} is used twice ({both}); ids must be unique across nodes "
                                  "and edges")
        seen[ident] = role
        cls = _metadata_class(props, f"{at} ({role} {ident})")
        if kind == "Point":
            coords = geometry.get("coordinates")
            xy = [_number(c) for c in coords[:2]] if isinstance(coords, list) and len(coords) >= 2 else None
            if xy is None or None in xy:
                raise RouteGraphError(f"{at} (node {ident}) needs finite [x, y] coordinates, got "
                                      f"{json.dumps(coords, default=str)[:80]}")
            frame = props.get("frame")
            if frame is not None and not isinstance(frame, str):
                raise RouteGraphError(f"{at} (node {ident}): frame must be a string, got {frame!r}"[:200])
            nodes.append((ident, xy[0], xy[1], frame, cls))  # type: ignore[arg-type]
            continue
        ends = []
        for key in ("startid", "endid"):
            if key not in props:
                raise RouteGraphError(f"{at} (edge {ident}) has no '{key}'")
            ends.append(_uint_id(props[key], key, f"{at} (edge {ident})"))
        cost = math.nan
        if "cost" in props:
            c = _number(props["cost"])
            if c is None:
                raise RouteGraphError(f"{at} (edge {ident}): cost must be a finite number, got "
                                      f"{props['cost']!r}"[:200])
            if c < 0:
                raise RouteGraphError(f"{at} (edge {ident}): cost {c:g} is negative; Nav2 plans with costs > 0")
            cost = c
        over = props.get("overridable", True)
        if not isinstance(over, bool):
            raise RouteGraphError(f"{at} (edge {ident}): overridable must be true or false, got {over!r}"[:200])
        if not over and not (cost > 0):
            raise RouteGraphError(f"{at} (edge {ident}) is not overridable but has no positive cost; Nav2 "
                                  "refuses to plan over it")
        edges.append((ident, ends[0], ends[1], cost, over, cls))
    if not nodes or not edges:
        raise _fail(where, f"the graph has {len(nodes)} nodes and {len(edges)} edges; Nav2 needs both "
                           "(nodes are Point features, edges LineString or MultiLineString)")
    index = {n[0]: i for i, n in enumerate(nodes)}
    for ident, s, e, *_ in edges:
        for key, end in (("startid", s), ("endid", e)):
            if end not in index:
                role = seen.get(end)
                raise _fail(where, f"edge {ident}: {key} {end} is not a node"
                                   + (f" (it is an {role})" if role else ""))
    return RouteGraph(
        node_ids=np.array([n[0] for n in nodes], dtype=np.int64),
        xy=np.array([[n[1], n[2]] for n in nodes], dtype=np.float64).reshape(-1, 2),
        edge_ids=np.array([e[0] for e in edges], dtype=np.int64),
        start=np.array([index[e[1]] for e in edges], dtype=np.intp),
        end=np.array([index[e[2]] for e in edges], dtype=np.intp),
        cost=np.array([e[3] for e in edges], dtype=np.float64),
        overridable=np.array([e[4] for e in edges], dtype=bool),
        node_class=tuple(n[4] for n in nodes), edge_class=tuple(e[5] for e in edges),
        frames=tuple(sorted({n[3] for n in nodes if n[3] is not None})))


def _read_document(path: PathLike) -> tuple[Any, str]:
    src = Path(path)
    where = str(src)
    if not src.is_file():
        raise RouteGraphError(f"route graph file not found: {src}")
    size = src.stat().st_size
    if size > MAX_FILE_BYTES:
        raise _fail(where, f"{size:,} bytes is over the {MAX_FILE_BYTES:,}-byte limit")
    try:
        return json.loads(src.read_bytes().decode("utf-8")), where
    except (UnicodeDecodeError, ValueError, RecursionError) as exc:
        raise _fail(where, f"not valid JSON ({str(exc).splitlines()[0][:120]})") from None


def load_route_graph(path: PathLike) -> RouteGraph:
    """Read a Nav2 route graph GeoJSON file (written by igprm or by anyone else).

    Raises:
        RouteGraphError: a missing or unreadable file, a document without nodes or edges,
            a feature without an id, a duplicate id, an id over :data:`MAX_ID`, an edge whose
            ``startid``/``endid`` names no node, non-finite coordinates, a cost that is not a
            finite number >= 0 (or not positive on an edge that is not overridable), metadata
            that is not an object; one line each.
    """
    doc, where = _read_document(path)
    return route_graph_from_geojson(doc, where)


@dataclass(frozen=True)
class RouteGraphCheck:
    """What :func:`check_route_graph` found: the graph, and the igprm pairs re-checked.

    Attributes:
        graph: the loaded :class:`RouteGraph`.
        pairs: sampled pairs in the file's ``igprm`` member (0 for other files).
        pairs_max_error: largest relative difference between the file's recorded pair costs
            and a Dijkstra on the loaded graph (None without pairs).
        report: the file's ``igprm`` member (None for other files).
    """

    graph: RouteGraph
    pairs: int
    pairs_max_error: float | None
    report: dict[str, Any] | None

    def line(self, where: str) -> str:
        """One human line."""
        g = self.graph
        classes = g.classes()
        costs = int(np.isfinite(g.cost).sum())
        fixed = int((~g.overridable).sum())
        text = (f"{where}: a valid Nav2 route graph: {g.n_nodes:,} nodes, {g.n_edges:,} directed edges, ids up to "
                f"{max(int(g.node_ids.max()), int(g.edge_ids.max())):,}; {costs:,} edges with a cost "
                f"({fixed:,} not overridable); frame {', '.join(g.frames) or 'none given'}")
        if classes:
            text += f"; classes {', '.join(sorted(classes))}"
        if self.pairs:
            text += f"; {self.pairs} recorded pair costs re-checked (largest difference {self.pairs_max_error:.1e})"
        return text

    def to_dict(self) -> dict[str, Any]:
        g = self.graph
        return {"nodes": g.n_nodes, "edges": g.n_edges,
                "max_id": max(int(g.node_ids.max()), int(g.edge_ids.max())),
                "edges_with_cost": int(np.isfinite(g.cost).sum()), "not_overridable": int((~g.overridable).sum()),
                "frames": list(g.frames), "classes": g.classes(), "pairs": self.pairs,
                "pairs_max_error": self.pairs_max_error}


def check_route_graph(path: PathLike) -> RouteGraphCheck:
    """Validate a route graph file (:func:`load_route_graph`'s refusals); for a file igprm
    wrote, also re-run Dijkstra on its recorded node pairs and refuse when a cost differs
    from the recorded one by more than :data:`PAIR_RTOL` (relative)."""
    doc, where = _read_document(path)
    graph = route_graph_from_geojson(doc, where)
    extra = doc.get("igprm")
    if not isinstance(extra, dict) or not isinstance(extra.get("pairs"), list) or not extra["pairs"]:
        return RouteGraphCheck(graph, 0, None, extra if isinstance(extra, dict) else None)
    try:
        rows = np.array([[p["from"], p["to"], p["cost"]] for p in extra["pairs"]], dtype=np.float64)
        if not np.isfinite(rows).all() or (rows[:, :2] != np.round(rows[:, :2])).any():
            raise ValueError("non-integer ids or non-finite costs")
    except (TypeError, KeyError, ValueError, IndexError) as exc:
        raise _fail(where, f"the igprm pairs are malformed ({type(exc).__name__}: {exc})"[:200]) from None
    got = graph.costs_between(rows[:, 0].astype(np.int64), rows[:, 1].astype(np.int64))
    err = np.abs(got - rows[:, 2]) / np.maximum(np.abs(rows[:, 2]), 1e-300)
    worst = int(np.argmax(err))
    if not err[worst] <= PAIR_RTOL:
        raise _fail(where, f"recorded pair {int(rows[worst, 0])} -> {int(rows[worst, 1])} costs {rows[worst, 2]:.6g} "
                           f"but Dijkstra on the file gives {got[worst]:.6g}")
    return RouteGraphCheck(graph, len(rows), float(err.max()), extra)


# ----------------------------------------------------------------------------- export
@dataclass
class RouteGraphReport:
    """What :func:`route_graph` made of a roadmap.

    Attributes:
        nodes, edges: the graph's nodes and directed edges (two per kept roadmap edge).
        roadmap_nodes, roadmap_edges: the roadmap's nodes and (undirected) edges.
        max_id: the largest id written (<= :data:`MAX_ID`).
        stretch: the spanner's bound; ``stretch_max`` / ``stretch_median`` the ratios measured
            on ``pairs`` sampled node pairs (graph cost / roadmap graph cost).
        avoided_nodes, avoided_edges: roadmap nodes and edges removed inside avoided places.
        dead_ends: nodes pruned as costly dead ends; ``isolated``: nodes left without edges.
        via_nodes: {via place: id of the node kept inside it}.
        classes: {class: nodes and edges carrying it}.
        components: connected pieces of the graph.
        sample: [{"from", "to", "cost", "roadmap_cost"}] per sampled pair (ids, metres).
        instruction, reading: the sentence and its reading.
        export_ms: milliseconds from the prepared roadmap to the graph (file writing apart).
        path: the file written (None before writing).
    """

    nodes: int
    edges: int
    roadmap_nodes: int
    roadmap_edges: int
    max_id: int
    stretch: float
    stretch_max: float | None
    stretch_median: float | None
    avoided_nodes: int
    avoided_edges: int
    dead_ends: int
    isolated: int
    via_nodes: dict[str, int]
    classes: dict[str, int]
    components: int
    sample: list[dict[str, Any]]
    instruction: str | None
    reading: dict[str, Any] | None
    export_ms: float = 0.0
    write_ms: float = 0.0
    path: str | None = None
    notes: list[str] = field(default_factory=list)

    def to_dict(self, *, pairs: bool = True) -> dict[str, Any]:
        out = {k: getattr(self, k) for k in self.__dataclass_fields__ if k != "sample"}
        out["format"] = "nav2_route geojson (igprm)"
        if pairs:
            out["pairs"] = self.sample
        out["pairs_sampled"] = len(self.sample)
        return to_jsonable(out)

    def line(self) -> str:
        """One human line: sizes, stretch, what was left out."""
        text = (f"route graph: {self.nodes:,} nodes, {self.edges:,} directed edges (roadmap {self.roadmap_nodes:,} "
                f"nodes, {self.roadmap_edges:,} edges), ids up to {self.max_id:,}; stretch <= {self.stretch:g}")
        if self.stretch_max is not None:
            text += f" (largest {self.stretch_max:.3f} on {len(self.sample)} sampled pairs)"
        left = [f"{n} {what}" for n, what in ((self.dead_ends, "costly dead ends"),
                                              (self.avoided_nodes, "nodes in avoided places")) if n]
        if left:
            text += f"; left out {', '.join(left)}"
        return text


def _labels(grid: Any, masks: dict[str, np.ndarray]) -> tuple[np.ndarray, list[str]]:
    """int32 (H, W) label image (0 = no region, k = names[k - 1]; first region wins)."""
    names = list(masks)
    label = np.zeros(grid.shape, dtype=np.int32)
    for k, name in enumerate(names, start=1):
        label[(label == 0) & masks[name]] = k
    return label, names


def _lookup(label: np.ndarray, names: list[str], px: np.ndarray) -> list[str | None]:
    h, w = label.shape
    r = np.clip(np.floor(px[:, 1]).astype(np.intp), 0, h - 1)
    c = np.clip(np.floor(px[:, 0]).astype(np.intp), 0, w - 1)
    return [names[v - 1] if v else None for v in label[r, c].tolist()]


def _edges_touching(mask: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """bool (E,): segments a -> b (original px) with a sample point in ``mask`` (every
    :data:`_AVOID_STEP` px or closer)."""
    out = np.zeros(len(a), dtype=bool)
    if not len(a):
        return out
    h, w = mask.shape
    steps = np.maximum(1, np.ceil(np.hypot(*(b - a).T) / _AVOID_STEP).astype(np.intp))
    for lo in range(0, len(a), 4096):
        s = steps[lo:lo + 4096]
        seg = np.repeat(np.arange(lo, lo + len(s)), s + 1)
        t = (np.arange(int((s + 1).sum())) - np.repeat(np.cumsum(s + 1) - (s + 1), s + 1)) / np.repeat(s, s + 1)
        p = a[seg] + t[:, None] * (b[seg] - a[seg])
        hit = mask[np.clip(p[:, 1].astype(np.intp), 0, h - 1), np.clip(p[:, 0].astype(np.intp), 0, w - 1)]
        out[np.unique(seg[hit])] = True
    return out


def _prune_dead_ends(n: int, edges: np.ndarray, costly: np.ndarray, protected: np.ndarray) -> np.ndarray:
    """bool (E,) edges kept after removing, repeatedly, the nodes with one edge that is
    ``costly`` (and not ``protected``)."""
    keep = np.ones(len(edges), dtype=bool)
    while True:
        deg = np.bincount(edges[keep].ravel(), minlength=n)
        leaf = (deg == 1) & ~protected
        drop = keep & costly & (leaf[edges[:, 0]] | leaf[edges[:, 1]])
        if not drop.any():
            return keep
        keep &= ~drop


def _sample_pairs(labels: np.ndarray, count: int, rng: np.random.Generator) -> np.ndarray:
    """intp (K, 2) distinct node pairs inside one component each, up to ``count``."""
    n = len(labels)
    sizes = np.bincount(labels)
    if n < 2 or sizes.max() < 2:
        return np.zeros((0, 2), dtype=np.intp)
    weight = np.where(sizes[labels] >= 2, sizes[labels], 0).astype(np.float64)
    out: list[tuple[int, int]] = []
    for _ in range(count * 20):
        if len(out) >= count:
            break
        a = int(rng.choice(n, p=weight / weight.sum()))
        same = np.flatnonzero(labels == labels[a])
        b = int(rng.choice(same))
        if a != b and (a, b) not in out:
            out.append((a, b))
    return np.array(out, dtype=np.intp).reshape(-1, 2)


def route_graph(prepared: Any, *, regions: Any = None, stretch: float = DEFAULT_STRETCH,
                dead_end_cost: float = DEFAULT_DEAD_END_COST, pairs: int = DEFAULT_PAIRS,
                seed: int = 0) -> tuple[RouteGraph, RouteGraphReport]:
    """The Nav2 route graph of a prepared map's roadmap, and its report.

    Args:
        prepared: a :class:`igprm.dropin.MapRoadmap` with a roadmap (planner "igprm" or "prm").
        regions: the named places whose names become ``metadata.class``
            (:class:`igprm.regions.Regions`; default: the prepared map's regions, else the
            places its sentence names).
        stretch: the cost spanner's bound (>= 1).
        dead_end_cost: prune a dead end whose edge's mean cost is at least this ([0, 1];
            above 1 prunes none).
        pairs: node pairs sampled to measure the stretch.
        seed: seed of the pair sample.

    Raises:
        ParameterError: no roadmap, a bad ``stretch``/``dead_end_cost``/``pairs``, or a
            graph over :data:`MAX_ID` ids (the message says how many nodes would fit).
    """
    t0 = time.perf_counter()
    rm = getattr(prepared, "roadmap", None)
    if rm is None:
        raise ParameterError(f"planner {getattr(prepared, 'planner', None)!r} builds no roadmap to export; "
                             "use 'igprm' or 'prm'")
    if not (isinstance(dead_end_cost, (int, float)) and math.isfinite(dead_end_cost)):
        raise ParameterError(f"dead_end_cost must be a finite number, got {dead_end_cost!r}")
    if isinstance(pairs, bool) or not isinstance(pairs, int) or pairs < 0:
        raise ParameterError(f"pairs must be an integer >= 0, got {pairs!r}")
    grid = prepared.loaded_grid
    px = prepared.resampling.to_original(rm.points)
    edges, weights = rm.edges, rm.weights * float(prepared.working.resolution)
    notes: list[str] = []
    alive, usable, avoided_edges = _keep_out(prepared.places, px, edges)
    usable &= weights > 0
    protected, via_index = _via_nodes(prepared.places, px, edges, usable & alive[edges].all(axis=1), notes)
    usable &= alive[edges].all(axis=1)

    keep, dead_ends = _thin(rm, edges, weights, usable, protected, stretch, dead_end_cost)
    used = np.bincount(edges[keep].ravel(), minlength=rm.n_nodes) > 0
    spanned = np.bincount(edges[usable].ravel(), minlength=rm.n_nodes) > 0
    old = np.flatnonzero(used)
    new_of = np.full(rm.n_nodes, -1, dtype=np.intp)
    new_of[old] = np.arange(len(old))
    kept = edges[keep]
    m = len(old) + 2 * len(kept)
    if m - 1 > MAX_ID:
        fit = int((MAX_ID + 1) * len(old) / max(m, 1))
        raise ParameterError(f"the route graph needs {m:,} ids ({len(old):,} nodes, {2 * len(kept):,} directed edges) "
                             f"but Nav2 takes ids up to {MAX_ID:,}; build the roadmap with about {fit:,} nodes "
                             "(--nodes) or allow a larger --stretch")
    s, e = new_of[kept[:, 0]], new_of[kept[:, 1]]
    cost = weights[keep]
    node_class, edge_class = _classes(prepared, regions, grid, px[old], 0.5 * (px[kept[:, 0]] + px[kept[:, 1]]))
    graph = RouteGraph(node_ids=np.arange(len(old), dtype=np.int64), xy=grid.pixel_to_world(px[old]),
                       edge_ids=np.arange(len(old), m, dtype=np.int64),
                       start=np.concatenate([s, e]).astype(np.intp), end=np.concatenate([e, s]).astype(np.intp),
                       cost=np.concatenate([cost, cost]), overridable=np.zeros(2 * len(kept), dtype=bool),
                       node_class=tuple(node_class), edge_class=tuple(edge_class + edge_class), frames=(FRAME,))

    sparse = symmetric_graph(len(old), np.stack([s, e], 1), cost)
    components, comp = connected_components(sparse, directed=False)
    chosen = _sample_pairs(comp, pairs, np.random.default_rng(seed))
    sample = _pair_costs(chosen, sparse, symmetric_graph(rm.n_nodes, edges[usable], weights[usable]), old)
    ratios = np.array([p["cost"] / p["roadmap_cost"] for p in sample])
    report = RouteGraphReport(
        nodes=graph.n_nodes, edges=graph.n_edges, roadmap_nodes=rm.n_nodes, roadmap_edges=rm.n_edges, max_id=m - 1,
        stretch=float(stretch), stretch_max=float(ratios.max()) if len(ratios) else None,
        stretch_median=float(np.median(ratios)) if len(ratios) else None,
        avoided_nodes=int((~alive).sum()), avoided_edges=avoided_edges, dead_ends=dead_ends,
        isolated=int((alive & ~spanned).sum()), via_nodes={k: int(new_of[v]) for k, v in via_index.items()},
        classes=graph.classes(), components=int(components), sample=sample,
        instruction=getattr(prepared, "instruction", None),
        reading=(getattr(prepared, "interpretation", None) or {}).get("reading"), notes=notes)
    report.export_ms = (time.perf_counter() - t0) * 1e3
    logger.info("%s (%.0f ms)", report.line(), report.export_ms)
    return graph, report


def _at(mask: np.ndarray, px: np.ndarray) -> np.ndarray:
    """bool (N,): ``mask`` at the cells of original pixel points ``px`` (clipped onto it)."""
    h, w = mask.shape
    return mask[np.clip(px[:, 1].astype(np.intp), 0, h - 1), np.clip(px[:, 0].astype(np.intp), 0, w - 1)]


def _keep_out(places: Any, px: np.ndarray, edges: np.ndarray) -> tuple[np.ndarray, np.ndarray, int]:
    """(bool (N,) nodes outside every avoided place, bool (E,) edges that touch none, the
    number of edges dropped for touching one). With impassable places the roadmap was built
    with their cells blocked, so only its nodes are checked."""
    usable = np.ones(len(edges), dtype=bool)
    avoid = places.avoid_mask() if places is not None else None
    if avoid is None:
        return np.ones(len(px), dtype=bool), usable, 0
    alive = ~_at(avoid, px)
    if places.mode == "impassable":
        return alive, usable, 0
    crossing = _edges_touching(avoid, px[edges[:, 0]], px[edges[:, 1]]) & alive[edges].all(axis=1)
    return alive, ~crossing, int(crossing.sum())


def _via_nodes(places: Any, px: np.ndarray, edges: np.ndarray, usable: np.ndarray,
               notes: list[str]) -> tuple[np.ndarray, dict[str, int]]:
    """(bool (N,) protected nodes, {via place: roadmap node}): per via place, the node inside
    it with a usable edge nearest its via point (a note when there is none)."""
    protected = np.zeros(len(px), dtype=bool)
    chosen: dict[str, int] = {}
    if places is None or not places.via_points:
        return protected, chosen
    has_edge = np.bincount(edges[usable].ravel(), minlength=len(px)) > 0
    for name, point in places.via_points.items():
        cand = np.flatnonzero(_at(places.masks[name], px) & has_edge)
        if not len(cand):
            notes.append(f"the via place {name!r} holds no roadmap node with an edge; the graph has none inside it")
            continue
        chosen[name] = int(cand[np.argmin(np.hypot(*(px[cand] - point).T))])
        protected[chosen[name]] = True
    return protected, chosen


def _thin(rm: Any, edges: np.ndarray, weights: np.ndarray, usable: np.ndarray, protected: np.ndarray,
          stretch: float, dead_end_cost: float) -> tuple[np.ndarray, int]:
    """(bool (E,) edges kept, dead ends pruned): the cost spanner of the usable edges, then
    the costly dead ends pruned (a "prm" roadmap's weights are lengths: none is costly)."""
    idx = np.flatnonzero(usable)
    keep = np.zeros(len(edges), dtype=bool)
    keep[idx[cost_spanner(rm.n_nodes, edges[idx], weights[idx], stretch)]] = True
    if rm.policy == "igprm":
        seg = rm.points[edges[:, 1]] - rm.points[edges[:, 0]]
        costly = (rm.weights / np.maximum(np.hypot(seg[:, 0], seg[:, 1]), 1e-12) - rm.floor) >= dead_end_cost
    else:
        costly = np.zeros(len(edges), dtype=bool)
    before = np.bincount(edges[keep].ravel(), minlength=rm.n_nodes) > 0
    spanned = np.flatnonzero(keep)
    keep[spanned] = _prune_dead_ends(rm.n_nodes, edges[spanned], costly[spanned], protected)
    after = np.bincount(edges[keep].ravel(), minlength=rm.n_nodes) > 0
    return keep, int((before & ~after).sum())


def _classes(prepared: Any, regions: Any, grid: Any, nodes_px: np.ndarray,
             mids_px: np.ndarray) -> tuple[list[str | None], list[str | None]]:
    """``metadata.class`` of the nodes and of the edges (by midpoint): the region holding
    them, from ``regions``, else the prepared map's regions, else the sentence's places."""
    places = prepared.places
    source = regions if regions is not None else getattr(prepared, "regions", None)
    if source is not None:
        masks = source.masks(grid)
    elif places is not None:
        masks = {k: v for k, v in places.masks.items() if k not in places.request.avoid}
    else:
        return [None] * len(nodes_px), [None] * len(mids_px)
    label, names = _labels(grid, masks)
    return _lookup(label, names, nodes_px), _lookup(label, names, mids_px)


def _pair_costs(chosen: np.ndarray, sparse: csr_matrix, dense: csr_matrix, old: np.ndarray) -> list[dict[str, Any]]:
    """[{"from", "to", "cost", "roadmap_cost"}]: per sampled pair of graph node ids, its
    cheapest cost on the graph and on the roadmap between the same nodes (metres)."""
    if not len(chosen):
        return []
    uniq, row = np.unique(chosen[:, 0], return_inverse=True)
    on_graph = dijkstra(sparse, directed=True, indices=uniq)[row, chosen[:, 1]]
    uniq, row = np.unique(old[chosen[:, 0]], return_inverse=True)
    on_roadmap = dijkstra(dense, directed=True, indices=uniq)[row, old[chosen[:, 1]]]
    return [{"from": int(a), "to": int(b), "cost": float(c), "roadmap_cost": float(d)}
            for (a, b), c, d in zip(chosen.tolist(), on_graph, on_roadmap)]


def export_route_graph(prepared: Any, path: PathLike, **kwargs: Any) -> RouteGraphReport:
    """Write the Nav2 route graph of ``prepared`` (:func:`route_graph`, same keyword
    arguments) to ``path`` (GeoJSON, atomically, folders created); returns the report.

    Raises:
        ParameterError: ``path`` does not end in ``.geojson`` or ``.json``; what
            :func:`route_graph` raises.
    """
    out = Path(path)
    if out.suffix.lower() not in (".geojson", ".json"):
        raise ParameterError(f"a route graph file must end in .geojson or .json, got {out}")
    graph, report = route_graph(prepared, **kwargs)
    t0 = time.perf_counter()
    report.path = str(out)
    doc = graph.to_geojson(report.to_dict())
    atomic_write(out, json.dumps(doc, separators=(",", ":"), allow_nan=False).encode())
    report.write_ms = (time.perf_counter() - t0) * 1e3
    logger.info("wrote route graph %s", out)
    return report
