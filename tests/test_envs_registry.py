"""The environment table: every row is complete, and the public names are views of it."""

from __future__ import annotations

import numpy as np
import pytest

from igprm.envs import ALL_ENVS, ENVIRONMENTS, ENVS, INTENTS, check_env, env_spec
from igprm.envs.base import expert_cost
from igprm.errors import DatasetError
from igprm.instructions.corpus import PAPER_INTENTS
from igprm.reading.fields import INTENT_READINGS


def test_public_names_are_views_of_the_table():
    assert ALL_ENVS == tuple(ENVIRONMENTS) == ("synthetic", "indoor", "building")
    assert ENVS == ("synthetic", "indoor")
    assert INTENTS == {name: spec.intents for name, spec in ENVIRONMENTS.items()}
    # the paper environments' intents are the corpora's labels and the readings' keys
    assert {e: INTENTS[e] for e in ENVS} == PAPER_INTENTS
    assert {e: tuple(INTENT_READINGS[e]) for e in ENVS} == PAPER_INTENTS


@pytest.mark.parametrize("env", ALL_ENVS)
def test_every_row_is_complete(env):
    spec = env_spec(env)
    assert spec.name == env and spec.intents and check_env(env) == env
    module = spec.module()
    for name in ("draw_scene", "expert_cost", "manifest_params"):
        assert callable(getattr(module, name)), f"{spec.generator} lacks {name}"
    assert isinstance(spec.manifest_params(), dict)
    assert spec.held_out == (spec.heldout_fraction > 0)
    if spec.held_out:
        assert spec.sources is not None  # held-out buildings come from source maps
    if spec.sources is None:
        with pytest.raises(DatasetError, match="crops no source maps"):
            spec.load_sources()
        assert spec.default_sources(None) is None


@pytest.mark.parametrize("env", ["synthetic", "building"])
def test_a_row_draws_scenes_and_costs(env):
    spec = env_spec(env)
    scene = spec.draw_scene(3)
    assert scene.env == env and set(scene.layers) <= set(spec.layers)
    cost = expert_cost(env, scene, spec.intents[0])
    assert cost.dtype == np.float32 and cost.shape == scene.shape


def test_building_samples_reading_keys_and_paper_envs_cycle():
    rng = np.random.default_rng(0)
    keys = env_spec("building").sample_intents(30, rng)
    assert len(keys) == 30 and set(keys) == set(INTENTS["building"])
    assert env_spec("synthetic").sample_intents(5, rng) is None


def test_unknown_environment():
    with pytest.raises(DatasetError, match="unknown environment 'mars'"):
        env_spec("mars")
    with pytest.raises(DatasetError, match="unknown environment"):
        check_env(3)  # type: ignore[arg-type]
