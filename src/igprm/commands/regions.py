"""``igprm regions``: check a regions file against its map, convert it between formats, and
write a Nav2 keepout mask of named regions (docs/regions.md)."""

from __future__ import annotations

import argparse
import json


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("regions", help="check, convert or export a regions file (named places)")
    sub = p.add_subparsers(dest="regions_command", metavar="ACTION")
    sub.required = True

    check = sub.add_parser("check", help="read a regions file (with --map: check it against the map) and list it")
    check.add_argument("file", help="regions file: .yaml, .geojson, label image (+ .labels.yaml) or keepout YAML")
    check.add_argument("--map", help="map_server YAML, image or .npy, or a bundled map name")
    check.add_argument("--json", action="store_true", help="print one JSON object as the last line")
    check.set_defaults(func=run_check)

    convert = sub.add_parser("convert", help="write a regions file as YAML or GeoJSON (by the output suffix)")
    convert.add_argument("file", help="regions file to read")
    convert.add_argument("out", help="output .yaml/.yml or .geojson/.json")
    convert.add_argument("--map", help="map to check against (and needed by a label image without placement)")
    convert.set_defaults(func=run_convert)

    keepout = sub.add_parser("keepout", help="write a Nav2 keepout filter mask (YAML + PGM + names) of regions")
    keepout.add_argument("file", help="regions file to read")
    keepout.add_argument("--map", required=True, help="the map the mask covers (its size, resolution, origin)")
    keepout.add_argument("--names", nargs="+", metavar="NAME", help="regions to keep out (default: all)")
    keepout.add_argument("-o", "--out", required=True, help="mask YAML to write (.yaml)")
    keepout.set_defaults(func=run_keepout)


def _map(spec: str | None):  # -> Grid | None
    if spec is None:
        return None
    from pathlib import Path

    from igprm.mapio import bundled_map_path, bundled_maps, load_map

    path = Path(spec)
    if not path.exists() and spec in bundled_maps():
        path = bundled_map_path(spec)
    return load_map(path)


def run_check(args: argparse.Namespace) -> int:
    from igprm.regions import load_regions

    grid = _map(args.map)
    regions = load_regions(args.file, grid)
    masks = regions.masks(grid) if grid is not None else {}
    rows = []
    for region in regions:
        row = {"name": region.name, "aliases": list(region.aliases), "source": region.source,
               "parts": len(region.parts) or None, "area_m2": round(region.area_m2(), 3)}
        if grid is not None:
            mask = masks[region.name]
            row["cells"] = int(mask.sum())
            row["free_cells"] = int((mask & ~grid.occupancy).sum())
        rows.append(row)
    where = f" on {args.map}" if grid is not None else ""
    print(f"{args.file}: {len(regions)} region(s){where}")
    for row in rows:
        aliases = f" (also {', '.join(row['aliases'])})" if row["aliases"] else ""
        cells = f", {row['cells']} cells ({row['free_cells']} free)" if grid is not None else ""
        print(f"  {row['name']}{aliases}: {row['area_m2']:g} m2{cells}")
    if args.json:
        print(json.dumps({"file": args.file, "map": args.map, "regions": rows}))
    return 0


def run_convert(args: argparse.Namespace) -> int:
    from igprm.regions import load_regions, save_regions

    regions = load_regions(args.file, _map(args.map))
    out = save_regions(regions, args.out)
    print(f"wrote {out}: {len(regions)} region(s)")
    return 0


def run_keepout(args: argparse.Namespace) -> int:
    from igprm.exports import write_keepout_mask
    from igprm.regions import load_regions

    grid = _map(args.map)
    regions = load_regions(args.file, grid)
    out = write_keepout_mask(args.out, grid, regions, args.names)
    chosen = args.names or list(regions.names)
    print(f"wrote {out} (+ {out.with_suffix('.pgm').name}, {out.stem}.names.yaml): keep out of {', '.join(chosen)}")
    return 0
