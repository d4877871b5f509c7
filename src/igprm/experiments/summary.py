"""Aggregate evaluation rows into the ``results`` and ``timing`` tables of summary.json.

``results[method][nodes][instruction_set]`` (nodes as a string, ``"grid"`` for A*) holds::

    {"success": .., "success_ci": [lo, hi], "spl": .., "spl_ci": [..], "dtw": .., "dtw_ci": [..],
     "ndtw": .., "ndtw_ci": [..], "dtw_median": .., "found": .., "n": instances,
     "dtw_n": instances with a DTW, "runs": rows}

``found`` is the share of queries where the planner returned any path (successful or not);
``dtw_median`` the median over instances of the per-instance DTW (the mean is sensitive to
the few long detours).

Aggregation, the same for every metric: first the mean over an instance's K seed rows
(for ``dtw`` over the seeds that found a path; an instance where none did has no DTW), then
the mean over the instances of the set. Sums use ``math.fsum`` (correctly rounded, so the
numbers do not depend on row order). Confidence intervals (:mod:`igprm.experiments.ci`)
resample instances, the independent unit; a set without instances has ``n`` 0 and null
metrics.

Instruction sets of an instance: its ``instruction_set`` (``seen``/``unseen`` from the
dataset, or ``custom`` under ``--instructions``), ``all``, and for indoor and building data
``unseen_building`` or ``seen_building``. Building data (intents are reading keys) adds one
set per said field value (``passage=wide``, ``pace=careful``, ``robot=legged``, ...) and
``single`` (one field said), ``composite`` (two or more) or ``nothing_said`` ("none"), and
the same sets restricted to the held-out building (``unseen_building/passage=wide``, ...).
"""

from __future__ import annotations

import math
import statistics
from collections import defaultdict
from typing import Any, Iterable, Sequence

from igprm.envs import ENVIRONMENTS
from igprm.experiments.ci import CI_LEVEL, N_RESAMPLES, mean_ci
from igprm.reading.fields import FIELD_VALUES, parse_reading_key

#: Metrics averaged per set, each with a confidence interval.
METRICS: tuple[str, ...] = ("success", "spl", "dtw", "ndtw")
#: Bounds of each metric (for the normal-approximation interval).
BOUNDS: dict[str, tuple[float, float]] = {"success": (0.0, 1.0), "spl": (0.0, 1.0), "ndtw": (0.0, 1.0),
                                          "dtw": (0.0, math.inf)}
#: The sets of the building environment's readings (module docstring).
READING_SETS: tuple[str, ...] = (*(f"{f}={v}" for f, vals in FIELD_VALUES.items() for v in vals),
                                 "single", "composite", "nothing_said")
#: The reading sets restricted to the held-out building(s): ``unseen_building/passage=wide``, ...
HELD_OUT_READING_SETS: tuple[str, ...] = tuple(f"unseen_building/{r}" for r in READING_SETS)
#: Every instruction set name, in report order.
ALL_SETS: tuple[str, ...] = ("seen", "unseen", "custom", "all", "seen_building", "unseen_building",
                             *READING_SETS, *HELD_OUT_READING_SETS)


def instruction_sets(custom: bool, buildings: bool, readings: bool = False) -> tuple[str, ...]:
    """The sets a run reports: seen/unseen (or custom), all, the building sets (indoor and
    building data) and the reading sets (building data)."""
    sets = ["custom"] if custom else ["seen", "unseen"]
    sets.append("all")
    if buildings:
        sets += ["seen_building", "unseen_building"]
    if readings:
        sets += [*READING_SETS, *HELD_OUT_READING_SETS]
    return tuple(sets)


def reading_sets(key: str) -> list[str]:
    """The reading sets of a reading key: "wide+careful" -> passage=wide, pace=careful, composite."""
    fields = parse_reading_key(key)
    said = [f"{f}={v}" for f, v in fields.items() if v is not None]
    kind = "nothing_said" if not said else ("single" if len(said) == 1 else "composite")
    return [*said, kind]


def sets_of(row: dict[str, Any]) -> list[str]:
    """The instruction sets the instance of ``row`` belongs to."""
    out = [str(row["instruction_set"]), "all"]
    if row.get("unseen_building") is True:
        out.append("unseen_building")
    elif row.get("unseen_building") is False:
        out.append("seen_building")
    spec = ENVIRONMENTS.get(str(row.get("env")))
    if spec is not None and spec.reading_keys:
        mine = reading_sets(str(row["intent"]))
        out += mine
        if row.get("unseen_building") is True:
            out += [f"unseen_building/{r}" for r in mine]
    return out


