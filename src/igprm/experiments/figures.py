"""Figures like the paper's: SPL and DTW vs nodes, the embedding-dimension ablation, and
qualitative IG-PRM vs PRM panels (the paper's colours, via :mod:`igprm.viz`).

Plots use matplotlib's object API with the Agg canvas and are saved as PNG. Error bars are
the summaries' 95 % confidence intervals.
"""

from __future__ import annotations

import logging
import textwrap
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from igprm.envs import ENVIRONMENTS
from igprm.errors import ParameterError

logger = logging.getLogger(__name__)

LABELS = {"igprm": "IG-PRM", "prm": "PRM", "oracle": "IG-PRM (expert cost)", "astar": "A* (predicted cost)"}
COLORS = {"igprm": "#d62728", "prm": "#1f77b4", "oracle": "#7f7f7f", "astar": "#2ca02c"}
SET_STYLE = {"seen": ("-", "o"), "unseen": ("--", "s"), "all": ("-", "^"), "custom": ("-", "D"),
             "seen_building": ("-", "v"), "unseen_building": (":", "x")}
ENV_TITLES = {name: spec.title for name, spec in ENVIRONMENTS.items()}


def _figure(ncols: int, width: float = 4.2, height: float = 3.3) -> Any:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width * ncols, height), dpi=120, layout="constrained")
    FigureCanvasAgg(fig)
    return fig, fig.subplots(1, ncols, squeeze=False)[0]


def save_figure(fig: Any, out: str | Path) -> Path:
    """Write ``fig`` to ``out`` (parent folders created); returns the path."""
    target = Path(out)
    target.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(target)
    logger.info("saved figure to %s", target)
    return target


def _errorbar(ax: Any, xs: Sequence[float], entries: Sequence[Mapping[str, Any]], metric: str, **style: Any) -> None:
    ys, lo, hi, xv = [], [], [], []
    for x, e in zip(xs, entries):
        if e.get(metric) is None:
            continue
        y = float(e[metric])
        ci = e.get(f"{metric}_ci") or [y, y]
        xv.append(x)
        ys.append(y)
        lo.append(max(0.0, y - ci[0]))
        hi.append(max(0.0, ci[1] - y))
    if xv:
        ax.errorbar(xv, ys, yerr=[lo, hi], capsize=3, linewidth=1.6, markersize=5, **style)


def nodes_figure(summary: Mapping[str, Any], out: str | Path, *, methods: Sequence[str] = ("igprm", "prm", "oracle"),
                 sets: Sequence[str] = ("seen", "unseen")) -> Path:
    """SPL vs nodes and DTW vs nodes (two panels) for ``methods`` and instruction ``sets``.

    Methods or sets missing from the summary are skipped; A* (no node count) is not drawn.
    """
    results = summary.get("results")
    if not isinstance(results, Mapping):
        raise ParameterError("the summary has no 'results' table")
    fig, axes = _figure(2)
    series = [(m, s) for m in methods if results.get(m) for s in sets]
    drawn = 0
    for method in methods:
        table = results.get(method)
        if not table:
            continue
        keys = sorted((k for k in table if k.isdigit()), key=int)
        for s in sets:
            entries = [table[k].get(s) or {} for k in keys]
            if not any(e.get("n") for e in entries):
                continue
            line, marker = SET_STYLE.get(s, ("-", "o"))
            style = dict(color=COLORS.get(method, "black"), linestyle=line, marker=marker,
                         label=f"{LABELS.get(method, method)}, {s}")
            # a small horizontal offset per series keeps overlapping error bars apart
            shift = 1.0 + 0.012 * (series.index((method, s)) - (len(series) - 1) / 2)
            for ax, metric in zip(axes, ("spl", "dtw")):
                _errorbar(ax, [int(k) * shift for k in keys], entries, metric, **style)
            drawn += 1
    if not drawn:
        raise ParameterError(f"the summary has none of the methods {', '.join(methods)} with instances "
                             f"in the sets {', '.join(sets)}")
    env = summary.get("env", "")
    ticks = sorted({int(k) for m in methods for k in (results.get(m) or {}) if k.isdigit()})
    for ax, metric, better in zip(axes, ("SPL", "DTW (px)"), ("higher is better", "lower is better")):
        ax.set_xticks(ticks)
        ax.set_xlabel("roadmap nodes")
        ax.set_ylabel(metric)
        ax.set_title(f"{ENV_TITLES.get(env, env)}: {metric.split()[0]} ({better})", fontsize=9)
        ax.grid(alpha=0.3)
    axes[0].set_ylim(-0.02, 1.02)
    axes[0].legend(fontsize=7, loc="lower right")
    return save_figure(fig, out)


