"""Instruction corpora: labelled sentences per environment, their splits and loaders.

A corpus file is JSON, either a list of entries or an object whose ``"sentences"`` holds
that list (the packaged files also carry ``"env"``, ``"corpus"`` and a description). Each
entry is ``{"text": str, "intent": str, "split": "seen" | "unseen"}`` with the optional
keys ``"negation"`` (bool, the intent hinges on a negated or avoid-phrase) and
``"source"`` (``"hand"`` or ``"template"``, how the sentence was made).

``seen`` sentences are for training and validation (and the seen half of the test set);
``unseen`` ones only for the unseen half of the test set.
"""

from __future__ import annotations

import hashlib
import json
import re
import unicodedata
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Any, Iterable, Sequence

import numpy as np

from igprm.errors import DatasetError

#: The intents the packaged corpora are labelled with, per paper environment, in their fixed
#: order (the environment registry, :mod:`igprm.envs.registry`, takes them from here).
PAPER_INTENTS: dict[str, tuple[str, ...]] = {
    "synthetic": ("narrow", "wide", "shortest"),
    "indoor": ("wheeled_careful", "wheeled_rapid", "legged_careful", "legged_rapid"),
}
#: Names of the packaged corpora.
CORPORA: tuple[str, ...] = ("paper", "extended")
#: Split names of a corpus.
SPLITS: tuple[str, ...] = ("seen", "unseen")
#: Split names of the unrelated-sentence file.
UNRELATED_SPLITS: tuple[str, ...] = ("calibration", "heldout")
#: Sentence sources an entry may declare.
SOURCES: tuple[str, ...] = ("hand", "template")

_REQUIRED = ("text", "intent", "split")
_OPTIONAL = ("negation", "source")
_APOSTROPHES = "'\u2019\u2018`\u00b4"

#: Robot-type words (regular expressions over :func:`normalise`-d text). Every indoor
#: sentence names or clearly implies its robot's type with one of these.
ROBOT_WORDS: dict[str, tuple[str, ...]] = {
    "wheeled": (
        r"wheel\w*", r"agvs?", r"carts?", r"rovers?", r"trolley", r"mobile base",
        r"delivery (?:robot|bot)", r"roomba", r"robot vacuum", r"vacuum robot",
        r"differential drive", r"forklift", r"pallet jack", r"tugger", r"scooter",
        r"rolling robot", r"rolls?", r"rolling", r"drive", r"driving", r"casters?", r"tires?",
        r"tyres?",
    ),
    "legged": (
        r"legs?", r"\w*legged", r"quadrupeds?", r"quadraped", r"(?:robot )?dogs?",
        r"robodog", r"pup(?:py)?", r"walker", r"walking robot", r"hexapods?", r"biped\w*",
        r"humanoid", r"spider robot", r"paws?", r"feet", r"footing", r"trot\w*",
        r"gallop\w*", r"scamper\w*",
    ),
}
_ROBOT_RES = {kind: re.compile(r"\b(?:" + "|".join(words) + r")\b") for kind, words in ROBOT_WORDS.items()}

#: Negation cues (regular expression over lower-cased text): every entry marked
#: ``negation`` contains one of them.
NEGATION_CUES = re.compile(
    r"n't\b|n’t\b|\b(?:not|no|never|nothing|none|nowhere|nobody|neither|nor|without|dont|"
    r"avoid\w*|forget\w*|ignore\w*|skip\w*|stop\w*|refrain\w*|bypass\w*|disregard\w*|"
    r"shun\w*)\b|away from|clear of|out of|off limits|\b(?:stay|keep|steer|go|route) (?:off|around)\b"
)


@dataclass(frozen=True)
class Sentence:
    """One labelled instruction: its text, intent, split and whether it is a negation."""

    text: str
    intent: str
    split: str
    negation: bool = False


