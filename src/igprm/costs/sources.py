"""Where a plan's cost map comes from: the :class:`CostSource` protocol and its three
implementations.

=================  ==============================================================
:class:`LearnedCost`  a cost network (:class:`igprm.CostModel`) conditioned on the
                      request as its :class:`~igprm.costs.conditioning.Conditioning`
                      says, predicted in tiles over the working map
:class:`ExpertCost`   the building environment's exact rule of the reading
                      (:func:`igprm.envs.building.building_cost`), in metres
:class:`GivenCost`    a cost map the caller gives (file or array), no sentence
=================  ==============================================================

Each source has a ``name`` (what the result reports as its cost source), a working
``scale`` (m/px it wants the map at; None: the map's own pixels), ``gate(request)`` (the one
gate, :mod:`igprm.costs.gating`), ``cost(working, request, resampling)`` (float32 (H, W) in
[0, 1] on the working map) and ``interpretation(request, verdict)`` (what was understood,
plain JSON, or None). A learned cost map is predicted once per network input
(:mod:`igprm.costs.memo`): sentences read alike on one map share it.
"""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

import numpy as np

from igprm.costs.conditioning import Conditioning, conditioning_for
from igprm.costs.gating import Verdict, gate
from igprm.costs.network import CostNetwork
from igprm.costs.request import Request
from igprm.costs.tiling import DEFAULT_MARGIN, DEFAULT_TILE, predict_tiled
from igprm.grid import Grid
from igprm.resample import Resampling, cost_to_working, model_scale


@runtime_checkable
class CostSource(Protocol):
    """The cost of a plan (module docstring)."""

    name: str
    scale: float | None

    def gate(self, request: Request | None) -> Verdict:
        """The gate's verdict on ``request`` (raises a refusal)."""

    def cost(self, working: Grid, request: Request | None, resampling: Resampling) -> np.ndarray:
        """float32 (H, W) in [0, 1] of the working map ``working``."""

    def interpretation(self, request: Request | None, verdict: Verdict | None = None) -> dict[str, Any] | None:
        """What the sentence was understood as (plain JSON), or None."""


def _reading_dict(request: Request) -> dict[str, Any]:
    return request.reading.to_dict()


class LearnedCost:
    """A cost network conditioned on the request (module docstring).

    Args:
        model: a :class:`igprm.CostModel` (or an object with its ``data``, ``embed``,
            ``project``, ``map_channels`` and ``predict_embedded``).
        conditioning: "reading" (the default of every bundled model: the cost follows the
            reading the result reports), "sentence" (the paper's protocol, paper models
            only), or None (the model's declared default).
        tile, margin, progress: tiled prediction (:func:`igprm.costs.tiling.predict_tiled`).
    """

    name = "model"

    def __init__(self, model: CostNetwork, conditioning: str | None = None, *, tile: int = DEFAULT_TILE,
                 margin: int = DEFAULT_MARGIN, progress: bool = False) -> None:
        self.model = model
        self.conditioning: Conditioning = conditioning_for(getattr(model, "data", None) or {}, conditioning)
        self.scale = model_scale(model)
        self.tile, self.margin, self.progress = tile, margin, progress

    def __repr__(self) -> str:
        return f"LearnedCost({self.model!r}, {self.conditioning.option!r})"

    def gate(self, request: Request | None) -> Verdict:
        if request is None:
            return Verdict()
        return gate(request)

    def vectors(self, requests: list[Request]) -> np.ndarray:
        """float32 (n, embed_dim) conditioning vectors of ``requests``."""
        return self.conditioning.vectors(self.model, requests)

    def cost(self, working: Grid, request: Request | None, resampling: Resampling | None = None) -> np.ndarray:
        if request is None:
            from igprm.errors import ParameterError

            raise ParameterError("a learned cost needs an instruction")
        from igprm.costs.memo import input_key, remembered

        vector = self.vectors([request])[0]
        channels = self.model.map_channels(working)
        key = input_key(self.model, channels[0], vector, self.tile, self.margin)
        return remembered(key, lambda: predict_tiled(
            self.model, working, vector, tile=self.tile, margin=self.margin, progress=self.progress,
            channels=channels))

    def interpretation(self, request: Request | None, verdict: Verdict | None = None) -> dict[str, Any] | None:
        """The reading, the intent the network was conditioned on (``intent``, with what it
        received: ``conditioned_on``), the conditioning option; for sentence-embedding
        networks also the embedding readout (``embedding_intent``, probabilities, nearest
        training sentence)."""
        if request is None:
            return None
        out: dict[str, Any] = {"text": request.text}
        if self.conditioning.embedding_readout:
            from igprm.understanding.api import interpret_with

            out.update(interpret_with(self.model.embedder, self.model.env, request.text).to_dict())
            out["embedding_intent"] = out.get("intent")
        out.update(self.conditioning.describe(self.model, request))
        out["reading"] = _reading_dict(request)
        out["conditioning"] = self.conditioning.option
        return out


class ExpertCost:
    """The building environment's exact rule of the reading (module docstring), at the
    building model's working scale (:data:`igprm.envs.building.SCALE_M`) unless given."""

    name = "expert"

    def __init__(self, scale: float | None = None) -> None:
        from igprm.envs.building import SCALE_M

        self.scale = SCALE_M if scale is None else float(scale)

    def gate(self, request: Request | None) -> Verdict:
        if request is None:
            from igprm.errors import ParameterError

            raise ParameterError("cost source 'expert' needs an instruction: the expert rule follows its reading")
        return gate(request)

    def cost(self, working: Grid, request: Request | None, resampling: Resampling | None = None) -> np.ndarray:
        from igprm.envs.building import building_cost

        assert request is not None  # gate() refuses a missing instruction
        return building_cost(working.occupancy, working.resolution, request.reading.fields(), working.layers)

    def interpretation(self, request: Request | None, verdict: Verdict | None = None) -> dict[str, Any] | None:
        if request is None:
            return None
        from igprm.reading.fields import reading_key

        return {"text": request.text, "intent": reading_key(request.reading.fields()),
                "reading": _reading_dict(request), "conditioning": "reading"}


class GivenCost:
    """A cost map given by the caller: float (H, W) in [0, 1] at the original map's
    resolution, taken to the working map by block maximum (or repetition)."""

    name = "cost map"
    scale = None

    def __init__(self, cost: np.ndarray) -> None:
        self.original = np.asarray(cost, dtype=np.float32)

    def gate(self, request: Request | None) -> Verdict:
        if request is not None:
            from igprm.errors import ParameterError

            raise ParameterError("give an instruction or a cost map, not both")
        return Verdict()

    def cost(self, working: Grid, request: Request | None, resampling: Resampling) -> np.ndarray:
        return cost_to_working(self.original, resampling)

    def interpretation(self, request: Request | None, verdict: Verdict | None = None) -> dict[str, Any] | None:
        return None
