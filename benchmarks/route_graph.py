"""Measure the Nav2 route graph export on Willow (issue 24's targets) and draw its figure.

For each sentence, on ``willow-full-0.05`` (0.05 m/px) with its bundled regions file: build
the roadmap once (``build_map_roadmap``, the building model), then

* time :func:`igprm.integrations.nav2_route.route_graph` (the export without writing the
  file): median and range over ``--repeats`` runs;
* write the file, read it back with ``load_route_graph`` and check: every id <= 65,535; on
  the 50 sampled node pairs, scipy Dijkstra over the file's ``cost`` fields equals the
  exporter's own cost (relative difference) and lies within the stretch (1.05) of the dense
  roadmap's graph cost between the same nodes.

Usage::

    .venv/bin/python benchmarks/route_graph.py --repeats 5 --figure docs/figures/nav2_route_willow.png

Prints one line per sentence and one JSON object as the last line.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

import numpy as np

from igprm.dropin import build_map_roadmap
from igprm.integrations.nav2_route import MAX_ID, export_route_graph, load_route_graph, route_graph
from igprm.mapio import bundled_map_path
from igprm.regions import bundled_regions_path

MAP = "willow-full-0.05"
SENTENCES = ("Keep to the wide corridors and stay out of the kitchen.",
             "We're late, take the shortest route through the lobby.",
             "Move carefully and avoid the robot lab.")
#: The two sentences of the figure.
FIGURE = (0, 1)


def measure(text: str, repeats: int, folder: Path) -> tuple[dict, object, object]:
    t0 = time.perf_counter()
    prepared = build_map_roadmap(bundled_map_path(MAP), text, regions=bundled_regions_path(MAP))
    build_s = time.perf_counter() - t0
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        route_graph(prepared)
        times.append(time.perf_counter() - t)
    out = folder / "graph.geojson"
    report = export_route_graph(prepared, out)
    graph = load_route_graph(out)
    sample = report.sample
    got = graph.costs_between([p["from"] for p in sample], [p["to"] for p in sample])
    exporter = np.array([p["cost"] for p in sample])
    dense = np.array([p["roadmap_cost"] for p in sample])
    row = {
        "sentence": text, "build_s": round(build_s, 3),
        "export_s_median": round(float(np.median(times)), 3), "export_s_min": round(min(times), 3),
        "export_s_max": round(max(times), 3), "write_s": round(report.write_ms / 1e3, 3),
        "file_mb": round(out.stat().st_size / 1e6, 2),
        "roadmap_nodes": report.roadmap_nodes, "roadmap_edges": report.roadmap_edges,
        "nodes": report.nodes, "directed_edges": report.edges, "max_id": report.max_id,
        "within_id_limit": report.max_id <= MAX_ID,
        "dense_ids_needed": report.roadmap_nodes + 2 * report.roadmap_edges,
        "pairs": len(sample), "max_rel_diff_file_vs_exporter": float(np.max(np.abs(got - exporter) / exporter)),
        "stretch_max": float(np.max(got / dense)), "stretch_median": float(np.median(got / dense)),
        "dead_ends": report.dead_ends, "avoided_nodes": report.avoided_nodes, "via_nodes": report.via_nodes,
        "classes": sorted(report.classes), "reading": report.reading and {k: report.reading[k] for k in
                                                                        ("passage", "pace", "avoid", "via")},
    }
    return row, prepared, graph


def figure(cases: list, out: Path) -> None:
    """Two panels side by side: the map, the sentence's cost, the places and the graph's
    two-way edges (one line each), titled with the sentence, its reading and the sizes."""
    import textwrap

    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from igprm.dropin.outputs import place_panels
    from igprm.dropin.result import reading_words
    from igprm.viz import plot_plan

    fig = Figure(figsize=(7.5 * len(cases), 6.6), layout="constrained")
    FigureCanvasAgg(fig)
    for ax, (text, prepared, graph) in zip(fig.subplots(1, len(cases), squeeze=False)[0], cases):
        grid = prepared.loaded_grid
        px = grid.world_to_pixel(graph.xy)
        pairs = np.stack([graph.start, graph.end], 1)
        pairs = pairs[pairs[:, 0] < pairs[:, 1]]  # one line per two-way edge
        words = reading_words(prepared.interpretation["reading"])
        title = textwrap.fill(f'"{text}" (read as: {words})', 80)
        title += f"\n{graph.n_nodes:,} nodes, {len(pairs):,} two-way edges ({graph.n_edges:,} directed)"
        plot_plan(ax, grid.occupancy, cost=prepared.cost_map(), roadmap_edges=px[pairs],
                  places=place_panels(prepared), title=title)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=160)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--figure", type=Path, help="write the two-sentence figure to this PNG")
    args = ap.parse_args()
    rows, cases = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for i, text in enumerate(SENTENCES):
            row, prepared, graph = measure(text, args.repeats, Path(tmp))
            rows.append(row)
            if i in FIGURE:
                cases.append((text, prepared, graph))
            print(f"{text!r}: {row['nodes']:,} nodes, {row['directed_edges']:,} directed edges, ids <= {row['max_id']:,}; "
                  f"export {row['export_s_median']:.3f} s (median of {args.repeats}); stretch max "
                  f"{row['stretch_max']:.4f} on {row['pairs']} pairs; file vs exporter "
                  f"{row['max_rel_diff_file_vs_exporter']:.1e}", flush=True)
    if args.figure:
        figure(cases, args.figure)
    print(json.dumps({"map": MAP, "repeats": args.repeats, "rows": rows}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
