"""The relevance data: opposite intents, hand-written ambiguous sentences, unrelated sentences
by category, their seeded stratified halves, and fingerprints of sentence lists.

The files live in ``igprm/instructions/data/`` (``ambiguous.json``, ``unrelated.json``).
"""

from __future__ import annotations

import hashlib
import json
from functools import lru_cache
from importlib import resources
from typing import Any, Sequence

import numpy as np

from igprm.envs import INTENTS, check_env
from igprm.errors import DatasetError, ParameterError


def _data_file(name: str) -> Any:
    return resources.files("igprm.instructions").joinpath("data", name)


@lru_cache(maxsize=None)
def _json(name: str) -> Any:
    try:
        return json.loads(_data_file(name).read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise DatasetError(f"{name}: cannot be read ({exc})") from exc


def opposites(env: str) -> tuple[tuple[tuple[str, ...], tuple[str, ...]], ...]:
    """The axes of opposite intents of ``env``: ((side a intents), (side b intents)) each."""
    check_env(env)
    raw = _json("ambiguous.json").get("opposites", {}).get(env)
    if not isinstance(raw, list) or not raw:
        raise DatasetError(f"ambiguous.json: no opposite intents for environment {env!r}")
    axes = []
    for axis in raw:
        if not (isinstance(axis, list) and len(axis) == 2 and all(isinstance(s, list) and s for s in axis)):
            raise DatasetError(f"ambiguous.json: an axis of {env!r} must be two non-empty lists of intents")
        a, b = (tuple(str(i) for i in side) for side in axis)
        unknown = sorted(set(a + b) - set(INTENTS[env]))
        if unknown or set(a) & set(b):
            raise DatasetError(f"ambiguous.json: axis {axis} of {env!r} has unknown intents {unknown} "
                               f"or an intent on both sides")
        axes.append((a, b))
    return tuple(axes)


def are_opposite(env: str, first: str, second: str) -> bool:
    """Whether two intents of ``env`` sit on different sides of one opposite axis."""
    return any((first in a and second in b) or (first in b and second in a) for a, b in opposites(env))


def ambiguous_sentences(env: str) -> list[str]:
    """The hand-written ambiguous sentences of ``env`` (ambiguous.json)."""
    check_env(env)
    texts = _json("ambiguous.json").get("sentences", {}).get(env)
    if not isinstance(texts, list) or not texts or not all(isinstance(t, str) and t.strip() for t in texts):
        raise DatasetError(f"ambiguous.json: 'sentences' of {env!r} must be a non-empty list of sentences")
    return list(texts)


def unrelated_categories() -> dict[str, list[str]]:
    """``{category: [sentence, ...]}`` of unrelated.json; every sentence of
    :func:`igprm.instructions.load_unrelated` lies in exactly one category."""
    from igprm.instructions import load_unrelated

    raw = _json("unrelated.json").get("categories")
    if not isinstance(raw, dict) or not raw:
        raise DatasetError("unrelated.json: expected a 'categories' object {category: [sentences]}")
    owner: dict[str, str] = {}
    for name, texts in raw.items():
        if not isinstance(texts, list) or not texts:
            raise DatasetError(f"unrelated.json: category {name!r} must list its sentences")
        for t in texts:
            if t in owner:
                raise DatasetError(f"unrelated.json: {t!r} is in categories {owner[t]!r} and {name!r}")
            owner[t] = name
    sentences = load_unrelated()
    missing = [t for t in sentences if t not in owner]
    extra = [t for t in owner if t not in set(sentences)]
    if missing or extra:
        raise DatasetError(f"unrelated.json: categories and sentences differ: without a category "
                           f"{missing[:3]}, not a sentence {extra[:3]}")
    return {name: list(texts) for name, texts in raw.items()}


def _check_seed(seed: Any) -> int:
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ParameterError(f"seed must be an integer >= 0, got {seed!r}")
    return int(seed)


def stratified_halves(groups: dict[str, list[str]], seed: int) -> tuple[list[str], list[str]]:
    """(first half, second half) of the texts of every group, drawn per group by a seeded
    permutation; a group's odd text goes to the first half for every other odd group, so the
    halves differ by at most one. Each half keeps the groups' order."""
    rng = np.random.default_rng(_check_seed(seed))
    first_set: set[str] = set()
    odd = 0
    for texts in groups.values():
        n = len(texts)
        take = n // 2
        if n % 2:
            take += 1 - odd % 2
            odd += 1
        first_set.update(texts[i] for i in rng.permutation(n)[:take])
    every = [t for texts in groups.values() for t in texts]
    return [t for t in every if t in first_set], [t for t in every if t not in first_set]


def split_unrelated(seed: int = 0) -> tuple[list[str], list[str]]:
    """(calibration, held-out) halves of the unrelated sentences, stratified by category.
    Seed 0 gives the ``split`` recorded in unrelated.json."""
    return stratified_halves(unrelated_categories(), seed)


def split_ambiguous(env: str, seed: int = 0) -> tuple[list[str], list[str]]:
    """(calibration, held-out) halves of the ambiguous sentences of ``env``."""
    return stratified_halves({env: ambiguous_sentences(env)}, seed)


@lru_cache(maxsize=None)
def intent_examples(env: str) -> dict[str, str]:
    """One example sentence per intent: the first seen sentence of that intent in the
    paper corpus (the paper's own phrasing)."""
    from igprm.instructions import load_corpus

    by_intent = load_corpus(env, "paper").by_intent("seen")
    return {intent: texts[0] for intent, texts in by_intent.items() if texts}


def texts_hash(texts: Sequence[str]) -> str:
    """SHA-256 hex digest of a list of sentences, in order."""
    return hashlib.sha256(json.dumps(list(texts), ensure_ascii=False).encode("utf-8")).hexdigest()
