"""``igprm plan``: one path on a real map that honours a sentence (or a cost map file).

Start and goal are world metres for map_server YAML maps (``--pixels`` switches to pixels
of the original map) and pixels for bare images and ``.npy`` arrays. Prints one human
line (found or not, the length, the reading in words, the places kept out of and passed
through, the files written); ``--json`` prints the full JSON summary instead and
``--summary FILE`` writes it. Exit code 0 with a path, 3 when there is none, 1 for bad
input (an instruction the relevance check refuses as unrelated or ambiguous included;
``--force`` plans anyway).
"""

from __future__ import annotations

import argparse
import json
import time
from typing import Any

from igprm.support import parse_point, to_jsonable, write_json

EXIT_NO_PATH = 3
PATH_FORMATS = ("yaml", "json", "geojson")
#: ``--k`` default: igprm.dropin.DEFAULT_MAP_K, repeated here so that building the parser
#: does not import the pipeline (and scipy); tests/test_cold_start.py pins the two together.
DEFAULT_MAP_K = 20
#: ``--planner`` choices: igprm.planning.api.PLANNERS, repeated for the same reason (pinned too).
PLANNERS = ("igprm", "prm", "astar")


def add_map_arguments(p: argparse.ArgumentParser) -> None:
    """Arguments shared by ``plan`` and ``roadmap build``: map, cost source, roadmap size."""
    from igprm.costs.tiling import DEFAULT_TILE
    from igprm.resample import DEFAULT_NODE_DENSITY, MAX_NODES_PER_M2

    p.add_argument("--map", required=True, help="map file: map_server YAML, PNG/PGM image or .npy")
    p.add_argument("--instruction", help="the sentence the path should honour (cost map from --model)")
    p.add_argument("--model", help="bundled model name or .pt checkpoint (default: the map model, "
                                   "igprm.model.resolve.DEFAULT_MAP_MODEL)")
    p.add_argument("--cost", help="cost map file instead of an instruction (.npy or grey image at the "
                                  "map's resolution, values in [0, 1], 1 = avoid)")
    p.add_argument("--planner", choices=PLANNERS, default="igprm",
                   help="igprm (default), prm (plain shortest roadmap path) or astar (grid A*)")
    p.add_argument("--nodes", type=int, help="roadmap nodes (default: by free area, see --density)")
    p.add_argument("--density", type=float,
                   help=f"roadmap nodes per free working pixel (default {DEFAULT_NODE_DENSITY}, at most "
                        f"{MAX_NODES_PER_M2:g} per free square metre)")
    p.add_argument("--k", type=int, default=DEFAULT_MAP_K, help=f"neighbours per node (default {DEFAULT_MAP_K})")
    p.add_argument("--seed", type=int, default=0, help="roadmap seed (default 0)")
    p.add_argument("--scale", type=float, help="working pixel size in m/px (default: the model's)")
    p.add_argument("--tile", type=int, default=DEFAULT_TILE,
                   help=f"largest window side predicted at once, working px (default {DEFAULT_TILE})")
    p.add_argument("--force", action="store_true",
                   help="plan even when the sentence is refused as not about the route, partly not understood "
                        "or ambiguous (the reason goes into the result's notes)")
    p.add_argument("--max-speed", type=float, metavar="M/S",
                   help="the robot's maximum speed: speeds said in m/s ('no faster than 0.3 m/s') become "
                        "percents of it (without it such a sentence is refused)")
    p.add_argument("--regions", metavar="FILE",
                   help="named places the sentence may name (YAML, GeoJSON, label image or Nav2 keepout "
                        "mask; docs/regions.md): 'stay out of the kitchen', 'go through the lobby'")
    p.add_argument("--layer", action="append", default=[], metavar="NAME=FILE",
                   help="an extra map layer of the map's size, e.g. step_height=steps.png (grey / 255) or "
                        "steps.npy; repeatable")
    p.add_argument("--cost-source", choices=("model", "expert"), default="model",
                   help="model (the learned cost, default) or expert (the building model's exact rule for "
                        "the reading, docs/building.md)")
    p.add_argument("--raw-path", action="store_true",
                   help="keep the roadmap's polyline (no shortcutting and smoothing on the original map)")
    p.add_argument("--lenient-map", action="store_true",
                   help="read a map YAML that lacks keys Nav2 requires, filling map_server's defaults "
                        "(docs/maps.md)")


