"""The "understood as" readout: which intent a sentence was read as, with what probability
per intent, and the nearest training sentence.

A :class:`Reader` is a multinomial logistic regression (fitted with scikit-learn) over the
sentence embeddings of one environment's seen sentences, together with those embeddings for
the nearest-sentence lookup. It reads with numpy only (no scikit-learn, no torch at run
time), and uses the same embedder as the cost network, named by ``embedder_name``.
"""

from __future__ import annotations

import io
import json
import logging
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from igprm.arraycheck import check_plain_array
from igprm.envs import INTENTS, check_env
from igprm.errors import InstructionError, ModelError, ParameterError
from igprm.instructions.text import check_instruction, check_instructions

logger = logging.getLogger(__name__)

READER_FORMAT = 1
_META_KEY = "__meta__"
#: Inverse regularisation strength of the logistic regression (chosen on a held-out part of
#: the seen split, see docs/instructions.md).
DEFAULT_C = 1.0


@dataclass(frozen=True)
class Interpretation:
    """How one instruction was understood.

    Attributes:
        text: the instruction (surrounding whitespace removed).
        intent: the most probable intent.
        probabilities: probability per intent (sums to 1), in the environment's order.
        nearest: the training sentence closest to ``text`` (cosine of embeddings).
        nearest_intent: that sentence's intent.
        similarity: their cosine similarity in [-1, 1].
        env: the environment.
        embedder: name of the embedder (the cost network's).
    """

    text: str
    intent: str
    probabilities: dict[str, float]
    nearest: str
    nearest_intent: str
    similarity: float
    env: str
    embedder: str

    @property
    def confidence(self) -> float:
        """Probability of the understood intent."""
        return self.probabilities[self.intent]

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-able dict (floats rounded to 4 digits)."""
        return {"text": self.text, "intent": self.intent,
                "probabilities": {k: round(float(v), 4) for k, v in self.probabilities.items()},
                "nearest": self.nearest, "nearest_intent": self.nearest_intent,
                "similarity": round(float(self.similarity), 4), "env": self.env,
                "embedder": self.embedder}


def softmax(logits: np.ndarray) -> np.ndarray:
    """Row-wise softmax of float (n, k)."""
    shifted = logits - logits.max(axis=1, keepdims=True)
    e = np.exp(shifted)
    return e / e.sum(axis=1, keepdims=True)


@dataclass
class Reader:
    """Intent readout over sentence embeddings.

    Attributes:
        env: environment; ``intents`` are its intents in order.
        embedder_name: the registered name of the embedder whose vectors it reads.
        coef: float32 (k, D) logistic-regression weights; ``intercept`` float32 (k,).
        texts: the training sentences; ``labels`` their intents.
        vectors: float32 (n, D) unit embeddings of ``texts``.
        info: how it was fitted (corpus, C, training accuracy, ...).
    """

    env: str
    intents: tuple[str, ...]
    embedder_name: str
    coef: np.ndarray
    intercept: np.ndarray
    texts: tuple[str, ...]
    labels: tuple[str, ...]
    vectors: np.ndarray
    info: dict[str, Any] = field(default_factory=dict)
    _embedder: Any = field(default=None, repr=False, compare=False)

    # ---------------------------------------------------------------- fitting
    @classmethod
    def fit(cls, env: str, embedder: Any, *, corpus: str = "extended",
            sentences: Sequence[tuple[str, str]] | None = None, C: float = DEFAULT_C) -> "Reader":
        """Fit on the seen split of ``corpus`` (or on ``sentences``, (text, intent) pairs).

        Args:
            env: "synthetic" or "indoor".
            embedder: an embedder object (``name``, ``dim``, ``embed``) or a registered name.
            C: inverse L2 strength of scikit-learn's ``LogisticRegression``.
        """
        from sklearn.linear_model import LogisticRegression

        from igprm.instructions import load_corpus

        check_env(env)
        if not isinstance(C, (int, float)) or isinstance(C, bool) or not C > 0:
            raise ParameterError(f"C must be a positive number, got {C!r}")
        embedder = _resolve_embedder(embedder)
        if sentences is None:
            sentences = [(s.text, s.intent) for s in load_corpus(env, corpus).split("seen")]
            source = {"corpus": corpus, "split": "seen"}
        else:
            source = {"corpus": "custom"}
        texts = [t for t, _ in sentences]
        labels = [i for _, i in sentences]
        intents = INTENTS[env]
        missing = [k for k in intents if k not in labels]
        unknown = sorted(set(labels) - set(intents))
        if unknown or missing:
            raise ParameterError(f"reader training sentences must cover exactly the intents "
                                 f"{', '.join(intents)}; unknown {unknown}, missing {missing}")
        vectors = np.asarray(embedder.embed(texts), dtype=np.float32)
        y = np.array([intents.index(i) for i in labels])
        clf = LogisticRegression(C=float(C), max_iter=5000).fit(vectors, y)
        coef = np.asarray(clf.coef_, dtype=np.float32)
        intercept = np.asarray(clf.intercept_, dtype=np.float32)
        if coef.shape[0] == 1:  # binary case: scikit-learn keeps one row
            coef = np.concatenate([-coef / 2, coef / 2])
            intercept = np.concatenate([-intercept / 2, intercept / 2])
        reader = cls(env, tuple(intents), str(embedder.name), coef, intercept, tuple(texts),
                     tuple(labels), vectors, {**source, "C": float(C), "n": len(texts)},
                     _embedder=embedder)
        reader.info["train_accuracy"] = round(float(np.mean(
            reader.probabilities(vectors).argmax(1) == y)), 4)
        return reader

    # ---------------------------------------------------------------- reading
    @property
    def embedder(self) -> Any:
        """The embedder (resolved by name on first use)."""
        if self._embedder is None:
            self._embedder = _resolve_embedder(self.embedder_name)
        return self._embedder

    def probabilities(self, vectors: np.ndarray) -> np.ndarray:
        """float64 (n, k) probability per intent of embeddings float (n, D)."""
        x = np.asarray(vectors, dtype=np.float32)
        if x.ndim != 2 or x.shape[1] != self.coef.shape[1]:
            raise ModelError(f"reader expects embeddings of shape (n, {self.coef.shape[1]}), "
                             f"got {x.shape}")
        return softmax(x.astype(np.float64) @ self.coef.T.astype(np.float64) + self.intercept)

    def nearest(self, vectors: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(index (n,), cosine (n,)) of the closest training sentence of each embedding."""
        sims = np.asarray(vectors, dtype=np.float32) @ self.vectors.T
        index = sims.argmax(axis=1)
        return index, sims[np.arange(len(index)), index]

    def read_vectors(self, texts: Sequence[str], vectors: np.ndarray) -> list[Interpretation]:
        """Interpretations of already embedded ``texts`` (float (n, D))."""
        probs = self.probabilities(vectors)
        index, cosine = self.nearest(vectors)
        out = []
        for text, p, i, c in zip(texts, probs, index, cosine):
            out.append(Interpretation(text, self.intents[int(p.argmax())],
                                      {k: float(v) for k, v in zip(self.intents, p)},
                                      self.texts[int(i)], self.labels[int(i)],
                                      float(np.clip(c, -1.0, 1.0)), self.env, self.embedder_name))
        return out

    def read(self, texts: Sequence[str]) -> list[Interpretation]:
        """Interpretations of ``texts`` (each checked: a non-empty string of at most
        :data:`igprm.embed.MAX_INSTRUCTION_CHARS` characters)."""
        checked = check_instructions(texts)
        if not checked:
            raise InstructionError("no instructions to interpret")
        return self.read_vectors(checked, self.embedder.embed(checked))

    def read_one(self, text: str) -> Interpretation:
        """The interpretation of one instruction."""
        return self.read([check_instruction(text)])[0]

    # ---------------------------------------------------------------- files
    def save(self, path: str | Path) -> Path:
        """Write as one ``.npz`` (arrays plus JSON settings and sentences)."""
        out = Path(path)
        out.parent.mkdir(parents=True, exist_ok=True)
        meta = {"format": READER_FORMAT, "env": self.env, "intents": list(self.intents),
                "embedder": self.embedder_name, "texts": list(self.texts),
                "labels": list(self.labels), "info": self.info}
        buffer = io.BytesIO()
        np.savez_compressed(buffer, **{_META_KEY: np.frombuffer(json.dumps(meta).encode(), np.uint8),
                                       "coef": self.coef, "intercept": self.intercept,
                                       "vectors": self.vectors.astype(np.float32)})
        tmp = out.with_name(f".{out.name}.tmp")
        tmp.write_bytes(buffer.getvalue())
        tmp.replace(out)
        return out

    @classmethod
    def load(cls, path: str | Path, embedder: Any | None = None) -> "Reader":
        """Read a file written by :meth:`save`; ``embedder`` (optional) must have the
        reader's embedder name."""
        src = Path(path)
        label = f"reader {str(src)!r}"
        try:
            with np.load(src, allow_pickle=False) as data:
                meta = json.loads(data[_META_KEY].tobytes().decode())
                coef, intercept, vectors = (np.array(data[k]) for k in ("coef", "intercept", "vectors"))
        except FileNotFoundError:
            raise ModelError(f"{label} does not exist") from None
        except (OSError, ValueError, KeyError) as exc:
            raise ModelError(f"{label} is not an igprm reader file ({exc})") from exc
        for key, arr in (("coef", coef), ("intercept", intercept), ("vectors", vectors)):
            check_plain_array(arr.dtype, arr.shape, f"{label}: array {key!r}", ModelError)
        if meta.get("format") != READER_FORMAT:
            raise ModelError(f"{label} has format {meta.get('format')!r}; expected {READER_FORMAT}")
        try:
            reader = cls(str(meta["env"]), tuple(meta["intents"]), str(meta["embedder"]),
                         coef.astype(np.float32), intercept.astype(np.float32),
                         tuple(meta["texts"]), tuple(meta["labels"]), vectors.astype(np.float32),
                         dict(meta.get("info", {})))
        except (KeyError, TypeError) as exc:
            raise ModelError(f"{label} lacks {exc}") from exc
        k, d = reader.coef.shape
        if (k != len(reader.intents) or reader.intercept.shape != (k,)
                or reader.vectors.shape != (len(reader.texts), d) or len(reader.labels) != len(reader.texts)):
            raise ModelError(f"{label} has inconsistent array shapes")
        if embedder is not None:
            if str(embedder.name) != reader.embedder_name:
                raise ModelError(f"{label} reads embeddings of {reader.embedder_name!r}, "
                                 f"not {embedder.name!r}")
            reader._embedder = embedder
        return reader


def _resolve_embedder(embedder: Any) -> Any:
    if isinstance(embedder, str):
        from igprm.embed import get_embedder

        return get_embedder(embedder)
    if not all(hasattr(embedder, a) for a in ("name", "dim", "embed")):
        raise ParameterError("embedder must be a registered name or an object with name, dim and embed")
    return embedder
