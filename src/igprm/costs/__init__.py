"""Sentence -> cost, with one owner: the sentence is read once into a :class:`Request`,
the one gate (:func:`gate`) decides whether it is planned, and a :class:`CostSource`
(learned network, expert rule or given cost map) turns it into a cost map that follows
exactly that reading.

    >>> from igprm.costs import LearnedCost, make_request  # doctest: +SKIP
    >>> request = make_request("stay out of the wide hall", regions=regions)
    >>> source = LearnedCost(CostModel.pretrained("building"))
    >>> verdict = source.gate(request)           # refuses, naming why
    >>> cost = source.cost(working_grid, request, resampling)

Layers: this package looks only down (reading, envs, embed, understanding, resample,
regions); the cost model (:mod:`igprm.model`) and the planner (:mod:`igprm.dropin`) call
it.
"""

from __future__ import annotations

from igprm.lazy import lazy_getattr

_LAZY = {
    "Request": "igprm.costs.request", "make_request": "igprm.costs.request",
    "Verdict": "igprm.costs.gating", "gate": "igprm.costs.gating", "read_clearly": "igprm.costs.gating",
    "PlaceRequest": "igprm.costs.places", "place_request": "igprm.costs.places",
    "Conditioning": "igprm.costs.conditioning", "ReadingCode": "igprm.costs.conditioning",
    "IntentPrototype": "igprm.costs.conditioning", "SentenceEmbedding": "igprm.costs.conditioning",
    "CONDITIONINGS": "igprm.costs.conditioning", "conditioning_for": "igprm.costs.conditioning",
    "CostSource": "igprm.costs.sources", "LearnedCost": "igprm.costs.sources",
    "ExpertCost": "igprm.costs.sources", "GivenCost": "igprm.costs.sources",
    "predict_tiled": "igprm.costs.tiling",
}
__getattr__ = lazy_getattr(__name__, _LAZY, globals())

__all__ = sorted(_LAZY)
