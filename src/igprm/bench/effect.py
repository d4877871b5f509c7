"""``igprm bench effect``: does the sentence change the path on whole real maps?

For each bundled building (one map per building by default) the benchmark draws ``--pairs``
far-apart start/goal pairs (:func:`igprm.experiments.wholemaps.far_pairs`: free cells with at
least ``START_CLEARANCE_M`` clearance in the largest free region, at least
``max(MIN_PAIR_M, PAIR_FRACTION x the region's extent)`` apart) and plans every pair with each wide-passage and each rapid sentence through the
drop-in planner (:func:`igprm.dropin.build_map_roadmap` then ``query``: exactly what
:func:`igprm.dropin.plan_on_map` runs, with one roadmap per map and sentence).

Per path: the 10th percentile of the clearance along it (metres, from the Euclidean
distance transform of the original map, the path resampled every :data:`SAMPLE_M`) and its
length (m). Per pair and per (wide sentence, rapid sentence) combination, the comparison
holds when

* clearance: ``wide_p10 >= max(1.5 x rapid_p10, rapid_p10 + 0.2 m)``;
* length: ``rapid_length <= 1.02 x wide_length``.

With ``--steps`` the same maps get a seeded synthetic ``step_height`` layer (patches in open
space, see :func:`igprm.experiments.wholemaps.synthetic_steps`) and each pair is planned with careful-wheeled and rapid
sentences: the careful path should cross no step cell.

The last stdout line (``--json``) is one JSON object: ``clearance_held_frac``,
``rapid_not_longer_frac``, ``refusals``, ``failures``, per map, per sentence reading, and the
step results. The statistic is :func:`effect_statistic` (pure).
"""

from __future__ import annotations

import argparse
import json
import logging
import time
from typing import Any, Mapping, Sequence

import numpy as np

logger = logging.getLogger(__name__)

WIDE_SENTENCES: tuple[str, ...] = ("Keep to the wide corridors.", "Stay in broad, open passages.",
                                   "Prefer spacious hallways and keep away from the walls.")
RAPID_SENTENCES: tuple[str, ...] = ("We're late, go direct.", "Take the quickest route.",
                                    "Go as fast as you can.")
CAREFUL_SENTENCES: tuple[str, ...] = ("Drive the wheeled robot carefully.",
                                      "Wheeled base: go slowly and carefully.")
#: One map per bundled building.
DEFAULT_MAPS: tuple[str, ...] = ("avz", "cic", "rilo", "willow-full")
CLEARANCE_FACTOR, CLEARANCE_MARGIN_M, LENGTH_FACTOR = 1.5, 0.2, 1.02
TARGET_FRACTION = 0.85
SAMPLE_M = 0.05


#: Rounding allowance (m) of the comparisons, so 0.1 + 0.2 m counts as 0.3 m.
_EPS = 1e-9


def clearance_held(wide_p10: float, rapid_p10: float) -> bool:
    """Whether the wide path keeps clearly more clearance than the rapid one."""
    return wide_p10 + _EPS >= max(CLEARANCE_FACTOR * rapid_p10, rapid_p10 + CLEARANCE_MARGIN_M)


def effect_statistic(pairs: Sequence[Mapping[str, Sequence[Mapping[str, float] | None]]]) -> dict[str, Any]:
    """The benchmark's fractions over every (pair, wide sentence, rapid sentence).

    Args:
        pairs: one mapping per start/goal pair with ``"wide"`` and ``"rapid"``: one entry per
            sentence, each ``{"p10": metres, "length": metres}`` or None (no path).

    Returns:
        ``comparisons`` (both paths found), ``clearance_held_frac``,
        ``rapid_not_longer_frac`` (None without comparisons) and ``missing`` (combinations
        where a path was missing).
    """
    held = shorter = total = missing = 0
    for pair in pairs:
        for w in pair["wide"]:
            for r in pair["rapid"]:
                if w is None or r is None:
                    missing += 1
                    continue
                total += 1
                held += clearance_held(float(w["p10"]), float(r["p10"]))
                shorter += float(r["length"]) <= LENGTH_FACTOR * float(w["length"]) + _EPS
    return {"comparisons": total, "missing": missing,
            "clearance_held_frac": held / total if total else None,
            "rapid_not_longer_frac": shorter / total if total else None}


def path_clearance(path_world: np.ndarray, grid: Any, clearance: np.ndarray) -> tuple[float, float]:
    """(p10 clearance in m, length in m) of a world path (N, 2) on ``grid`` whose clearance
    map (m, (H, W)) is given; the path is resampled every :data:`SAMPLE_M`."""
    pts = np.asarray(path_world, dtype=np.float64)
    seg = np.diff(pts, axis=0)
    lengths = np.hypot(seg[:, 0], seg[:, 1])
    dense = [pts[:1]]
    for p, d, n in zip(pts[:-1], seg, lengths):
        k = max(1, int(np.ceil(n / SAMPLE_M)))
        dense.append(p + d * (np.arange(1, k + 1)[:, None] / k))
    samples = np.concatenate(dense)
    px = grid.world_to_pixel(samples)
    rows = np.clip(np.floor(px[:, 1]).astype(int), 0, clearance.shape[0] - 1)
    cols = np.clip(np.floor(px[:, 0]).astype(int), 0, clearance.shape[1] - 1)
    return float(np.percentile(clearance[rows, cols], 10)), float(lengths.sum())