def add_output_arguments(p: argparse.ArgumentParser) -> None:
    """Arguments shared by ``plan`` and ``roadmap query``: points and output files."""
    p.add_argument("--start", required=True, type=parse_point,
                   help="start X,Y (metres; pixels with --pixels), e.g. --start -1.5,2")
    p.add_argument("--goal", required=True, type=parse_point,
                   help="goal X,Y (metres; pixels with --pixels), e.g. --goal -3,-2.5")
    p.add_argument("--pixels", action="store_true", default=None,
                   help="start and goal in pixels of the original map (default for images and .npy)")
    p.add_argument("--out", help="write the path (nav_msgs/Path YAML or JSON, or GeoJSON) to this file")
    p.add_argument("--format", choices=PATH_FORMATS, help="format of --out (default: from its suffix)")
    p.add_argument("--nav2-mask", metavar="OUT.yaml", help="write the cost map as a Nav2 mask (YAML + PGM)")
    p.add_argument("--keepout", metavar="OUT.yaml",
                   help="write the avoided regions as a Nav2 keepout filter mask (YAML + PGM)")
    p.add_argument("--regions-geojson", metavar="OUT.geojson",
                   help="write the regions and the path as GeoJSON")
    p.add_argument("--route-graph", metavar="OUT.geojson",
                   help="write the roadmap as a Nav2 Route Server graph (GeoJSON, directed edges with the "
                        "sentence's cost; docs/nav2.md)")
    p.add_argument("--plot", help="write a figure of the map, the places, the cost and the path to this PNG")
    p.add_argument("--summary", metavar="FILE.json",
                   help="write the JSON summary (path.pixels, path.world, length, cost, roadmap nodes/edges, "
                        "timings, interpretation) to this file")
    p.add_argument("--json", action="store_true",
                   help="print the full JSON summary on stdout instead of one line")


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("plan", help="plan a path on a map that honours an instruction")
    add_map_arguments(p)
    add_output_arguments(p)
    p.add_argument("--speed-mask", metavar="OUT.yaml",
                   help="write the sentence's speed zones (and, for a careful route, the cells near obstacles) "
                        "as a Nav2 SpeedFilter mask (YAML + PGM, filter type 1: percent, 0 = no limit; "
                        "docs/nav2.md)")
    p.set_defaults(func=run)


def check_output_arguments(args: argparse.Namespace) -> None:
    """Refuse bad output file names before any planning work is done."""
    from igprm.errors import ParameterError
    from igprm.exports import path_format

    if args.out:
        path_format(args.out, args.format)
    elif args.format:
        raise ParameterError("--format applies to --out; give --out FILE as well")
    for flag in ("nav2_mask", "keepout", "speed_mask"):
        value = getattr(args, flag, None)
        if value and not str(value).lower().endswith((".yaml", ".yml")):
            raise ParameterError(f"--{flag.replace('_', '-')} must name a .yaml file, got {value!r}")
    route = getattr(args, "route_graph", None)
    if route and not str(route).lower().endswith((".geojson", ".json")):
        raise ParameterError(f"--route-graph must name a .geojson file, got {route!r}")
    if route and getattr(args, "planner", None) == "astar":
        raise ParameterError("--route-graph writes the roadmap, and planner 'astar' builds none")


