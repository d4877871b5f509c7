"""Reading-anchored conditioning for the paper's sentence-embedding models.

The paper's cost networks (synthetic, indoor) are conditioned on a sentence embedding, so
a sentence the encoder misreads ("Go by way of the cramped doorways" embedded near the
wide sentences) gets the cost map of the wrong intent. :class:`ReadingAnchoredModel`
conditions the same network on what the structured reader understood instead: each
sentence is read (:func:`igprm.reading.read`), mapped to the environment's intent
(:func:`igprm.understanding.ensemble.paper_intent`: the reading, with the embedding reader
deciding only fields the sentence leaves unsaid), and the network receives the embedding
of that intent's **prototype**: the seen training sentence closest to the mean embedding
of its intent's seen sentences (a real training input, so in distribution).

The paper's reproduction tables condition on the sentence itself (``conditioning
"sentence"``); the product conditions on the reading (``"reading"``), so that the cost map
follows the reading the result reports. docs/reading.md measures both.
"""

from __future__ import annotations

import logging
import threading
from typing import Any, Sequence

import numpy as np

from igprm.errors import ModelError

logger = logging.getLogger(__name__)

#: How a model is conditioned: on the sentence's own embedding (the paper) or on the
#: prototype of the intent its structured reading gives.
CONDITIONINGS: tuple[str, ...] = ("sentence", "reading")

_PROTOTYPES: dict[tuple[str, str, str], dict[str, str]] = {}
_LOCK = threading.Lock()


#: File beside a bundled adapter holding its environment's prototypes (written by
#: :func:`write_prototypes`; used when it records the model's embedder).
PROTOTYPES_FILE = "prototypes.json"


def compute_prototypes(model: Any, corpus: str = "paper") -> dict[str, str]:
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


def write_prototypes(model: Any, corpus: str = "paper") -> Any:
    """Write :func:`compute_prototypes` of a bundled paper model beside its adapter."""
    import json

    from igprm.support import atomic_write

    doc = {"embedder": str(model.embedder_name), "corpus": corpus, "prototypes": compute_prototypes(model, corpus)}
    return atomic_write(_bundled_prototypes(model.env), (json.dumps(doc, indent=2) + "\n").encode())


def prototypes(model: Any, corpus: str = "paper") -> dict[str, str]:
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


class ReadingAnchoredModel:
    """A paper cost model conditioned on the structured reading (module docstring).

    Everything but :meth:`embed` is the wrapped model's (``predict``, ``interpret``,
    ``env``, ``pixel_scale``, ``fingerprint``, ...).
    """

    def __init__(self, model: Any) -> None:
        env = getattr(model, "env", None)
        from igprm.reading.fields import INTENT_READINGS

        if env not in INTENT_READINGS:
            raise ModelError(f"reading-anchored conditioning needs a paper model (synthetic or indoor), "
                             f"got one of environment {env!r}")
        self.model = model
        self.conditioning = "reading"

    def __getattr__(self, name: str) -> Any:
        return getattr(self.__dict__["model"], name)

    def __repr__(self) -> str:
        return f"ReadingAnchoredModel({self.model!r})"

    def intents(self, texts: Sequence[str]) -> list[str]:
        """The paper intent each sentence is read as."""
        from igprm.reading import read
        from igprm.understanding.ensemble import paper_intent

        return [paper_intent(read(t), self.model.env)[0] for t in texts]

    def anchors(self, texts: Sequence[str]) -> list[str]:
        """The prototype sentence each sentence is conditioned on."""
        protos = prototypes(self.model)
        return [protos[i] for i in self.intents(texts)]

    def embed(self, texts: str | Sequence[str]) -> np.ndarray:
        """float32 (n, embed_dim): the wrapped model's embedding of each sentence's intent
        prototype (a str gives n = 1)."""
        from igprm.embed import check_instruction, check_instructions

        items = [check_instruction(texts)] if isinstance(texts, str) else check_instructions(texts)
        if not items:
            return np.zeros((0, self.model.embed_dim), dtype=np.float32)
        return np.asarray(self.model.embed(self.anchors(items)), dtype=np.float32)

    def predict(self, grid: Any, instruction: str) -> np.ndarray:
        """The wrapped model's cost map of ``grid`` under the prototype of ``instruction``."""
        from igprm.embed import check_instruction

        return self.model.predict(grid, self.anchors([check_instruction(instruction)])[0])

    def predict_batch(self, grids: Sequence[Any], instructions: Sequence[str]) -> list[np.ndarray]:
        """:meth:`predict` of each (grid, instruction) pair."""
        from igprm.embed import check_instructions

        if isinstance(instructions, str):
            raise ModelError("predict_batch takes a sequence of instructions, got one string; use predict")
        texts = check_instructions(instructions) if len(instructions) else []
        return self.model.predict_batch(grids, self.anchors(texts) if texts else [])


def condition(model: Any, conditioning: str) -> Any:
    """``model`` conditioned as asked: itself for "sentence" or for models that read the
    structured fields already (the building model), a :class:`ReadingAnchoredModel` for
    "reading" on a paper model."""
    if conditioning not in CONDITIONINGS:
        raise ModelError(f"unknown conditioning {conditioning!r}; expected one of {', '.join(CONDITIONINGS)}")
    if conditioning == "sentence" or isinstance(model, ReadingAnchoredModel):
        return model
    from igprm.reading.fields import INTENT_READINGS

    if getattr(model, "env", None) not in INTENT_READINGS:
        return model  # the building model (or a custom one) conditions itself
    return ReadingAnchoredModel(model)
