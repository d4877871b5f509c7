"""The reader's learned layer: a fast clause classifier for everyday, implied speech.

One clause in (lower case, every mention of a known place replaced by ``PLACE``: "the PLACE
floor is still wet", "collect the parcel from PLACE on the way"), one :class:`ClauseGuess`
out: the most likely of :data:`LABELS`, its probability and every label's.

Labels:

* ``avoid_place``: the clause makes its PLACE one to stay out of (a state: wet floor, locked,
  being cleaned, an event in progress, crowded, under repair, fumes, closed; or said: "keep
  out of PLACE", "instead of PLACE");
* ``via_place``: an errand or stop makes PLACE a via point (collect, deliver, drop off, call
  in at, swing by, stop at, check on, go through, "then PLACE");
* ``place_ok``: a reversal or permission ("PLACE is open again", "you may go through PLACE"):
  understood, no constraint;
* ``relative_place`` (added): a place named by its relation to a known one ("the room next to
  PLACE is off limits"): the reader must refuse it by name, never map it to PLACE;
* ``wide``, ``narrow``: passage width, load implications included (a bulky load -> wide);
* ``careful``, ``rapid``: pace, loads (fragile, hot, spillable -> careful) and urgency ("the
  surgeon needs this now" -> rapid) included;
* ``wheeled``, ``legged``: the robot's kind;
* ``goal``: route talk that sets nothing ("then head to the goal", "go");
* ``unsupported``: a route-relevant constraint the planner cannot honour (keep to the left,
  take the lift, follow someone, wait or park, open doors, a time, be quiet or beep);
* ``offtopic``: not about the route (chit-chat, questions, facts, other tasks, route words
  in another sense: "fast food is unhealthy", "is PLACE open on sundays?");
* ``filler``: pleasantries and filler alone ("please", "thanks", "whenever you're ready").

The model: :func:`features` (word unigrams and bigrams with clause boundaries, skip-bigrams,
words in a negation's scope marked as such, character 3-5-grams within word boundaries, the
number of PLACE mentions), hashed with
``zlib.crc32`` into :data:`BUCKETS` buckets, each present feature weighted 1/sqrt(n); a
linear softmax over them (weights + bias) with a temperature fitted on held-out generated
data. Trained by ``tools/train_clause_model.py`` on the generated corpus
(:mod:`igprm.reading.training.clause_corpus`); weights in ``data/clause_model.npz``. numpy
and the standard library only.
"""

from __future__ import annotations

import math
import re
import threading
import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable

import numpy as np

from igprm.errors import InstructionError, ModelError

MODEL_PATH = Path(__file__).resolve().parent / "data" / "clause_model.npz"
#: The hashing space of :func:`features`.
BUCKETS = 1 << 18
#: The labels, in the model's column order (a loaded model must list the same).
LABELS: tuple[str, ...] = ("avoid_place", "via_place", "place_ok", "relative_place", "wide", "narrow",
                           "careful", "rapid", "wheeled", "legged", "goal", "unsupported", "offtopic",
                           "filler")
PLACE = "PLACE"
_TOKEN = re.compile(r"PLACE|[a-z0-9]+(?:'[a-z]+)?|[?]")
_APOSTROPHES = str.maketrans({"\u2019": "'", "\u2018": "'", "`": "'", "\u00b4": "'"})
_P = "<P>"
#: Words that turn the scope of the words after them (to the clause's end): each flips it,
#: so "no need to avoid" is back to plain. Words in scope also give ``n:`` features.
NEGATORS = frozenset({"not", "no", "never", "don't", "dont", "doesn't", "isn't", "aren't", "won't", "can't",
                      "cannot", "mustn't", "shouldn't", "wasn't", "avoid", "avoiding", "skip", "skipping",
                      "without", "nor", "bypass", "dodge", "shun", "instead", "rather", "except", "away",
                      "out", "clear", "nothing", "nobody", "anything", "anywhere", "neither"})


@dataclass(frozen=True)
class ClauseGuess:
    """The model's guess for one clause: ``label`` (one of :data:`LABELS`), its probability
    ``prob`` and ``probs`` (label -> probability, summing to 1)."""

    label: str
    prob: float
    probs: dict[str, float]


def words_of(clause: str) -> list[str]:
    """The words of a clause: ``PLACE`` kept as the place token, the rest lower-cased,
    apostrophes unified, "?" kept, other punctuation dropped."""
    text = clause.translate(_APOSTROPHES)
    text = re.sub(r"(?<![A-Za-z])PLACE(?![A-Za-z])", "\x00", text).lower().replace("\x00", "PLACE")
    return [_P if w == PLACE else w for w in _TOKEN.findall(text)]


