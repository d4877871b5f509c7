"""Path shortcutting and clearance-keeping smoothing that respect the cost map.

A roadmap path is a polyline through sampled nodes: it zig-zags and, once shortcut, runs
tangent to obstacle corners. :class:`PathRefiner` prepares an occupancy (and cost) map once
and refines paths on it; :func:`refine_path` is the one-call form.

* **Shortcutting** (:meth:`PathRefiner.shortcut`): replace the waypoints between ``i`` and
  ``j`` by the straight segment ``i -> j`` where that segment is collision-free (the exact
  closed-square test of :mod:`igprm.planning.collision`) and its weight under the IG-PRM edge
  rule (:mod:`igprm.planning.edgecost`; the length without a cost map) is not above the
  summed weights of the waypoints it replaces. Greedy, farthest ``j`` first (among the
  offsets of ``_LADDER``: every ``j`` up to 8 waypoints ahead, then a geometric ladder),
  repeated until nothing changes (at most :data:`SHORTCUT_PASSES` passes). Every step keeps the path free
  and never raises its cost, so the result is free and costs at most what the input cost.
* **Smoothing** (``smooth=True``, after shortcutting), two steps, each move checked:

  1. *Clearance*: every inner waypoint closer than ``clearance`` px to an obstacle square is
     pushed straight away from the nearest one, to that distance (or as far as its two
     segments allow: the push is halved up to twice); then every segment that passes a
     cell within ``ceil(clearance) + 1`` cells of an obstacle is bent: a new waypoint at its
     near-wall sample closest to its middle, pushed away the same way.
  2. *Corner rounding*: :data:`ROUNDS` rounds of Chaikin corner cutting (each inner corner
     ``P`` between ``A`` and ``B`` becomes ``P + (A - P) / 4`` and ``P + (B - P) / 4``).

  A move (a push or one corner cut) is kept only when the new segments are collision-free,
  pass no cell costlier than the costliest cell of the segments they replace, weigh at
  most ``1 + SMOOTH_SLACK`` times as much, and the rise fits in what the shortcuts saved
  (moves that lower the cost add to that room); otherwise that waypoint stays as it was.
  So a smoothed path is free, enters no costlier cells than the shortcut path did there,
  and never costs more than the input path (checked once more at the end: where the sums'
  rounding would break that, the shortcut path is returned).

Points are (x, y) pixel coordinates of the map the refiner was built on. Off for the
paper's reproduction tables (which keep raw roadmap paths); measured in docs/planning.md.
"""

from __future__ import annotations

import logging
from typing import Any

import numpy as np

from igprm.costmap import check_cost_map
from igprm.errors import ParameterError
from igprm.planning.collision import as_occupancy, check_point, exact_free
from igprm.planning.edgecost import DEFAULT_FLOOR, DEFAULT_STEP, EdgeCost, check_floor_step, edge_cost, pieces
from igprm.planning.gridgraph import dedupe_path, exact_maps

log = logging.getLogger(__name__)

#: Most greedy shortcut passes.
SHORTCUT_PASSES = 4
#: The shortcuts a pass tries from waypoint ``i``: to ``i + offset`` for these offsets (all
#: of them up to 8 waypoints ahead, then a geometric ladder), in one vectorised call.
_LADDER = np.array([2, 3, 4, 5, 6, 7, 8, 10, 12, 16, 20, 24, 32, 48, 64, 96, 128, 192, 256])
#: Largest spacing (px) of the points sampled along a shortcut candidate before its exact
#: test: at most 1 px from a sample to the part of the segment it stands for, so within
#: one cell of the sample's cell (the 3 x 3 cells of its cost bound).
_SPACING = 2.0
#: Most shortcut candidates left after the pre-filter that a pass tests exactly in one call
#: (more: each waypoint's farthest first, then the rest; the same targets either way).
_ONE_ROUND = 64
#: Default clearance (px) the smoothing keeps from obstacle squares where it can.
DEFAULT_CLEARANCE = 2.0
#: Chaikin corner-cutting rounds of the smoothing.
ROUNDS = 2
#: Push lengths tried per waypoint (each half the one before).
_PUSH_TRIES = 3
#: Largest relative weight increase of one smoothing move.
SMOOTH_SLACK = 0.05
#: Maps above this many cells get no whole-map lookup tables: each query reads the cells
#: it needs (on a 17.6 Mpx map the tables took 0.7 s per refiner and 0.3 GB).
LAZY_TABLE_CELLS = 4_000_000


