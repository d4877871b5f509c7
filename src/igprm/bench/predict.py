"""``igprm bench predict``: cost-prediction and embedding latency at batch 1 (and,
with ``--train-steps N``, the time of one training step).

For every registered backbone (random weights: speed does not depend on them) it times one
64 x 64 map with a 128-D embedding, median over ``runs`` calls after ``warmup`` calls, in
three modes: eager fp32 (contiguous ``CostNet`` forward), channels_last (what
:class:`igprm.CostModel` runs on CPU by default, timed through its own ``predict_embedded``),
and ``CostModel(runtime="onnx")`` (ONNX Runtime) when installed. It also
times the sentence embedder on one new sentence per call (warm). ``default_ms`` and
``vgg16_ms`` are the channels_last (CostModel) latencies.
"""

from __future__ import annotations

import argparse
import logging
import statistics
import time
from typing import Any, Callable, Sequence

import numpy as np
from igprm.support import positive_int

logger = logging.getLogger(__name__)


def _median_ms(fn: Callable[[], Any], runs: int, warmup: int) -> float:
    for _ in range(warmup):
        fn()
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return 1000.0 * statistics.median(times)


def _train_step_s(name: str, embed_dim: int, size: int, batch: int, steps: int, *,
                  channels_last: bool, bf16: bool) -> float:
    """Median seconds of one Adam training step (forward, BCE, backward, update)."""
    import torch
    from torch.nn import functional as F

    from igprm.model.network import CostNet

    torch.manual_seed(0)
    net = CostNet(name, embed_dim).train()
    if channels_last:
        net.set_channels_last(True)
    opt = torch.optim.Adam(net.parameters(), lr=1e-3)
    maps = (torch.rand(batch, 1, size, size) < 0.2).float()
    if channels_last:
        maps = maps.contiguous(memory_format=torch.channels_last)
    emb = torch.randn(batch, embed_dim)
    target = (torch.rand(batch, 1, size, size) < 0.1).float()

    def step() -> None:
        with torch.autocast("cpu", dtype=torch.bfloat16, enabled=bf16):
            logits = net(maps, emb)
        loss = F.binary_cross_entropy_with_logits(logits.float(), target)
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()

    return _median_ms(step, steps, 1) / 1000.0


def _embed_ms(runs: int, warmup: int, name: str) -> tuple[float | None, float | None]:
    try:
        from igprm.embed import get_embedder

        embedder = get_embedder(name)
        start = time.perf_counter()
        embedder.embed(["warm up the sentence model"])
        cold = time.perf_counter() - start
    except Exception as exc:  # no model installed: report None instead of failing
        logger.warning("embedder %r unavailable: %s", name, exc)
        return None, None
    counter = iter(range(10**9))
    ms = _median_ms(lambda: embedder.embed([f"keep about {next(counter)} cm away from the walls"]), runs, warmup)
    return ms, cold


