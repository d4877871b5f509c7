"""The structured-reading corpora: sentences with their full gold reading.

``reading_seen.json`` (template sentences, tools/build_reading_corpus.py) and
``reading_unseen.json`` (hand-written). Each file is ``{"places": {name: [aliases]},
"sentences": [entry, ...]}``; an entry is ``{"text", "split", "passage", "pace", "robot",
"avoid", "via"}`` with the optional keys ``negation``, ``typo``, ``with_places`` (read with
the file's place table: avoid/via hold canonical names; otherwise the spans as said) and
``unknown_places`` (names said that the table lacks).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Any

from igprm.errors import DatasetError, InstructionError
from igprm.instructions.corpus import SPLITS, _check_split, _check_text, _data_file, _read_json, normalise
from igprm.reading.fields import FIELDS, check_field

_KEYS = ("text", "split", "passage", "pace", "robot", "avoid", "via")
_OPTIONAL = ("negation", "typo", "with_places", "unknown_places", "source")


@dataclass(frozen=True)
class ReadingSentence:
    """One sentence and its gold reading."""

    text: str
    split: str
    passage: str | None
    pace: str | None
    robot: str | None
    avoid: tuple[str, ...]
    via: tuple[str, ...]
    negation: bool = False
    typo: bool = False
    with_places: bool = False
    unknown_places: tuple[str, ...] = ()

    @property
    def composite(self) -> bool:
        """Whether two or more of passage, pace, robot and places are set."""
        said = sum(getattr(self, f) is not None for f in FIELDS)
        return said + bool(self.avoid or self.via) >= 2

    def gold(self) -> dict[str, Any]:
        """The DESIGN.md fields: passage, pace, robot, avoid, via."""
        return {"passage": self.passage, "pace": self.pace, "robot": self.robot,
                "avoid": list(self.avoid), "via": list(self.via)}


@dataclass(frozen=True)
class ReadingCorpus:
    """The sentences of one reading corpus file and its place table."""

    places: dict[str, tuple[str, ...]]
    sentences: tuple[ReadingSentence, ...]

    def split(self, name: str) -> list[ReadingSentence]:
        """The sentences of split ``name``."""
        _check_split(name)
        return [s for s in self.sentences if s.split == name]


def _names(value: Any, where: str, key: str) -> tuple[str, ...]:
    if not isinstance(value, list) or not all(isinstance(v, str) and v.strip() for v in value):
        raise DatasetError(f"{where}: {key} must be a list of non-empty strings")
    return tuple(value)


def _entry(raw: Any, where: str) -> ReadingSentence:
    if not isinstance(raw, dict):
        raise DatasetError(f"{where}: an entry must be an object")
    missing = [k for k in _KEYS if k not in raw]
    if missing:
        raise DatasetError(f"{where}: missing key(s) {', '.join(missing)}")
    unknown = sorted(set(raw) - set(_KEYS) - set(_OPTIONAL))
    if unknown:
        raise DatasetError(f"{where}: unknown key(s) {', '.join(unknown)}")
    text = _check_text(raw["text"], where)
    if raw["split"] not in SPLITS:
        raise DatasetError(f"{where}: unknown split {raw['split']!r}")
    values = {}
    for f in FIELDS:
        try:
            values[f] = check_field(f, raw[f])
        except InstructionError as exc:
            raise DatasetError(f"{where}: {exc}") from None
    flags = {k: raw.get(k, False) for k in ("negation", "typo", "with_places")}
    for k, v in flags.items():
        if not isinstance(v, bool):
            raise DatasetError(f"{where}: {k} must be true or false")
    return ReadingSentence(text, raw["split"], values["passage"], values["pace"], values["robot"],
                           _names(raw["avoid"], where, "avoid"), _names(raw["via"], where, "via"),
                           unknown_places=_names(raw.get("unknown_places", []), where, "unknown_places"),
                           **flags)


def parse_reading_corpus(raw: Any, label: str) -> ReadingCorpus:
    """A :class:`ReadingCorpus` from the parsed JSON of a reading corpus file."""
    if not isinstance(raw, dict) or not isinstance(raw.get("sentences"), list) or not raw["sentences"]:
        raise DatasetError(f"{label}: expected an object with a non-empty 'sentences' list")
    places = raw.get("places", {})
    if not isinstance(places, dict):
        raise DatasetError(f"{label}: places must be an object name -> aliases")
    table = {str(k): _names(v, f"{label} place {k!r}", "aliases") if v else () for k, v in places.items()}
    seen: dict[str, int] = {}
    out = []
    for i, entry in enumerate(raw["sentences"]):
        sentence = _entry(entry, f"{label} entry {i}")
        key = normalise(sentence.text)
        if key in seen:
            raise DatasetError(f"{label} entry {i}: duplicate of entry {seen[key]}")
        seen[key] = i
        out.append(sentence)
    return ReadingCorpus(table, tuple(out))


@lru_cache(maxsize=None)
def load_reading_corpus(split: str) -> ReadingCorpus:
    """The packaged reading corpus of ``split`` ("seen" or "unseen"), read once."""
    _check_split(split)
    filename = f"reading_{split}.json"
    corpus = parse_reading_corpus(_read_json(_data_file(filename), filename), filename)
    wrong = [s.text for s in corpus.sentences if s.split != split]
    if wrong:
        raise DatasetError(f"{filename}: entries of another split ({wrong[0]!r})")
    return corpus
