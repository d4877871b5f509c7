"""Checkpoint files: one ``torch.save`` dict holding everything needed to rebuild a model.

Layout (format version 1)::

    format          "igprm.costmodel"
    format_version  1
    config          {"backbone", "backbone_kwargs", "embed_dim", "layer_names", "in_channels"}
                    (+ "derived", e.g. {"clearance_px": 16}, for networks with derived channels)
    state_dict      network weights (CPU tensors)
    embedder        {"name", "dim"}: the frozen sentence embedder the model was trained with
    projection      the random projection's state (arrays stored as tensors)
    data            {"env", "intents", "manifest_hash", "pixel_scale_m", "pixel_scale_source"}
    training        {"epochs", "best_epoch", "val_loss", "seed", "seconds", ...}
    resume          (last.pt only) optimizer state, epoch, RNG states, history

Files are read with ``torch.load(weights_only=True)``: only tensors and plain containers,
never arbitrary pickled objects. Writes are atomic (temporary file, then rename), so an
interrupted save never leaves a half-written checkpoint behind.
"""

from __future__ import annotations

import hashlib
import json
import pickle
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any, Mapping

import numpy as np

from igprm.errors import ModelError

if TYPE_CHECKING:  # torch is imported where a function needs it, so that reading configs stays light
    from igprm.model.network import CostNet

FORMAT = "igprm.costmodel"
FORMAT_VERSION = 1
_REQUIRED = ("config", "state_dict", "embedder", "projection", "data", "training")
_CONFIG_KEYS = ("backbone", "backbone_kwargs", "embed_dim", "layer_names", "in_channels")


def to_storable(value: Any) -> Any:
    """Nested dicts/lists with numpy arrays and scalars -> the same with torch tensors and
    Python scalars (loadable with ``weights_only=True``)."""
    if isinstance(value, Mapping):
        return {k: to_storable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return type(value)(to_storable(v) for v in value)
    if isinstance(value, np.ndarray):
        import torch

        return torch.from_numpy(np.ascontiguousarray(value).copy())
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, str):
        return str(value)  # plain str: subclasses such as torch's TorchVersion are not loadable
    return value


