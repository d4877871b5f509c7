"""``igprm bench instructions``: how well instructions are understood, and how fast.

Reports (``--json``: one JSON object as the last line):

* ``synthetic_unseen_acc``, ``indoor_unseen_acc``: intent readout accuracy of the bundled
  readers on the extended corpora's unseen splits;
* ``negation_acc``: the same over the unseen negation sentences of both environments;
* ``fixture_frac``: on a 64 x 64 map with one wall holding a narrow (3 px) and a wide (10 px)
  gap, the share of unseen synthetic sentences whose predicted cost (mean over the gap's
  passage mask) is >= 0.5 over the disfavoured gap and < 0.5 over the favoured one (both
  < 0.5 for ``shortest``), predicted by the library call ``CostModel.predict_batch`` with
  its default conditioning (the reading, as the planner plans); null when no synthetic
  cost model can be loaded; ``fixture_frac_sentence``: the same with the paper's
  conditioning on the sentence's own embedding (``conditioning="sentence"``);
* ``embed_ms``: median time to embed one new sentence with the bundled adapted embedder, warm;
* ``interpret_cold_s``: wall time of a fresh ``igprm interpret --model synthetic TEXT``
  process (interpreter start included), median of ``--cold-runs``;
* ``relevance_precision``, ``relevance_recall``: precision and recall of "unrelated"
  detection by the bundled relevance calibrations on held-out data (the unseen split as
  relevant, the held-out half of the unrelated sentences as unrelated), ``{"synthetic",
  "indoor", "pooled"}`` (pooled over the counts of both);
* ``ambiguous_recall``: share of the held-out ambiguous sentences flagged ambiguous, and
  ``clear_flagged_rate``: share of the unseen split flagged ambiguous (same keys);
* ``relevance_ms``: median time of one warm :func:`~igprm.understanding.relevance.assess_relevance`
  call on a new sentence (bundled synthetic reader);
* ``reading_unseen_acc``, ``reading_negation_acc``, ``reading_composite_acc``: share of the
  reading corpus's unseen sentences (and of its negation and composite subsets) whose
  structured reading (:func:`igprm.reading.read`) is right in every field;
* ``reading_ms``: median ms to read one new sentence, warm;
* ``reading_synthetic_unseen_acc``, ``reading_indoor_unseen_acc``,
  ``reading_negation_unseen_acc``: paper-intent accuracy through the reader with the
  embedding fallback (:func:`igprm.understanding.ensemble.paper_intent`) on the extended corpora's unseen
  splits, and over their negation sentences (both environments pooled).
"""

from __future__ import annotations

import argparse
import logging
import statistics
import subprocess
import sys
import time
from typing import Any

import numpy as np

from igprm.envs import ENVS

logger = logging.getLogger(__name__)

#: The fixture wall: vertical, 2 px thick at column 31, narrow gap rows 12-14, wide gap rows 38-47.
FIXTURE_WALL = {"orientation": "v", "position": 31, "thickness": 2, "narrow": (12, 3), "wide": (38, 10)}
#: Which gap each synthetic intent disfavours (None: neither).
DISFAVOURED = {"narrow": "wide", "wide": "narrow", "shortest": None}


def fixture_masks() -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """(occupancy bool (64, 64), {"narrow", "wide"} passage masks) of the fixture map."""
    from igprm.envs.synthetic import Wall, rasterize

    occ, narrow, wide = rasterize([Wall(**FIXTURE_WALL)])
    return occ, {"narrow": narrow, "wide": wide}


