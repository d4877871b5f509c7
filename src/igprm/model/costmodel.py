"""The public cost model: ``CostModel.pretrained("synthetic").predict(grid, text)``.

A :class:`CostModel` holds a trained cost network, the random projection it was trained
with and the name of its frozen sentence embedder (loaded lazily on the first text). The
network runs in one of two runtimes:

- ``"torch"``: a :class:`~igprm.model.network.CostNet` in eval mode under
  ``torch.inference_mode`` with channels_last weights (measured faster on CPU, see
  docs/model.md);
- ``"onnx"``: ONNX Runtime. A checkpoint's export beside it (``<name>.onnx``, written by
  :func:`igprm.model.export.export_onnx`) loads without importing torch at all; without a
  fresh export the network is exported in memory on the first prediction.

``runtime="auto"`` takes the export beside the checkpoint when it is fresh (it records the
checkpoint's SHA-256) and onnxruntime is installed, else torch; a stale export is ignored
with a warning. The planning pipeline loads models this way, so a planning process on a
bundled model never imports torch.
"""

from __future__ import annotations

import logging
import math
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any, Mapping, Sequence

import numpy as np

from igprm.errors import ModelError
from igprm.grid import Grid
from igprm.model.checkpoint import check_compatible, from_storable, network_fingerprint

if TYPE_CHECKING:
    import torch

    from igprm.model.network import CostNet
    from igprm.model.onnxrt import OnnxCostNet

logger = logging.getLogger(__name__)

#: Folder (inside the package) holding bundled weights ``<name>.pt`` (and ``<name>.onnx``).
PRETRAINED_DIR = "data/models"
#: Maps of the same shape predicted in one forward pass by :meth:`CostModel.predict_batch`.
PREDICT_CHUNK = 32
#: Ways to run the network (module docstring): torch, ONNX Runtime, or the fastest fresh one.
RUNTIMES = ("torch", "onnx", "auto")
#: A grid resolution further than this factor from the training pixel scale is warned about.
SCALE_TOLERANCE = 1.5


def resolve_device(device: "str | torch.device") -> "torch.device":
    """``"auto"`` -> CUDA when available, else CPU; anything else as torch reads it."""
    import torch

    if isinstance(device, str) and device == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    try:
        dev = torch.device(device)
    except (RuntimeError, TypeError) as exc:
        raise ModelError(f"unknown device {device!r}; use 'auto', 'cpu' or 'cuda'") from exc
    if dev.type == "cuda" and not torch.cuda.is_available():
        raise ModelError("device 'cuda' was asked for but torch sees no CUDA device")
    return dev


def sigmoid(x: np.ndarray) -> np.ndarray:
    """float32 logistic function of float logits, without overflow for large ``|x|``."""
    return np.exp(-np.logaddexp(0.0, -np.asarray(x, dtype=np.float32))).astype(np.float32, copy=False)


def _is_cpu(device: Any) -> bool:
    return (isinstance(device, str) and device == "cpu") or getattr(device, "type", None) == "cpu"