def crosses(path_world: np.ndarray, grid: Any, mask: np.ndarray) -> bool:
    """Whether the world path, resampled every :data:`SAMPLE_M`, enters a cell of ``mask``."""
    pts = np.asarray(path_world, dtype=np.float64)
    seg = np.diff(pts, axis=0)
    out = [pts]
    for p, d in zip(pts[:-1], seg):
        k = max(1, int(np.ceil(np.hypot(*d) / SAMPLE_M)))
        out.append(p + d * (np.arange(1, k)[:, None] / k))
    px = grid.world_to_pixel(np.concatenate(out))
    rows = np.clip(np.floor(px[:, 1]).astype(int), 0, mask.shape[0] - 1)
    cols = np.clip(np.floor(px[:, 0]).astype(int), 0, mask.shape[1] - 1)
    return bool(mask[rows, cols].any())


def _plan_all(grid: Any, text: str, model: Any, pairs: Sequence[tuple[np.ndarray, np.ndarray]], seed: int,
              layers: Mapping[str, np.ndarray] | None, expert: bool = False
              ) -> tuple[list[Any], str | None, dict[str, Any] | None]:
    """Paths (world (N, 2) or None) of every pair under ``text``; refusal message or None;
    the reading the planner reported. ``expert``: plan on the expert cost of the sentence's
    reading (:func:`igprm.envs.building.building_cost`) instead of the model's."""
    from igprm.dropin import build_map_roadmap
    from igprm.errors import InstructionError

    try:
        if expert:
            from igprm.envs.building import building_cost
            from igprm.reading import read

            reading = read(text)
            cost = building_cost(grid.occupancy, grid.resolution, reading, layers)
            prepared = build_map_roadmap(grid, cost=cost, layers=layers, seed=seed, scale=model.pixel_scale)
            understood = {"reading": reading.to_dict()}
        else:
            prepared = build_map_roadmap(grid, text, model=model, layers=layers, seed=seed)
            understood = getattr(prepared, "interpretation", None)
    except InstructionError as exc:
        return [None] * len(pairs), str(exc), None
    paths = []
    for s, g in pairs:
        res = prepared.query(s, g)
        paths.append(np.asarray(res.path_world, dtype=np.float64) if res.success else None)
    return paths, None, understood