@dataclass(frozen=True)
class Corpus:
    """The labelled sentences of one environment.

    Attributes:
        env: environment name (``"synthetic"`` or ``"indoor"``).
        name: corpus name (``"paper"``, ``"extended"`` or a user file's stem).
        sentences: all sentences, in file order.
    """

    env: str
    name: str
    sentences: tuple[Sentence, ...]

    def __len__(self) -> int:
        return len(self.sentences)

    @property
    def intents(self) -> tuple[str, ...]:
        """The environment's intents, in their fixed order."""
        return PAPER_INTENTS[self.env]

    def split(self, name: str) -> list[Sentence]:
        """The sentences of split ``name`` (``"seen"`` or ``"unseen"``)."""
        _check_split(name)
        return [s for s in self.sentences if s.split == name]

    def by_intent(self, split: str | None = None) -> dict[str, list[str]]:
        """``{intent: [text, ...]}`` for every intent of the environment (lists may be
        empty), restricted to ``split`` unless it is None."""
        if split is not None:
            _check_split(split)
        out: dict[str, list[str]] = {intent: [] for intent in self.intents}
        for s in self.sentences:
            if split is None or s.split == split:
                out[s.intent].append(s.text)
        return out

    @property
    def hash(self) -> str:
        """sha256 hex digest of the canonical JSON of ``env`` and the sentences (text,
        intent, split, negation, in order); the corpus name does not enter it."""
        payload = {"env": self.env,
                   "sentences": [[s.text, s.intent, s.split, s.negation] for s in self.sentences]}
        canonical = json.dumps(payload, ensure_ascii=False, separators=(",", ":"), sort_keys=True)
        return hashlib.sha256(canonical.encode("utf-8")).hexdigest()


def normalise(text: str) -> str:
    """Lower-case ``text``, drop apostrophes, turn other punctuation and symbols into
    spaces and collapse whitespace: ``"Don't  squeeze-through!"`` -> ``"dont squeeze through"``."""
    if not isinstance(text, str):
        raise DatasetError(f"a sentence must be a string, got {type(text).__name__}")
    chars = []
    for ch in text.lower():
        if ch in _APOSTROPHES:
            continue
        cat = unicodedata.category(ch)
        chars.append(" " if cat[0] in "PSZC" else ch)
    return " ".join("".join(chars).split())


def tokens(text: str) -> frozenset[str]:
    """The set of words of ``normalise(text)``."""
    return frozenset(normalise(text).split())


def token_jaccard(a: str, b: str) -> float:
    """Jaccard similarity in [0, 1] of the word sets of two sentences (1 = same words)."""
    ta, tb = tokens(a), tokens(b)
    if not ta and not tb:
        return 1.0
    return len(ta & tb) / len(ta | tb)


def max_jaccard(queries: Sequence[str], references: Sequence[str]) -> list[float]:
    """For each query sentence, its highest :func:`token_jaccard` to any reference
    (0.0 when there are no references)."""
    ref_sets = [tokens(r) for r in references]
    out = []
    for q in queries:
        tq = tokens(q)
        best = 0.0
        for tr in ref_sets:
            union = len(tq | tr)
            if union:
                best = max(best, len(tq & tr) / union)
        out.append(best)
    return out


def robot_types(text: str) -> set[str]:
    """The robot types (``"wheeled"``, ``"legged"``) named or implied in ``text`` by a
    word of :data:`ROBOT_WORDS`."""
    norm = normalise(text)
    return {kind for kind, pattern in _ROBOT_RES.items() if pattern.search(norm)}


def has_negation_cue(text: str) -> bool:
    """Whether ``text`` contains a word of :data:`NEGATION_CUES`."""
    return NEGATION_CUES.search(text.lower()) is not None


# --------------------------------------------------------------------------- loading
def _check_env(env: str) -> str:
    """``env`` if it has corpora (a key of :data:`PAPER_INTENTS`), else :class:`DatasetError`."""
    if env not in PAPER_INTENTS:
        raise DatasetError(f"unknown environment {env!r}; the corpora are of {', '.join(PAPER_INTENTS)}")
    return env


def _check_split(name: str) -> None:
    if name not in SPLITS:
        raise DatasetError(f"unknown split {name!r}; expected one of {', '.join(SPLITS)}")


def _read_json(path: Path | Any, label: str) -> Any:
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError as exc:
        raise DatasetError(f"{label}: file not found") from exc
    except (OSError, UnicodeDecodeError) as exc:
        raise DatasetError(f"{label}: cannot read file ({exc})") from exc
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise DatasetError(f"{label}: not valid JSON ({exc.msg} at line {exc.lineno}, "
                           f"column {exc.colno})") from exc
    except RecursionError:
        raise DatasetError(f"{label}: not valid JSON (nested too deeply)") from None


def _check_text(text: Any, where: str) -> str:
    if not isinstance(text, str):
        raise DatasetError(f"{where}: text must be a string, got {type(text).__name__}")
    if not normalise(text):
        raise DatasetError(f"{where}: empty text")
    return text


