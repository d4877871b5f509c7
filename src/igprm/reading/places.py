"""Known place names and how a span of a sentence matches one.

``places`` may be None, a sequence of names, a mapping canonical name -> aliases, or an
object with ``place_names() -> {name: aliases}`` (what :func:`igprm.regions.load_regions`
returns). Matching ignores case, articles and plural endings, and forgives one wrong,
missing, extra or swapped letter in a word of five letters or more.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

from igprm.errors import InstructionError
from igprm.reading.grammar import DETERMINERS
from igprm.reading.lexicon import is_known

#: Longest place name, in words, that the reader looks for.
MAX_NAME_WORDS = 5


@dataclass(frozen=True)
class PlaceTable:
    """Known places: ``names`` in the caller's order and ``forms``, each alias as a tuple of
    normalised words mapped to its canonical name (``firsts`` indexes them by first word)."""

    names: tuple[str, ...]
    forms: dict[tuple[str, ...], str]
    firsts: dict[str, list[tuple[tuple[str, ...], str]]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for form, name in self.forms.items():
            self.firsts.setdefault(form[0], []).append((form, name))

    def __bool__(self) -> bool:
        return bool(self.names)

    def starting_with(self, word: str) -> list[tuple[tuple[str, ...], str]]:
        """(form, name) of the aliases whose first word ``word`` may be (exactly, or up to
        the typo :func:`word_matches` forgives)."""
        firsts = self.firsts
        said = _singular(word)
        keys = [said] if said in firsts else []
        if not keys and len(said) >= 4 and not is_known(said):
            from rapidfuzz import process
            from rapidfuzz.distance import OSA

            keys = [k for k, _, _ in process.extract(said, list(firsts), scorer=OSA.distance,
                                                      score_cutoff=1, limit=None)]
        return [pair for key in keys for pair in firsts[key]]


def _words(name: str) -> tuple[str, ...]:
    from igprm.reading.tokens import tokenize

    words = [t.norm for t in tokenize(name) if t.norm.isalnum()]
    while words and words[0] in DETERMINERS:
        words.pop(0)
    return tuple(_singular(w) for w in words)


def _singular(word: str) -> str:
    if len(word) > 3 and word.endswith("ies"):
        return word[:-3] + "y"
    if len(word) > 3 and word.endswith(("ches", "shes", "sses", "xes")):
        return word[:-2]
    if len(word) > 3 and word.endswith("s") and not word.endswith("ss"):
        return word[:-1]
    return word


def place_table(places: Any) -> PlaceTable | None:
    """A :class:`PlaceTable` of ``places`` (see the module docstring), None for None."""
    if places is None:
        return None
    if hasattr(places, "place_names") and callable(places.place_names):
        places = places.place_names()
    if isinstance(places, str):
        raise InstructionError("places must be a list of names or a mapping name -> aliases, "
                               "not a single string")
    if isinstance(places, Mapping):
        pairs = [(name, tuple(aliases or ())) for name, aliases in places.items()]
    elif isinstance(places, Sequence):
        pairs = [(name, ()) for name in places]
    else:
        raise InstructionError(f"places must be a list of names or a mapping name -> aliases, "
                               f"got {type(places).__name__}")
    names: list[str] = []
    forms: dict[tuple[str, ...], str] = {}
    for name, aliases in pairs:
        if not isinstance(name, str) or not name.strip():
            raise InstructionError(f"a place name must be a non-empty string, got {name!r}")
        if isinstance(aliases, str):
            aliases = (aliases,)
        names.append(name)
        for alias in (name, *aliases):
            if not isinstance(alias, str):
                raise InstructionError(f"aliases of place {name!r} must be strings, got {alias!r}")
            words = _words(alias)
            if words and len(words) <= MAX_NAME_WORDS:
                forms.setdefault(words, name)
    return PlaceTable(tuple(names), forms)


def word_matches(said: str, known: str) -> bool:
    """Whether the sentence word ``said`` is the place word ``known`` (singular forms), up to
    one typo in words of five letters or more that are not English words themselves."""
    said = _singular(said)
    if said == known:
        return True
    if len(known) < 5 or len(said) < 4 or is_known(said):
        return False
    from rapidfuzz.distance import OSA

    return OSA.distance(said, known) <= 1


def match_at(table: PlaceTable, words: Sequence[str], i: int) -> tuple[str, int] | None:
    """(canonical name, number of words) of the longest known name starting at ``words[i]``."""
    best: tuple[str, int] | None = None
    for form, name in table.starting_with(words[i]):
        n = len(form)
        if i + n <= len(words) and all(word_matches(words[i + k], form[k]) for k in range(n)):
            if best is None or n > best[1]:
                best = (name, n)
    return best
