"""The reading development corpus (issue 22): full sentences for choosing how the reader's
layers combine, never for reported figures. Checks its schema and counts, that every place a
planned sentence names is in its map's regions file, and that it shares no sentence with the
frozen benchmark (compared as sets, nothing of the benchmark printed)."""

from __future__ import annotations

import json
import re
from collections import Counter
from pathlib import Path

import pytest

from igprm.regions import load_regions

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "igprm"
DEV_PATH = PACKAGE / "bench" / "data" / "reading_dev.json"
BENCHMARK_PATH = PACKAGE / "bench" / "data" / "reading_benchmark.json"

LEVELS = ("L0", "L1", "L2", "L3", "L4")
CATEGORIES = ("route", "irrelevant", "contradiction", "unsupported")
VALUES = {"passage": {"wide", "narrow", None}, "pace": {"careful", "rapid", None}, "robot": {"wheeled", "legged", None}}
KEYS = {"text", "map", "category", "level", "passage", "pace", "robot", "avoid", "via", "refuse"}
OPTIONAL = {"names"}
#: A distance or a numeric speed (issue 23's category, kept out of this corpus).
QUANTITY = re.compile(r"\d\s*(m|cm|mm|km|ft|metres?|meters?|feet|foot|%|percent|m/s|km/h|mph)\b", re.I)


def _norm(text: str) -> str:
    return " ".join(re.findall(r"[a-z0-9]+", text.lower()))


@pytest.fixture(scope="module")
def corpus():
    with open(DEV_PATH, encoding="utf-8") as f:
        return json.load(f)


@pytest.fixture(scope="module")
def sentences(corpus):
    return corpus["sentences"]


def _regions_path(entry) -> Path:
    """A map entry is the regions path relative to src/igprm, or {"regions": that path}."""
    rel = entry["regions"] if isinstance(entry, dict) else entry
    return PACKAGE / rel


@pytest.fixture(scope="module")
def regions(corpus):
    return {key: load_regions(_regions_path(entry)) for key, entry in corpus["maps"].items()}


def test_readme_says_development_set_apart_from_the_benchmark(corpus):
    readme = " ".join(corpus["readme"]).lower()
    assert "development" in readme and "benchmark" in readme and "never" in readme
    assert "reading_benchmark.json" in readme and "by hand" in readme


def test_schema(corpus, sentences):
    assert set(corpus) >= {"readme", "maps", "sentences"}
    assert isinstance(corpus["readme"], list) and all(isinstance(x, str) for x in corpus["readme"])
    for s in sentences:
        assert KEYS <= set(s) <= KEYS | OPTIONAL, s
        assert isinstance(s["text"], str) and s["text"].strip(), s
        assert s["map"] in corpus["maps"], s
        assert s["category"] in CATEGORIES, s
        for f, allowed in VALUES.items():
            assert s[f] in allowed, s
        assert isinstance(s["avoid"], list) and isinstance(s["via"], list), s
        assert all(isinstance(p, str) for p in s["avoid"] + s["via"]), s
        assert isinstance(s["refuse"], bool) and s["refuse"] == (s["category"] != "route"), s
        if s["category"] == "route":
            assert s["level"] in LEVELS, s
            assert not set(s["avoid"]) & set(s["via"]), s
            assert len(set(s["avoid"])) == len(s["avoid"]), s
        else:
            assert s["level"] is None, s
            assert s["avoid"] == [] and s["via"] == [] and all(s[f] is None for f in VALUES), s
        if s["category"] == "unsupported":
            assert isinstance(s.get("names"), str) and s["names"].lower() in s["text"].lower(), s
        else:
            assert "names" not in s, s
        assert not QUANTITY.search(s["text"]), s


def test_counts(sentences):
    cats = Counter(s["category"] for s in sentences)
    levels = Counter(s["level"] for s in sentences if s["category"] == "route")
    assert len(sentences) >= 200
    assert set(levels) == set(LEVELS) and min(levels.values()) >= 25
    assert cats["irrelevant"] >= 40 and cats["contradiction"] >= 15 and cats["unsupported"] >= 20


def test_design_covers_order_reversals_instead_of(sentences):
    route = [s for s in sentences if s["category"] == "route"]
    assert any(len(s["via"]) >= 2 for s in route if s["level"] == "L3")       # ordered errands
    assert any(s["level"] == "L3" and not any(s[k] for k in ("avoid", "via", *VALUES)) for s in route)  # reversal
    assert any(s["avoid"] and s["via"] for s in route if s["level"] == "L3")   # "instead of"
    for f in VALUES:   # every value of every field is asked for somewhere
        assert {s[f] for s in route} == VALUES[f], f


def test_three_maps_and_every_planned_place_exists(corpus, sentences, regions):
    assert len(corpus["maps"]) >= 3
    assert len({s["map"] for s in sentences if s["category"] == "route"}) >= 3
    for s in sentences:
        if s["refuse"]:
            continue
        names = set(regions[s["map"]].names)
        assert set(s["avoid"] + s["via"]) <= names, (s["text"], s["map"])


def test_each_labelled_place_is_mentioned(sentences, regions):
    """A word of the place's name or of one of its aliases is in the sentence (loose: typos and
    'the upper one' still count)."""
    for s in sentences:
        words = set(_norm(s["text"]).split())
        table = regions[s["map"]].place_names()
        for place in s["avoid"] + s["via"]:
            vocab = {w for n in (place, *table[place]) for w in _norm(n).split()}
            assert words & vocab, (s["text"], place)


def test_no_duplicate_sentences(sentences):
    counts = Counter(_norm(s["text"]) for s in sentences)
    assert sum(1 for n in counts.values() if n > 1) == 0


def test_no_sentence_of_the_frozen_benchmark():
    """Compared as sets of lower-cased (and of word-normalised) texts; only counts are reported,
    so no benchmark text is ever printed."""
    if not BENCHMARK_PATH.exists():
        pytest.skip("frozen benchmark not present")
    with open(BENCHMARK_PATH, encoding="utf-8") as f:
        bench = [s["text"] for s in json.load(f)["sentences"]]
    with open(DEV_PATH, encoding="utf-8") as f:
        dev = [s["text"] for s in json.load(f)["sentences"]]
    lower = len({t.strip().lower() for t in dev} & {t.strip().lower() for t in bench})
    normed = len({_norm(t) for t in dev} & {_norm(t) for t in bench})
    assert lower == 0
    assert normed == 0