def _parse_entry(entry: Any, env: str, where: str) -> Sentence:
    if not isinstance(entry, dict):
        raise DatasetError(f"{where}: an entry must be an object with keys "
                           f"{', '.join(_REQUIRED)}, got {type(entry).__name__}")
    missing = [k for k in _REQUIRED if k not in entry]
    if missing:
        raise DatasetError(f"{where}: missing key(s) {', '.join(missing)}")
    unknown = sorted(set(entry) - set(_REQUIRED) - set(_OPTIONAL))
    if unknown:
        raise DatasetError(f"{where}: unknown key(s) {', '.join(unknown)}; allowed are "
                           f"{', '.join(_REQUIRED + _OPTIONAL)}")
    text = _check_text(entry["text"], where)
    intent = entry["intent"]
    if intent not in PAPER_INTENTS[env]:
        raise DatasetError(f"{where}: unknown intent {intent!r} for environment {env!r}; "
                           f"expected one of {', '.join(PAPER_INTENTS[env])}")
    split = entry["split"]
    if split not in SPLITS:
        raise DatasetError(f"{where}: unknown split {split!r}; expected one of {', '.join(SPLITS)}")
    negation = entry.get("negation", False)
    if not isinstance(negation, bool):
        raise DatasetError(f"{where}: negation must be true or false, got {negation!r}")
    source = entry.get("source", "hand")
    if source not in SOURCES:
        raise DatasetError(f"{where}: unknown source {source!r}; expected one of {', '.join(SOURCES)}")
    return Sentence(text, intent, split, negation)


def _parse_corpus(raw: Any, env: str, name: str, label: str) -> Corpus:
    if isinstance(raw, dict):
        if "sentences" not in raw:
            raise DatasetError(f"{label}: a corpus object needs a 'sentences' list")
        file_env = raw.get("env", env)
        if file_env != env:
            raise DatasetError(f"{label}: the file is for environment {file_env!r}, not {env!r}")
        raw = raw["sentences"]
    if not isinstance(raw, list):
        raise DatasetError(f"{label}: expected a list of sentence entries, got {type(raw).__name__}")
    if not raw:
        raise DatasetError(f"{label}: no sentences")
    sentences = []
    first_seen: dict[str, int] = {}
    for i, entry in enumerate(raw):
        where = f"{label} entry {i}"
        sentence = _parse_entry(entry, env, where)
        key = normalise(sentence.text)
        if key in first_seen:
            raise DatasetError(f"{where}: duplicate sentence {sentence.text!r} "
                               f"(same as entry {first_seen[key]} after normalisation)")
        first_seen[key] = i
        sentences.append(sentence)
    return Corpus(env, name, tuple(sentences))


def _data_file(filename: str) -> Any:
    return resources.files("igprm.instructions").joinpath("data", filename)


def load_corpus(env: str, corpus: str = "extended") -> Corpus:
    """The packaged corpus ``corpus`` (one of :data:`CORPORA`) of environment ``env``
    (read once, then cached)."""
    _check_env(env)
    if corpus not in CORPORA:
        raise DatasetError(f"unknown corpus {corpus!r}; expected one of {', '.join(CORPORA)}")
    return _load_packaged(env, corpus)


@lru_cache(maxsize=None)
def _load_packaged(env: str, corpus: str) -> Corpus:
    filename = f"{env}_{corpus}.json"
    return _parse_corpus(_read_json(_data_file(filename), filename), env, corpus, filename)


def load_corpus_file(path: str | Path, env: str) -> Corpus:
    """A user corpus file in the packaged entry format (see the module docstring), for
    environment ``env``; its name is the file's stem."""
    _check_env(env)
    path = Path(path)
    return _parse_corpus(_read_json(path, str(path)), env, path.stem, str(path))


def load_instruction_file(path: str | Path, env: str,
                          intents: Sequence[str] | None = None) -> dict[str, list[str]]:
    """A JSON object ``{intent: [sentence, ...]}`` for environment ``env`` (intents may be a
    subset of the environment's; a bare string counts as one sentence), as passed to
    ``igprm evaluate --instructions``. Returns the intents in the environment's order.

    ``intents``: the environment's intents, in order (default: the corpus labels of a paper
    environment, :data:`PAPER_INTENTS`; callers above the environment registry pass
    ``igprm.envs.INTENTS[env]``, which also covers the building environment's reading keys).

    Raises :class:`DatasetError` for bad JSON, an unknown intent, an intent without
    sentences, an empty or non-string sentence, or one sentence under two intents."""
    allowed = tuple(intents) if intents is not None else PAPER_INTENTS[_check_env(env)]
    path = Path(path)
    label = str(path)
    raw = _read_json(path, label)
    if not isinstance(raw, dict):
        raise DatasetError(f"{label}: expected an object {{intent: [sentences]}}, got {type(raw).__name__}")
    if not raw:
        raise DatasetError(f"{label}: no sentences")
    out: dict[str, list[str]] = {}
    owner: dict[str, str] = {}
    for intent, texts in raw.items():
        if intent not in allowed:
            raise DatasetError(f"{label}: unknown intent {intent!r} for environment {env!r}; "
                               f"expected one of {', '.join(allowed)}")
        if isinstance(texts, str):
            texts = [texts]
        if not isinstance(texts, list):
            raise DatasetError(f"{label}: intent {intent!r} must map to a list of sentences")
        if not texts:
            raise DatasetError(f"{label}: intent {intent!r} has no sentences")
        for j, text in enumerate(texts):
            _check_text(text, f"{label} intent {intent!r} sentence {j}")
            key = normalise(text)
            if key in owner and owner[key] != intent:
                raise DatasetError(f"{label}: sentence {text!r} is listed under both "
                                   f"{owner[key]!r} and {intent!r}")
            owner[key] = intent
        out[intent] = list(texts)
    return {intent: out[intent] for intent in allowed if intent in out}


