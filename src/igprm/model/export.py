"""Cost networks exported to ONNX beside their checkpoint, so planning runs without torch.

``export_onnx("indoor.pt")`` writes ``indoor.onnx``: the whole network as one ONNX graph
(see :mod:`igprm.model.onnxrt`: dynamic N, H, W; padding and crop inside the graph) whose
``metadata_props`` carry everything else a prediction needs:

==================== =========================================================================
key                  value
==================== =========================================================================
``igprm``            JSON: ``format`` (:data:`EXPORT_FORMAT`), ``config`` (constructor config:
                     backbone, backbone_kwargs, embed_dim, layer_names, in_channels),
                     ``size_multiple``, ``embedder`` (name, dim), ``projection`` (kind,
                     input_dim, output_dim, seed), ``data`` (env, intents, pixel_scale_m, ...),
                     ``training``, ``source_sha256`` (SHA-256 of the ``.pt`` file's bytes),
                     ``source_name``, ``fingerprint``
                     (:func:`~igprm.model.checkpoint.network_fingerprint`), ``opset``, ``torch``
``igprm.projection`` the projection matrix, float32 (d, D) little-endian, base64
==================== =========================================================================

So one file is the whole predictor; it is read with ONNX Runtime alone
(:func:`read_exported`). An export is *fresh* for a checkpoint when its ``source_sha256``
equals the checkpoint file's SHA-256 (:func:`export_status`); a stale one is never used
(:meth:`igprm.CostModel.load` falls back to torch with a warning).

The bundled models' exports are regenerated with ``igprm model export-onnx --bundled``
(:func:`export_bundled`) after replacing a bundled ``.pt``.
"""

from __future__ import annotations

import base64
import json
import logging
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from igprm.errors import ModelError, ParameterError
from igprm.hashing import file_sha256
from igprm.support import atomic_write

logger = logging.getLogger(__name__)

#: Bump when the metadata layout or the graph's contract changes.
EXPORT_FORMAT = 1
META_KEY = "igprm"
PROJECTION_KEY = "igprm.projection"
SUFFIX = ".onnx"
#: Folder (inside the package) of the bundled ``<name>.pt`` and ``<name>.onnx`` files.
BUNDLED_DIR = "data/models"
#: Payload sections copied into the metadata (all plain JSON in a checkpoint).
_SECTIONS = ("config", "embedder", "data", "training")


def exported_path(checkpoint: str | Path) -> Path:
    """Where the export of ``checkpoint`` lives: the same name with suffix ``.onnx``."""
    return Path(checkpoint).with_suffix(SUFFIX)


def _jsonable(value: Any) -> Any:
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    return value


def export_onnx(checkpoint: str | Path, out: str | Path | None = None) -> Path:
    """Export the checkpoint's network to ONNX with its metadata (module docstring).

    Args:
        checkpoint: a ``.pt`` written by ``igprm train`` (or a bundled model).
        out: the ``.onnx`` file to write (default :func:`exported_path` of ``checkpoint``).

    Returns:
        The written path (written atomically; the export is checked against torch on a
        random map before it is published).

    Raises:
        ModelError: unreadable checkpoint, torch or onnx missing, exporter failure, or an
            export whose predictions differ from torch's.
        ParameterError: ``out`` does not end in ``.onnx``.
    """
    from igprm.model.checkpoint import build_network, from_storable, network_fingerprint, read_checkpoint
    from igprm.model.onnxrt import OPSET, export_graph, exporter_available

    src = Path(checkpoint)
    target = Path(out) if out is not None else exported_path(src)
    if target.suffix != SUFFIX:
        raise ParameterError(f"the ONNX export must be a {SUFFIX} file, got {str(target)!r}")
    if not exporter_available():
        raise ModelError("exporting a cost network to ONNX needs torch and onnx (pip install onnx)")
    import onnx
    import torch

    payload = read_checkpoint(src)
    net = build_network(payload)
    graph = onnx.load_from_string(export_graph(net))
    projection = from_storable(dict(payload["projection"]))
    matrix = np.ascontiguousarray(projection["matrix"], dtype="<f4")
    meta = {
        "format": EXPORT_FORMAT,
        **{key: _jsonable(from_storable(payload[key])) for key in _SECTIONS},
        "size_multiple": int(net.size_multiple),
        "projection": {"kind": str(projection["kind"]), "input_dim": int(projection["input_dim"]),
                       "output_dim": int(projection["output_dim"]), "seed": int(projection["seed"]),
                       "shape": list(matrix.shape)},
        "source_sha256": file_sha256(src), "source_name": src.name,
        "fingerprint": network_fingerprint(payload["config"], payload["state_dict"]),
        "opset": OPSET, "torch": str(torch.__version__),
    }
    for key, value in ((META_KEY, json.dumps(meta, sort_keys=True)),
                       (PROJECTION_KEY, base64.b64encode(matrix.tobytes()).decode("ascii"))):
        entry = graph.metadata_props.add()
        entry.key, entry.value = key, value
    data = graph.SerializeToString()
    _check_against_torch(data, net, payload)
    atomic_write(target, data)
    logger.info("wrote %s (%d bytes) from %s", target, len(data), src)
    return target


