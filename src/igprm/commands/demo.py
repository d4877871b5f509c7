"""``igprm demo``: the README's main job. Plans one bundled synthetic map and one indoor
real-building crop under several instructions with the paper's bundled weights, and the
whole Willow Garage floor plan with the building model and its bundled named places
through the drop-in planner; writes one figure of them side by side (and a JSON summary
next to it)."""

from __future__ import annotations

import argparse
import json
from typing import Any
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


#: The drop-in row: a bundled map file, start and goal (world metres), its sentences.
DEMO_MAP = "willow-full"
DEMO_START, DEMO_GOAL = (30.0, 9.6), (30.0, 21.0)
DEMO_MAP_INSTRUCTIONS = ("We're late, take the shortest route.",
                         "Keep to the wide corridors.",
                         "Stay out of the west corridor.")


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
        model = CostModel.pretrained(env, runtime="auto")  # conditioned on the reading, as the planner is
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
    panels += _map_row(args.seed, summary)
    out = Path(args.out)
    figure_plans(panels, ncols=3, out=out)
    write_json(out.with_suffix(".json"), summary)
    for row in summary:
        metres = row.get("length_m")  # map files: metres, as the figure says; generated crops: pixels
        status = ("no path" if not row["success"] else
                  f"length {metres:.1f} m" if metres is not None else f"length {row['length_px']:.1f} px")
        print(f"[{row['env']}] {row['instruction']!r}: {status}")
    print(f"wrote {out} and {out.with_suffix('.json')}")
    print(json.dumps(to_jsonable({"figure": str(out), "plans": len(summary),
                                  "solved": sum(r["success"] for r in summary)})))
    return 0


def _map_row(seed: int, summary: list[dict]) -> list[dict]:
    """Panels of the drop-in row (the building model on a whole floor plan, with places)."""
    from igprm.dropin import plan_on_map
    from igprm.dropin.outputs import plan_panel
    from igprm.mapio import bundled_map_path
    from igprm.regions import bundled_regions_path

    panels = []
    for text in DEMO_MAP_INSTRUCTIONS:
        result = plan_on_map(bundled_map_path(DEMO_MAP), DEMO_START, DEMO_GOAL, text,
                             regions=bundled_regions_path(DEMO_MAP), seed=seed)
        reading = result.interpretation["reading"]
        said = ", ".join(f"{k} {reading[k]}" for k in ("passage", "pace", "robot") if reading[k])
        said = ", ".join(x for x in (said, *(f"avoid {p}" for p in reading["avoid"])) if x) or "nothing"
        length = f"{result.length_m:.1f} m" if result.success else "no path"
        panels.append(plan_panel(result, _wrap(f'"{text}" -> {said}; {length}'), roadmap=False))
        summary.append({"env": f"{DEMO_MAP} (building model)", "instruction": text, "understood_as": reading,
                        "success": result.success, "length_px": result.length_m / result.grid.resolution
                        if result.success else None, "length_m": result.length_m if result.success else None,
                        "places": result.places, "timings": result.timings})
    return panels


def _understood(model: Any, text: str) -> dict:
    """What ``text`` is read as (the model's interpretation, the one the cost followed): the
    intent, its probabilities and source, and the structured reading."""
    doc = model.interpret(text).to_dict()
    return {k: doc.get(k) for k in ("intent", "probabilities", "intent_source", "reading")}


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
