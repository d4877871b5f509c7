"""What a cost network is conditioned on, as types: one class per kind of conditioning.

A checkpoint's config (``data`` beside the weights) declares which conditionings it
supports (:func:`declared_conditionings`); each maps a :class:`~igprm.costs.request.Request`
to the network's conditioning vectors from the request's one reading:

========================  ==========================================================
:class:`ReadingCode`       the building model: the one-hot code of the reading's fields
                           (the training label path, ``embed_labels`` of its key)
:class:`IntentPrototype`   the paper models, product default ("reading"): the embedding
                           of the prototype sentence of the paper intent the reading
                           gives (:func:`igprm.understanding.ensemble.paper_intent`)
:class:`SentenceEmbedding` the paper's protocol ("sentence"): the sentence's own
                           embedding; chosen explicitly (evaluation's paper tables)
========================  ==========================================================

Options are named as users say them: ``"reading"`` (the default everywhere: the cost
follows the reading the result reports) and ``"sentence"``. A prototype is the seen
training sentence closest to the mean embedding of its intent's seen sentences (a real
training input, so in distribution), shipped beside each bundled adapter.
"""

from __future__ import annotations

import logging
import threading
from typing import Any, ClassVar, Mapping, Sequence

import numpy as np

from igprm.costs.network import CostNetwork
from igprm.costs.request import Request
from igprm.errors import ModelError

logger = logging.getLogger(__name__)

#: The conditioning options a caller may name, in the order of preference.
CONDITIONINGS: tuple[str, ...] = ("reading", "sentence")
#: File beside a bundled adapter holding its environment's prototypes.
PROTOTYPES_FILE = "prototypes.json"


class Conditioning:
    """How a network is conditioned (module docstring). Subclasses set :attr:`option` (the
    name callers use), :attr:`kind` (what the network receives) and
    :attr:`judges_relevance` (whether a sentence the reader finds nothing clear in is judged
    by the embedding relevance check before planning)."""

    option: ClassVar[str]
    kind: ClassVar[str]
    #: Whether the model's embedding readout (intent, nearest training sentence) says what
    #: the sentence embedding holds (the paper's models).
    embedding_readout: ClassVar[bool] = False

    def vectors(self, model: CostNetwork, requests: Sequence[Request]) -> np.ndarray:
        """float32 (n, embed_dim): the network's conditioning vector of each request."""
        raise NotImplementedError

    def describe(self, model: CostNetwork, request: Request) -> dict[str, Any]:
        """What the network understood: ``intent`` (and what it was conditioned on)."""
        raise NotImplementedError

    def __repr__(self) -> str:
        return f"{type(self).__name__}()"


class ReadingCode(Conditioning):
    """The reading's field code (the building model)."""

    option, kind = "reading", "code"

    def vectors(self, model: CostNetwork, requests: Sequence[Request]) -> np.ndarray:
        from igprm.embed.reading import field_codes

        if not requests:
            return np.zeros((0, model.embed_dim), dtype=np.float32)
        return np.asarray(model.project(field_codes([r.reading.fields() for r in requests])), dtype=np.float32)

    def describe(self, model: CostNetwork, request: Request) -> dict[str, Any]:
        from igprm.reading.fields import reading_key

        return {"intent": reading_key(request.reading.fields())}


class IntentPrototype(Conditioning):
    """The prototype sentence of the reading's paper intent (the paper models' default)."""

    option, kind = "reading", "prototype"
    embedding_readout = True

    def intents(self, model: CostNetwork, requests: Sequence[Request]) -> list[tuple[str, dict[str, float], str]]:
        """(intent, probabilities, source) of each request's reading."""
        from igprm.understanding.ensemble import paper_intent

        return [paper_intent(r.reading, model.env) for r in requests]

    def vectors(self, model: CostNetwork, requests: Sequence[Request]) -> np.ndarray:
        if not requests:
            return np.zeros((0, model.embed_dim), dtype=np.float32)
        protos = prototypes(model)
        return np.asarray(model.embed([protos[i] for i, _, _ in self.intents(model, requests)]), dtype=np.float32)

    def describe(self, model: CostNetwork, request: Request) -> dict[str, Any]:
        intent, probabilities, source = self.intents(model, [request])[0]
        return {"intent": intent, "probabilities": probabilities, "intent_source": source,
                "conditioned_on": prototypes(model)[intent]}


class SentenceEmbedding(Conditioning):
    """The sentence's own embedding (the paper's protocol)."""

    option, kind = "sentence", "sentence"
    embedding_readout = True

    def vectors(self, model: CostNetwork, requests: Sequence[Request]) -> np.ndarray:
        if not requests:
            return np.zeros((0, model.embed_dim), dtype=np.float32)
        return np.asarray(model.embed([r.text for r in requests]), dtype=np.float32)

    def describe(self, model: CostNetwork, request: Request) -> dict[str, Any]:
        return {"conditioned_on": request.text}