def features(clause: str) -> list[int]:
    """The sorted, distinct hashed feature indices (in [0, :data:`BUCKETS`)) of one clause."""
    words = words_of(clause)
    seq = ["<s>", *words, "</s>"]
    feats = [f"w:{w}" for w in words]
    feats += [f"b:{a} {b}" for a, b in zip(seq, seq[1:])]
    feats += [f"s:{a} {b}" for a, b in zip(seq, seq[2:])]
    negated = False
    for w in words:
        if w in NEGATORS:
            negated = not negated
        elif negated:
            feats.append(f"n:{w}")
    for w in words:
        if w == _P or w == "?" or len(w) < 2:
            continue
        padded = f"<{w}>"
        for n in (3, 4, 5):
            feats += [f"c:{padded[i:i + n]}" for i in range(len(padded) - n + 1)]
    places = sum(1 for w in words if w == _P)
    feats.append(f"p:{min(places, 2)}")
    feats.append(f"n:{min(len(words), 12) // 3}")
    return sorted({zlib.crc32(f.encode("utf-8")) & (BUCKETS - 1) for f in feats})


class ClauseModel:
    """A loaded model: ``lookup`` (BUCKETS,) int32, the row of ``weights`` ((R, L) int8,
    times ``scale`` (L,) float32) holding a bucket's weights, or -1 for a bucket no training
    clause used; ``bias`` (L,); ``temperature`` (scores are divided by it before the softmax)."""

    def __init__(self, labels: tuple[str, ...], lookup: np.ndarray, weights: np.ndarray, scale: np.ndarray,
                 bias: np.ndarray, temperature: float) -> None:
        self.labels = labels
        self.lookup = lookup
        self.weights = weights
        self.scale = scale
        self.bias = bias
        self.temperature = temperature

    @classmethod
    def load(cls, path: Path | str = MODEL_PATH) -> "ClauseModel":
        """Read a model file written by ``tools/train_clause_model.py``: the used buckets
        (``rows``), their weights quantised to int8 with one scale per label (``q``,
        ``scale``), ``bias``, ``temperature``, ``labels``, ``buckets``. Raises ModelError
        naming the path when it is missing, corrupt or does not match this code."""
        path = Path(path)
        try:
            with np.load(path, allow_pickle=False) as z:
                labels = tuple(str(x) for x in z["labels"])
                buckets = int(z["buckets"])
                rows = z["rows"].astype(np.int64)
                q = z["q"]
                scale = z["scale"].astype(np.float32)
                bias = z["bias"].astype(np.float32)
                temperature = float(z["temperature"])
        except (OSError, KeyError, ValueError, TypeError, EOFError) as exc:
            raise ModelError(f"cannot read the clause model {path}: {exc}") from exc
        if labels != LABELS or buckets != BUCKETS or q.shape != (len(rows), len(labels)) \
                or bias.shape != (len(labels),) or not math.isfinite(temperature) or temperature <= 0 \
                or (len(rows) and (rows.min() < 0 or rows.max() >= buckets)):
            raise ModelError(f"the clause model {path} does not match this code (labels, buckets or shapes)")
        lookup = np.full(buckets, -1, dtype=np.int32)
        lookup[rows] = np.arange(len(rows), dtype=np.int32)
        return cls(labels, lookup, np.ascontiguousarray(q, dtype=np.int8), scale, bias, temperature)

    def logits(self, clause: str) -> np.ndarray:
        """The raw scores (L,) of one clause, before the temperature."""
        idx = features(clause)
        rows = self.lookup[idx]
        rows = rows[rows >= 0]
        total = self.weights[rows].sum(axis=0, dtype=np.int32)
        return total * (self.scale / math.sqrt(len(idx))) + self.bias

    def guess(self, clause: str) -> ClauseGuess:
        """The guess for one clause (see :func:`guess`)."""
        z = self.logits(clause) / self.temperature
        z = np.exp(z - z.max())
        p = z / z.sum()
        k = int(p.argmax())
        probs = {lab: float(v) for lab, v in zip(self.labels, p)}
        return ClauseGuess(self.labels[k], float(p[k]), probs)


_MODEL: ClauseModel | None = None
_LOCK = threading.Lock()


def model() -> ClauseModel:
    """The bundled model, loaded once (ModelError naming the file when it cannot be read)."""
    global _MODEL
    if _MODEL is None:
        with _LOCK:
            if _MODEL is None:
                _MODEL = ClauseModel.load(MODEL_PATH)
    return _MODEL


def _check(clause: object) -> str:
    if not isinstance(clause, str):
        raise InstructionError(f"a clause must be a string, got {type(clause).__name__}")
    return clause


def guess(clause: str) -> ClauseGuess:
    """The bundled model's guess for one clause (lower case, known places written
    ``PLACE``). Any string gets a guess (an empty one too); a non-string raises
    InstructionError."""
    return model().guess(_check(clause))


def guess_many(clauses: Iterable[str]) -> list[ClauseGuess]:
    """:func:`guess` for each clause, in order."""
    m = model()
    return [m.guess(_check(c)) for c in clauses]