def _check_against_torch(data: bytes, net: Any, payload: dict[str, Any], atol: float = 1e-4) -> None:
    """Refuse an export whose logits differ from torch's on a random 2 x (C, 45, 61) batch."""
    import torch

    from igprm.model.onnxrt import OnnxCostNet, open_session

    rng = np.random.default_rng(0)
    maps = rng.random((2, net.n_map_channels, 45, 61)).astype(np.float32)
    maps[:, 0] = maps[:, 0] < 0.2
    emb = rng.normal(size=(2, net.embed_dim)).astype(np.float32)
    with torch.inference_mode():
        ref = net(torch.from_numpy(maps), torch.from_numpy(emb)).numpy()
    got = OnnxCostNet(open_session(data), payload["config"], net.size_multiple)(maps, emb)
    worst = float(np.max(np.abs(got - ref)))
    if got.shape != ref.shape or not worst <= atol:
        raise ModelError(f"the ONNX export differs from torch (largest logit difference {worst:.3g} > {atol})")



@dataclass(frozen=True)
class Exported:
    """An opened export: ``net`` (an :class:`~igprm.model.onnxrt.OnnxCostNet`), ``meta``
    (the ``igprm`` metadata dict) and ``payload`` (checkpoint-shaped sections ``config``,
    ``embedder``, ``data``, ``training`` and ``projection`` with its matrix, as
    :class:`~igprm.model.costmodel.CostModel` takes them)."""

    net: Any
    meta: dict[str, Any]
    payload: dict[str, Any]


def read_exported(path: str | Path, threads: int | None = None) -> Exported:
    """Open an ``.onnx`` written by :func:`export_onnx` with ONNX Runtime (no torch).

    Raises:
        ModelError: missing file, onnxruntime missing, not an igprm export, another format.
    """
    from igprm.model.onnxrt import OnnxCostNet, open_session

    src = Path(path)
    label = f"ONNX cost model {str(src)!r}"
    if not src.is_file():
        raise ModelError(f"{label} does not exist")
    session = open_session(src, threads)
    props = session.get_modelmeta().custom_metadata_map
    try:
        meta = json.loads(props[META_KEY])
        fmt = meta.get("format")
        if fmt != EXPORT_FORMAT:
            raise ModelError(f"{label} has export format {fmt!r}; this igprm reads {EXPORT_FORMAT}: "
                             "export it again (igprm model export-onnx)")
        shape = tuple(int(v) for v in meta["projection"]["shape"])
        matrix = np.frombuffer(base64.b64decode(props[PROJECTION_KEY]), dtype="<f4").reshape(shape)
        payload = {key: meta[key] for key in _SECTIONS}
        payload["projection"] = {**{k: meta["projection"][k] for k in ("kind", "input_dim", "output_dim", "seed")},
                                 "matrix": matrix.astype(np.float32)}
    except ModelError:
        raise
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        raise ModelError(f"{label} is not an igprm cost-model export (metadata: {exc!r})") from None
    try:
        net = OnnxCostNet(session, meta["config"], int(meta["size_multiple"]))
    except (KeyError, TypeError, ValueError) as exc:
        raise ModelError(f"{label} has a malformed config ({exc})") from None
    return Exported(net, meta, payload)


