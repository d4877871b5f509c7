"""Training of the cost network (paper V-B): BCE against the expert cost, Adam, keep the
checkpoint with the lowest validation loss.

``train`` writes three files into ``out_dir``:

* ``best.pt``  the inference checkpoint of the epoch with the lowest validation loss;
* ``last.pt``  the latest epoch plus optimizer state, shuffling-generator state and history,
  from which a re-run of the same call resumes (a finished run is a no-op);
* ``history.json``  per-epoch train/validation loss and timing.

The frozen sentence embedder runs once, on the distinct instructions of both splits.
With ``resample_instructions`` every epoch pairs each training map with a sentence drawn
afresh from the training sentences of its intent (the expert cost depends on the map and
the intent only), so the network sees every map under many phrasings; the paper's setting
(off) keeps each instance's own sentence.
Runs are deterministic from ``seed`` on CPU: weight init under a forked, seeded torch RNG,
shuffling by a seeded ``torch.Generator`` whose state is saved with every epoch, and
``torch.use_deterministic_algorithms`` (warn-only) while training.
"""

from __future__ import annotations

import json
import logging
import math
import time
from contextlib import contextmanager, nullcontext
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Iterator, Mapping, Sequence

import numpy as np
import torch
from torch.nn import functional as F
from tqdm.auto import tqdm

from igprm.dataset import data_hash, manifest_hash
from igprm.errors import DatasetError, ModelError, ParameterError
from igprm.model.backbones import DEFAULT_BACKBONE
from igprm.model.checkpoint import make_checkpoint, read_checkpoint, save_checkpoint
from igprm.model.costmodel import resolve_device
from igprm.model.channels import map_channels
from igprm.model.network import CostNet

logger = logging.getLogger(__name__)

BEST, LAST, HISTORY = "best.pt", "last.pt", "history.json"
#: Values of settings added after the first format, for last.pt files that predate them.
_SETTING_DEFAULTS = {"projection": "gaussian", "resample_instructions": False, "condition": "text", "derived": {}}
#: Settings an environment implies when the caller leaves them at None: the building model
#: is conditioned on the label's structured reading and reads a missing step layer as flat
#: floor. It derives no channel: a clearance channel (``derived={"clearance_px": 8}``) was
#: measured to give nothing (docs/building.md: validation BCE 0.0593 with it, 0.0585 without;
#: the same effect-benchmark fractions), so the plain network is the default.
ENV_DEFAULTS: dict[str, dict[str, Any]] = {
    "building": {"condition": "label", "missing_layers": "zeros", "derived": {},
                 "embedder": "reading", "projection": "identity"},
}
CONDITIONS = ("text", "label")
#: Manifest keys read (first found wins) for the metres-per-pixel of the training maps.
PIXEL_SCALE_KEYS = ("pixel_scale_m", "resolution_m_per_px", "resolution")


@dataclass
class TrainResult:
    """Outcome of :func:`train`.

    Attributes:
        out_dir: folder holding best.pt, last.pt and history.json.
        best_epoch: 1-based epoch of the lowest validation loss.
        best_val_loss: that loss (mean BCE per pixel).
        epochs: epochs completed.
        seconds: wall-clock training time summed over all sessions.
        history: one dict per epoch: epoch, train_loss, val_loss, seconds.
        resumed_from: epochs already done when this call started (0 = fresh run).
    """

    out_dir: Path
    best_epoch: int
    best_val_loss: float
    epochs: int
    seconds: float
    history: list[dict[str, float]] = field(default_factory=list)
    resumed_from: int = 0

    @property
    def best_path(self) -> Path:
        return self.out_dir / BEST

    @property
    def last_path(self) -> Path:
        return self.out_dir / LAST

    @property
    def history_path(self) -> Path:
        return self.out_dir / HISTORY


def pixel_scale(manifest: Mapping[str, Any]) -> tuple[float, str]:
    """Metres per pixel of the training maps and where it came from ("manifest"/"default").

    Indoor manifests list their source maps with ``resolution_m_per_px`` after resizing
    (shorter edge 128 px); the mean over the training buildings is returned. Without a
    recorded resolution (synthetic maps are in pixel units) it is 1.0, "default".
    """
    maps = manifest.get("maps")
    if isinstance(maps, list):
        seen = set(manifest.get("seen_buildings") or [])
        values = [m.get("resolution_m_per_px") for m in maps if isinstance(m, Mapping)
                  and (not seen or m.get("building") in seen)]
        values = [float(v) for v in values if _positive_number(v)]
        if values:
            return float(np.mean(values)), "manifest"
    for key in PIXEL_SCALE_KEYS:
        if _positive_number(manifest.get(key)):
            return float(manifest[key]), "manifest"
    return 1.0, "default"