def run(args: argparse.Namespace) -> int:
    from igprm.dropin import plan_on_map

    check_output_arguments(args)
    result = plan_on_map(args.map, args.start, args.goal, args.instruction, model=args.model, cost=args.cost,
                         pixels=args.pixels, regions=args.regions, layers=layers_argument(args),
                         options=plan_options(args))
    return report(result, args)


def plan_options(args: argparse.Namespace) -> Any:
    """The :class:`igprm.dropin.PlanOptions` the map arguments ask for."""
    from igprm.dropin import PlanOptions

    return PlanOptions(nodes=args.nodes, seed=args.seed, planner=args.planner, scale=args.scale,
                       density=args.density, k=args.k, tile=args.tile, force=args.force, progress=True,
                       cost_source=args.cost_source, refine=not args.raw_path, strict_map=not args.lenient_map,
                       max_speed=args.max_speed)


def layers_argument(args: argparse.Namespace) -> dict[str, str]:
    """``--layer NAME=FILE`` arguments as {name: file} (a repeated name is an error)."""
    from igprm.dropin.layers import parse_layer_argument
    from igprm.errors import ParameterError

    out: dict[str, str] = {}
    for text in args.layer:
        name, file = parse_layer_argument(text)
        if name in out:
            raise ParameterError(f"--layer {name} is given twice")
        out[name] = file
    return out


def report(result: Any, args: argparse.Namespace) -> int:
    """Write the requested files, print one line (``--json``: the JSON summary); 0 with a
    path, 3 without."""
    from igprm.dropin.outputs import write_outputs

    t0 = time.perf_counter()
    written = write_outputs(result, out=args.out, format=args.format, nav2_mask=args.nav2_mask, plot=args.plot,
                            keepout=getattr(args, "keepout", None),
                            regions_geojson=getattr(args, "regions_geojson", None),
                            speed_mask=getattr(args, "speed_mask", None))
    graph = None
    if getattr(args, "route_graph", None):
        from igprm.integrations.nav2_route import export_route_graph

        graph = export_route_graph(result.roadmap, args.route_graph)
        written["route_graph"] = str(graph.path)
    if written:
        result.timings["write_ms"] = (time.perf_counter() - t0) * 1e3
    summary = result.summary()
    summary["files"] = written
    if graph is not None:
        summary["route_graph"] = graph.to_dict(pairs=False)
    if getattr(args, "summary", None):
        summary["files"]["summary"] = str(write_json(args.summary, summary))
    if getattr(args, "json", False):
        print(json.dumps(to_jsonable(summary)))
    else:
        print(plan_line(result, summary["files"], graph))
    return 0 if result.success else EXIT_NO_PATH


#: Longest line ``igprm plan`` prints by default.
MAX_LINE = 299


def plan_line(result: Any, files: dict[str, str], graph: Any = None) -> str:
    """One human line: found or not, the length (metres on map files), the reading in
    words, what was kept out of and passed through, the files written; at most
    :data:`MAX_LINE` characters."""
    if result.success:
        unit_px = result.roadmap.default_pixels
        length = result.length_m / result.grid.resolution if unit_px else result.length_m
        text = f"path found: {length:.1f} {'px' if unit_px else 'm'}"
    else:
        text = result.message if result.message.startswith("no path") else f"no path: {result.message}"
    text += f"; read as {result.reading_words()}"
    places = result.places or {}
    if result.success and places.get("avoided"):
        text += f"; kept out of {', '.join(places['avoided'])}"
    if result.success and places.get("visited"):
        text += f"; through {', '.join(places['visited'])}"
    if result.notes:
        text += f"; {len(result.notes)} note{'s' if len(result.notes) > 1 else ''} (--json)"
    if files:
        text += f"; wrote {', '.join(files.values())}"
    if graph is not None:
        text += f" (route graph {graph.nodes:,} nodes, {graph.edges:,} edges)"
    return text if len(text) <= MAX_LINE else text[:MAX_LINE - 1] + "…"
