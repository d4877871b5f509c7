"""Reading-anchored conditioning: the paper models see the prototype of the read intent."""

from __future__ import annotations

import numpy as np
import pytest

from igprm.errors import ModelError
from igprm.model.anchored import ReadingAnchoredModel, compute_prototypes, condition, prototypes
from igprm.model.resolve import resolve_model


@pytest.fixture(scope="module")
def synthetic():
    return resolve_model("synthetic")[0]


def test_shipped_prototypes_equal_a_fresh_computation(synthetic):
    shipped = prototypes(synthetic)
    assert set(shipped) == {"narrow", "wide", "shortest"}
    assert shipped == compute_prototypes(synthetic)


@pytest.mark.parametrize("text, intent", [
    ("Go by way of the cramped doorways", "narrow"),
    ("Move through the spacious doorways only", "wide"),
    ("Take the snug corridors", "narrow"),
    ("Under no circumstances should you pass through the spacious gaps.", "narrow"),
    ("we're late, go direct", "shortest"),
])
def test_a_sentence_is_conditioned_on_its_read_intent(synthetic, text, intent):
    anchored = condition(synthetic, "reading")
    protos = prototypes(synthetic)
    assert anchored.intents([text]) == [intent]
    assert np.allclose(anchored.embed(text), synthetic.embed(protos[intent]))
    occ = np.zeros((32, 32), dtype=bool)
    occ[16, 4:28] = True
    assert np.allclose(anchored.predict(occ, text), synthetic.predict(occ, protos[intent]), atol=1e-6)


def test_condition_leaves_sentence_conditioning_and_other_models_alone(synthetic):
    assert condition(synthetic, "sentence") is synthetic
    anchored = condition(synthetic, "reading")
    assert isinstance(anchored, ReadingAnchoredModel) and condition(anchored, "reading") is anchored
    assert anchored.fingerprint == synthetic.fingerprint and anchored.env == "synthetic"
    with pytest.raises(ModelError, match="unknown conditioning"):
        condition(synthetic, "vibes")
    with pytest.raises(ModelError, match="paper model"):
        ReadingAnchoredModel(type("M", (), {"env": "building"})())
