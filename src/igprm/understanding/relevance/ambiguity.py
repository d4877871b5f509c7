"""The ambiguity check: a sentence is cut into clauses, and it is ambiguous when two clauses
read as opposite intents while the whole sentence reads as neither (the package docstring
states the rule); and the choice of its two confidence settings."""

from __future__ import annotations

import re
from dataclasses import dataclass
from functools import lru_cache
from typing import Sequence

import numpy as np

from igprm.understanding.relevance.data import opposites
from igprm.understanding.relevance.space import _Space

#: Grids searched for the ambiguity settings.
CLAUSE_CONFIDENCES: tuple[float, ...] = (0.6, 0.7, 0.8, 0.9, 0.95, 0.97, 0.99)
WHOLE_CONFIDENCES: tuple[float, ...] = (0.8, 0.9, 0.95, 0.97, 0.98, 0.99, 0.995, 1.0)
#: Largest share of seen sentences the ambiguity settings may flag.
MAX_CLEAR_FLAGGED = 0.03

_CLAUSE_SPLIT = re.compile(
    r"[,;:.!?\u2026]+|\b(?:but|and|or|yet|while|though|although|whereas|however|then)\b", re.I)
#: Generic words for a robot; with :data:`igprm.instructions.corpus.ROBOT_WORDS` they make up
#: the words that name the robot rather than say how it should move.
_GENERIC_ROBOT = (r"robot\w*", r"bots?")


@lru_cache(maxsize=1)
def _robot_words() -> re.Pattern[str]:
    from igprm.instructions.corpus import ROBOT_WORDS

    words = [w for kind in ROBOT_WORDS.values() for w in kind] + list(_GENERIC_ROBOT)
    return re.compile(r"\b(?:" + "|".join(words) + r")\b")


def _names_only_the_robot(piece: str) -> bool:
    """Whether ``piece`` names the robot and has fewer than two other words ("robot dog",
    "okay hexapod"): it says who moves, not how, and a reader reads such a piece as the
    robot's usual manner."""
    from igprm.instructions.corpus import normalise

    words = normalise(piece).split()
    rest = _robot_words().sub(" ", " ".join(words)).split()
    return len(rest) < len(words) and len(rest) < 2


def clauses(text: str) -> list[str]:
    """The clauses of ``text`` that are read on their own for the ambiguity check: pieces
    between punctuation and conjunctions, without a negation cue (a negated fragment read
    alone flips its meaning), that do not merely name the robot; a one-word piece
    ("slowly", "quick") is a clause."""
    from igprm.instructions.corpus import has_negation_cue

    pieces = (p.strip() for p in _CLAUSE_SPLIT.split(text))
    return [p for p in pieces if p.split() and not has_negation_cue(p) and not _names_only_the_robot(p)]


def _side_probabilities(env: str, intents: Sequence[str], probs: np.ndarray) -> np.ndarray:
    """float (n, axes, 2): per sentence and axis the summed probability of each side."""
    probs = np.asarray(probs, float)
    out = np.zeros((len(probs), len(opposites(env)), 2))
    for k, sides in enumerate(opposites(env)):
        for s, side in enumerate(sides):
            out[:, k, s] = probs[:, [intents.index(i) for i in side]].sum(axis=1)
    return out


@dataclass(frozen=True)
class _Ambiguity:
    """Per sentence: whole-sentence side probabilities (n, axes, 2), the best clause
    probability of each side (n, axes, 2) and the clause giving it (n, axes, 2), "" if none."""

    whole: np.ndarray
    clause: np.ndarray
    which: np.ndarray

    def flags(self, clause_conf: float, whole_conf: float) -> np.ndarray:
        conflict = self.clause.min(axis=2) >= clause_conf
        undecided = self.whole.max(axis=2) <= whole_conf
        return (conflict & undecided).any(axis=1)


def _ambiguity(space: _Space, texts: Sequence[str], whole_probs: np.ndarray) -> _Ambiguity:
    """Ambiguity features of ``texts`` given their whole-sentence probabilities (n, k)."""
    reader = space.reader
    env, intents = reader.env, list(reader.intents)
    whole = _side_probabilities(env, intents, whole_probs)
    parts = [clauses(t) for t in texts]
    flat = [p for ps in parts for p in ps if len(ps) >= 2]
    clause = np.zeros_like(whole)
    which = np.full(whole.shape, "", dtype=object)
    if flat:
        vecs = np.asarray(space.embedder.embed(flat), dtype=np.float32)
        sides = _side_probabilities(env, intents, reader.probabilities(vecs))
        k = 0
        for i, ps in enumerate(parts):
            if len(ps) < 2:
                continue
            block = sides[k:k + len(ps)]
            best = block.argmax(axis=0)  # (axes, 2)
            clause[i] = block.max(axis=0)
            for ax in range(best.shape[0]):
                for s in range(2):
                    which[i, ax, s] = ps[int(best[ax, s])]
            k += len(ps)
    return _Ambiguity(whole, clause, which)


def _choose_ambiguity(amb: _Ambiguity, clear: _Ambiguity) -> tuple[float, float]:
    """(clause confidence, whole confidence) with the highest recall on the ambiguous
    sentences among the settings that flag at most :data:`MAX_CLEAR_FLAGGED` of the clear
    ones; ties (and no feasible setting) go to the fewest clear sentences flagged."""
    best: tuple[float, float, float, float] | None = None  # (-feasible recall, flagged, c, w)
    for c in sorted(CLAUSE_CONFIDENCES, reverse=True):
        for w in sorted(WHOLE_CONFIDENCES):
            flagged = float(clear.flags(c, w).mean())
            recall = float(amb.flags(c, w).mean()) if flagged <= MAX_CLEAR_FLAGGED else 0.0
            key = (-recall, flagged, c, w)
            if best is None or key[:2] < best[:2]:
                best = key
    assert best is not None
    return best[2], best[3]
