"""The reader's word knowledge: the field lexicon (seeds + WordNet, built by
tools/build_lexicon.py), the English word list that guards typo correction, word stems and
typo correction with rapidfuzz.

Nothing here needs NLTK or WordNet at run time: both data files ship in ``reading/data``.
"""

from __future__ import annotations

import gzip
import json
import logging
from collections import Counter
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
from typing import Iterable

from igprm.errors import IgprmError

logger = logging.getLogger(__name__)

#: Evidence weight multiplier for a word reached through a typo correction.
TYPO_FACTOR = 0.8


class LexiconError(IgprmError):
    """The packaged lexicon files are missing or malformed."""


@dataclass(frozen=True)
class Entry:
    """What one lexicon word says: ``field`` takes ``value``, with evidence ``weight``
    (1 = a hand-chosen seed); ``source`` is "seed" or "wordnet:<seed>"."""

    field: str
    value: str
    weight: float
    source: str


def _data(name: str):  # noqa: ANN202 (importlib Traversable)
    return resources.files("igprm.reading").joinpath("data", name)


@lru_cache(maxsize=1)
def lexicon() -> dict[str, Entry]:
    """word -> :class:`Entry` of the packaged lexicon (read once)."""
    try:
        raw = json.loads(_data("lexicon.json").read_text(encoding="utf-8"))
        return {w: Entry(f, v, float(wt), s) for w, (f, v, wt, s) in raw["words"].items()}
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise LexiconError(f"reading lexicon unreadable ({exc}); rebuild it with "
                           f"tools/build_lexicon.py") from None


def _words(name: str, what: str) -> list[str]:
    """The words of a shipped gzip word list (one a line, no inner spaces);
    :class:`LexiconError` naming ``what`` when it cannot be read."""
    try:
        text = gzip.decompress(_data(name).read_bytes()).decode("utf-8")
    except (OSError, ValueError) as exc:
        raise LexiconError(f"reading {what} unreadable ({exc}); rebuild it with "
                           f"tools/build_lexicon.py") from None
    # split on whitespace in C: the lines, stripped, without empty ones (a fresh plan reads
    # 114,000 words: 120 -> 50 -> 20 ms here)
    return text.split()


def _word_list(name: str, what: str) -> frozenset[str]:
    """The words of a shipped gzip word list as a set (see :func:`_words`)."""
    return frozenset(_words(name, what))


@lru_cache(maxsize=1)
def known_words() -> frozenset[str]:
    """Every single-word English lemma of WordNet plus function words, and the words of
    SCOWL's American and British English lists (Debian ``wamerican``/``wbritish``; their
    inflections and interjections, which WordNet lacks: "hurray", "fats"), read once. A
    token in it is never typo-corrected, so a real word never becomes a field word."""
    return frozenset(_words("known_words.txt.gz", "word list") + _words("scowl_words.txt.gz", "SCOWL word list"))


@lru_cache(maxsize=1)
def verbs() -> frozenset[str]:
    """Words whose most frequent WordNet sense is a verb (read once)."""
    return _word_list("verbs.txt.gz", "verb list")


def is_verb(word: str) -> bool:
    """Whether ``word`` (or a base form of it) is mostly a verb."""
    known = verbs()
    return any(s in known for s in stems(word))


def stems(word: str) -> list[str]:
    """Candidate base forms of a lower-case word, the word itself first: plural, -ly, -er,
    -est, -ing, -ed (with doubled consonants and dropped e restored): "tighter" -> [...,
    "tight"], "squeezing" -> [..., "squeeze"], "carefully" -> [..., "careful"]."""
    out = [word]

    def add(base: str) -> None:
        if len(base) >= 2 and base not in out:
            out.append(base)

    for suffix, repl in (("ies", "y"), ("es", ""), ("s", ""), ("ily", "y"), ("ly", ""),
                         ("ier", "y"), ("iest", "y"), ("ied", "y"), ("er", ""), ("est", ""),
                         ("ing", ""), ("ed", ""), ("er", "e"), ("est", "e"), ("ing", "e"),
                         ("ed", "e"), ("ness", "")):
        if word.endswith(suffix) and len(word) > len(suffix) + 2:
            base = word[: -len(suffix)] + repl
            add(base)
            if not repl and len(base) > 3 and base[-1] == base[-2]:  # bigger -> big
                add(base[:-1])
    return out


@lru_cache(maxsize=65536)
def is_known(word: str) -> bool:
    """Whether ``word`` (or a base form of it) is an English word."""
    known = known_words()
    return any(s in known for s in stems(word))


def lookup(word: str) -> tuple[str, Entry] | None:
    """(matched base form, entry) of ``word``: the word itself if it is in the lexicon, else
    its longest base form that is ("cares" -> "care", not "car"); None if none is."""
    lex = lexicon()
    if word in lex:
        return word, lex[word]
    found = sorted((s for s in stems(word)[1:] if s in lex), key=len, reverse=True)
    return (found[0], lex[found[0]]) if found else None


class Corrector:
    """Typo correction against a vocabulary with rapidfuzz (optimal string alignment
    distance: a swap of two neighbouring letters counts 1).

    A token is corrected only when it is not an English word itself (so "arrow" never
    becomes "narrow", nor "cart" "care"), has at least 4 letters (3 for a handful of
    function words: "teh" -> "the"), and lies within distance 1 of exactly one vocabulary
    word (2 for tokens of 8 letters or more); between several, the ones that hold every
    typed letter win ("nevr" -> "never", not "near"), and several left must mean the same."""

    SHORT = ("the", "and", "not", "but", "via", "fast", "slow")

    def __init__(self, vocabulary: Iterable[str]) -> None:
        self.vocabulary = tuple(sorted({v for v in vocabulary if v.isalpha() and len(v) >= 3}))
        self._cache: dict[str, str | None] = {}

    def correct(self, token: str) -> str | None:
        """The vocabulary word ``token`` is a typo of, or None."""
        if token in self._cache:
            return self._cache[token]
        result = self._correct(token)
        if len(self._cache) < 50_000:
            self._cache[token] = result
        return result

    def _correct(self, token: str) -> str | None:
        from rapidfuzz import process
        from rapidfuzz.distance import OSA

        if not token.isalpha() or is_known(token):
            return None
        if len(token) == 3:
            hits = [w for w in self.SHORT if len(w) == 3 and OSA.distance(token, w) <= 1
                    and sorted(w) == sorted(token)]
            return hits[0] if len(hits) == 1 else None
        if len(token) < 4:
            return None
        limit = 2 if len(token) >= 8 else 1
        found = process.extract(token, self.vocabulary, scorer=OSA.distance,
                                score_cutoff=limit, limit=3)
        if not found:
            return None
        best = min(score for _, score, _ in found)
        winners = sorted({w for w, score, _ in found if score == best})
        if len(winners) > 1:  # keep those holding every typed letter: "nevr" -> never, not near
            holding = [w for w in winners if not Counter(token) - Counter(w)]
            winners = holding or winners
        if len(winners) > 1:  # "widr": wide or wider, one meaning, so either will do
            meanings = {(e[1].field, e[1].value) if (e := lookup(w)) else w for w in winners}
            if len(meanings) != 1:
                return None
        if winners[0][0] != token[0] and best > 1:
            return None
        return winners[0]
