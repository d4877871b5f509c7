"""``igprm demo``: the README's main job. Plans one bundled synthetic map and one indoor
real-building crop under several instructions with the bundled weights, and writes one
figure of them side by side (and a JSON summary next to it)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from igprm.support import to_jsonable, write_json

#: (env, scene seed, instructions) planned by the demo.
DEMO_CASES: tuple[tuple[str, int, tuple[str, ...]], ...] = (
    ("synthetic", 7, ("Squeeze through the narrowest gaps you can find.",
                      "Aim for wider paths, please.",
                      "We are late, take the shortest route.")),
    ("indoor", 3, ("Move the wheeled robot carefully.",
                   "The quadruped should watch out for the tall steps.",
                   "Get the delivery cart there as fast as possible.")),
)


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("demo", help="plan bundled maps under several instructions; write a figure")
    p.add_argument("--out", default="out/demo.png", help="figure to write (default out/demo.png)")
    p.add_argument("--nodes", type=int, default=300, help="roadmap nodes (default 300)")
    p.add_argument("--seed", type=int, default=0, help="roadmap seed (default 0)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from igprm.envs.base import generate_scene
    from igprm.grid import Grid
    from igprm.model.costmodel import CostModel
    from igprm.planning.roadmap import build_roadmap
    from igprm.viz import figure_plans

    panels, summary = [], []
    for env, scene_seed, instructions in DEMO_CASES:
        model = CostModel.pretrained(env, runtime="auto")
        scene = generate_scene(env, scene_seed)
        # A generated crop is a sample of the training distribution: it is at the model's
        # working scale by construction.
        grid = Grid(scene.occupancy, model.pixel_scale or 1.0, layers=scene.layers)
        for text in instructions:
            cost = model.predict(grid, text)
            roadmap = build_roadmap(grid.occupancy, cost, nodes=args.nodes, seed=args.seed)
            result = roadmap.query(scene.start, scene.goal)
            understood = _understood(model, text)
            label = f" -> {understood['intent']}" if understood else ""
            panels.append(dict(occupancy=grid.occupancy, cost=cost, roadmap_points=roadmap.points,
                               roadmap_edges=roadmap.edges, path=result.path if result.success else None,
                               start=scene.start, goal=scene.goal, title=_wrap(f'"{text}"{label}')))
            summary.append({"env": env, "instruction": text, "understood_as": understood,
                            "success": result.success, "length_px": result.length if result.success else None,
                            "timings": result.timings})
    out = Path(args.out)
    figure_plans(panels, ncols=3, out=out)
    write_json(out.with_suffix(".json"), summary)
    for row in summary:
        status = f"length {row['length_px']:.1f} px" if row["success"] else "no path"
        print(f"[{row['env']}] {row['instruction']!r}: {status}")
    print(f"wrote {out} and {out.with_suffix('.json')}")
    print(json.dumps(to_jsonable({"figure": str(out), "plans": len(summary),
                                  "solved": sum(r["success"] for r in summary)})))
    return 0


def _understood(model, text: str) -> dict | None:
    """The model's "understood as" readout, when the model offers one."""
    interpret = getattr(model, "interpret", None)
    if interpret is None:
        return None
    reading = interpret(text)
    return reading.to_dict() if hasattr(reading, "to_dict") else dict(reading)


def _wrap(text: str, width: int = 38) -> str:
    words, lines, line = text.split(), [], ""
    for word in words:
        if line and len(line) + 1 + len(word) > width:
            lines.append(line)
            line = word
        else:
            line = f"{line} {word}".strip()
    lines.append(line)
    return "\n".join(lines)