def recorded_source(path: str | Path) -> str | None:
    """The ``source_sha256`` an export records (None when the file is not a readable export)."""
    try:
        return str(read_exported(path).meta.get("source_sha256"))
    except ModelError:
        return None


def export_status(checkpoint: str | Path, exported: str | Path | None = None) -> str:
    """``"fresh"`` (the export records this checkpoint's SHA-256), ``"stale"`` (it records
    another, or is unreadable) or ``"missing"``."""
    if not Path(checkpoint).is_file():
        raise ModelError(f"checkpoint {str(checkpoint)!r} does not exist")
    target = Path(exported) if exported is not None else exported_path(checkpoint)
    if not target.is_file():
        return "missing"
    return "fresh" if recorded_source(target) == file_sha256(checkpoint) else "stale"


def bundled_checkpoints() -> dict[str, Path]:
    """Bundled ``name -> .pt`` path (``igprm/data/models``)."""
    folder = Path(str(resources.files("igprm").joinpath(BUNDLED_DIR)))
    if not folder.is_dir():
        return {}
    return {p.stem: p for p in sorted(folder.glob("*.pt"))}


def export_bundled(names: Sequence[str] | None = None) -> list[Path]:
    """Regenerate ``igprm/data/models/<name>.onnx`` from each bundled ``<name>.pt`` (all by
    default); returns the written paths.

    Raises:
        ModelError: a name that is not bundled (listing those that are).
    """
    have = bundled_checkpoints()
    wanted = list(have) if names is None else list(names)
    unknown = [n for n in wanted if n not in have]
    if unknown:
        raise ModelError(f"no bundled cost model named {', '.join(map(repr, unknown))}; "
                         f"available: {', '.join(have) or 'none'}")
    return [export_onnx(have[name]) for name in wanted]


#: Suffix and format of the plain-JSON description written beside a checkpoint.
CONFIG_SUFFIX, CONFIG_FORMAT = ".json", "igprm.costmodel-config"


def export_config(checkpoint: str | Path, out: str | Path | None = None) -> Path:
    """Write ``<checkpoint>.json`` (or ``out``): the network config, embedder, data
    (environment, intents, pixel scale, conditioning), training summary and projection
    shape of a checkpoint, plus its SHA-256, as plain JSON readable without torch.

    Raises:
        ModelError: unreadable checkpoint.
        ParameterError: ``out`` does not end in ``.json``.
    """
    from igprm.model.checkpoint import from_storable, read_checkpoint

    src = Path(checkpoint)
    target = Path(out) if out is not None else src.with_suffix(CONFIG_SUFFIX)
    if target.suffix != CONFIG_SUFFIX:
        raise ParameterError(f"the config must be a {CONFIG_SUFFIX} file, got {str(target)!r}")
    payload = read_checkpoint(src)
    projection = from_storable(dict(payload["projection"]))
    doc = {
        "format": CONFIG_FORMAT,
        **{key: _jsonable(from_storable(payload[key])) for key in _SECTIONS},
        "projection": {k: _jsonable(projection[k]) for k in ("kind", "input_dim", "output_dim", "seed")
                       if k in projection},
        "source_sha256": file_sha256(src), "source_name": src.name,
    }
    atomic_write(target, (json.dumps(doc, indent=2, sort_keys=True) + "\n").encode("utf-8"))
    logger.info("wrote %s from %s", target, src)
    return target