def run_predict_benchmark(*, runs: int = 50, warmup: int = 10, size: int = 64, embed_dim: int = 128,
                          threads: int = 2, backbones: Sequence[str] | None = None, onnx: bool = True,
                          embedder: str | None = "minilm", train_steps: int = 0,
                          train_batch: int = 64) -> dict[str, Any]:
    """Batch-1 latencies in milliseconds (see the module docstring).

    Returns:
        ``{"default_backbone", "default_ms", "vgg16_ms", "embed_ms", "embed_cold_s",
        "backbones": {name: {"params", "eager_ms", "channels_last_ms", "onnx_ms"}}, "settings"}``;
        with ``train_steps`` > 0 each backbone also gets ``"train_step_s"``: median seconds of
        one training step at batch ``train_batch`` in fp32, fp32 channels_last and bf16
        autocast + channels_last.
    """
    import torch

    from igprm.embed import Projection
    from igprm.model.backbones import DEFAULT_BACKBONE, available_backbones
    from igprm.model.checkpoint import make_checkpoint
    from igprm.model.costmodel import CostModel
    from igprm.model.network import CostNet
    from igprm.model.onnxrt import onnxruntime_available

    names = list(backbones or available_backbones())
    before = torch.get_num_threads()
    torch.set_num_threads(threads)
    results: dict[str, dict[str, Any]] = {}
    try:
        rng = np.random.default_rng(0)
        maps_np = (rng.random((1, 1, size, size)) < 0.2).astype(np.float32)
        emb_np = rng.normal(size=(1, embed_dim)).astype(np.float32)
        maps, emb = torch.from_numpy(maps_np), torch.from_numpy(emb_np)
        for name in names:
            torch.manual_seed(0)
            net = CostNet(name, embed_dim).eval()
            row: dict[str, Any] = {"params": sum(p.numel() for p in net.parameters())}
            with torch.inference_mode():
                row["eager_ms"] = _median_ms(lambda: net(maps, emb), runs, warmup)
            payload = make_checkpoint(net, embedder_name="none", embedder_dim=embed_dim, data={}, training={},
                                      projection_state=Projection(embed_dim, identity=True).to_state())
            model = CostModel(net, payload, device="cpu")  # channels_last, exactly as predict runs
            row["channels_last_ms"] = _median_ms(lambda: model.predict_embedded(maps_np, emb_np), runs, warmup)
            row["onnx_ms"] = None
            if onnx and onnxruntime_available():
                ort_model = CostModel(net, payload, device="cpu", runtime="onnx")
                row["onnx_ms"] = _median_ms(lambda: ort_model.predict_embedded(maps_np, emb_np), runs, warmup)
            if train_steps:
                row["train_step_s"] = {
                    mode: _train_step_s(name, embed_dim, size, train_batch, train_steps, channels_last=cl, bf16=bf)
                    for mode, cl, bf in (("fp32", False, False), ("fp32_channels_last", True, False),
                                         ("bf16_channels_last", True, True))}
            results[name] = row
            logger.info("%s: %s", name, row)
        embed_ms, embed_cold = _embed_ms(runs, warmup, embedder) if embedder else (None, None)
    finally:
        torch.set_num_threads(before)
    return {
        "default_backbone": DEFAULT_BACKBONE,
        "default_ms": results.get(DEFAULT_BACKBONE, {}).get("channels_last_ms"),
        "vgg16_ms": results.get("vgg16", {}).get("channels_last_ms"),
        "embed_ms": embed_ms,
        "embed_cold_s": embed_cold,
        "backbones": results,
        "settings": {"runs": runs, "warmup": warmup, "size": size, "embed_dim": embed_dim,
                     "threads": threads, "train_steps": train_steps, "train_batch": train_batch,
                     "torch": str(torch.__version__)},
    }


_positive_int = positive_int


def _run(args: argparse.Namespace) -> int:
    result = run_predict_benchmark(runs=args.runs, warmup=args.warmup, size=args.size, threads=args.threads,
                                   backbones=args.backbone or None, onnx=not args.no_onnx,
                                   embedder=None if args.no_embed else args.embedder,
                                   train_steps=args.train_steps, train_batch=args.train_batch)

    def fmt(v: float | None) -> str:
        return "-" if v is None else f"{v:.2f}"

    print(f"batch 1, {args.size}x{args.size}, {args.threads} threads, median of {args.runs} runs (ms)")
    print(f"{'backbone':<10} {'params':>11} {'eager':>8} {'ch_last':>8} {'onnx':>8}")
    for name, row in result["backbones"].items():
        print(f"{name:<10} {row['params']:>11,} {fmt(row['eager_ms']):>8} {fmt(row['channels_last_ms']):>8} "
              f"{fmt(row['onnx_ms']):>8}")
    print(f"embedding (one new sentence, warm): {fmt(result['embed_ms'])} ms")
    if args.train_steps:
        print(f"training step, batch {args.train_batch} (s): fp32 / fp32 channels_last / bf16 channels_last")
        for name, row in result["backbones"].items():
            print(f"{name:<10} " + " / ".join(f"{v:.3f}" for v in row["train_step_s"].values()))
    if args.json:
        from igprm.support import print_json_line

        print_json_line(result)
    return 0


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    """Register ``igprm bench predict``."""
    p = subparsers.add_parser("predict", help="cost-prediction and embedding latency (batch 1)")
    p.add_argument("--runs", type=_positive_int, default=50, help="timed calls per mode (default 50)")
    p.add_argument("--warmup", type=_positive_int, default=10, help="untimed calls first (default 10)")
    p.add_argument("--size", type=_positive_int, default=64, help="map side in pixels (default 64)")
    p.add_argument("--threads", type=_positive_int, default=2, help="torch threads (default 2)")
    p.add_argument("--backbone", action="append", help="only this backbone (repeatable)")
    p.add_argument("--embedder", default="minilm", help="embedder to time (default minilm)")
    p.add_argument("--no-onnx", action="store_true", help="skip ONNX Runtime")
    p.add_argument("--no-embed", action="store_true", help="skip the embedding timing")
    p.add_argument("--train-steps", type=int, default=0, metavar="N",
                   help="also time N training steps per backbone and mode (default 0: skip)")
    p.add_argument("--train-batch", type=_positive_int, default=64, help="training batch size (64)")
    p.add_argument("--json", action="store_true", help="print one JSON object as the last line")
    p.set_defaults(func=_run)
