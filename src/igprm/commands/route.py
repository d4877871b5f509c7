"""``igprm route check FILE``: validate a Nav2 Route Server graph file (GeoJSON).

Any route graph (igprm's or another tool's) is read as Nav2's ``GeoJsonGraphFileLoader``
reads it and refused, one line, for what that loader refuses and for what it does not
check but should (:func:`igprm.integrations.nav2_route.load_route_graph`); a file igprm
wrote also has its recorded node pairs re-checked by Dijkstra. Prints one line (``--json``:
a JSON object); exit 0 when valid, 1 otherwise.
"""

from __future__ import annotations

import argparse
import json


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("route", help="check a Nav2 route graph file")
    sub = p.add_subparsers(dest="action", metavar="ACTION")
    sub.required = True
    c = sub.add_parser("check", help="validate a Nav2 Route Server graph (GeoJSON)")
    c.add_argument("file", help="the route graph file (.geojson)")
    c.add_argument("--json", action="store_true", help="print a JSON object instead of one line")
    c.set_defaults(func=run_check)


def run_check(args: argparse.Namespace) -> int:
    from igprm.integrations.nav2_route import check_route_graph

    result = check_route_graph(args.file)
    if args.json:
        print(json.dumps({"file": args.file, "valid": True, **result.to_dict()}))
    else:
        print(result.line(args.file))
    return 0
