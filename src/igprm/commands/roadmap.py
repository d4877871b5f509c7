"""``igprm roadmap build|query``: build a cost map and roadmap once, answer many queries.

``build`` writes one ``.npz`` (see :mod:`igprm.dropin.storage`) that records the map's
hash, the instruction and the model (an instruction the relevance check refuses exits 1
unless ``--force``); ``query`` reuses it without the model and, with
``--map``, refuses a map that is not the one it was built on.
"""

from __future__ import annotations

import argparse
import json

from igprm.support import to_jsonable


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