def from_storable(value: Any) -> Any:
    """Inverse of :func:`to_storable`: tensors back to numpy arrays (imports no torch)."""
    if isinstance(value, Mapping):
        return {k: from_storable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return type(value)(from_storable(v) for v in value)
    torch = sys.modules.get("torch")  # without torch imported there can be no tensor
    if torch is not None and isinstance(value, torch.Tensor):
        return value.detach().cpu().numpy()
    return value


def make_checkpoint(net: CostNet, *, embedder_name: str, embedder_dim: int,
                    projection_state: Mapping[str, Any], data: Mapping[str, Any],
                    training: Mapping[str, Any], resume: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """Assemble the checkpoint dict for ``net`` (weights copied to CPU, contiguous)."""
    payload: dict[str, Any] = {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "config": to_storable(dict(net.config)),
        "state_dict": {k: v.detach().cpu().contiguous().clone() for k, v in net.state_dict().items()},
        "embedder": {"name": str(embedder_name), "dim": int(embedder_dim)},
        "projection": to_storable(dict(projection_state)),
        "data": to_storable(dict(data)),
        "training": to_storable(dict(training)),
    }
    if resume is not None:
        payload["resume"] = to_storable(dict(resume))
    return payload


def save_checkpoint(path: str | Path, payload: Mapping[str, Any]) -> Path:
    """Write ``payload`` to ``path`` atomically; returns the path."""
    import torch

    from igprm.support import atomic_write

    return atomic_write(path, lambda fh: torch.save(dict(payload), fh))  # 0o644: shareable data


def read_checkpoint(path: str | Path) -> dict[str, Any]:
    """Read and validate a checkpoint file.

    Raises:
        ModelError: the file is missing, truncated, corrupted, not an igprm cost-model
            checkpoint, or of an unsupported format version.
    """
    import torch

    src = Path(path)
    if not src.is_file():
        raise ModelError(f"checkpoint {str(src)!r} does not exist")
    try:
        payload = torch.load(src, map_location="cpu", weights_only=True)
    except pickle.UnpicklingError as exc:
        if "Unsupported global" not in str(exc):
            raise ModelError(f"cannot read checkpoint {str(src)!r}: the file is truncated, corrupted or "
                             "not a torch checkpoint (unpickling failed)") from exc
        raise ModelError(f"checkpoint {str(src)!r} holds objects other than tensors and plain containers; "
                         "igprm loads only weights-only checkpoints") from exc
    except Exception as exc:  # torch raises RuntimeError, EOFError, ... for damaged files
        raise ModelError(f"cannot read checkpoint {str(src)!r}: the file is truncated, corrupted or "
                         f"not a torch checkpoint ({type(exc).__name__}: {str(exc).splitlines()[0][:200]})") from exc
    if not isinstance(payload, dict) or payload.get("format") != FORMAT:
        raise ModelError(f"{str(src)!r} is not an igprm cost-model checkpoint")
    version = payload.get("format_version")
    if version != FORMAT_VERSION:
        raise ModelError(f"checkpoint {str(src)!r} has format version {version!r}; "
                         f"this igprm reads version {FORMAT_VERSION}")
    missing = [k for k in _REQUIRED if k not in payload]
    missing += [f"config.{k}" for k in _CONFIG_KEYS if k not in payload.get("config", {})]
    if missing:
        raise ModelError(f"checkpoint {str(src)!r} lacks {', '.join(missing)}")
    return payload


def check_compatible(payload: Mapping[str, Any], *, embedder_name: str | None = None,
                     config: Mapping[str, Any] | None = None, source: str = "checkpoint") -> None:
    """Refuse a checkpoint that does not match what the caller asks for.

    Args:
        payload: a dict from :func:`read_checkpoint`.
        embedder_name: the embedder the caller will use (None = accept any).
        config: expected values for any subset of the config keys (``backbone``,
            ``backbone_kwargs``, ``embed_dim``, ``layer_names``, ``in_channels``).

    Raises:
        ModelError: naming every difference.
    """
    problems = []
    trained_with = payload["embedder"]["name"]
    if embedder_name is not None and embedder_name != trained_with:
        problems.append(f"embedder: {source} was trained with {trained_with!r}, asked for {embedder_name!r}")
    for key, want in dict(config or {}).items():
        if key not in _CONFIG_KEYS:
            raise ModelError(f"unknown config key {key!r}; known: {', '.join(_CONFIG_KEYS)}")
        have = payload["config"][key]
        if _normalise(have) != _normalise(want):
            problems.append(f"{key}: {source} has {have!r}, asked for {want!r}")
    if problems:
        raise ModelError(f"{source} does not match: " + "; ".join(problems))


def _normalise(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {k: _normalise(v) for k, v in sorted(value.items())}
    if isinstance(value, (list, tuple)):
        return [_normalise(v) for v in value]
    return value


def network_fingerprint(config: Mapping[str, Any], state_dict: Mapping[str, Any]) -> str:
    """SHA-256 hex of a network's constructor config and weights (tensors or arrays, in
    standard layout); the identity saved roadmaps record as ``model_hash``."""
    h = hashlib.sha256(b"igprm-model-v1")
    h.update(json.dumps(dict(config), sort_keys=True, default=str).encode())
    for name, value in sorted(state_dict.items()):
        if hasattr(value, "detach"):
            value = value.detach().cpu().contiguous().numpy()
        h.update(name.encode())
        h.update(np.ascontiguousarray(value).tobytes())
    return h.hexdigest()


def build_network(payload: Mapping[str, Any]) -> CostNet:
    """Rebuild the network stored in ``payload`` and load its weights (eval mode, CPU)."""
    from igprm.model.network import CostNet

    cfg = payload["config"]
    net = CostNet(cfg["backbone"], int(cfg["embed_dim"]), layer_names=list(cfg["layer_names"]),
                  backbone_kwargs=dict(cfg["backbone_kwargs"]), derived=cfg.get("derived"))
    if net.config["in_channels"] != cfg["in_channels"]:
        raise ModelError(f"checkpoint config says in_channels={cfg['in_channels']}, "
                         f"its backbone and layers give {net.config['in_channels']}")
    try:
        net.load_state_dict(payload["state_dict"], strict=True)
    except RuntimeError as exc:
        raise ModelError(f"checkpoint weights do not fit backbone {cfg['backbone']!r}: "
                         f"{str(exc).splitlines()[0][:300]}") from exc
    return net.eval()
