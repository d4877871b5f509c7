"""ONNX Runtime execution of a :class:`~igprm.model.network.CostNet`, with or without torch.

The exported graph is the whole ``CostNet.forward``: inputs ``maps`` float32 (N, C, H, W)
and ``embedding`` float32 (N, d), output ``logits`` float32 (N, 1, H, W), with N, H and W
dynamic. The padding to the backbone's ``size_multiple`` (occupancy padded with 1, other
layers by repeating their border) and the crop back to H x W happen inside the graph, so
one file serves every map size and batch size and running it needs only ``onnxruntime``
and numpy.

- :func:`export_graph` (needs torch) turns a network into the graph's bytes (TorchScript
  exporter, about a second for ``unet16``).
- :class:`OnnxCostNet` runs a graph (an :func:`open_session` over bytes or a file);
  :meth:`OnnxCostNet.from_net`
  exports a live network in memory first (``CostModel(runtime="onnx")``), while
  :mod:`igprm.model.export` writes the graph to a file that loads without torch.

Importing this module imports neither torch nor onnxruntime.
"""

from __future__ import annotations

import importlib.util
import io
import logging
import warnings
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from igprm.errors import ModelError

logger = logging.getLogger(__name__)

#: ONNX opset of the exported cost networks.
OPSET = 18
INPUT_NAMES = ("maps", "embedding")
OUTPUT_NAME = "logits"


def onnxruntime_available() -> bool:
    """True when ``onnxruntime`` can be imported (nothing is imported)."""
    return importlib.util.find_spec("onnxruntime") is not None


def exporter_available() -> bool:
    """True when torch and ``onnx`` (needed to export) can be imported."""
    return all(importlib.util.find_spec(m) is not None for m in ("torch", "onnx"))


def export_graph(net: Any) -> bytes:
    """The ONNX graph of ``net`` (a :class:`~igprm.model.network.CostNet`) as bytes.

    The network is exported in eval mode with contiguous weights; its training mode and
    memory format are restored afterwards.

    Raises:
        ModelError: torch or onnx is missing, or the exporter fails on the backbone.
    """
    if not exporter_available():
        raise ModelError("exporting a cost network to ONNX needs torch and onnx (pip install onnx)")
    import torch

    class Whole(torch.nn.Module):
        def __init__(self, inner: torch.nn.Module) -> None:
            super().__init__()
            self.inner = inner

        def forward(self, maps: torch.Tensor, embedding: torch.Tensor) -> torch.Tensor:
            return self.inner(maps, embedding)

    m = net.size_multiple
    # an example size that is not a multiple, so the padding is traced as shape arithmetic
    maps = torch.zeros(1, net.n_map_channels, 2 * m + 1, 3 * m - 1)
    emb = torch.zeros(1, net.embed_dim)
    buffer = io.BytesIO()
    was_training, was_cl = net.training, net.channels_last
    net.eval()
    net.set_channels_last(False)
    try:
        with torch.no_grad(), warnings.catch_warnings():
            warnings.simplefilter("ignore")
            torch.onnx.export(Whole(net).eval(), (maps, emb), buffer, dynamo=False, opset_version=OPSET,
                              input_names=list(INPUT_NAMES), output_names=[OUTPUT_NAME],
                              dynamic_axes={"maps": {0: "n", 2: "h", 3: "w"}, "embedding": {0: "n"},
                                            OUTPUT_NAME: {0: "n", 2: "h", 3: "w"}})
    except Exception as exc:  # exporter errors vary by torch version
        raise ModelError(f"cannot export backbone {net.config['backbone']!r} to ONNX: {exc}") from exc
    finally:
        net.train(was_training)
        net.set_channels_last(was_cl)
    logger.info("exported %s to ONNX (%d bytes)", net.config["backbone"], buffer.tell())
    return buffer.getvalue()


def open_session(graph: bytes | str | Path, threads: int | None = None) -> Any:
    """An ONNX Runtime CPU session over ``graph`` (bytes or a ``.onnx`` path).

    Raises:
        ModelError: onnxruntime is missing or cannot load the graph.
    """
    if not onnxruntime_available():
        raise ModelError("runtime 'onnx' needs the onnxruntime package "
                         "(pip install onnxruntime); use runtime 'torch' otherwise")
    import onnxruntime as ort

    options = ort.SessionOptions()
    options.log_severity_level = 3
    # idle workers sleep instead of spinning: on a few shared cores spinning steals time
    options.add_session_config_entry("session.intra_op.allow_spinning", "0")
    if threads:
        options.intra_op_num_threads = int(threads)
        options.inter_op_num_threads = 1
    source = graph if isinstance(graph, bytes) else str(graph)
    try:
        return ort.InferenceSession(source, options, providers=["CPUExecutionProvider"])
    except Exception as exc:  # onnxruntime raises its own Fail/InvalidGraph types
        where = "the exported graph" if isinstance(graph, bytes) else f"ONNX file {str(graph)!r}"
        raise ModelError(f"cannot load {where}: {str(exc).splitlines()[0][:300]}") from exc


class OnnxCostNet:
    """Cost-network logits computed by ONNX Runtime on the CPU.

    Args:
        session: an ONNX Runtime session over an exported graph (:func:`open_session`).
        config: the network's constructor config (``backbone``, ``backbone_kwargs``,
            ``embed_dim``, ``layer_names``, ``in_channels``).
        size_multiple: the backbone's pooling grid (tiled prediction aligns windows to it).

    Attributes mirror :class:`~igprm.model.network.CostNet`'s: ``config``,
    ``n_map_channels``, ``embed_dim``, ``size_multiple``.
    """

    def __init__(self, session: Any, config: Mapping[str, Any], size_multiple: int) -> None:
        self.session = session
        self.config: dict[str, Any] = dict(config)
        self.embed_dim = int(self.config["embed_dim"])
        self.n_map_channels = 1 + len(self.config["layer_names"])
        self.size_multiple = int(size_multiple)
        names = tuple(i.name for i in session.get_inputs())
        if names != INPUT_NAMES:
            raise ModelError(f"ONNX cost network has inputs {names}, expected {INPUT_NAMES}")

    @classmethod
    def from_net(cls, net: Any, threads: int | None = None) -> "OnnxCostNet":
        """Export ``net`` in memory (needs torch) and open it."""
        return cls(open_session(export_graph(net), threads), net.config, net.size_multiple)

    def __call__(self, maps: np.ndarray, embedding: np.ndarray) -> np.ndarray:
        """Logits float32 (N, 1, H, W) for maps float32 (N, C, H, W) and embeddings (N, d)."""
        c, d = self.n_map_channels, self.embed_dim
        maps = np.asarray(maps)
        embedding = np.asarray(embedding)
        if maps.ndim != 4 or maps.shape[1] != c or embedding.shape != (maps.shape[0], d):
            raise ModelError(f"expected maps (N, {c}, H, W) and embeddings (N, {d}), "
                             f"got {maps.shape} and {embedding.shape}")
        feeds = {"maps": np.ascontiguousarray(maps, dtype=np.float32),
                 "embedding": np.ascontiguousarray(embedding, dtype=np.float32)}
        return self.session.run([OUTPUT_NAME], feeds)[0]

    def __repr__(self) -> str:
        return f"OnnxCostNet(backbone={self.config.get('backbone')!r}, embed_dim={self.embed_dim})"