def ablation_figure(doc: Mapping[str, Any], out: str | Path, *, sets: Sequence[str] = ("seen", "unseen")) -> Path:
    """Seen and unseen SPL and DTW vs embedding dimension from an ablation.json document."""
    variants = [v for v in doc.get("variants", []) if v.get("results")]
    if not variants:
        raise ParameterError("the ablation document has no finished variant to plot")
    fig, axes = _figure(2)
    xs = list(range(len(variants)))
    labels = [v["label"] for v in variants]
    for s in sets:
        entries = [v["results"].get(s) or {} for v in variants]
        line, marker = SET_STYLE.get(s, ("-", "o"))
        for ax, metric in zip(axes, ("spl", "dtw")):
            _errorbar(ax, xs, entries, metric, color=COLORS["igprm"], linestyle=line, marker=marker,
                      label=f"IG-PRM, {s}")
    for ax, metric in zip(axes, ("SPL", "DTW (px)")):
        ax.set_xticks(xs, labels, fontsize=8)
        ax.set_xlabel("instruction embedding dimension d")
        ax.set_ylabel(metric)
        ax.grid(alpha=0.3)
    nodes = doc.get("nodes")
    axes[0].set_title(f"SPL at {nodes} nodes (higher is better)", fontsize=9)
    axes[1].set_title(f"DTW at {nodes} nodes (lower is better)", fontsize=9)
    axes[0].set_ylim(-0.02, 1.02)
    axes[0].legend(fontsize=7, loc="lower right")
    return save_figure(fig, out)


def pick_instances(split: Any, per_intent: int = 1) -> list[int]:
    """The first ``per_intent`` instances of each intent, in the environment's intent order."""
    from igprm.envs import INTENTS

    out: list[int] = []
    for intent in INTENTS[split.env]:
        out += [i for i, it in enumerate(split.intent) if it == intent][:per_intent]
    return out


def qualitative_figure(split: Any, model: Any, out: str | Path, *, indices: Sequence[int] | None = None,
                       nodes: int = 150, seed: int = 0) -> Path:
    """IG-PRM (left, over its predicted cost) vs PRM (right, over the expert cost) at
    ``nodes`` nodes for instances ``indices`` of ``split`` (default: one per intent), each
    with its roadmap (gray), path (black) and the ground truth (dashed)."""
    from igprm.envs.base import child_seed
    from igprm.experiments.inputs import instance_grid
    from igprm.metrics import path_success
    from igprm.planning.roadmap import build_roadmap
    from igprm.viz import figure_plans

    idx = list(pick_instances(split) if indices is None else indices)
    if not idx:
        raise ParameterError("no instances to draw")
    bad = [i for i in idx if not 0 <= int(i) < len(split)]
    if bad:
        raise ParameterError(f"instance index(es) {bad} out of range for a split of {len(split)}")
    costs = model.predict_batch([instance_grid(split, i, model.pixel_scale) for i in idx], [split.instruction[i] for i in idx])
    panels = []
    for i, cost in zip(idx, costs):
        occ, start, goal = split.occupancy[i], split.start[i], split.goal[i]
        text = "\n".join(textwrap.wrap(f"\u201c{split.instruction[i]}\u201d", 48)[:2])
        for policy, cmap, name in (("igprm", cost, "IG-PRM"), ("prm", split.expert_cost[i], "PRM")):
            rm = build_roadmap(occ, cost if policy == "igprm" else None, nodes=nodes, policy=policy,
                               seed=child_seed(seed, int(i), 0))
            res = rm.query(start, goal)
            ok = res.success and path_success(res.path, occ, split.expert_cost[i])
            verdict = "no path" if not res.success else f"{res.length:.0f} px, {'success' if ok else 'fails'}"
            title = f"{name} ({split.intent[i]}, {verdict})" + (f"\n{text}" if policy == "igprm" else "\nexpert cost shown")
            panels.append(dict(occupancy=occ, cost=np.asarray(cmap, dtype=np.float32), roadmap_points=rm.points,
                               roadmap_edges=rm.edges, path=res.path if res.success else None, start=start,
                               goal=goal, title=title, extra_paths={"ground truth": split.gt_path[i]}))
    target = Path(out)
    figure_plans(panels, ncols=2, out=target)
    return target
