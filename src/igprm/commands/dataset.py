"""``igprm dataset``: build a dataset of problem instances (``build``) or check and
summarise one (``info``)."""

from __future__ import annotations

import argparse
import json
import shlex
import sys


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    from igprm.dataset import DEFAULT_COUNTS
    from igprm.envs import ALL_ENVS

    p = subparsers.add_parser("dataset", help="build or inspect datasets of planning instances")
    sub = p.add_subparsers(dest="dataset_command", metavar="ACTION")
    sub.required = True

    b = sub.add_parser("build", help="generate train/val/test instances with expert costs and ground-truth paths")
    b.add_argument("--env", required=True, choices=ALL_ENVS, help="environment")
    b.add_argument("--out", required=True, help="output folder (split .npz files and manifest.json)")
    b.add_argument("--seed", type=int, default=0, help="dataset seed (default 0); same seed, same arrays")
    for split, n in DEFAULT_COUNTS.items():
        b.add_argument(f"--{split}", type=int, default=n, metavar="N",
                       help=f"{split} instances (default {n})")
    b.add_argument("--maps", help="indoor and building: folder of map_server YAMLs (default: the bundled maps)")
    b.add_argument("--holdout", action="append", metavar="BUILDING",
                   help="indoor and building: building held out of train/val (repeatable; default cic)")
    b.add_argument("--corpus", choices=("paper", "extended"), default="extended",
                   help="instruction corpus (default extended)")
    b.add_argument("--jobs", type=int, default=1, help="parallel worker processes (-1: all cores; default 1)")
    b.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    b.set_defaults(func=run_build)

    i = sub.add_parser("info", help="verify a dataset's file hashes and print its summary as JSON")
    i.add_argument("path", help="dataset folder")
    i.set_defaults(func=run_info)


def run_build(args: argparse.Namespace) -> int:
    from igprm.dataset import build_dataset

    counts = {"train": args.train, "val": args.val, "test": args.test}
    command = "igprm " + " ".join(shlex.quote(a) for a in sys.argv[1:]) if sys.argv[1:] else None
    manifest = build_dataset(args.env, args.out, seed=args.seed, counts=counts, maps=args.maps,
                             holdout=args.holdout, corpus=args.corpus, jobs=args.jobs,
                             progress=not args.no_progress, command=command)
    total = sum(f["instances"] for f in manifest["files"].values())
    parts = ", ".join(f"{k} {v['instances']}" for k, v in manifest["files"].items())
    print(f"wrote {total} {args.env} instances to {args.out} in {manifest['build_seconds']:.1f} s ({parts})")
    return 0


def run_info(args: argparse.Namespace) -> int:
    from igprm.dataset import verify_dataset

    manifest = verify_dataset(args.path)
    summary = {k: manifest.get(k) for k in ("env", "seed", "counts", "igprm_version", "corpus",
                                            "seen_buildings", "holdout_buildings", "build_seconds",
                                            "command", "created_utc") if k in manifest}
    summary["files_verified"] = sorted(manifest["files"])
    print(json.dumps(summary))
    return 0