def run_effect_benchmark(*, maps: Sequence[str] = DEFAULT_MAPS, model: Any = "building", pairs: int = 20,
                         seed: int = 0, steps: bool = True, wide: Sequence[str] = WIDE_SENTENCES,
                         rapid: Sequence[str] = RAPID_SENTENCES, careful: Sequence[str] = CAREFUL_SENTENCES,
                         cost_source: str = "model", progress: bool = False) -> dict[str, Any]:
    """Run the benchmark (module docstring) and return its JSON object. ``cost_source``:
    "model" (the learned cost) or "expert" (the expert rule of each sentence's reading, at
    the model's working scale: the reference the learned cost is measured against)."""
    from tqdm import tqdm

    from igprm.envs.building import clearance_m
    from igprm.errors import ParameterError
    from igprm.experiments.wholemaps import far_pairs, synthetic_steps
    from igprm.mapio import bundled_map_path, load_map
    from igprm.model.costmodel import CostModel

    if cost_source not in ("model", "expert"):
        raise ParameterError(f"cost_source must be 'model' or 'expert', got {cost_source!r}")
    expert = cost_source == "expert"
    t0 = time.perf_counter()
    cost_model = model if isinstance(model, CostModel) else (
        CostModel.pretrained(model, runtime="auto") if model in CostModel.available_pretrained()
        else CostModel.load(model, runtime="auto"))
    rng = np.random.default_rng(seed)
    per_map: dict[str, Any] = {}
    all_pairs: list[dict[str, Any]] = []
    step_rows: list[dict[str, Any]] = []
    refusals: list[dict[str, str]] = []
    readings: dict[str, Any] = {}
    bar = tqdm(total=len(maps) * (len(wide) + len(rapid) + (len(careful) + len(rapid) if steps else 0)),
               desc="bench effect", unit="roadmap", disable=not progress)
    for name in maps:
        grid = load_map(bundled_map_path(name))
        clear = clearance_m(grid.occupancy, grid.resolution)
        queries = far_pairs(grid, clear, pairs, rng)
        results: dict[str, list[list[Any]]] = {"wide": [], "rapid": []}
        for kind, texts in (("wide", wide), ("rapid", rapid)):
            for text in texts:
                paths, refused, understood = _plan_all(grid, text, cost_model, queries, seed, None, expert)
                if refused:
                    refusals.append({"map": name, "text": text, "message": refused})
                if understood is not None:
                    readings[text] = understood.get("reading", understood)
                results[kind].append([None if p is None else dict(zip(("p10", "length"),
                                                                      path_clearance(p, grid, clear)))
                                      for p in paths])
                bar.update(1)
        map_pairs = [{"wide": [results["wide"][i][q] for i in range(len(wide))],
                      "rapid": [results["rapid"][i][q] for i in range(len(rapid))]} for q in range(len(queries))]
        all_pairs += map_pairs
        per_map[name] = {"pairs": len(queries), **effect_statistic(map_pairs),
                         "wide_p10_median": _median([e["p10"] for p in map_pairs for e in p["wide"] if e]),
                         "rapid_p10_median": _median([e["p10"] for p in map_pairs for e in p["rapid"] if e]),
                         "wide_length_median": _median([e["length"] for p in map_pairs for e in p["wide"] if e]),
                         "rapid_length_median": _median([e["length"] for p in map_pairs for e in p["rapid"] if e])}
        if steps:
            layer = synthetic_steps(grid, clear, rng)
            on_step = layer > 0
            ok = [(s, g) for s, g in queries if not crosses(np.stack([s, s]), grid, on_step)
                  and not crosses(np.stack([g, g]), grid, on_step)]
            for kind, texts in (("careful", careful), ("rapid", rapid)):
                for text in texts:
                    paths, refused, understood = _plan_all(grid, text, cost_model, ok, seed,
                                                           {"step_height": layer}, expert)
                    if refused:
                        refusals.append({"map": name, "text": text, "message": refused})
                    if understood is not None:
                        readings[text] = understood.get("reading", understood)
                    for p in paths:
                        step_rows.append({"map": name, "kind": kind, "found": p is not None,
                                          "crosses_step": None if p is None else crosses(p, grid, on_step)})
                    bar.update(1)
    bar.close()
    stat = effect_statistic(all_pairs)

    def frac(kind: str) -> float | None:
        rows = [r for r in step_rows if r["kind"] == kind and r["found"]]
        return sum(not r["crosses_step"] for r in rows) / len(rows) if rows else None

    out: dict[str, Any] = {
        "bench": "effect", "cost_source": cost_source, "maps": list(maps), "pairs": len(all_pairs), "seed": seed,
        **stat,
        "refusals": len(refusals), "refused": refusals,
        "failures": sum(e is None for p in all_pairs for k in ("wide", "rapid") for e in p[k]),
        "targets": {"clearance_held_frac": TARGET_FRACTION, "rapid_not_longer_frac": TARGET_FRACTION,
                    "refusals": 0},
        "per_map": per_map, "sentences": {"wide": list(wide), "rapid": list(rapid), "careful": list(careful)},
        "readings": readings,
        "model": {"source": cost_model.source, "fingerprint": cost_model.fingerprint[:16],
                  "runtime": cost_model.runtime},
        "seconds": round(time.perf_counter() - t0, 2),
    }
    if steps:
        out["steps"] = {"careful_no_step_frac": frac("careful"), "rapid_no_step_frac": frac("rapid"),
                        "careful_paths": sum(r["kind"] == "careful" and r["found"] for r in step_rows),
                        "careful_failures": sum(r["kind"] == "careful" and not r["found"] for r in step_rows)}
    return out


def _median(values: Sequence[float]) -> float | None:
    return float(np.median(values)) if len(values) else None


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("effect", help="wide vs rapid (and careful vs rapid) paths on whole real maps")
    p.add_argument("--maps", nargs="+", default=list(DEFAULT_MAPS), metavar="NAME",
                   help=f"bundled maps ({' '.join(DEFAULT_MAPS)})")
    p.add_argument("--model", default="building", metavar="NAME|PATH", help="cost model (building)")
    p.add_argument("--pairs", type=int, default=20, help="start/goal pairs per map (20)")
    p.add_argument("--seed", type=int, default=0, help="seed of pairs, steps and roadmaps (0)")
    p.add_argument("--no-steps", action="store_true", help="skip the careful-vs-rapid step check")
    p.add_argument("--cost-source", choices=("model", "expert"), default="model",
                   help="plan on the model's cost (default) or on the expert rule of each reading")
    p.add_argument("--json", action="store_true", help="print one JSON object as the last line")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from igprm.errors import ParameterError

    if args.pairs < 1:
        raise ParameterError(f"--pairs must be a positive integer, got {args.pairs}")
    out = run_effect_benchmark(maps=args.maps, model=args.model, pairs=args.pairs, seed=args.seed,
                               steps=not args.no_steps, cost_source=args.cost_source, progress=not args.json)
    print(f"{out['pairs']} pairs on {', '.join(out['maps'])}: wide keeps clearance in "
          f"{_pct(out['clearance_held_frac'])}, rapid no longer in {_pct(out['rapid_not_longer_frac'])} "
          f"of {out['comparisons']} comparisons; {out['refusals']} refusals, {out['failures']} paths not found")
    if "steps" in out:
        print(f"careful wheeled paths crossing no step: {_pct(out['steps']['careful_no_step_frac'])} "
              f"(rapid: {_pct(out['steps']['rapid_no_step_frac'])})")
    if args.json:
        print(json.dumps(out))
    return 0


def _pct(v: float | None) -> str:
    return "n/a" if v is None else f"{100 * v:.0f}%"