@lru_cache(maxsize=None)
def _unrelated() -> tuple[tuple[str, str], ...]:
    filename = "unrelated.json"
    raw = _read_json(_data_file(filename), filename)
    entries = raw.get("sentences") if isinstance(raw, dict) else raw
    if not isinstance(entries, list) or not entries:
        raise DatasetError(f"{filename}: expected a non-empty 'sentences' list")
    out = []
    seen: set[str] = set()
    for i, entry in enumerate(entries):
        where = f"{filename} entry {i}"
        if not isinstance(entry, dict) or set(entry) != {"text", "split"}:
            raise DatasetError(f"{where}: an entry must be an object with exactly the keys text, split")
        text = _check_text(entry["text"], where)
        if entry["split"] not in UNRELATED_SPLITS:
            raise DatasetError(f"{where}: unknown split {entry['split']!r}; expected one of "
                               f"{', '.join(UNRELATED_SPLITS)}")
        key = normalise(text)
        if key in seen:
            raise DatasetError(f"{where}: duplicate sentence {text!r}")
        seen.add(key)
        out.append((text, entry["split"]))
    return tuple(out)


def load_unrelated(split: str | None = None) -> list[str]:
    """Sentences unrelated to navigation preferences (chit-chat, other tasks, nonsense),
    for calibrating a refusal threshold: split ``"calibration"``, ``"heldout"`` or None
    for both."""
    if split is not None and split not in UNRELATED_SPLITS:
        raise DatasetError(f"unknown split {split!r} of the unrelated sentences; expected "
                           f"one of {', '.join(UNRELATED_SPLITS)} or None")
    return [text for text, s in _unrelated() if split is None or s == split]


def all_sentences(env: str, split: str) -> list[Sentence]:
    """The sentences of ``split`` across every packaged corpus of ``env`` (duplicates
    between corpora kept once, first corpus first)."""
    _check_split(split)
    seen: set[str] = set()
    out = []
    for name in CORPORA:
        for s in load_corpus(env, name).split(split):
            key = normalise(s.text)
            if key not in seen:
                seen.add(key)
                out.append(s)
    return out


def texts(sentences: Iterable[Sentence]) -> list[str]:
    """The texts of ``sentences``."""
    return [s.text for s in sentences]


def corpus_stats(corpus: Corpus) -> dict[str, dict[str, int]]:
    """``{intent: {"seen", "unseen", "negation_seen", "negation_unseen"}}`` counts."""
    out = {intent: {"seen": 0, "unseen": 0, "negation_seen": 0, "negation_unseen": 0}
           for intent in corpus.intents}
    for s in corpus.sentences:
        out[s.intent][s.split] += 1
        if s.negation:
            out[s.intent][f"negation_{s.split}"] += 1
    return out


def overlap_stats(env: str) -> dict[str, float | int | list[int]]:
    """How close the unseen sentences of ``env`` (all corpora) come to the seen ones: the
    distribution of each unseen sentence's highest word-set Jaccard similarity to any seen
    sentence (min, median, p90, p99, max and a histogram over the bin edges 0, .2, .3, .4,
    .5, .6, .8, 1)."""
    unseen = texts(all_sentences(env, "unseen"))
    seen = texts(all_sentences(env, "seen"))
    scores = np.asarray(max_jaccard(unseen, seen))
    hist = np.histogram(scores, bins=[0, 0.2, 0.3, 0.4, 0.5, 0.6, 0.8, 1.0])[0]
    return {"unseen": len(unseen), "seen": len(seen), "min": round(float(scores.min()), 3),
            "median": round(float(np.median(scores)), 3),
            "p90": round(float(np.quantile(scores, 0.9)), 3),
            "p99": round(float(np.quantile(scores, 0.99)), 3),
            "max": round(float(scores.max()), 3), "histogram": [int(h) for h in hist]}