class CostModel:
    """Instruction-conditioned cost-map predictor.

    Build one with :meth:`load`, :meth:`pretrained` or :meth:`load_onnx`. Attributes:
    ``config`` (network constructor config), ``env``, ``intents``, ``layer_names``,
    ``pixel_scale`` (m/px of the training maps), ``training`` (training summary),
    ``embedder_name``, ``runtime`` ("torch" or "onnx"), ``net`` (the
    :class:`~igprm.model.network.CostNet`, or the
    :class:`~igprm.model.onnxrt.OnnxCostNet` of an exported file), ``fingerprint``.

    Args:
        net: a ``CostNet`` (either runtime) or an ``OnnxCostNet`` (runtime "onnx", CPU).
        payload: checkpoint-shaped sections ``config``, ``embedder``, ``data``,
            ``training``, ``projection``.
        embedder: an embedder object to use instead of loading one by name.
        device: torch device for a ``CostNet`` ("cpu", "cuda", "auto"); an
            ``OnnxCostNet`` runs on "cpu".
        runtime: "torch" or "onnx".
        source: how the model was found, for messages.
        fingerprint: the network's :func:`~igprm.model.checkpoint.network_fingerprint`
            when known (an export records it); computed from the weights otherwise.
    """

    def __init__(self, net: "CostNet | OnnxCostNet", payload: Mapping[str, Any], *, embedder: Any | None = None,
                 device: "str | torch.device" = "cpu", runtime: str = "torch", source: str = "model",
                 fingerprint: str | None = None) -> None:
        if runtime not in RUNTIMES[:2]:
            raise ModelError(f"unknown runtime {runtime!r}; expected one of {', '.join(RUNTIMES[:2])}")
        if hasattr(net, "state_dict"):  # a torch CostNet
            self.device: Any = resolve_device(device)
            if runtime == "onnx" and self.device.type != "cpu":
                raise ModelError("runtime 'onnx' runs on the CPU; use runtime 'torch' for CUDA")
            self._onnx: Any | None = None
            self.net: Any = net.to(self.device).eval()
            if self.device.type == "cpu":
                self.net.set_channels_last(True)
        else:  # an OnnxCostNet from an exported file: no torch
            if runtime != "onnx":
                raise ModelError("a network loaded from an ONNX file runs with runtime 'onnx', not 'torch'")
            if not _is_cpu(device):
                raise ModelError("an exported ONNX cost model runs on the CPU; load the .pt for CUDA")
            self.device = "cpu"
            self.net = self._onnx = net
        self.runtime = runtime
        self.source = source
        self.config: dict[str, Any] = dict(payload["config"])
        self.embedder_name: str = str(payload["embedder"]["name"])
        self.embedder_dim: int = int(payload["embedder"]["dim"])
        self.data: dict[str, Any] = dict(payload["data"])
        self.training: dict[str, Any] = dict(payload["training"])
        self._projection_state = from_storable(dict(payload["projection"]))
        self._projection: Any | None = None
        self._embedder = embedder
        self._fingerprint = fingerprint

    # ------------------------------------------------------------------ construction
    @classmethod
    def load(cls, path: str | Path, *, embedder: Any | None = None,
             expect: Mapping[str, Any] | None = None, device: str = "cpu",
             runtime: str = "torch") -> "CostModel":
        """Load a checkpoint written by ``igprm train``.

        Args:
            path: a ``.pt`` checkpoint (best.pt, last.pt or a bundled model).
            embedder: an embedder object (``name``, ``dim``, ``embed``) to use instead of
                loading the checkpoint's by name; its name and dim must match.
            expect: expected config values (any of ``backbone``, ``backbone_kwargs``,
                ``embed_dim``, ``layer_names``, ``in_channels``).
            device: "cpu" (default), "cuda" or "auto".
            runtime: "torch" (default), "onnx" (ONNX Runtime on the CPU: the fresh export
                beside the checkpoint, else one made in memory) or "auto" (the fresh export
                when onnxruntime is installed, without importing torch; else torch).

        Raises:
            ModelError: unreadable file, or a checkpoint that differs from what was asked
                for (the message names each difference).
        """
        if runtime not in RUNTIMES:
            raise ModelError(f"unknown runtime {runtime!r}; expected one of {', '.join(RUNTIMES)}")
        if runtime in ("onnx", "auto") and _is_cpu(device):
            model = cls._fresh_export(path, embedder=embedder, expect=expect)
            if model is not None:
                return model
        from igprm.model.checkpoint import build_network, read_checkpoint

        payload = read_checkpoint(path)
        source = f"checkpoint {str(path)!r}"
        cls._check(payload, embedder, expect, source)
        return cls(build_network(payload), payload, embedder=embedder, device=device,
                   runtime="torch" if runtime == "auto" else runtime, source=source)

    @classmethod
    def load_onnx(cls, path: str | Path, *, embedder: Any | None = None,
                  expect: Mapping[str, Any] | None = None, threads: int | None = None) -> "CostModel":
        """Load an export written by :func:`igprm.model.export.export_onnx` (runtime "onnx",
        CPU, no torch). ``embedder`` and ``expect`` as for :meth:`load`; ``threads``: ONNX
        Runtime intra-op threads (None: one per core).

        Raises:
            ModelError: missing or foreign file, onnxruntime missing, or a mismatch.
        """
        from igprm.model.export import read_exported

        exported = read_exported(path, threads=threads)
        source = f"ONNX export {str(path)!r}"
        cls._check(exported.payload, embedder, expect, source)
        return cls(exported.net, exported.payload, embedder=embedder, runtime="onnx", source=source,
                   fingerprint=str(exported.meta["fingerprint"]))

    @classmethod
    def _fresh_export(cls, checkpoint: str | Path, *, embedder: Any | None,
                      expect: Mapping[str, Any] | None) -> "CostModel | None":
        """The model from the export beside ``checkpoint`` when it is fresh and onnxruntime
        is installed; None otherwise (a stale or unreadable export is warned about)."""
        from igprm.hashing import file_sha256
        from igprm.model.export import exported_path, read_exported
        from igprm.model.onnxrt import onnxruntime_available

        target = exported_path(checkpoint)
        if not target.is_file() or not Path(checkpoint).is_file():
            return None
        if not onnxruntime_available():
            logger.info("onnxruntime is not installed; %s runs with torch", checkpoint)
            return None
        try:
            exported = read_exported(target)
        except ModelError as exc:
            logger.warning("ignoring %s (%s); loading %s with torch", target, exc, checkpoint)
            return None
        if exported.meta.get("source_sha256") != file_sha256(checkpoint):
            logger.warning("%s is stale: it was exported from another version of %s; loading the checkpoint "
                           "with torch instead (regenerate it: igprm model export-onnx %s)",
                           target, Path(checkpoint).name, checkpoint)
            return None
        source = f"checkpoint {str(checkpoint)!r}"
        cls._check(exported.payload, embedder, expect, source)
        logger.debug("%s: using the fresh ONNX export %s", checkpoint, target)
        return cls(exported.net, exported.payload, embedder=embedder, runtime="onnx", source=source,
                   fingerprint=str(exported.meta["fingerprint"]))

    @staticmethod
    def _check(payload: Mapping[str, Any], embedder: Any | None, expect: Mapping[str, Any] | None,
               source: str) -> None:
        check_compatible(payload, embedder_name=None if embedder is None else str(embedder.name),
                         config=expect, source=source)
        if embedder is not None and int(embedder.dim) != int(payload["embedder"]["dim"]):
            raise ModelError(f"{source} does not match: embedder dim: checkpoint has "
                             f"{payload['embedder']['dim']}, the given embedder has {embedder.dim}")

    @staticmethod
    def available_pretrained() -> tuple[str, ...]:
        """Names of the bundled models (files ``igprm/data/models/<name>.pt``)."""
        folder = resources.files("igprm").joinpath(PRETRAINED_DIR)
        if not folder.is_dir():
            return ()
        return tuple(sorted(p.name[:-3] for p in folder.iterdir() if p.name.endswith(".pt")))

    @classmethod
    def pretrained(cls, name: str, *, embedder: Any | None = None, device: str = "cpu",
                   runtime: str = "torch") -> "CostModel":
        """Load the bundled model ``name`` ("synthetic" or "indoor"); ``runtime`` as for
        :meth:`load` ("auto" uses the bundled ``<name>.onnx`` when it is fresh).

        Raises:
            ModelError: no bundled model has that name (the message lists those there are).
        """
        available = cls.available_pretrained()
        if not isinstance(name, str) or name not in available:
            have = ", ".join(available) if available else "none are bundled in this installation"
            raise ModelError(f"no bundled cost model named {name!r}; available: {have}")
        ref = resources.files("igprm").joinpath(PRETRAINED_DIR, f"{name}.pt")
        with resources.as_file(ref) as path:
            return cls.load(path, embedder=embedder, device=device, runtime=runtime)

    # ------------------------------------------------------------------ properties
    @property
    def env(self) -> str | None:
        """The environment of the training data ("synthetic", "indoor"), if recorded."""
        return self.data.get("env")

    @property
    def intents(self) -> tuple[str, ...]:
        """Intent identifiers of the training data."""
        return tuple(self.data.get("intents", ()))

    @property
    def layer_names(self) -> tuple[str, ...]:
        """Extra map layers the model reads after occupancy, in channel order."""
        return tuple(self.config["layer_names"])

    @property
    def embed_dim(self) -> int:
        return int(self.config["embed_dim"])

    @property
    def pixel_scale(self) -> float:
        """Metres per pixel of the training maps (1.0 when the data gave none)."""
        return float(self.data.get("pixel_scale_m", 1.0))

    @property
    def embedder(self) -> Any:
        """The frozen sentence embedder (loaded on first use)."""
        if self._embedder is None:
            from igprm.embed import get_embedder

            emb = get_embedder(self.embedder_name)
            if int(emb.dim) != self.embedder_dim:
                raise ModelError(f"embedder {self.embedder_name!r} gives {emb.dim}-D vectors, "
                                 f"the model was trained on {self.embedder_dim}-D ones")
            self._embedder = emb
        return self._embedder

    @property
    def projection(self) -> Any:
        if self._projection is None:
            from igprm.embed import Projection

            self._projection = Projection.from_state(self._projection_state)
        return self._projection

    @property
    def fingerprint(self) -> str:
        """SHA-256 hex of the network's config and weights
        (:func:`~igprm.model.checkpoint.network_fingerprint`): the same for a checkpoint and
        its ONNX export; saved roadmaps record it."""
        if self._fingerprint is None:
            self._fingerprint = network_fingerprint(self.config, self.net.state_dict())
        return self._fingerprint

    def __repr__(self) -> str:
        return (f"CostModel(backbone={self.config['backbone']!r}, env={self.env!r}, "
                f"embed_dim={self.embed_dim}, layers={list(self.layer_names)}, embedder={self.embedder_name!r}, "
                f"runtime={self.runtime!r})")

    # ------------------------------------------------------------------ embedding
    def embed(self, texts: str | Sequence[str]) -> np.ndarray:
        """Projected instruction embeddings, float32 (n, embed_dim); a str gives n = 1.

        Raises:
            InstructionError: an empty or non-string instruction.
        """
        from igprm.embed import check_instruction, check_instructions

        items = [check_instruction(texts)] if isinstance(texts, str) else check_instructions(texts)
        if not items:
            return np.zeros((0, self.embed_dim), dtype=np.float32)
        return self.project(self.embedder.embed(items))

    def project(self, raw: np.ndarray) -> np.ndarray:
        """float32 (n, embed_dim): the model's projection of raw embedder vectors (n, dim)."""
        return np.asarray(self.projection.apply(np.asarray(raw, dtype=np.float32)), dtype=np.float32)

    def conditioning(self, option: str | None = None) -> Any:
        """The :class:`~igprm.costs.conditioning.Conditioning` of ``option`` ("reading",
        "sentence"; None: the default, "reading" for every bundled model), as this model's
        config declares (:func:`igprm.costs.conditioning.declared_conditionings`).

        Raises:
            ModelError: an option the model does not support.
        """
        from igprm.costs.conditioning import conditioning_for

        return conditioning_for(self.data, option)

    # ------------------------------------------------------------------ prediction
    @property
    def missing_layers(self) -> str:
        """How a grid without one of the model's layers is read: "zeros" for every model
        (a floor plan without ``step_height`` reads as flat floor, extra layers such as
        ``unknown`` are ignored; :mod:`igprm.model.channels`), the rule the drop-in planner
        plans by, unless a checkpoint records "error"."""
        return str(self.data.get("missing_layers", "zeros"))

    def map_channels(self, grid: Grid | np.ndarray) -> tuple[np.ndarray, tuple[str, ...]]:
        """float32 (1 + C, H, W) network map channels of ``grid`` and the model layers the
        grid lacked (read as zeros; always empty for "error" models)."""
        from igprm.model.channels import grid_channels

        return grid_channels(grid, self.layer_names, missing=self.missing_layers)

    def _map_input(self, grid: Grid | np.ndarray) -> np.ndarray:
        """(1 + C, H, W) float32 map channels of ``grid``, checked against the model's layers."""
        if not isinstance(grid, Grid):
            grid = Grid(np.asarray(grid))
        out, absent = self.map_channels(grid)
        if absent:
            logger.info("grid has no layer(s) %s; the model reads them as 0", ", ".join(absent))
        self._check_scale(grid)
        return out

    def predict_embedded(self, maps: np.ndarray, embeddings: np.ndarray) -> np.ndarray:
        """Costs for prepared inputs: maps float32 (N, 1 + C, H, W), embeddings (N, d) ->
        float32 (N, H, W) in [0, 1]."""
        if self.runtime == "onnx":
            if self._onnx is None:
                import torch

                from igprm.model.onnxrt import OnnxCostNet

                self._onnx = OnnxCostNet.from_net(self.net, threads=torch.get_num_threads())
            return np.ascontiguousarray(sigmoid(self._onnx(maps, embeddings)[:, 0]))
        import torch

        x = torch.from_numpy(np.ascontiguousarray(maps, dtype=np.float32)).to(self.device)
        e = torch.from_numpy(np.ascontiguousarray(embeddings, dtype=np.float32)).to(self.device)
        if self.net.channels_last:
            x = x.contiguous(memory_format=torch.channels_last)
        with torch.inference_mode():
            cost = torch.sigmoid(self.net(x, e))[:, 0]
        return np.ascontiguousarray(cost.float().cpu().numpy(), dtype=np.float32)

    def predict(self, grid: Grid | np.ndarray, instruction: str, *, places: Any = None,
                conditioning: str | None = None) -> np.ndarray:
        """Cost map float32 (H, W) in [0, 1] (1 = avoid) for ``grid`` under ``instruction``:
        the cost :func:`igprm.plan_on_map` plans by for the same map, sentence and places.

        The sentence is read once (:func:`igprm.costs.make_request`, with the names of
        ``places``) and the network conditioned on that reading
        (:class:`igprm.costs.LearnedCost`); a :class:`~igprm.grid.Grid` is resampled by an
        integer factor to the model's working scale (:func:`igprm.resample.model_scale`),
        predicted in tiles and returned at the grid's own resolution and shape. A bare
        occupancy array is taken to be at the model's working scale already. A layer the
        map lacks (``step_height``) reads as zeros.

        Args:
            grid: a :class:`~igprm.grid.Grid` or a bool occupancy array (H, W).
            instruction: a non-empty sentence.
            places: the named places the sentence may name: a regions file,
                :class:`igprm.regions.Regions`, or a mapping name -> aliases.
            conditioning: "reading" (default), or "sentence" (the paper's protocol: the
                sentence's own embedding; paper models only).

        Raises:
            ModelError: an unsupported conditioning, or layers that cannot be read.
            InstructionError: empty or non-string instruction.
            MapError: a malformed occupancy array.
        """
        from igprm.costs import LearnedCost, make_request
        from igprm.resample import choose_resampling, cost_to_original, resample_grid

        bare = not isinstance(grid, Grid)
        g = Grid(np.asarray(grid)) if bare else grid
        request = make_request(instruction, regions=_places(places, g), layers=g.layers)
        source = LearnedCost(self, conditioning)
        rs = choose_resampling(g.resolution, None if bare else source.scale)
        working = resample_grid(g, rs)
        self._check_scale(working)
        return cost_to_original(source.cost(working, request, rs), rs, g.shape)

    def _check_scale(self, grid: Grid) -> None:
        """Warn when ``grid`` is far from the model's recorded training scale."""
        if self.data.get("pixel_scale_source") == "manifest":
            ratio = grid.resolution / self.pixel_scale
            if abs(math.log(ratio)) > math.log(SCALE_TOLERANCE):
                logger.warning("grid resolution %.4g m/px differs from the model's training scale %.4g m/px;"
                               " resample the map first for reliable costs", grid.resolution, self.pixel_scale)

    def predict_batch(self, grids: Sequence[Grid | np.ndarray], instructions: Sequence[str], *,
                      conditioning: str | None = None) -> list[np.ndarray]:
        """Cost maps for pairs ``(grids[i], instructions[i])``: a list of float32 (H_i, W_i),
        each grid at its own pixels (dataset instances at the model's scale), each sentence
        read once and conditioned as ``conditioning`` says (as :meth:`predict`).

        Maps of the same shape are predicted together, up to ``PREDICT_CHUNK`` at a time.
        """
        if isinstance(instructions, str):
            raise ModelError("predict_batch takes a sequence of instructions, got one string; use predict")
        grids, instructions = list(grids), list(instructions)
        if len(grids) != len(instructions):
            raise ModelError(f"predict_batch got {len(grids)} grids but {len(instructions)} instructions")
        from igprm.costs import make_request

        conditioned = self.conditioning(conditioning)
        maps = [self._map_input(g) for g in grids]
        emb = conditioned.vectors(self, [make_request(t) for t in instructions])
        out: list[np.ndarray | None] = [None] * len(maps)
        groups: dict[tuple[int, ...], list[int]] = {}
        for i, m in enumerate(maps):
            groups.setdefault(m.shape, []).append(i)
        for idx in groups.values():
            for start in range(0, len(idx), PREDICT_CHUNK):
                chunk = idx[start:start + PREDICT_CHUNK]
                costs = self.predict_embedded(np.stack([maps[i] for i in chunk]), emb[chunk])
                for i, cost in zip(chunk, costs):
                    out[i] = cost
        return out  # type: ignore[return-value]

    # ------------------------------------------------------------------ understanding
    def interpret(self, text: str, *, places: Any = None, conditioning: str | None = None) -> "CostInterpretation":
        """What ``text`` is understood as, exactly as :func:`igprm.plan_on_map` reports it for
        the same sentence and places: the structured reading, the intent the network is
        conditioned on (``intent``, ``conditioning``) and, for the paper's
        sentence-embedding models, the embedding readout (``embedding_intent``,
        probabilities, nearest training sentence). ``.to_dict()`` gives plain JSON.

        Raises:
            InstructionError: empty, non-string or over-long text.
            ModelError: an unsupported conditioning, or a paper model that records no
                environment.
        """
        from igprm.costs import LearnedCost, make_request

        request = make_request(text, regions=_places(places, None))
        return CostInterpretation(request.text, LearnedCost(self, conditioning).interpretation(request) or {})


class CostInterpretation:
    """What a cost model understands of one sentence (:meth:`CostModel.interpret`):
    ``text``, ``intent``, ``reading`` (the structured reading as plain JSON) and
    :meth:`to_dict` (the whole interpretation)."""

    def __init__(self, text: str, doc: Mapping[str, Any]) -> None:
        self.text = text
        self._doc = dict(doc)
        self.intent = self._doc.get("intent")
        self.reading = self._doc.get("reading")

    def to_dict(self) -> dict[str, Any]:
        return dict(self._doc)


def _places(places: Any, grid: Grid | None) -> Any:
    """A mapping name -> aliases as it is (it only names places for the reader); a regions
    file or :class:`igprm.regions.Regions` through :func:`igprm.regions.as_regions` (on
    ``grid`` when given)."""
    if isinstance(places, Mapping):
        return places
    from igprm.regions import as_regions

    return as_regions(places, grid)