def _mean(values: Sequence[float]) -> float | None:
    return math.fsum(values) / len(values) if values else None


def _value(row: dict[str, Any], metric: str) -> float | None:
    v = row.get(metric)
    if v is None:
        return None
    return float(v)


def per_instance(rows: Iterable[dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """Seed means of one (method, nodes) group: ``{instance: {metric: mean, "found": .., "runs": k, "sets": [..]}}``."""
    groups: dict[str, list[dict[str, Any]]] = defaultdict(list)
    for row in rows:
        groups[str(row["instance"])].append(row)
    out = {}
    for inst, items in groups.items():
        entry: dict[str, Any] = {"runs": len(items), "sets": sets_of(items[0])}
        for metric in (*METRICS, "found"):
            vals = [v for v in (_value(r, metric) for r in items) if v is not None]
            entry[metric] = _mean(vals)
        out[inst] = entry
    return out


def _set_entry(instances: list[dict[str, Any]], ci_method: str) -> dict[str, Any]:
    entry: dict[str, Any] = {}
    for metric in METRICS:
        vals = [e[metric] for e in instances if e[metric] is not None]
        entry[metric] = _mean(vals)
        ci = mean_ci(vals, level=CI_LEVEL, method=ci_method, bounds=BOUNDS[metric]) if vals else None
        entry[f"{metric}_ci"] = None if ci is None else [ci[0], ci[1]]
    dtws = [e["dtw"] for e in instances if e["dtw"] is not None]
    entry["dtw_median"] = float(statistics.median(dtws)) if dtws else None
    entry["found"] = _mean([e["found"] for e in instances if e["found"] is not None])
    entry["n"] = len(instances)
    entry["dtw_n"] = sum(1 for e in instances if e["dtw"] is not None)
    entry["runs"] = sum(e["runs"] for e in instances)
    return entry


def aggregate(rows: Sequence[dict[str, Any]], methods: Sequence[str], nodes: dict[str, list[int | str]],
              sets: Sequence[str], *, ci_method: str = "bootstrap") -> dict[str, Any]:
    """``results[method][str(nodes)][set]`` (see the module docstring) from ``rows``.

    ``nodes``: the sweep keys of each method (``methods.sweep_keys``); ``sets``: the sets
    to report (:func:`instruction_sets`).
    """
    by_group: dict[tuple[str, str], list[dict[str, Any]]] = defaultdict(list)
    for row in rows:
        by_group[(str(row["method"]), str(row["nodes"]))].append(row)
    results: dict[str, Any] = {}
    for method in methods:
        results[method] = {}
        for key in nodes[method]:
            inst = per_instance(by_group.get((method, str(key)), []))
            results[method][str(key)] = {
                s: _set_entry([e for e in inst.values() if s in e["sets"]], ci_method) for s in sets}
    return results


def _stats(values: Sequence[float]) -> dict[str, Any]:
    if not values:
        return {"mean": None, "median": None, "n": 0}
    return {"mean": math.fsum(values) / len(values), "median": float(statistics.median(values)),
            "n": len(values)}


def timing(rows: Sequence[dict[str, Any]], methods: Sequence[str], nodes: dict[str, list[int | str]]) -> dict[str, Any]:
    """Mean and median milliseconds: ``predict_ms`` per instance (batched prediction, amortised)
    and ``plan_ms[method][nodes]`` (roadmap build + query, or A*) per query."""
    predict: dict[str, float] = {}
    for row in rows:
        if row.get("predict_ms") is not None:
            predict[str(row["instance"])] = float(row["predict_ms"])
    plan: dict[str, Any] = {}
    for method in methods:
        plan[method] = {}
        for key in nodes[method]:
            vals = [float(r["plan_ms"]) for r in rows if r["method"] == method and str(r["nodes"]) == str(key)]
            plan[method][str(key)] = _stats(vals)
    return {"predict_ms": _stats(list(predict.values())), "plan_ms": plan}


def ci_description(ci_method: str) -> dict[str, Any]:
    """How the intervals of a summary were computed."""
    text = ("percentile bootstrap over instances (scipy.stats.bootstrap)" if ci_method == "bootstrap"
            else "normal approximation over instances (mean +- z sd / sqrt(n))")
    return {"level": CI_LEVEL, "method": ci_method, "description": text,
            "n_resamples": N_RESAMPLES if ci_method == "bootstrap" else None, "unit": "instance", "seed": 0}