def _positive_number(value: Any) -> bool:
    return (isinstance(value, (int, float)) and not isinstance(value, bool)
            and math.isfinite(value) and value > 0)


@dataclass
class _Tensors:
    maps: torch.Tensor       # (N, 1 + C, H, W) float32
    target: torch.Tensor     # (N, 1, H, W) float32
    text_index: torch.Tensor  # (N,) int64 into the embedding table


def _check_split(split: Any, label: str) -> tuple[np.ndarray, np.ndarray | None, np.ndarray, list[str]]:
    try:
        occ = np.asarray(split.occupancy)
        cost = np.asarray(split.expert_cost, dtype=np.float32)
        texts = list(split.instruction)
        names = tuple(split.layer_names)
        layers = np.asarray(split.layers, dtype=np.float32) if names else None
    except AttributeError as exc:
        raise DatasetError(f"{label} split lacks a field: {exc}") from exc
    if occ.ndim != 3 or occ.shape[0] < 1:
        raise DatasetError(f"{label} occupancy must be (N, H, W) with N >= 1, got {occ.shape}")
    if cost.shape != occ.shape:
        raise DatasetError(f"{label} expert_cost has shape {cost.shape}, occupancy {occ.shape}")
    if not np.isfinite(cost).all() or cost.min() < 0 or cost.max() > 1:
        raise DatasetError(f"{label} expert_cost must be finite and within [0, 1]")
    if len(texts) != occ.shape[0]:
        raise DatasetError(f"{label} has {len(texts)} instructions for {occ.shape[0]} maps")
    if layers is not None and layers.shape != (occ.shape[0], len(names), *occ.shape[1:]):
        raise DatasetError(f"{label} layers have shape {layers.shape}, expected "
                           f"{(occ.shape[0], len(names), *occ.shape[1:])} for layers {list(names)}")
    if layers is not None and not np.isfinite(layers).all():
        raise DatasetError(f"{label} layers contain NaN or infinite values")
    return occ.astype(bool), layers, cost, texts


def _embedding_table(embedder: Any, projection: Any, texts: Sequence[str], *, labels: bool = False
                     ) -> tuple[torch.Tensor, dict[str, int]]:
    from igprm.embed import check_instruction

    distinct = list(dict.fromkeys(check_instruction(t) for t in texts))
    logger.info("embedding %d distinct %s with %s", len(distinct), "labels" if labels else "instructions",
                embedder.name)
    if labels:
        inner = getattr(embedder, "inner", embedder)  # a CachedEmbedder wraps the real one
        if not hasattr(inner, "embed_labels"):
            raise ParameterError(f"embedder {embedder.name!r} cannot embed labels; condition 'label' "
                                 "needs one with embed_labels (the 'reading' embedder)")
        raw = np.asarray(inner.embed_labels(distinct), dtype=np.float32)
    else:
        raw = np.asarray(embedder.embed(distinct), dtype=np.float32)
    table = torch.from_numpy(np.asarray(projection.apply(raw), dtype=np.float32).copy())
    return table, {t: i for i, t in enumerate(distinct)}


def _tensors(occ: np.ndarray, layers: np.ndarray | None, cost: np.ndarray, texts: Sequence[str],
             index: Mapping[str, int], device: torch.device) -> _Tensors:
    from igprm.embed import check_instruction

    maps = torch.from_numpy(map_channels(occ, layers)).to(device)
    target = torch.from_numpy(np.ascontiguousarray(cost[:, None])).to(device)
    ids = torch.tensor([index[check_instruction(t)] for t in texts], dtype=torch.int64, device=device)
    return _Tensors(maps, target, ids)


