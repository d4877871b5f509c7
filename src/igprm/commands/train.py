"""``igprm train``: train a cost network on a dataset folder built by ``igprm dataset``."""

from __future__ import annotations

import argparse
import json

from igprm.envs import ALL_ENVS
from igprm.support import positive_int


_positive_int = positive_int


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = float("nan")
    if not value > 0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}")
    return value


def _kwargs(text: str) -> dict:
    try:
        value = json.loads(text)
    except json.JSONDecodeError:
        value = None
    if not isinstance(value, dict):
        raise argparse.ArgumentTypeError(f"expected a JSON object such as '{{\"base\": 32}}', got {text!r}")
    return value


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "train", help="train an instruction-conditioned cost network",
        description="Train on DATA/train.npz, keep the checkpoint with the lowest loss on DATA/val.npz. "
                    "Writes OUT/best.pt, OUT/last.pt (for resuming) and OUT/history.json; re-running "
                    "the same command resumes, a finished run does nothing.")
    p.add_argument("--env", required=True, choices=ALL_ENVS, help="environment the dataset must be of")
    p.add_argument("--data", required=True, metavar="DIR", help="dataset folder (igprm dataset)")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    p.add_argument("--backbone", default=None, metavar="NAME",
                   help="registered backbone (default: the light default; vgg16 = the paper's)")
    p.add_argument("--backbone-kwargs", type=_kwargs, default=None, metavar="JSON",
                   help="extra backbone arguments as a JSON object, e.g. '{\"base\": 24}'")
    p.add_argument("--embed-dim", type=_positive_int, default=128, help="projected embedding size d (128)")
    p.add_argument("--projection", choices=("gaussian", "identity"), default="gaussian",
                   help="gaussian random projection to --embed-dim (paper) or identity (no projection; "
                        "--embed-dim must be the embedder's dimension, 384 for minilm)")
    p.add_argument("--epochs", type=_positive_int, default=30, help="epochs (30)")
    p.add_argument("--batch-size", type=_positive_int, default=64, help="batch size (64)")
    p.add_argument("--lr", type=_positive_float, default=1e-3, help="Adam learning rate (1e-3)")
    p.add_argument("--seed", type=int, default=0, help="seed of init, shuffling and projection (0)")
    p.add_argument("--embedder", default="minilm", help="sentence embedder (minilm)")
    p.add_argument("--device", default="auto", help="auto (CUDA when present), cpu or cuda")
    p.add_argument("--bf16", action="store_true", help="bfloat16 autocast (fast on AMX CPUs and GPUs)")
    p.add_argument("--threads", type=_positive_int, default=None, help="torch CPU threads")
    p.add_argument("--resample-instructions", action="store_true",
                   help="each epoch, pair every training map with a sentence drawn afresh from the "
                        "training sentences of its intent (off: the paper's fixed pairs)")
    p.add_argument("--no-resume", action="store_true", help="start afresh even if OUT/last.pt exists")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import torch

    from igprm.dataset import load_dataset
    from igprm.errors import DatasetError
    from igprm.model.backbones import DEFAULT_BACKBONE
    from igprm.model.train import train

    if args.threads:
        torch.set_num_threads(args.threads)
    train_split = load_dataset(args.data, "train")
    val_split = load_dataset(args.data, "val")
    if train_split.env != args.env:
        raise DatasetError(f"{args.data} is a {train_split.env!r} dataset, not {args.env!r}")
    backbone = args.backbone or DEFAULT_BACKBONE
    result = train(train_split, val_split, out_dir=args.out, backbone=backbone,
                   backbone_kwargs=args.backbone_kwargs, embed_dim=args.embed_dim, epochs=args.epochs,
                   batch_size=args.batch_size, lr=args.lr, seed=args.seed, embedder=args.embedder,
                   resume=not args.no_resume, device=args.device, bf16=args.bf16,
                   projection=args.projection, resample_instructions=args.resample_instructions,
                   progress=not args.quiet)
    if result.resumed_from >= args.epochs:
        print(f"{args.out}: already trained for {result.resumed_from} epochs; nothing to do")
    print(f"{backbone}: {result.epochs} epochs in {result.seconds:.1f} s; best epoch {result.best_epoch} "
          f"with validation loss {result.best_val_loss:.4f}")
    print(f"wrote {result.best_path}, {result.last_path}, {result.history_path}")
    return 0
