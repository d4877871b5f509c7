"""The environments, in one table: :data:`ENVIRONMENTS` (name -> :class:`EnvSpec`).

Everything that differs between environments is a field of its row: the intents, the
generator module (scenes, expert costs, manifest constants), the source maps it crops and
how they load, the layers its instances carry, whether it is one of the paper's
environments (instruction corpora, an intent reader, a relevance calibration), how many
test instances come from held-out buildings, and whether its intents are structured-reading
keys. Code elsewhere asks the row (``env_spec(env).layers``), never the name.

A generator module provides ``draw_scene(seed, maps, *, intent, plans) -> Scene``,
``expert_cost(scene, intent) -> float32 (H, W)`` and ``manifest_params() -> dict``. The table
names modules and loaders as ``"module"`` / ``"module:function"`` strings, imported on first
use (as :data:`igprm.embed.BUILTIN_EMBEDDERS` does), so importing :mod:`igprm.envs` stays
light and the generators, which build :class:`igprm.envs.base.Scene` objects, sit above it.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from types import ModuleType
from typing import Any, Mapping

from igprm.errors import DatasetError
from igprm.instructions.corpus import PAPER_INTENTS
from igprm.reading.fields import all_reading_keys


@dataclass(frozen=True)
class EnvSpec:
    """One environment.

    Attributes:
        name: the environment's name (``Scene.env``, dataset manifests, ``--env``).
        intents: its intents, in their fixed order.
        generator: the module drawing its scenes and expert costs (see the module docstring).
        title: a title for figures.
        paper: one of the paper's environments: it has instruction corpora, an intent
            reader and a relevance calibration (:data:`igprm.envs.ENVS`).
        layers: the named float32 layers its instances carry (dataset ``layer_names``).
        sources: ``"module:function"`` loading its source maps (``folder=None`` -> the
            bundled maps) as :class:`igprm.envs.indoor.SourceMap`; None: it crops no map.
        needs_sources: scenes need source maps (None loads the bundled ones); otherwise
            None means procedural maps only.
        heldout_fraction: share of test instances drawn from held-out buildings (0: none).
        reading_keys: its intents are structured-reading keys (``"wide+careful"``): sentences
            come from the reading corpora, a key without one is its own sentence, and the
            evaluation reports the reading sets.
        intent_sampler: ``"module:function"`` ``(n, rng) -> [intent, ...]`` drawing a split's
            intents; None: the intents cycled evenly, then shuffled.
    """

    name: str
    intents: tuple[str, ...]
    generator: str
    title: str = ""
    paper: bool = False
    layers: tuple[str, ...] = ()
    sources: str | None = None
    needs_sources: bool = False
    heldout_fraction: float = 0.0
    reading_keys: bool = False
    intent_sampler: str | None = None

    @property
    def held_out(self) -> bool:
        """Whether some test instances come from held-out buildings (tag ``unseen_building``)."""
        return self.heldout_fraction > 0

    def module(self) -> ModuleType:
        """The generator module (imported on first use)."""
        return importlib.import_module(self.generator)

    def draw_scene(self, seed: int, maps: Any = None, *, intent: str | None = None, plans: bool = True) -> Any:
        """A random :class:`~igprm.envs.base.Scene` from ``seed``: ``maps`` as
        :meth:`default_sources` gives them; ``intent`` for environments whose start and goal
        depend on it (None: the plain scene); ``plans``: procedural maps allowed."""
        return self.module().draw_scene(seed, maps, intent=intent, plans=plans)

    def expert_cost(self, scene: Any, intent: str) -> Any:
        """The expert cost of ``scene`` under ``intent``: float32 (H, W) in {0, 1}."""
        return self.module().expert_cost(scene, intent)

    def manifest_params(self) -> dict[str, Any]:
        """The generator constants a dataset manifest records."""
        return self.module().manifest_params()

    def load_sources(self, folder: Any = None) -> list[Any]:
        """Its source maps from ``folder`` (None: the bundled maps); :class:`DatasetError`
        for an environment that crops no map."""
        if self.sources is None:
            raise DatasetError(f"environment {self.name!r} crops no source maps")
        return _resolve(self.sources)(folder)

    def default_sources(self, maps: Any) -> Any:
        """``maps``, or the bundled source maps when it is None and scenes need them."""
        return self.load_sources() if maps is None and self.needs_sources else maps

    def sample_intents(self, n: int, rng: Any) -> list[str] | None:
        """``n`` intents drawn by :attr:`intent_sampler`, or None when the intents are cycled."""
        return None if self.intent_sampler is None else list(_resolve(self.intent_sampler)(n, rng))


def _resolve(target: str) -> Any:
    module, _, attr = target.partition(":")
    return getattr(importlib.import_module(module), attr)


#: Every environment, in the order ``--env`` lists them.
ENVIRONMENTS: Mapping[str, EnvSpec] = {spec.name: spec for spec in (
    EnvSpec("synthetic", PAPER_INTENTS["synthetic"], "igprm.envs.synthetic", title="Synthetic", paper=True),
    EnvSpec("indoor", PAPER_INTENTS["indoor"], "igprm.envs.indoor", title="Indoor (real buildings)", paper=True,
            layers=("step_height",), sources="igprm.envs.indoor:load_source_maps", needs_sources=True,
            heldout_fraction=0.25),
    # the building environment's "intents" are the 27 reading keys ("wide+careful", "none", ...)
    EnvSpec("building", all_reading_keys(), "igprm.envs.building", title="building", layers=("step_height",),
            sources="igprm.envs.building:load_building_maps", heldout_fraction=0.5, reading_keys=True,
            intent_sampler="igprm.envs.building:sample_keys"),
)}


def env_spec(env: str) -> EnvSpec:
    """The row of ``env``; :class:`DatasetError` for an unknown name."""
    spec = ENVIRONMENTS.get(env) if isinstance(env, str) else None
    if spec is None:
        raise DatasetError(f"unknown environment {env!r}; expected one of {', '.join(ENVIRONMENTS)}")
    return spec
