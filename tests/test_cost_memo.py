"""The per-process store of predicted cost maps (igprm.costs.memo): a network's output is
computed once per input and conditioning vector, and a kept map is the one a fresh
prediction gives."""

from __future__ import annotations

import numpy as np
import pytest

from igprm.costs import LearnedCost, make_request
from igprm.costs import memo
from igprm.grid import Grid
from igprm.model.resolve import resolve_model


class Counting:
    """A bundled model whose predictions are counted (the rest, its fingerprint too, passes
    through)."""

    def __init__(self, model):
        self._model, self.calls = model, 0

    def __getattr__(self, name):
        return getattr(self._model, name)

    def predict_embedded(self, maps, embeddings):
        self.calls += 1
        return self._model.predict_embedded(maps, embeddings)


@pytest.fixture()
def counting():
    memo.forget()
    model, _ = resolve_model("building")
    yield Counting(model)
    memo.forget()


def _grid(seed: int, shape=(64, 80)) -> Grid:
    occ = np.random.default_rng(seed).random(shape) < 0.15
    return Grid(occ, 0.1)


def test_sentences_read_alike_share_one_prediction(counting):
    source, grid = LearnedCost(counting), _grid(0)
    first = source.cost(grid, make_request("move carefully"))
    again = source.cost(grid, make_request("go carefully please"))
    assert counting.calls == 1
    np.testing.assert_array_equal(first, again)
    source.cost(grid, make_request("hurry up"))                  # another reading: predicted
    assert counting.calls == 2
    source.cost(_grid(1), make_request("move carefully"))        # another map: predicted
    assert counting.calls == 3


def test_a_kept_prediction_equals_a_fresh_one_and_is_the_callers_copy(counting):
    source, grid = LearnedCost(counting), _grid(2)
    kept = source.cost(grid, make_request("take the wide corridors"))
    kept[:] = 0.5                                                # the caller's copy
    again = source.cost(grid, make_request("take the wide corridors"))
    memo.forget()
    fresh = source.cost(grid, make_request("take the wide corridors"))
    assert counting.calls == 2
    np.testing.assert_array_equal(again, fresh)
    assert not np.all(again == 0.5)


def test_the_store_is_bounded(counting, monkeypatch):
    source = LearnedCost(counting)
    one = source.cost(_grid(3), make_request("move carefully"))
    monkeypatch.setattr(memo._kept, "max_bytes", int(one.nbytes * 2.5))
    for seed in (4, 5, 6):
        source.cost(_grid(seed), make_request("move carefully"))
    calls = counting.calls
    source.cost(_grid(3), make_request("move carefully"))        # the oldest was dropped
    assert counting.calls == calls + 1
    source.cost(_grid(6), make_request("move carefully"))        # the newest is kept
    assert counting.calls == calls + 1


def test_a_network_without_a_fingerprint_is_predicted_every_time(counting):
    class Bare(Counting):
        fingerprint = None

    bare = Bare(counting._model)
    source, grid = LearnedCost(bare), _grid(7)
    source.cost(grid, make_request("move carefully"))
    source.cost(grid, make_request("move carefully"))
    assert bare.calls == 2