def _intent_pools(intents: Sequence[str], text_index: torch.Tensor) -> list[tuple[torch.Tensor, torch.Tensor]]:
    """Per intent: (instances of that intent, distinct embedding-table rows of its sentences)."""
    labels = np.asarray([str(i) for i in intents])
    if labels.shape[0] != text_index.shape[0]:
        raise DatasetError(f"train split has {labels.shape[0]} intents for {text_index.shape[0]} instructions")
    pools = []
    for intent in dict.fromkeys(labels.tolist()):
        members = torch.from_numpy(np.flatnonzero(labels == intent))
        pools.append((members, torch.unique(text_index.cpu()[members])))
    return pools


def _resampled(data: _Tensors, pools: Sequence[tuple[torch.Tensor, torch.Tensor]],
               generator: torch.Generator) -> _Tensors:
    """``data`` with each instance's sentence replaced by one drawn from its intent's pool."""
    index = data.text_index.cpu().clone()
    for members, rows in pools:
        draw = torch.randint(len(rows), (len(members),), generator=generator)
        index[members] = rows[draw]
    return replace(data, text_index=index.to(data.text_index.device))


@contextmanager
def _deterministic() -> Iterator[None]:
    enabled = torch.are_deterministic_algorithms_enabled()
    warn_only = torch.is_deterministic_algorithms_warn_only_enabled()
    torch.use_deterministic_algorithms(True, warn_only=True)
    try:
        yield
    finally:
        torch.use_deterministic_algorithms(enabled, warn_only=warn_only)


def _autocast(device: torch.device, bf16: bool):
    return torch.autocast(device.type, dtype=torch.bfloat16) if bf16 else nullcontext()


def _batches(n: int, size: int, order: torch.Tensor | None = None) -> Iterator[torch.Tensor]:
    idx = torch.arange(n) if order is None else order
    for start in range(0, n, size):
        yield idx[start:start + size]


def _loss(net: CostNet, data: _Tensors, table: torch.Tensor, idx: torch.Tensor,
          device: torch.device, bf16: bool, channels_last: bool) -> torch.Tensor:
    idx = idx.to(device)
    maps = data.maps[idx]
    if channels_last:
        maps = maps.contiguous(memory_format=torch.channels_last)
    with _autocast(device, bf16):
        logits = net(maps, table[data.text_index[idx]])
    return F.binary_cross_entropy_with_logits(logits.float(), data.target[idx])


def evaluate_loss(net: CostNet, data: _Tensors, table: torch.Tensor, *, batch_size: int,
                  device: torch.device, bf16: bool = False, channels_last: bool = False) -> float:
    """Mean BCE per pixel of ``net`` (eval mode) over all of ``data``."""
    net.eval()
    total, n = 0.0, data.maps.shape[0]
    with torch.inference_mode():
        for idx in _batches(n, batch_size):
            total += float(_loss(net, data, table, idx, device, bf16, channels_last)) * len(idx)
    return total / n


def _check_positive(**values: Any) -> None:
    for name, value in values.items():
        ok = isinstance(value, (int, float)) and not isinstance(value, bool) and value > 0
        if name != "lr" and not isinstance(value, int):
            ok = False
        if not ok or (isinstance(value, float) and not math.isfinite(value)):
            raise ParameterError(f"{name} must be a positive {'number' if name == 'lr' else 'integer'}, got {value!r}")


def _resolve_embedder(embedder: Any) -> Any:
    if isinstance(embedder, str):
        from igprm.embed import get_embedder

        return get_embedder(embedder)
    if not all(hasattr(embedder, a) for a in ("name", "dim", "embed")):
        raise ParameterError("embedder must be a registered name or an object with name, dim and embed")
    return embedder


