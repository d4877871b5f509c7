"""``igprm model export-onnx``: write a cost network's ONNX export beside its checkpoint, so
planning with it runs without torch (see :mod:`igprm.model.export`).

``igprm model export-onnx CHECKPOINT [--out FILE]`` exports one checkpoint;
``igprm model export-onnx --bundled`` regenerates the bundled ``igprm/data/models/*.onnx``
from the bundled ``.pt`` files (run it after replacing one). Prints one JSON line listing
the written files.
"""

from __future__ import annotations

import argparse
import json


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("model", help="export cost networks to ONNX for torch-free planning")
    sub = p.add_subparsers(dest="action", metavar="ACTION")
    sub.required = True

    e = sub.add_parser("export-onnx", help="write CHECKPOINT.onnx (or --out) for torch-free planning")
    e.add_argument("checkpoint", nargs="?", help="a .pt checkpoint written by 'igprm train'")
    e.add_argument("--out", help="the .onnx file to write (default: beside the checkpoint)")
    e.add_argument("--bundled", action="store_true",
                   help="regenerate every bundled model's .onnx from its bundled .pt")
    e.set_defaults(func=run_export)


def run_export(args: argparse.Namespace) -> int:
    from igprm.errors import ParameterError
    from igprm.model.export import export_bundled, export_onnx

    if args.bundled == bool(args.checkpoint):
        raise ParameterError("give either a CHECKPOINT or --bundled")
    if args.bundled and args.out:
        raise ParameterError("--out applies to one CHECKPOINT, not to --bundled")
    written = export_bundled() if args.bundled else [export_onnx(args.checkpoint, args.out)]
    print(json.dumps({"written": [str(p) for p in written]}))
    return 0

