"""``igprm roadmap build|query|export``: build a cost map and roadmap once, answer many
queries, or write the roadmap for another tool (``--format nav2-route``: a Nav2 Route Server
graph, :mod:`igprm.integrations.nav2_route`).

``build`` writes one ``.npz`` (see :mod:`igprm.dropin.storage`) that records the map's
hash, the instruction and the model (an instruction the relevance check refuses exits 1
unless ``--force``); ``query`` reuses it without the model and, with
``--map``, refuses a map that is not the one it was built on.
"""

from __future__ import annotations

import argparse
import json

from igprm.support import to_jsonable

#: ``--stretch`` and ``--dead-end-cost`` defaults of ``export``: DEFAULT_STRETCH and
#: DEFAULT_DEAD_END_COST of igprm.integrations.nav2_route, repeated so that building the
#: parser imports no scipy (tests/test_nav2_route.py pins them together).
DEFAULT_STRETCH = 1.05
DEFAULT_DEAD_END_COST = 0.5


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    from igprm.commands.plan import add_map_arguments, add_output_arguments

    p = subparsers.add_parser("roadmap", help="build a reusable roadmap, or query one")
    sub = p.add_subparsers(dest="action", metavar="ACTION")
    sub.required = True

    b = sub.add_parser("build", help="predict the cost map and build the roadmap; save it as .npz")
    add_map_arguments(b)
    b.add_argument("--out", required=True, help="roadmap file to write (.npz)")
    b.set_defaults(func=run_build)

    q = sub.add_parser("query", help="plan a path on a saved roadmap")
    q.add_argument("roadmap", help="roadmap file written by 'igprm roadmap build'")
    q.add_argument("--map", help="the map file, to verify that the roadmap belongs to it")
    add_output_arguments(q)
    q.set_defaults(func=run_query)

    x = sub.add_parser("export", help="write a saved roadmap for another tool (Nav2 Route Server graph)")
    x.add_argument("roadmap", help="roadmap file written by 'igprm roadmap build'")
    x.add_argument("--format", choices=("nav2-route",), default="nav2-route",
                   help="nav2-route: GeoJSON for Nav2's Route Server (default; docs/nav2.md)")
    x.add_argument("--out", required=True, metavar="OUT.geojson", help="file to write")
    x.add_argument("--map", help="the map file, to verify that the roadmap belongs to it")
    x.add_argument("--regions", metavar="FILE",
                   help="named places whose names become the nodes' and edges' metadata.class "
                        "(default: the places the roadmap's sentence names)")
    x.add_argument("--stretch", type=float, default=DEFAULT_STRETCH,
                   help=f"largest ratio of a route's cost on the graph to the roadmap's (default {DEFAULT_STRETCH})")
    x.add_argument("--dead-end-cost", type=float, default=DEFAULT_DEAD_END_COST,
                   help="prune dead ends whose mean cost is at least this, 0..1 (default "
                        f"{DEFAULT_DEAD_END_COST}; above 1 keeps them)")
    x.add_argument("--json", action="store_true", help="print the export report as JSON instead of one line")
    x.set_defaults(func=run_export)


def run_build(args: argparse.Namespace) -> int:
    from igprm.errors import ParameterError
    from igprm.dropin import build_map_roadmap
    from igprm.dropin.storage import save_map_roadmap

    if args.planner == "astar":
        raise ParameterError("planner 'astar' builds no roadmap; use 'igprm' or 'prm'")
    if not str(args.out).lower().endswith(".npz"):
        raise ParameterError(f"--out must name a .npz file, got {args.out!r}")
    from igprm.commands.plan import plan_options

    from igprm.commands.plan import layers_argument

    prepared = build_map_roadmap(args.map, args.instruction, model=args.model, cost=args.cost,
                                 regions=args.regions, layers=layers_argument(args), options=plan_options(args))
    out = save_map_roadmap(prepared, args.out)
    rm = prepared.roadmap
    print(json.dumps(to_jsonable({
        "roadmap": str(out), "map_hash": prepared.map_hash, "instruction": prepared.instruction,
        "model": prepared.model_name, "model_hash": prepared.model_hash, "planner": prepared.planner,
        "interpretation": prepared.interpretation,
        "nodes": rm.n_nodes, "edges": rm.n_edges, "seed": prepared.seed,
        "working": {"width": prepared.working.width, "height": prepared.working.height,
                    "resolution": prepared.working.resolution},
        "timings": {k: round(v, 3) for k, v in prepared.timings.items()},
    })))
    return 0


def run_query(args: argparse.Namespace) -> int:
    from igprm.commands.plan import check_output_arguments, report
    from igprm.dropin.storage import load_map_roadmap

    check_output_arguments(args)
    prepared = load_map_roadmap(args.roadmap, map=args.map)
    result = prepared.query(args.start, args.goal, pixels=args.pixels)
    return report(result, args)


def run_export(args: argparse.Namespace) -> int:
    from igprm.dropin.storage import load_map_roadmap
    from igprm.integrations.nav2_route import export_route_graph

    prepared = load_map_roadmap(args.roadmap, map=args.map)
    regions = None
    if args.regions:
        from igprm.regions import load_regions

        regions = load_regions(args.regions, prepared.loaded_grid)
    report = export_route_graph(prepared, args.out, regions=regions, stretch=args.stretch,
                                dead_end_cost=args.dead_end_cost)
    if args.json:
        print(json.dumps(report.to_dict(pairs=False)))
    else:
        print(f"wrote {report.path}: {report.line()}")
    return 0