def train(train_split: Any, val_split: Any, *, out_dir: str | Path, backbone: str = DEFAULT_BACKBONE,
          backbone_kwargs: Mapping[str, Any] | None = None, embed_dim: int = 128, epochs: int = 30,
          batch_size: int = 64, lr: float = 1e-3, seed: int = 0, embedder: Any = "minilm",
          resume: bool = True, device: str = "auto", bf16: bool = False,
          channels_last: bool | None = None, projection: str | None = None,
          resample_instructions: bool = False, progress: bool = True, condition: str | None = None,
          derived: Mapping[str, Any] | None = None, missing_layers: str | None = None) -> TrainResult:
    """Train a cost network on ``train_split``, selecting by loss on ``val_split``.

    Args:
        train_split, val_split: :class:`igprm.dataset.DatasetSplit` objects (fields
            ``occupancy`` bool (N, H, W), ``layers`` float32 (N, C, H, W), ``layer_names``,
            ``expert_cost`` float32 (N, H, W) in [0, 1], ``instruction``, ``intent``, ``manifest``).
        out_dir: folder for best.pt, last.pt, history.json (created).
        backbone, backbone_kwargs: a registered backbone and its arguments.
        embed_dim: d, the projected embedding size.
        epochs, batch_size, lr, seed: as in the paper by default (30, 64, 1e-3).
        embedder: a registered embedder name or an object with ``name``, ``dim``, ``embed``.
        resume: continue from ``out_dir/last.pt`` when it exists (same settings required).
        device: "auto" (CUDA when present), "cpu" or "cuda".
        bf16: bfloat16 autocast for the forward pass (fast on CPUs with AMX; fp32 is the
            reference).
        channels_last: channels_last memory format; None = on for CPU.
        projection: "gaussian" (the paper: seeded random projection to ``embed_dim``) or
            "identity" (no projection; ``embed_dim`` must equal the embedder's dimension).
        resample_instructions: each epoch, draw every training instance's sentence afresh
            from the training sentences of its intent (seeded; needs ``train_split.intent``).
        progress: show a tqdm progress bar.
        condition: "text" (embed each instance's sentence, the paper) or "label" (embed its
            intent label with the embedder's ``embed_labels``: the building model's reading
            key, so reader mistakes never reach training).
        derived: channels the network derives from occupancy (``{"clearance_px": K}``).
        missing_layers: recorded for prediction: "error" or "zeros" (see
            :mod:`igprm.model.channels`).
        ``embedder``, ``projection``, ``condition``, ``derived`` and ``missing_layers`` left
        at None (or at the paper's defaults "minilm" and "gaussian" with d = 128) take the
        environment's
        :data:`ENV_DEFAULTS` (the building model: label, reading, identity, no derived
        channel, zeros), else the paper's settings.

    Raises:
        DatasetError: malformed splits or splits that disagree on layers.
        ParameterError: bad hyper-parameters.
        ModelError: ``out_dir`` holds a run with other settings (the message names them).
    """
    env_of = (getattr(train_split, "manifest", None) or {}).get("env") or getattr(train_split, "env", None)
    implied = ENV_DEFAULTS.get(str(env_of), {})
    if embedder == "minilm" and "embedder" in implied:
        embedder = implied["embedder"]
    if projection is None or (projection == "gaussian" and embed_dim == 128):  # the paper's defaults
        projection = implied.get("projection", "gaussian")
    condition = condition or implied.get("condition", "text")
    derived = dict(implied.get("derived", {}) if derived is None else derived)
    missing_layers = missing_layers or implied.get("missing_layers", "zeros")
    if condition not in CONDITIONS:
        raise ParameterError(f"condition must be one of {', '.join(CONDITIONS)}, got {condition!r}")
    if missing_layers not in ("error", "zeros"):
        raise ParameterError(f"missing_layers must be 'error' or 'zeros', got {missing_layers!r}")
    if projection == "identity" and embed_dim == 128 and implied.get("projection") == "identity":
        embed_dim = int(_resolve_embedder(embedder).dim)  # the default d follows the code length
    _check_positive(embed_dim=embed_dim, epochs=epochs, batch_size=batch_size, lr=lr)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ParameterError(f"seed must be a non-negative integer, got {seed!r}")
    if projection not in ("gaussian", "identity"):
        raise ParameterError(f"projection must be 'gaussian' or 'identity', got {projection!r}")
    dev = resolve_device(device)
    use_cl = (dev.type == "cpu") if channels_last is None else bool(channels_last)
    out = Path(out_dir)
    emb = _resolve_embedder(embedder)
    if projection == "identity" and embed_dim != int(emb.dim):
        raise ParameterError(f"an identity projection keeps the embedder's {emb.dim} dimensions; "
                             f"embed_dim is {embed_dim}")

    occ, layers, cost, texts = _check_split(train_split, "train")
    v_occ, v_layers, v_cost, v_texts = _check_split(val_split, "validation")
    names = [str(n) for n in train_split.layer_names]
    if list(val_split.layer_names) != names:
        raise DatasetError(f"train layers {names} differ from validation layers {list(val_split.layer_names)}")
    manifest = dict(getattr(train_split, "manifest", {}) or {})
    env = manifest.get("env") or getattr(train_split, "env", None)
    intents = list(manifest.get("intents") or dict.fromkeys(getattr(train_split, "intent", [])))
    scale, scale_source = pixel_scale(manifest)

    settings = {
        "backbone": backbone, "backbone_kwargs": dict(backbone_kwargs or {}), "embed_dim": embed_dim,
        "projection": projection, "layer_names": names, "batch_size": batch_size, "lr": float(lr), "seed": seed,
        "embedder": str(emb.name), "bf16": bool(bf16), "data_hash": data_hash(manifest),
        "n_train": int(occ.shape[0]), "n_val": int(v_occ.shape[0]),
        "resample_instructions": bool(resample_instructions), "condition": condition, "derived": derived,
    }
    data_info = {"env": env, "intents": intents, "manifest_hash": manifest_hash(manifest),
                 "data_hash": settings["data_hash"], "corpus": manifest.get("corpus"),
                 "pixel_scale_m": scale, "pixel_scale_source": scale_source,
                 "n_train": settings["n_train"], "n_val": settings["n_val"],
                 "condition": condition, "missing_layers": missing_layers}
    if condition == "label":
        texts = [str(t) for t in getattr(train_split, "intent", [])]
        v_texts = [str(t) for t in getattr(val_split, "intent", [])]
        if len(texts) != occ.shape[0] or len(v_texts) != v_occ.shape[0]:
            raise DatasetError("condition 'label' needs one intent label per instance in both splits")

    start_epoch = 0
    last_path = out / LAST
    state = _resume_state(last_path, settings) if resume and last_path.exists() else None
    if state is not None and int(state["resume"]["epoch"]) >= epochs:
        saved = state["resume"]
        logger.info("%s already finished %d epochs; nothing to do", out, saved["epoch"])
        history = [dict(h) for h in saved["history"]]
        return TrainResult(out, int(saved["best"]["epoch"]), float(saved["best"]["val_loss"]), len(history),
                           float(saved["seconds"]), history, resumed_from=int(saved["epoch"]))

    from igprm.embed import Projection

    proj = Projection(int(emb.dim), embed_dim, seed=seed, identity=projection == "identity")
    table, index = _embedding_table(emb, proj, [*texts, *v_texts], labels=condition == "label")
    table = table.to(dev)
    tr = _tensors(occ, layers, cost, texts, index, dev)
    va = _tensors(v_occ, v_layers, v_cost, v_texts, index, dev)
    pools = _intent_pools(getattr(train_split, "intent", []), tr.text_index) if resample_instructions else None

    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(seed)
        net = CostNet(backbone, embed_dim, layer_names=names, backbone_kwargs=backbone_kwargs, derived=derived)
    net.to(dev)
    if use_cl:
        net.set_channels_last(True)
    optimizer = torch.optim.Adam(net.parameters(), lr=lr)
    shuffle = torch.Generator().manual_seed(seed)
    history: list[dict[str, float]] = []
    best = {"epoch": 0, "val_loss": math.inf}
    seconds_before = 0.0

    if state is not None:
        saved = state["resume"]
        net.load_state_dict(state["state_dict"])
        optimizer.load_state_dict(saved["optimizer"])
        shuffle.set_state(saved["shuffle_state"])
        history = [dict(h) for h in saved["history"]]
        best = dict(saved["best"])
        seconds_before = float(saved["seconds"])
        start_epoch = int(saved["epoch"])
        logger.info("resuming %s at epoch %d of %d", out, start_epoch, epochs)

    def summary(epoch: int, seconds: float) -> dict[str, Any]:
        return {"epochs": epochs, "epochs_done": epoch, "best_epoch": int(best["epoch"]),
                "val_loss": float(best["val_loss"]), "seed": seed, "seconds": round(seconds, 3),
                "batch_size": batch_size, "lr": float(lr), "bf16": bool(bf16), "device": dev.type,
                "resample_instructions": bool(resample_instructions), "torch": str(torch.__version__)}

    def payload(epoch: int, seconds: float, resume_state: Mapping[str, Any] | None = None) -> dict[str, Any]:
        return make_checkpoint(net, embedder_name=emb.name, embedder_dim=int(emb.dim),
                               projection_state=proj.to_state(), data=data_info,
                               training=summary(epoch, seconds), resume=resume_state)

    n = tr.maps.shape[0]
    steps_per_epoch = math.ceil(n / batch_size)
    t0 = time.perf_counter()
    with _deterministic(), tqdm(total=steps_per_epoch * epochs, initial=steps_per_epoch * min(start_epoch, epochs),
                                disable=not progress, desc=f"train {backbone}", unit="step",
                                dynamic_ncols=True) as bar:
        for epoch in range(start_epoch + 1, epochs + 1):
            epoch_t0 = time.perf_counter()
            net.train()
            running = 0.0
            order = torch.randperm(n, generator=shuffle)
            epoch_data = _resampled(tr, pools, shuffle) if pools is not None else tr
            for step, idx in enumerate(_batches(n, batch_size, order), start=1):
                loss = _loss(net, epoch_data, table, idx, dev, bf16, use_cl)
                optimizer.zero_grad(set_to_none=True)
                loss.backward()
                optimizer.step()
                running += float(loss.detach()) * len(idx)
                bar.update(1)
                bar.set_postfix(epoch=epoch, loss=f"{running / min(step * batch_size, n):.4f}",
                                best_val=f"{best['val_loss']:.4f}")
            val_loss = evaluate_loss(net, va, table, batch_size=batch_size, device=dev, bf16=bf16,
                                     channels_last=use_cl)
            if not math.isfinite(val_loss):
                raise ModelError(f"validation loss became {val_loss} at epoch {epoch}; try a lower lr")
            history.append({"epoch": epoch, "train_loss": running / n, "val_loss": val_loss,
                            "seconds": round(time.perf_counter() - epoch_t0, 3)})
            elapsed = seconds_before + time.perf_counter() - t0
            if val_loss < best["val_loss"]:
                best = {"epoch": epoch, "val_loss": val_loss}
                save_checkpoint(out / BEST, payload(epoch, elapsed))
            save_checkpoint(last_path, payload(epoch, elapsed, {
                "epoch": epoch, "optimizer": optimizer.state_dict(), "shuffle_state": shuffle.get_state(),
                "history": history, "best": best, "seconds": elapsed, "settings": settings}))
            _write_history(out, settings, history, best)
            logger.info("epoch %d/%d train %.4f val %.4f", epoch, epochs, running / n, val_loss)

    total = seconds_before + time.perf_counter() - t0
    if start_epoch < epochs and (out / BEST).exists():
        final = read_checkpoint(out / BEST)  # record the whole run's summary in best.pt
        final["training"] = {**final["training"], "epochs_done": len(history), "seconds": round(total, 3)}
        save_checkpoint(out / BEST, final)
    _write_history(out, settings, history, best)
    return TrainResult(out, int(best["epoch"]), float(best["val_loss"]), len(history), total,
                       history, resumed_from=start_epoch)