def gap_costs(costs: np.ndarray, masks: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Mean cost over each gap's mask, per map: costs float (N, H, W) -> {gap: (N,)}."""
    return {gap: costs[:, m].mean(axis=1) for gap, m in masks.items()}


def fixture_pass(intent: str, narrow_cost: float, wide_cost: float) -> bool:
    """Whether one prediction honours ``intent`` on the fixture (threshold 0.5)."""
    cost = {"narrow": narrow_cost, "wide": wide_cost}
    bad = DISFAVOURED[intent]
    if bad is None:
        return cost["narrow"] < 0.5 and cost["wide"] < 0.5
    good = "narrow" if bad == "wide" else "wide"
    return cost[bad] >= 0.5 and cost[good] < 0.5


def fixture_frac(model: Any, conditioning: str | None = None) -> dict[str, Any]:
    """``{"fixture_frac", "per_intent"}`` of a synthetic cost model (``predict_batch`` with
    ``conditioning``; None: the library default, the reading) on the unseen synthetic
    sentences."""
    from igprm.instructions import load_corpus

    occ, masks = fixture_masks()
    unseen = load_corpus("synthetic").split("unseen")
    costs = np.stack(model.predict_batch([occ] * len(unseen), [s.text for s in unseen], conditioning=conditioning))
    per_gap = gap_costs(costs, masks)
    passed = np.array([fixture_pass(s.intent, per_gap["narrow"][i], per_gap["wide"][i])
                       for i, s in enumerate(unseen)])
    per_intent = {k: round(float(passed[[s.intent == k for s in unseen]].mean()), 4)
                  for k in DISFAVOURED}
    return {"fixture_frac": round(float(passed.mean()), 4), "per_intent": per_intent}


def _load_cost_model(spec: str | None) -> Any | None:
    try:
        from igprm.model.costmodel import CostModel
    except ImportError as exc:
        logger.warning("no cost model: %s", exc)
        return None
    try:
        if spec is None:
            if "synthetic" not in CostModel.available_pretrained():
                return None
            return CostModel.pretrained("synthetic")
        return CostModel.load(spec)
    except Exception as exc:  # a missing or mismatched model only means "no fixture figure"
        logger.warning("no synthetic cost model for the fixture: %s", exc)
        return None


def readout(env: str) -> dict[str, Any]:
    """Unseen accuracy and negation counts of the bundled reader of ``env``."""
    from igprm.instructions import load_corpus
    from igprm.understanding.api import bundled_reader

    reader = bundled_reader(env)
    unseen = load_corpus(env).split("unseen")
    got = reader.read([s.text for s in unseen])
    correct = np.array([g.intent == s.intent for g, s in zip(got, unseen)])
    neg = np.array([s.negation for s in unseen])
    return {"acc": round(float(correct.mean()), 4), "n": len(unseen),
            "negation_correct": int(correct[neg].sum()), "negation_n": int(neg.sum()),
            "embedder": reader.embedder_name}


def embed_ms(runs: int = 30) -> float:
    """Median ms to embed one sentence not seen before with the bundled synthetic embedder."""
    from igprm.understanding.api import bundled_reader

    embedder = bundled_reader("synthetic").embedder
    inner = getattr(embedder, "inner", embedder)  # skip the cache: every sentence is new
    inner.embed(["warm up the encoder"])
    times = []
    for i in range(runs):
        start = time.perf_counter()
        inner.embed([f"please keep to the wider passages number {i}"])
        times.append((time.perf_counter() - start) * 1e3)
    return round(statistics.median(times), 3)


def interpret_cold_s(runs: int = 3) -> float:
    """Median wall seconds of a fresh ``igprm interpret`` process."""
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        subprocess.run([sys.executable, "-m", "igprm.cli", "interpret", "--model", "synthetic",
                        "squeeze through the small gaps"], check=True, capture_output=True)
        times.append(time.perf_counter() - start)
    return round(statistics.median(times), 3)


def relevance_figures() -> dict[str, Any]:
    """Held-out relevance and ambiguity figures of the bundled calibrations, per env and pooled:
    ``{"relevance_precision", "relevance_recall", "ambiguous_recall", "clear_flagged_rate":
    {env | "pooled": float}, "relevance_details": {env: measurements}}``."""
    from igprm.understanding.relevance import measure

    details = {env: measure(env) for env in ENVS}
    out: dict[str, Any] = {key: {} for key in ("relevance_precision", "relevance_recall",
                                               "ambiguous_recall", "clear_flagged_rate")}
    for env, m in details.items():
        out["relevance_precision"][env] = m["unrelated_precision"]
        out["relevance_recall"][env] = m["unrelated_recall"]
        out["ambiguous_recall"][env] = m["ambiguous_recall"]
        out["clear_flagged_rate"][env] = m["clear_flagged_rate"]
    total = lambda group, key: sum(m[group][key] for m in details.values())  # noqa: E731
    caught, refused = total("counts", "unrelated_caught"), total("counts", "relevant_refused")
    missed = total("counts", "unrelated_passed")
    ratio = lambda a, b: round(a / b, 4) if b else None  # noqa: E731
    out["relevance_precision"]["pooled"] = ratio(caught, caught + refused)
    out["relevance_recall"]["pooled"] = ratio(caught, caught + missed)
    out["ambiguous_recall"]["pooled"] = ratio(total("ambiguity_counts", "ambiguous_flagged"),
                                              total("ambiguity_counts", "ambiguous"))
    out["clear_flagged_rate"]["pooled"] = ratio(total("ambiguity_counts", "clear_flagged"),
                                                total("ambiguity_counts", "clear"))
    out["relevance_details"] = details
    return out


def relevance_ms(runs: int = 30) -> float:
    """Median ms of one :func:`assess_relevance` call on a sentence not seen before (warm)."""
    from igprm.understanding.relevance import assess_relevance

    assess_relevance("warm up the relevance check", "synthetic")
    times = []
    for i in range(runs):
        start = time.perf_counter()
        assess_relevance(f"please take the wider passages, robot number {i}", "synthetic")
        times.append((time.perf_counter() - start) * 1e3)
    return round(statistics.median(times), 3)


def reading_figures(runs: int = 50) -> dict[str, Any]:
    """The structured-reading keys of the result (see the module docstring) and their details."""
    from igprm.understanding.evaluate import paper_scores, reading_ms, reading_scores

    scores = reading_scores("unseen")
    paper = {env: paper_scores(env, "ensemble") for env in ENVS}
    neg_n = sum(p["negation_n"] for p in paper.values())
    neg_ok = sum(round(p["negation_acc"] * p["negation_n"]) for p in paper.values() if p["negation_n"])
    return {"reading_unseen_acc": scores["acc"], "reading_negation_acc": scores["negation_acc"],
            "reading_composite_acc": scores["composite_acc"], "reading_ms": reading_ms(runs),
            "reading_synthetic_unseen_acc": paper["synthetic"]["acc"],
            "reading_indoor_unseen_acc": paper["indoor"]["acc"],
            "reading_negation_unseen_acc": round(neg_ok / neg_n, 4) if neg_n else None,
            "reading_details": {"reading": scores, "paper": paper}}


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("instructions", help="instruction readout accuracy and speed")
    p.add_argument("--cost-model", help="synthetic cost-model .pt for fixture_frac "
                                        "(default: the bundled one, if any)")
    p.add_argument("--runs", type=int, default=30, help="warm embedding runs (default 30)")
    p.add_argument("--cold-runs", type=int, default=3, help="cold interpret runs (default 3)")
    p.add_argument("--json", action="store_true", help="print one JSON object as the last line")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from igprm.support import print_json_line

    result: dict[str, Any] = {}
    steps = tqdm(total=8, desc="bench instructions", disable=not sys.stderr.isatty())
    details = {}
    for env in ENVS:
        details[env] = readout(env)
        result[f"{env}_unseen_acc"] = details[env]["acc"]
        steps.update()
    neg_n = sum(d["negation_n"] for d in details.values())
    result["negation_acc"] = round(sum(d["negation_correct"] for d in details.values()) / neg_n, 4)
    model = _load_cost_model(args.cost_model)
    fixture = fixture_frac(model) if model is not None else None
    result["fixture_frac"] = None if fixture is None else fixture["fixture_frac"]
    result["fixture_per_intent"] = None if fixture is None else fixture["per_intent"]
    if model is not None:  # the same network conditioned on the sentence's own embedding (the paper)
        paper = fixture_frac(model, "sentence")
        result["fixture_frac_sentence"] = paper["fixture_frac"]
        result["fixture_per_intent_sentence"] = paper["per_intent"]
    steps.update()
    result["embed_ms"] = embed_ms(args.runs)
    steps.update()
    result["interpret_cold_s"] = interpret_cold_s(args.cold_runs)
    steps.update()
    relevance = relevance_figures()
    details["relevance"] = relevance.pop("relevance_details")
    result.update(relevance)
    steps.update()
    result["relevance_ms"] = relevance_ms(args.runs)
    steps.update()
    reading = reading_figures(max(args.runs, 10))
    details["reading"] = reading.pop("reading_details")
    result.update(reading)
    steps.update()
    steps.close()
    result["details"] = details
    for key in ("synthetic_unseen_acc", "indoor_unseen_acc", "negation_acc", "fixture_frac",
                "embed_ms", "interpret_cold_s", "relevance_precision", "relevance_recall",
                "ambiguous_recall", "clear_flagged_rate", "relevance_ms", "reading_unseen_acc",
                "reading_negation_acc", "reading_composite_acc", "reading_ms",
                "reading_synthetic_unseen_acc", "reading_indoor_unseen_acc",
                "reading_negation_unseen_acc"):
        print(f"{key}: {result[key]}")
    if args.json:
        print_json_line(result)
    return 0