#: kind -> class (the names a checkpoint's config may declare).
KINDS: dict[str, type[Conditioning]] = {c.kind: c for c in (ReadingCode, IntentPrototype, SentenceEmbedding)}


def declared_conditionings(data: Mapping[str, Any]) -> dict[str, str]:
    """option -> kind a checkpoint supports, first the default: ``data["conditionings"]``
    when its config declares them, else from how it was trained (``data["condition"] ==
    "label"``: the reading code; a paper environment: the intent prototype, then the
    sentence; any other: the sentence)."""
    from igprm.reading.fields import INTENT_READINGS

    declared = data.get("conditionings")
    if declared:
        out = {str(k): str(v) for k, v in dict(declared).items()}
        bad = [f"{k}={v}" for k, v in out.items() if k not in CONDITIONINGS or v not in KINDS]
        if bad:
            raise ModelError(f"the model's config declares unknown conditionings {', '.join(bad)}; "
                             f"options {', '.join(CONDITIONINGS)}, kinds {', '.join(KINDS)}")
        return out
    if data.get("condition") == "label":
        return {"reading": "code"}
    if data.get("env") in INTENT_READINGS:
        return {"reading": "prototype", "sentence": "sentence"}
    return {"sentence": "sentence"}


def conditioning_for(data: Mapping[str, Any], option: str | None = None) -> Conditioning:
    """The :class:`Conditioning` of ``option`` ("reading", "sentence"; None: the model's
    default, its first declared) for a model whose config is ``data``.

    Raises:
        ModelError: an unknown option, or one the model does not support.
    """
    supported = declared_conditionings(data)
    if option is None:
        option = next(iter(supported))
    if option not in CONDITIONINGS:
        raise ModelError(f"unknown conditioning {option!r}; expected one of {', '.join(CONDITIONINGS)}")
    if option not in supported:
        raise ModelError(f"this model is not conditioned on the {option}; it supports "
                         f"{', '.join(supported)}")
    return KINDS[supported[option]]()


# ------------------------------------------------------------------ prototypes
_PROTOTYPES: dict[tuple[str, str, str], dict[str, str]] = {}
_LOCK = threading.Lock()


def compute_prototypes(model: CostNetwork, corpus: str = "paper") -> dict[str, str]:
    """Intent -> prototype sentence of ``model``'s environment: the seen sentence of
    ``corpus`` whose embedding (``model.embed``) is closest to its intent's mean embedding
    (ties: the first)."""
    from igprm.instructions.corpus import load_corpus

    out: dict[str, str] = {}
    for intent, texts in load_corpus(model.env, corpus).by_intent("seen").items():
        if not texts:
            raise ModelError(f"the {corpus} corpus of {model.env!r} has no seen sentence of intent {intent!r}")
        vecs = np.asarray(model.embed(list(texts)), dtype=np.float64)
        vecs /= np.linalg.norm(vecs, axis=1, keepdims=True).clip(1e-12)
        out[intent] = texts[int(np.argmax(vecs @ vecs.mean(axis=0)))]
    return out


def _bundled_prototypes(env: str) -> Any:
    from igprm.understanding.registry import bundled_dir

    return bundled_dir(env) / PROTOTYPES_FILE


def write_prototypes(model: CostNetwork, corpus: str = "paper") -> Any:
    """Write :func:`compute_prototypes` of a bundled paper model beside its adapter."""
    import json

    from igprm.support import atomic_write

    doc = {"embedder": str(model.embedder_name), "corpus": corpus, "prototypes": compute_prototypes(model, corpus)}
    return atomic_write(_bundled_prototypes(model.env), (json.dumps(doc, indent=2) + "\n").encode())


def prototypes(model: CostNetwork, corpus: str = "paper") -> dict[str, str]:
    """:func:`compute_prototypes` of ``model``, read from the file shipped beside the bundled
    adapter when it records the same embedder and corpus, else computed (once per
    embedder, environment, corpus and process)."""
    import json

    env = getattr(model, "env", None)
    name = str(getattr(model, "embedder_name", ""))
    key = (name, str(env), corpus)
    with _LOCK:
        if key in _PROTOTYPES:
            return _PROTOTYPES[key]
    out = None
    path = _bundled_prototypes(env)
    if path.is_file():
        doc = json.loads(path.read_text())
        if doc.get("embedder") == name and doc.get("corpus") == corpus:
            out = {str(k): str(v) for k, v in doc["prototypes"].items()}
    if out is None:
        out = compute_prototypes(model, corpus)
    with _LOCK:
        _PROTOTYPES.setdefault(key, out)
    logger.info("prototype sentences of %s: %s", env, out)
    return out
