"""``igprm show``: sample maps of an environment with their expert cost maps and
ground-truth paths, one row per map and one column per intent."""

from __future__ import annotations

import argparse


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    from igprm.envs import ENVS

    p = subparsers.add_parser(
        "show", help="render sample maps with expert costs and ground-truth paths (rows = maps, columns = intents)")
    p.add_argument("--env", required=True, choices=ENVS, help="environment")
    p.add_argument("--n", type=int, default=8, help="number of maps (rows, default 8)")
    p.add_argument("--seed", type=int, default=0, help="seed of the sampled maps (default 0)")
    p.add_argument("--maps", help=f"{_cropping()} only: folder of map_server YAMLs (default: the bundled maps)")
    p.add_argument("--out", required=True, help="PNG file to write")
    p.set_defaults(func=run)


def _cropping() -> str:
    """The environments ``--maps`` applies to: the paper environments that crop source maps."""
    from igprm.envs import ENVIRONMENTS, ENVS

    return ", ".join(name for name in ENVS if ENVIRONMENTS[name].sources is not None)


def run(args: argparse.Namespace) -> int:
    from matplotlib.patches import Rectangle

    from igprm.envs import env_spec
    from igprm.envs.base import sample_scenes
    from igprm.errors import ParameterError
    from igprm.viz import figure_plans

    if args.n < 1:
        raise ParameterError(f"--n must be at least 1, got {args.n}")
    if args.seed < 0:
        raise ParameterError(f"--seed must be >= 0, got {args.seed}")
    spec = env_spec(args.env)
    if args.maps and spec.sources is None:
        raise ParameterError(f"--maps applies to --env {_cropping()} only")
    maps = spec.load_sources(args.maps) if spec.sources is not None else None
    rows = sample_scenes(args.env, args.n, args.seed, maps=maps)
    panels = []
    for r, row in enumerate(rows):
        for inst in row:
            where = inst.tags.get("map")
            title = f"{inst.intent}" + (f" | {where}" if where else "") + f" | map {r}"
            panels.append({"occupancy": inst.occupancy, "cost": inst.expert_cost, "path": inst.gt_path,
                           "start": inst.start, "goal": inst.goal, "title": title})
    ncols = len(rows[0])
    fig = figure_plans(panels, ncols=ncols)
    axes = fig.axes[:len(panels)]  # panel axes come first; colorbars follow
    for ax, inst in zip(axes, (i for row in rows for i in row)):
        for r0, c0, kind in inst.tags.get("steps", []):
            high = kind == "high"
            ax.add_patch(Rectangle((c0, r0), 4, 4, fill=False, linewidth=1.1 if high else 0.8,
                                   edgecolor="#222222" if high else "#777777",
                                   linestyle="-" if high else "--", hatch="////" if high else None, zorder=4))
    if "step_height" in spec.layers:
        fig.suptitle("steps: hatched = high, dashed = low; orange = expert cost 1; black = ground truth",
                     fontsize=10)
    else:
        fig.suptitle("blue = walls; orange = expert cost 1 (disfavoured passages); black = ground truth",
                     fontsize=10)
    fig.savefig(args.out, dpi=100)
    print(f"wrote {args.out}: {len(rows)} {args.env} maps x {ncols} intents")
    return 0