def _resume_state(path: Path, settings: Mapping[str, Any]) -> dict[str, Any]:
    """Read ``last.pt`` and refuse it when it was made with other settings."""
    state = read_checkpoint(path)
    saved = state.get("resume")
    if saved is None:
        raise ModelError(f"{str(path)!r} has no resume state; use another output folder or turn resuming off")
    before = {**_SETTING_DEFAULTS, **saved["settings"]}
    diffs = [f"{k}: saved {before.get(k)!r}, now {v!r}" for k, v in settings.items()
             if json.dumps(before.get(k), sort_keys=True) != json.dumps(v, sort_keys=True)]
    if diffs:
        raise ModelError(f"{str(path.parent)!r} holds a run with other settings ({'; '.join(diffs)}); "
                         "use a new output folder or turn resuming off")
    return state


def _write_history(out: Path, settings: Mapping[str, Any], history: list[dict[str, float]],
                   best: Mapping[str, Any]) -> None:
    out.mkdir(parents=True, exist_ok=True)
    doc = {"settings": dict(settings), "best_epoch": int(best["epoch"]),
           "best_val_loss": float(best["val_loss"]) if math.isfinite(best["val_loss"]) else None,
           "epochs": history}
    (out / HISTORY).write_text(json.dumps(doc, indent=2) + "\n")
