"""Items and clauses: a sentence's tokens grouped into known place names, grammar phrases
and lexicon words (:func:`items_of`), then cut into clauses (:func:`clauses_of`)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable, Sequence

from igprm.reading import grammar as g
from igprm.reading.lexicon import Entry, is_verb, lookup, stems
from igprm.reading.places import PlaceTable, match_at
from igprm.reading.tokens import PUNCT, Token


@dataclass
class Item:
    """One unit of a sentence: a place, a grammar cue, a field word, another word or punctuation."""

    kind: str            # "cue", "field", "place", "word", "punct"
    start: int           # token index range [start, end)
    end: int
    norm: str            # the normalised words joined by spaces
    cue: g.Cue | None = None
    entry: Entry | None = None
    place: str | None = None
    corrected: bool = False


def items_of(tokens: list[Token], table: PlaceTable | None) -> list[Item]:
    """The items of a sentence's tokens: known place names first (longest), then the
    longest grammar phrase, then lexicon words; route nouns are never field words."""
    words = [t.norm for t in tokens]
    out: list[Item] = []
    i = 0
    while i < len(tokens):
        tok = tokens[i]
        if tok.norm in PUNCT:
            out.append(Item("punct", i, i + 1, tok.norm))
            i += 1
            continue
        if table:
            hit = match_at(table, words, i)
            if hit is not None and all(w not in PUNCT for w in words[i:i + hit[1]]):
                out.append(Item("place", i, i + hit[1], " ".join(words[i:i + hit[1]]),
                                 place=hit[0]))
                i += hit[1]
                continue
        (n, cue), = _phrase_at(words, i)
        if cue is not None:
            text = " ".join(words[i:i + n])
            corrected = any(t.corrected for t in tokens[i:i + n])
            if cue.kind == "field":
                entry = Entry(cue.field or "", cue.value or "", cue.weight, "phrase")
                out.append(Item("field", i, i + n, text, entry=entry, corrected=corrected))
            else:
                out.append(Item("cue", i, i + n, text, cue=cue))
        else:
            found = None if tok.norm in g.STRUCTURE_WORDS else lookup(tok.norm)
            if found is not None:
                out.append(Item("field", i, i + 1, tok.norm, entry=found[1], corrected=tok.corrected))
            else:
                out.append(Item("word", i, i + 1, tok.norm))
        i += n
    return out


def _phrase_at(words: list[str], i: int) -> list[tuple[int, g.Cue | None]]:
    """[(length, cue)] of the longest grammar phrase at ``words[i]``, as typed or, failing
    that, with its first word inflected ("avoiding", "steering clear of"); [(1, None)] when
    there is none."""
    longest = min(g.MAX_PHRASE, len(words) - i)
    for n in range(longest, 0, -1):
        cue = g.PHRASES.get(tuple(words[i:i + n]))
        if cue is not None:
            return [(n, cue)]
    if words[i].isalpha():
        for n in range(longest, 0, -1):
            for base in stems(words[i])[1:]:
                cue = g.PHRASES.get((base, *words[i + 1:i + n]))
                if cue is not None and cue.kind != "field":
                    return [(n, cue)]
    return [(1, None)]


def _starts_clause(item: Item | None) -> bool:
    if item is None:
        return False
    if item.kind == "cue" and item.cue is not None and item.cue.kind in ("neg", "dismiss"):
        return True
    return item.norm.split()[0] in g.CLAUSE_STARTS


def _contrasts(before: list[Item], after: list[Item]) -> bool:
    """Whether "over"/"than" sets two values of one field against each other ("the little
    doorways over the more open ones")."""
    said = {c.entry.field for c in before if c.kind == "field" and c.entry is not None}
    for item in after:
        if item.kind == "field" and item.entry is not None:
            return item.entry.field in said & {"passage", "pace"}
        if item.norm not in g.DETERMINERS and item.norm not in ("more", "less", "much"):
            return False
    return False


def clauses_of(items: list[Item]) -> list[tuple[list[Item], bool]]:
    """(items, starts negated) per clause."""
    clauses: list[tuple[list[Item], bool]] = []
    current: list[Item] = []
    negated = False

    def close(next_negated: bool = False) -> None:
        nonlocal current, negated
        if current:
            clauses.append((current, negated))
        current, negated = [], next_negated

    for k, item in enumerate(items):
        nxt = items[k + 1] if k + 1 < len(items) else None
        if item.kind == "punct":
            prev = current[-1] if current else None
            if (item.norm == "," and prev is not None and nxt is not None
                    and prev.kind == "field" and nxt.kind == "field" and prev.entry and nxt.entry
                    and (prev.entry.field, prev.entry.value) == (nxt.entry.field, nxt.entry.value)):
                continue  # "tight, cramped gaps": one list of adjectives
            close()
            continue
        if item.kind == "cue" and item.cue is not None:
            if item.cue.kind == "boundary":
                close()
                continue
            if item.cue.kind == "contrast":
                close(True)
                continue
        if item.norm in ("and", "or", "and then", "plus") and _starts_clause(nxt):
            close()
            continue
        if item.norm in g.ORDER_STARTS and current and nxt is not None and (
                nxt.norm.endswith("ing") or nxt.norm in g.SUBJECTS):
            close()  # "go to the lobby after collecting the keys": a clause of its own, in time order
            current.append(item)
            continue
        if item.norm in ("by", "using") and nxt is not None and nxt.norm.endswith("ing"):
            close()  # "keep your distance from the walls by crossing at the widest points"
            continue
        if item.norm in ("over", "than", "beats", "beat", "trumps") and _contrasts(current, items[k + 1:k + 4]):
            close(True)
            continue
        current.append(item)
    close()
    return clauses


def clause_words(items: Sequence[Item], places: bool = True) -> list[str]:
    """The normalised words of a clause's items (multi-word items split), in order; without
    the words of known place names when ``places`` is False ("the loading dock" is no errand)."""
    return [w for it in items if places or it.kind != "place" for w in it.norm.split()]


def has_phrase(words: Sequence[str], phrases: Iterable[tuple[str, ...]]) -> bool:
    """Whether any of ``phrases`` (word tuples) occurs in ``words``."""
    words = tuple(words)
    return any(words[i:i + len(p)] == p for p in phrases for i in range(len(words) - len(p) + 1))


def has_cue(items: list[Item]) -> bool:
    return any(it.kind == "cue" and it.cue is not None and it.cue.kind != "skip" for it in items)


def imperative(items: list[Item]) -> bool:
    """Whether a clause is an instruction: its first word (after "please", "just", ...) is
    a verb of :data:`~igprm.reading.grammar.IMPERATIVES`."""
    for item in items:
        first = item.norm.split()[0]
        if first in g.LEAD_WORDS:
            continue
        if first in g.NOT_IMPERATIVE:
            return False
        return first in g.IMPERATIVES or (item.kind in ("word", "field") and is_verb(first))
    return False
