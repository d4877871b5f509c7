"""Tokens of a sentence for the reader: lower case, contractions expanded, typos corrected,
each with its character span in the original text."""

from __future__ import annotations

import re
from dataclasses import dataclass
from functools import lru_cache

from igprm.reading import grammar
from igprm.reading.lexicon import Corrector, lexicon, stems

_APOSTROPHES = "\u2019\u2018`\u00b4"
#: Words, decimal numbers ("0.3", "1,5") and unit fractions ("m/s", "km/h") as one token each, then
#: clause punctuation.
_WORD = re.compile(r"\d+(?:[.,]\d+)+|[a-z]{1,3}/[a-z]{1,3}\b|[a-z0-9]+(?:'[a-z]+)?|[,;.!?:()\[\]/]|[\u2014\u2013]| - ")
#: Contractions whose stem changes; other "Xn't" become "X not".
_IRREGULAR = {"won't": ("will", "not"), "can't": ("can", "not"), "shan't": ("shall", "not"),
              "ain't": ("is", "not")}
#: Contractions typed without the apostrophe (the ones that are not English words).
_BARE = {"dont": ("do", "not"), "doesnt": ("does", "not"), "didnt": ("did", "not"),
         "isnt": ("is", "not"), "arent": ("are", "not"), "wasnt": ("was", "not"),
         "werent": ("were", "not"), "shouldnt": ("should", "not"), "wouldnt": ("would", "not"),
         "couldnt": ("could", "not"), "mustnt": ("must", "not"), "havent": ("have", "not"),
         "hasnt": ("has", "not"), "neednt": ("need", "not"), "cannot": ("can", "not")}
PUNCT = frozenset(",;.!?:()[]/\u2014\u2013-")


@dataclass(frozen=True)
class Token:
    """One word (or punctuation mark) of a sentence: ``norm`` is its normalised, corrected
    form, ``raw`` the text as typed, ``start``/``end`` its character span."""

    norm: str
    raw: str
    start: int
    end: int
    corrected: bool = False


@lru_cache(maxsize=1)
def corrector() -> Corrector:
    """The typo corrector over the lexicon, the grammar words and their common inflections."""
    vocab: set[str] = set(lexicon())
    for phrase in grammar.PHRASES:
        vocab.update(phrase)
    vocab |= grammar.STEP_WORDS | grammar.STRUCTURE_WORDS | grammar.HIGH_WORDS | grammar.LOW_WORDS
    inflected = set()
    for word in vocab:
        if len(word) >= 4:
            inflected.update({word + "s", word + "ly", word + "er", word + "est", word + "ing"})
            if word.endswith("y"):
                inflected.update({word[:-1] + "ily", word[:-1] + "ier", word[:-1] + "iest"})
    from igprm.reading.lexicon import known_words

    known = known_words()
    vocab |= {w for w in inflected if w in known}
    vocab |= {"wider", "widest", "narrower", "narrowest", "quickest", "fastest", "shortest",
              "tighter", "tightest", "roomier", "broader", "slower", "slowest", "corridor",
              "corridors", "quickly", "carefully", "passages", "please", "through", "robot"}
    return Corrector(vocab)


def tokenize(text: str) -> list[Token]:
    """The tokens of ``text`` (words, numbers and clause punctuation), in order."""
    lowered = text.lower()
    for ch in _APOSTROPHES:
        lowered = lowered.replace(ch, "'")
    out: list[Token] = []
    fix = corrector()
    for match in _WORD.finditer(lowered):
        raw = text[match.start():match.end()]
        word = match.group().strip()
        start, end = match.start(), match.end()
        if word in PUNCT:
            out.append(Token(word, raw, start, end))
            continue
        if word in _IRREGULAR or word.endswith("n't"):
            head, tail = _IRREGULAR.get(word, (word[:-3], "not"))
            out += [Token(head, raw, start, end), Token(tail, raw, start, end)]
            continue
        if "'" in word:
            head, _, tail = word.partition("'")
            word = head + tail if tail not in ("s", "re", "ll", "d", "ve", "m") else head
            if tail == "s" and head in ("let", "it", "that", "there", "what", "here"):
                word = head
        if word in _BARE:
            head, tail = _BARE[word]
            out += [Token(head, raw, start, end), Token(tail, raw, start, end)]
            continue
        fixed = None
        if re.search(r"([a-z])\1\1", word):  # "wiiide", "sooo": stretched letters
            word = _unstretch(word)
        if word.isalpha() and not _plain(word):
            fixed = fix.correct(word)
        if fixed is not None and fixed in _BARE:
            head, tail = _BARE[fixed]
            out += [Token(head, raw, start, end, True), Token(tail, raw, start, end, True)]
            continue
        out.append(Token(fixed or word, raw, start, end, fixed is not None))
    return out


def _unstretch(word: str) -> str:
    """``word`` with letters repeated three times or more cut to one, or to two when that
    makes a known word ("wiiide" -> "wide", "sooo" -> "so", "gooood" -> "good")."""
    from igprm.reading.lexicon import is_known

    one = re.sub(r"([a-z])\1{2,}", r"\1", word)
    two = re.sub(r"([a-z])\1{2,}", r"\1\1", word)
    return two if is_known(two) and not is_known(one) else one


def _plain(word: str) -> bool:
    """Whether ``word`` needs no correction: a lexicon word or a grammar word."""
    if word in _GRAMMAR_WORDS:
        return True
    lex = lexicon()
    return any(s in lex for s in stems(word))


_GRAMMAR_WORDS = frozenset(w for phrase in grammar.PHRASES for w in phrase) | grammar.STRUCTURE_WORDS