class PathRefiner:
    """An occupancy (bool (H, W)) and optional cost map (float (H, W) in [0, 1]) prepared for
    many :meth:`shortcut` / :meth:`refine` calls (exact-check tables and the flat cost
    array; no distance transform, so preparing a 1 Mpx map takes a few ms)."""

    def __init__(self, occupancy: Any, cost: Any = None, *, floor: float = DEFAULT_FLOOR,
                 step: float = DEFAULT_STEP, edge_rule: EdgeCost | None = None) -> None:
        self.occupancy = as_occupancy(occupancy)
        self.cost = None if cost is None else check_cost_map(cost, self.occupancy.shape)
        self.floor, self.step = check_floor_step(floor, step)
        self.maps = exact_maps(self.occupancy)
        if edge_rule is not None and (self.cost is None or edge_rule.shape != self.cost.shape
                                      or (edge_rule.floor, edge_rule.step) != (self.floor, self.step)):
            raise ParameterError("edge_rule must be edge_cost(cost, floor=floor, step=step) of the same cost map")
        # ``edge_rule``: the caller's edge_cost(cost, floor, step, quick=False) of this cost map,
        # shared instead of a second float64 copy (0.14 GB on a 17.6 Mpx map)
        self._coster = None if self.cost is None else (
            edge_rule if edge_rule is not None else edge_cost(self.cost, floor=self.floor, step=self.step, quick=False))
        self._near: dict[int, np.ndarray] = {}          # reach (cells) -> obstacles dilated by it
        self._low: np.ndarray | None = None
        h, w = self.occupancy.shape
        self._top = np.array([w - 1e-9, h - 1e-9])               # the clip of points onto the map
        self._occ_flat = self.occupancy.ravel()                      # obstacle cells (bool weights count 1)

    # ------------------------------------------------------------------ segment tests
    def measure(self, p0: np.ndarray, p1: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(free bool (E,), weight (E,), peak (E,)) of segments ``p0[i] -> p1[i]``: the exact
        collision test, the edge rule's weight (length without a cost map) and the highest
        cost of a cell the segment passes (0 without a cost map)."""
        p0 = np.asarray(p0, dtype=np.float64).reshape(-1, 2)
        p1 = np.asarray(p1, dtype=np.float64).reshape(-1, 2)
        if len(p0) == 0:
            return np.zeros(0, dtype=bool), np.zeros(0), np.zeros(0)
        d = p1 - p0
        length = np.hypot(d[:, 0], d[:, 1])
        if self._coster is None:
            return exact_free(self.maps, p0, p1), length, np.zeros(len(p0))
        h, w = self.occupancy.shape
        q0 = np.clip(p0, 0.0, self._top)
        q1 = np.clip(p1, 0.0, self._top)
        # One cell traversal for the weight and the collision test (as
        # roadmap.free_and_weights): a segment is free when none of the cells it passes is an
        # obstacle, except where an end point or crossing lies within GRID_EPS of a grid line
        # or corner (a closed-square contact the cells can miss; a clipped end point is one),
        # where the exact break-point test decides. Equal to exact_free (tested).
        parts = pieces(q0, q1, (h, w), near_grid=True)
        free = np.bincount(parts.seg, weights=self._occ_flat.take(parts.cells), minlength=len(p0)) == 0
        exact = np.flatnonzero(parts.near_grid)
        if len(exact):
            free[exact] = exact_free(self.maps, p0[exact], p1[exact])
        weight = (self.floor + self._coster.base) * length + self._coster.extra(parts)
        vals = self._coster.flat.take(parts.cells)
        if parts.keep is not None:
            vals[parts.keep == 0] = -np.inf
        peak = np.maximum.reduceat(vals, np.searchsorted(parts.seg, np.arange(len(p0))))
        return free, weight, peak

    def _maybe_good(self, p0: np.ndarray, p1: np.ndarray, budget: np.ndarray) -> np.ndarray:
        """bool (E,): the segments that may be collision-free and weigh at most ``budget``
        (E,); the others certainly are not (a cheap reject before the exact test).

        Points are sampled every :data:`_SPACING` px or less (end points included), in
        blocks that grow from the start of each segment, and a segment is dropped as soon as
        a sample lies in an obstacle cell (so the segment collides) or a lower bound of its
        weight exceeds its budget: the length at ``floor + base`` plus, per sample, the part
        of the segment within half the sample spacing of it (1 px at most, so within one
        cell of the sample's cell) times the lowest excess cost of the 3 x 3 cells around it
        (the edge rule charges every cell at least its length times its excess). A segment
        that meets a wall or a costly patch early costs only the samples up to there."""
        e = len(p0)
        keep = np.ones(e, dtype=bool)
        if e == 0:
            return keep
        d = p1 - p0
        length = np.hypot(d[:, 0], d[:, 1])
        unit = 1.0 if self._coster is None else self.floor + self._coster.base   # weight per px at the lowest cost
        limit = budget * (1.0 + 1e-9) + 1e-12          # float slack: never drop a segment the exact test keeps
        bound = unit * length
        keep &= bound <= limit
        count = np.ceil(length / _SPACING).astype(np.intp) + 1
        gap = length / np.maximum(count - 1, 1)
        w = self.occupancy.shape[1]
        low = self._low_excess
        occ = self.occupancy.ravel()
        x0, y0 = p0[:, 0], p0[:, 1]
        sx, sy = d[:, 0] / np.maximum(count - 1, 1), d[:, 1] / np.maximum(count - 1, 1)
        if self._coster is not None:   # the two end samples stand for half a gap each
            c0 = y0.astype(np.intp) * w + x0.astype(np.intp)
            last = count - 1                          # the last sample as the loop computes it
            c1 = (y0 + last * sy).astype(np.intp) * w + (x0 + last * sx).astype(np.intp)
            bound -= 0.5 * gap * (low(c0) + low(c1))
        done = np.zeros(e, dtype=np.intp)
        block = 16
        active = np.flatnonzero(keep)
        while len(active):
            take = np.minimum(count[active] - done[active], block)
            starts = np.cumsum(take) - take
            seg = np.repeat(active, take)
            k = np.arange(len(seg)) - np.repeat(starts - done[active], take)
            # Points of the segments lie on the map (it is convex): no clipping needed.
            cell = (y0[seg] + k * sy[seg]).astype(np.intp) * w + (x0[seg] + k * sx[seg]).astype(np.intp)
            hit = np.logical_or.reduceat(occ[cell], starts)
            if self._coster is not None:
                bound[active] += gap[active] * np.add.reduceat(low(cell), starts)
                hit |= bound[active] > limit[active]
            keep[active[hit]] = False
            done[active] += take
            active = active[~hit & (done[active] < count[active])]
            block *= 4
        return keep

    def _low_excess(self, cells: np.ndarray) -> np.ndarray:
        """float64 (K,): at the flat ``cells``, the lowest cost minus ``base`` over the 3 x 3
        cells around each (edges repeated; a cost map is needed). From a table of the whole
        map built on first use, or, where :meth:`_on_demand` says so, from the nine
        cells themselves (the same values: the minimum of stored values, then the same
        float64 arithmetic)."""
        assert self.cost is not None and self._coster is not None
        if self._on_demand():
            rows, cols = np.divmod(cells, self.cost.shape[1])
            low = _window(self.cost, rows, cols, 1, np.minimum)
            return np.maximum(low.astype(np.float64) - self._coster.base, 0.0)
        if self._low is None:
            from igprm.planning.raster import min3

            self._low = min3(self.cost).ravel()              # exact: the minimum of stored values
        return np.maximum(self._low[cells].astype(np.float64) - self._coster.base, 0.0)

    def cost_of(self, path: Any) -> float:
        """The path's cost: the summed weights of its segments."""
        pts = _as_path(path)
        return float(self.measure(pts[:-1], pts[1:])[1].sum()) if len(pts) > 1 else 0.0

    # ------------------------------------------------------------------ shortcutting
    def shortcut(self, path: Any) -> np.ndarray:
        """The path with greedy cost-respecting shortcuts (module doc); float64 (M, 2)."""
        return self._shortcut(path)[0]

    def _shortcut(self, path: Any) -> tuple[np.ndarray, float, float]:
        """(:meth:`shortcut`'s path, the input's cost, the shortcut path's cost)."""
        pts = dedupe_path(_as_path(path))
        if len(pts) < 2:
            return pts, 0.0, 0.0
        wt = self.measure(pts[:-1], pts[1:])[1]
        cost_in = float(wt.sum())
        for _ in range(SHORTCUT_PASSES):
            if len(pts) <= 2:
                break
            new, wt_new = self._shortcut_pass(pts, wt)
            if len(new) == len(pts):
                break
            pts, wt = new, wt_new
        return pts, cost_in, float(wt.sum())

    def _shortcut_pass(self, pts: np.ndarray, wt: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """One greedy pass: from each waypoint the farthest target of :data:`_LADDER` whose
        segment is free and not costlier than the waypoints it replaces, then the chain of
        those targets from the start. Candidates are pre-filtered (:meth:`_maybe_good`), and
        those left are tested exactly farthest first per waypoint: one round of each
        waypoint's farthest candidate, then all the remaining ones of the waypoints left
        (all in one call when at most :data:`_ONE_ROUND` are left; the same targets as testing
        every candidate). ``wt``: the weights of the path's
        segments when known (from the pass before). Returns (the chain's points, the
        weights of its segments)."""
        n = len(pts)
        if wt is None:
            wt = self.measure(pts[:-1], pts[1:])[1]
        cum = np.concatenate([[0.0], np.cumsum(wt)])
        i = np.repeat(np.arange(n - 2), len(_LADDER))
        j = i + np.tile(_LADDER, n - 2)
        i, j = i[j < n], j[j < n]
        keep = self._maybe_good(pts[i], pts[j], cum[j] - cum[i])
        i, j = i[keep], j[keep]
        order = np.lexsort((-j, i))                     # per waypoint, farthest first
        i, j = i[order], j[order]
        best = np.arange(1, n + 1)                      # from each waypoint, the farthest good target
        best[-1] = n - 1
        weight = np.concatenate([wt, [0.0]])            # the weight of the segment to best[]
        for round_ in range(2):
            if len(i) == 0:
                break
            if round_ == 0 and len(i) > _ONE_ROUND:
                lead = np.concatenate([[True], i[1:] != i[:-1]])
            else:      # few candidates: all in one call (a call costs more than its segments)
                lead = np.ones(len(i), dtype=bool)
            ti, tj = i[lead], j[lead]
            ok, wij, _ = self.measure(pts[ti], pts[tj])
            good = np.flatnonzero(ok & (wij <= cum[tj] - cum[ti]))
            # The farthest good target per waypoint (targets come farthest first).
            first = good[np.concatenate([[True], ti[good][1:] != ti[good][:-1]])] if len(good) else good
            best[ti[first]] = tj[first]
            weight[ti[first]] = wij[first]
            resolved = np.zeros(n, dtype=bool)
            resolved[ti[first]] = True
            rest = ~lead & ~resolved[i]
            i, j = i[rest], j[rest]
        chain = [0]
        while chain[-1] < n - 1:
            chain.append(int(best[chain[-1]]))
        return pts[chain], weight[chain[:-1]]

    # ------------------------------------------------------------------ smoothing
    def _accept(self, old: list[np.ndarray], new: list[np.ndarray], room: list[float] | None = None,
                valid: np.ndarray | None = None) -> np.ndarray:
        """bool (C,): where the polyline ``new`` (points (C, 2) each) may replace ``old``
        (same end points), for C candidates at once (only where ``valid``): free, no
        costlier cell, weight within the slack, and, with ``room`` (a one-element list: how
        much the path's cost may still rise), within that room: every move that does not
        raise the cost, then the others in order while their rises fit (moves tested
        together share no segment, so their changes add up); ``room`` is updated."""
        ok, rise = self._judge(old, new, valid)
        return ok if room is None else _spend(ok, rise, room)

    def _judge(self, old: list[np.ndarray], new: list[np.ndarray], valid: np.ndarray | None = None
               ) -> tuple[np.ndarray, np.ndarray]:
        """(ok, rise), bool and float64 (T * C,): :meth:`_accept`'s tests without the room,
        and each move's weight rise, for T tries of C moves measured in one call: ``old``
        polylines of points (C, 2) each, ``new`` ones of points (T * C, 2) each (try-major:
        try t's moves at t * C .. t * C + C - 1, all replacing the same ``old``); ``valid``:
        bool (T * C,) or None. A move's figures do not depend on the others measured with
        it, so testing tries together gives what testing them one after another gives."""
        o, n = np.stack(old), np.stack(new)                # (K, C, 2), (K', T * C, 2)
        c, tc = o.shape[1], n.shape[1]
        split = (len(o) - 1) * c
        f, wt, pk = self.measure(np.concatenate([o[:-1].reshape(-1, 2), n[:-1].reshape(-1, 2)]),
                                 np.concatenate([o[1:].reshape(-1, 2), n[1:].reshape(-1, 2)]))
        w_old, p_old = wt[:split].reshape(-1, c).sum(0), pk[:split].reshape(-1, c).max(0)
        fn, wn, pn = f[split:].reshape(-1, tc), wt[split:].reshape(-1, tc), pk[split:].reshape(-1, tc)
        if tc != c:
            w_old, p_old = np.tile(w_old, tc // c), np.tile(p_old, tc // c)
        w_new = wn.sum(0)
        ok = fn.all(0) & (pn.max(0) <= p_old) & (w_new <= (1.0 + SMOOTH_SLACK) * w_old)
        if valid is not None:
            ok &= valid
        return ok, w_new - w_old

    def _nearest_obstacle(self, p: np.ndarray, reach: float) -> tuple[float, np.ndarray] | None:
        """(distance px, unit direction away) of the obstacle square nearest to ``p`` within
        ``reach`` px, or None."""
        h, w = self.occupancy.shape
        r = int(np.ceil(reach)) + 1
        x, y = float(p[0]), float(p[1])
        c0, c1 = max(0, int(x) - r), min(w, int(x) + r + 1)
        r0, r1 = max(0, int(y) - r), min(h, int(y) + r + 1)
        rows, cols = np.nonzero(self.occupancy[r0:r1, c0:c1])
        if len(rows) == 0:
            return None
        rows, cols = rows + r0, cols + c0
        nx, ny = np.clip(x, cols, cols + 1.0), np.clip(y, rows, rows + 1.0)   # nearest square points
        dist = np.hypot(x - nx, y - ny)
        m = int(np.argmin(dist))
        if dist[m] >= reach or dist[m] == 0.0:
            return None
        return float(dist[m]), np.array([x - nx[m], y - ny[m]]) / dist[m]

    def _push(self, pts: np.ndarray, clearance: float, room: list[float] | None = None) -> np.ndarray:
        """Inner waypoints pushed to ``clearance`` px from the nearest obstacle square where
        the checks allow (halving the push up to twice); odd and even waypoints in
        turn, so that the moves tested together share no segment."""
        out = pts.copy()
        for parity in (1, 2):
            ks, shifts = [], []
            for k in range(parity, len(out) - 1, 2):
                near = self._nearest_obstacle(out[k], clearance)
                if near is not None:
                    ks.append(k)
                    shifts.append(near[1] * (clearance - near[0]))
            if not ks:
                continue
            k_arr = np.asarray(ks)
            a, p, b = out[k_arr - 1], out[k_arr], out[k_arr + 1]
            chosen = self._tries(p, np.asarray(shifts), a, b, room)
            good = ~np.isnan(chosen[:, 0])
            out[k_arr[good]] = chosen[good]
        return out

    def _tries(self, base: np.ndarray, shift: np.ndarray, a: np.ndarray, b: np.ndarray,
               room: list[float] | None, replaced: bool = True) -> np.ndarray:
        """float64 (C, 2): for each of C moves of a point ``base[c]`` between ``a[c]`` and
        ``b[c]`` by ``shift[c]`` (the shift halved after each refusal, :data:`_PUSH_TRIES`
        tries), the first accepted point (NaN where none is). ``replaced``: the move
        replaces ``a, base, b`` (a waypoint pushed); else it replaces the segment ``a, b``
        (a bend added at ``base``). All tries are measured in one call; the room is then
        spent try by try, moves in order, as testing the tries one after another would
        spend it. Moves off the map are refused."""
        h, w = self.occupancy.shape
        c = len(base)
        cands = []
        for t in range(_PUSH_TRIES):
            q = base + shift / 2.0 ** t
            on_map = (q[:, 0] >= 0) & (q[:, 0] < w) & (q[:, 1] >= 0) & (q[:, 1] < h)
            cands.append((np.where(on_map[:, None], q, base), on_map))
        q_all = np.concatenate([q for q, _ in cands])
        old = [a, base, b] if replaced else [a, b]
        ok_all, rise_all = self._judge(old, [np.tile(a, (_PUSH_TRIES, 1)), q_all, np.tile(b, (_PUSH_TRIES, 1))],
                                       np.concatenate([m for _, m in cands]))
        chosen = np.full((c, 2), np.nan)
        todo = np.ones(c, dtype=bool)
        for t, (q, _) in enumerate(cands):
            idx = np.flatnonzero(todo)
            if len(idx) == 0:
                break
            ok = ok_all[t * c + idx]
            if room is not None:
                ok = _spend(ok, rise_all[t * c + idx], room)
            chosen[idx[ok]] = q[idx[ok]]
            todo[idx[ok]] = False
        return chosen

    def _near_walls(self, points: np.ndarray, clearance: float) -> np.ndarray:
        """bool (K,): points whose cell has an obstacle cell within ``ceil(clearance) + 1``
        cells (chessboard; a candidate flag only, :meth:`_nearest_obstacle` measures
        exactly), from the occupancy dilated by that many cells (built once per refiner and
        reach), or, where :meth:`_on_demand` says so, from the cells of each point's window."""
        h, w = self.occupancy.shape
        r = int(np.ceil(clearance)) + 1
        col = np.clip(points[:, 0].astype(np.intp), 0, w - 1)
        row = np.clip(points[:, 1].astype(np.intp), 0, h - 1)
        if self._on_demand():
            return _window(self.occupancy, row, col, r, np.logical_or)
        near = self._near.get(r)
        if near is None:
            from igprm.planning.raster import dilate3

            near = self.occupancy
            for _ in range(r):                               # r 3 x 3 dilations: the (2r+1)^2 box
                near = dilate3(near)
            self._near[r] = near
        return near[row, col]

    def _bend(self, pts: np.ndarray, clearance: float, room: list[float] | None = None) -> np.ndarray:
        """Segments that pass closer than ``clearance`` px to an obstacle get one new
        waypoint: the sample (every 2 px) in a near-wall cell closest to the segment's middle,
        pushed away from its nearest obstacle square (halving the push up to twice). Each
        bend replaces one segment and is checked like any move, so all are tested at once."""
        h, w = self.occupancy.shape
        p0, p1 = pts[:-1], pts[1:]
        d = p1 - p0
        count = np.maximum(np.ceil(np.hypot(d[:, 0], d[:, 1]) / 2.0).astype(np.intp) - 1, 0)
        seg = np.repeat(np.arange(len(p0)), count)
        if len(seg) == 0:
            return pts
        first = np.cumsum(count) - count
        t = (np.arange(len(seg)) - first[seg] + 1) / (count[seg] + 1)
        samples = p0[seg] + t[:, None] * d[seg]
        flagged = self._near_walls(samples, clearance)
        idx = np.flatnonzero(flagged)
        if len(idx) == 0:
            return pts
        order = np.lexsort((np.abs(t[idx] - 0.5), seg[idx]))
        idx = idx[order]
        firsts = idx[np.concatenate([[True], seg[idx][1:] != seg[idx][:-1]])]   # one sample per segment
        segs, cands, shifts = [], [], []
        for i in firsts:
            found = self._nearest_obstacle(samples[i], clearance)
            if found is not None:
                segs.append(int(seg[i]))
                cands.append(samples[i])
                shifts.append(found[1] * (clearance - found[0]))
        if not segs:
            return pts
        sg = np.asarray(segs)
        chosen = self._tries(np.asarray(cands), np.asarray(shifts), p0[sg], p1[sg], room, replaced=False)
        good = ~np.isnan(chosen[:, 0])
        if not good.any():
            return pts
        count_new = np.ones(len(pts), dtype=np.intp)
        count_new[sg[good]] = 2                              # a bent segment's start point, then the bend
        out = np.repeat(pts, count_new, axis=0)
        at = np.cumsum(count_new) - count_new
        out[at[sg[good]] + 1] = chosen[good]
        return out

    def _round(self, pts: np.ndarray, room: list[float] | None = None) -> np.ndarray:
        """One round of Chaikin corner cutting, odd and even corners in turn, each cut checked."""
        out = pts
        for parity in (1, 2):
            n = len(out)
            kk = np.arange(parity, n - 1, 2)
            if len(kk) == 0:
                continue
            a, p, b = out[kk - 1], out[kk], out[kk + 1]
            q, s = p + (a - p) / 4.0, p + (b - p) / 4.0
            ok = self._accept([a, p, b], [a, q, s, b], room)
            count = np.ones(n, dtype=np.intp)
            count[kk[ok]] = 2                                # a cut corner becomes two points
            first = np.cumsum(count) - count
            new = np.repeat(out, count, axis=0)
            new[first[kk[ok]]], new[first[kk[ok]] + 1] = q[ok], s[ok]
            out = new
        return dedupe_path(out)

    def _on_demand(self) -> bool:
        """Whether the refinement reads the cells it needs instead of whole-map tables (on
        maps above :data:`LAZY_TABLE_CELLS`; on Willow's 1.1 Mpx the two tables take about
        4 ms to build and a path 7-8 ms with them, 10-11 ms without)."""
        return self.occupancy.size > LAZY_TABLE_CELLS

    def refine(self, path: Any, *, smooth: bool = True, clearance: float = DEFAULT_CLEARANCE) -> np.ndarray:
        """Shortcut ``path`` (float (N, 2) pixel points, free under the exact test) and, with
        ``smooth``, keep ``clearance`` px from obstacles where it can and round its corners
        (module doc). Returns float64 (M, 2) from the same start to the same goal, never
        costlier than ``path``: the smoothing may spend only what the shortcuts saved."""
        if not isinstance(clearance, (int, float, np.number)) or not (np.isfinite(clearance) and clearance >= 0):
            raise ParameterError(f"clearance must be a number of px >= 0, got {clearance!r}")
        pts, cost_in, cost_short = self._shortcut(path)
        if smooth and len(pts) > 2:
            short = pts
            room = [cost_in - cost_short]
            if clearance > 0:
                pts = self._bend(self._push(pts, float(clearance), room), float(clearance), room)
            for _ in range(ROUNDS):
                pts = self._round(pts, room)
            # The room's sums round differently from the path's: where less than a 1e-9 share
            # of the cost is left, check the promise on the path itself.
            if room[0] <= 1e-9 * abs(cost_in) and self.cost_of(pts) > cost_in:
                pts = short
        log.debug("refined a %d-point path to %d points (smooth=%s)", len(path), len(pts), smooth)
        return pts


def _window(values: np.ndarray, rows: np.ndarray, cols: np.ndarray, r: int, reduce: Any) -> np.ndarray:
    """(K,): ``reduce`` (a binary ufunc: ``np.minimum``, ``np.logical_or``) of the cells of
    ``values`` (H, W) in the (2r + 1)^2 window around each cell (``rows``, ``cols``), edges
    repeated (so an "any" sees the window clipped to the map)."""
    h, w = values.shape
    flat = values.ravel()
    out = None
    for dr in range(-r, r + 1):
        at = np.clip(rows + dr, 0, h - 1) * w
        for dc in range(-r, r + 1):
            v = flat[at + np.clip(cols + dc, 0, w - 1)]
            out = v if out is None else reduce(out, v)
    assert out is not None
    return out


def _spend(ok: np.ndarray, rise: np.ndarray, room: list[float]) -> np.ndarray:
    """bool: of the moves ``ok`` allows (bool (C,)), every one whose weight ``rise`` (C,) is
    not positive, then the others in order while their rises fit in ``room`` (a
    one-element list, updated)."""
    fall = ok & (rise <= 0)
    left = room[0] - float(rise[fall].sum())
    up = np.flatnonzero(ok & (rise > 0))
    fits = np.cumsum(rise[up]) <= left
    out = fall
    out[up[fits]] = True
    room[0] = left - float(rise[up[fits]].sum())
    return out


def _as_path(path: Any) -> np.ndarray:
    try:
        pts = np.asarray(path, dtype=np.float64)
    except (TypeError, ValueError):
        raise ParameterError("a path must be an (N, 2) array of pixel points (x, y)") from None
    if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < 1 or not np.isfinite(pts).all():
        raise ParameterError(f"a path must be a finite (N, 2) array of pixel points (x, y), N >= 1, "
                             f"got shape {pts.shape}")
    return pts


def shortcut_path(path: Any, occupancy: Any, cost: Any = None, *, floor: float = DEFAULT_FLOOR,
                  step: float = DEFAULT_STEP) -> np.ndarray:
    """``path`` (float (N, 2) pixel points) with cost-respecting shortcuts on ``occupancy``
    (bool (H, W)) and ``cost`` (float (H, W) in [0, 1], or None: length); see the module doc."""
    return PathRefiner(occupancy, cost, floor=floor, step=step).shortcut(path)


def refine_path(path_px: Any, occupancy: Any, cost: Any = None, floor: float = DEFAULT_FLOOR, *,
                smooth: bool = True, clearance: float = DEFAULT_CLEARANCE, step: float = DEFAULT_STEP,
                check: bool = True) -> np.ndarray:
    """The drop-in planner's path refinement on the original map: shortcut, then (with
    ``smooth``) clearance and corner rounding; float64 (M, 2) pixel points.

    ``check``: refuse a path whose end points touch an obstacle (:class:`igprm.PointError`)
    or whose segments collide (:class:`ParameterError`); a refined path keeps its input's
    validity, so it must start valid.
    """
    refiner = PathRefiner(occupancy, cost, floor=floor, step=step)
    pts = _as_path(path_px)
    if check:
        check_point(refiner.occupancy, pts[0], "path start")
        check_point(refiner.occupancy, pts[-1], "path end")
        if len(pts) > 1 and not refiner.measure(pts[:-1], pts[1:])[0].all():
            raise ParameterError("refine_path needs a collision-free path; a segment of this one collides")
    return refiner.refine(pts, smooth=smooth, clearance=clearance)
