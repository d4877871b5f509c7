"""The frozen reading benchmark (issue 22 item 4): the corpus meets its brief, it is kept
apart from every training and tuning corpus, the scorer and the Wilson interval are right,
and ``igprm bench reading --json`` prints the agreed keys."""

from __future__ import annotations

import json
import re
from collections import Counter, defaultdict
from pathlib import Path

import pytest

from igprm.bench.reading import (CATEGORIES, LEVELS, LEXICON_BASELINE, RESULT_KEYS, Outcome, is_exact,
                                 load_baselines, load_corpus, regions_file, score, wilson)
from igprm.regions import load_regions

SRC = Path(__file__).resolve().parents[1] / "src" / "igprm"
#: The corpora a reader may be built, trained, calibrated or tuned on.
TRAINING_DIRS = (SRC / "instructions" / "data", SRC / "reading" / "data")
VALUES = {"passage": {"wide", "narrow", None}, "pace": {"careful", "rapid", None}, "robot": {"wheeled", "legged", None}}


def norm(text: str) -> str:
    """Lower case, words and digits only, single spaces."""
    return " ".join(re.findall(r"[a-z0-9]+", text.lower()))


@pytest.fixture(scope="module")
def corpus():
    return load_corpus()


@pytest.fixture(scope="module")
def sentences(corpus):
    return corpus["sentences"]


def by(sentences, category):
    return [s for s in sentences if s["category"] == category]


def test_corpus_says_it_is_frozen_and_how_it_was_written(corpus):
    readme = " ".join(corpus["readme"]).lower()
    assert corpus["frozen"] == "2026-12-23" and "frozen" in readme
    assert "before any tuning" in readme and "never" in readme and "training" in readme


def test_counts_per_level_and_category(sentences):
    route = by(sentences, "route")
    assert len(route) >= 200
    per_level = Counter(s["level"] for s in route)
    assert set(per_level) == set(LEVELS) and min(per_level.values()) >= 40
    assert len(by(sentences, "irrelevant")) >= 100
    assert len(by(sentences, "contradiction")) >= 30
    assert len(by(sentences, "unsupported")) >= 30
    assert len(by(sentences, "zones")) >= 30
    assert {s["category"] for s in sentences} == set(CATEGORIES)


def test_paraphrase_groups_share_one_label(sentences):
    groups = defaultdict(list)
    for s in sentences:
        if s["category"] in ("route", "zones"):
            groups[s["group"]].append(s)
    assert groups
    keys = ("map", "category", "level", "passage", "pace", "robot", "avoid", "via", "refuse", "zones", "margins",
            "clearance_m")
    for gid, members in groups.items():
        assert len(members) >= 3, gid
        assert all({k: m.get(k) for k in keys} == {k: members[0].get(k) for k in keys} for m in members), gid


def test_labels_are_well_formed(sentences):
    for s in sentences:
        for f, allowed in VALUES.items():
            assert s[f] in allowed, s
        assert isinstance(s["avoid"], list) and isinstance(s["via"], list) and isinstance(s["refuse"], bool)
        assert s["refuse"] == (s["category"] in ("irrelevant", "contradiction", "unsupported")), s
        if s["category"] == "route":
            assert s["level"] in LEVELS
        if s["refuse"]:
            assert s["avoid"] == [] and s["via"] == [] and all(s[f] is None for f in VALUES), s
        if s["category"] == "unsupported":
            assert s.get("names"), s
        if s["category"] == "zones":
            assert {"zones", "margins", "clearance_m"} <= set(s)
            assert s["zones"] or s["margins"] or s["clearance_m"] is not None, s


def test_design_covers_order_reversals_and_scoped_manners(sentences):
    route = by(sentences, "route")
    assert any(len(s["via"]) >= 3 for s in route if s["level"] == "L4")     # ordered errands
    assert any(s["level"] == "L4" and not any(s[k] for k in ("avoid", "via", *VALUES)) for s in route)  # reversal
    zones = by(sentences, "zones")
    assert any(s["pace"] and s["zones"] and s["zones"][0]["pace"] != s["pace"] for s in zones)
    assert any(s["margins"] for s in zones) and any(s["clearance_m"] for s in zones)


def test_three_maps_and_every_place_exists(corpus, sentences):
    assert len(corpus["maps"]) >= 3
    assert len({s["map"] for s in by(sentences, "route")}) >= 3
    regions = {key: load_regions(regions_file(corpus, key)) for key in corpus["maps"]}
    for s in sentences:
        names = set(regions[s["map"]].names)
        places = s["avoid"] + s["via"] + list(s.get("margins", {})) + [z["place"] for z in s.get("zones", [])
                                                                        if z["place"] is not None]
        assert set(places) <= names, (s["text"], s["map"])


def test_no_duplicate_sentences(sentences):
    counts = Counter(norm(s["text"]) for s in sentences)
    assert [t for t, n in counts.items() if n > 1] == []


def _strings(obj):
    if isinstance(obj, str):
        yield obj
    elif isinstance(obj, dict):
        for k, v in obj.items():
            yield from _strings(k)
            yield from _strings(v)
    elif isinstance(obj, (list, tuple)):
        for v in obj:
            yield from _strings(v)


def training_texts():
    """Every string of the training and tuning corpora (JSON strings, else lines), normalised,
    and the normalised whole text of each file."""
    strings, whole = set(), []
    for folder in TRAINING_DIRS:
        for path in sorted(folder.rglob("*")):
            if not path.is_file():
                continue
            text = path.read_bytes().decode("utf-8", errors="ignore")
            try:
                items = list(_strings(json.loads(text)))
            except ValueError:
                items = text.splitlines()
            strings.update(norm(t) for t in items)
            whole.append(" " + norm(text) + " ")
    return strings, whole


def test_benchmark_never_appears_in_training_data(sentences):
    strings, whole = training_texts()
    assert strings, "no training corpora found"
    assert [s["text"] for s in sentences if norm(s["text"]) in strings] == []
    # longer sentences must not sit inside a training text either (a template, a composite)
    long = [norm(s["text"]) for s in sentences if len(norm(s["text"]).split()) >= 6]
    assert [t for t in long if any(f" {t} " in w for w in whole)] == []


def test_wilson_interval_known_values():
    # Newcombe (1998), Stat. Med. 17:857, Table I, method 3 (score interval without correction)
    for (k, n), (lo, hi) in {(81, 263): (0.2553, 0.3662), (15, 148): (0.0624, 0.1605), (0, 20): (0.0, 0.1611),
                             (1, 29): (0.0061, 0.1718), (29, 29): (0.8830, 1.0)}.items():
        assert wilson(k, n) == pytest.approx([lo, hi], abs=5e-5)
    assert wilson(0, 0) is None
    with pytest.raises(ValueError):
        wilson(3, 2)


def _label(**kw):
    base = {"category": "route", "level": "L4", "passage": None, "pace": None, "robot": None, "avoid": [], "via": [],
            "refuse": False}
    base.update(kw)
    return base


def _fields(**kw):
    base = {"passage": None, "pace": None, "robot": None, "avoid": [], "via": [], "zones": [], "margins": {},
            "clearance_m": None}
    base.update(kw)
    return base


def test_exact_match_rules():
    label = _label(via=["lab", "lobby"], avoid=["kitchen", "server room"], pace="careful")
    assert is_exact(label, Outcome(False, "", _fields(via=["lab", "lobby"], avoid=["server room", "kitchen"],
                                                      pace="careful")))
    assert not is_exact(label, Outcome(False, "", _fields(via=["lobby", "lab"], avoid=["kitchen", "server room"],
                                                          pace="careful")))          # via out of order
    assert not is_exact(label, Outcome(False, "", _fields(via=["lab", "lobby"], avoid=["kitchen", "server room"])))
    assert not is_exact(label, Outcome(True, "refused"))
    refuse = _label(category="irrelevant", refuse=True)
    assert is_exact(refuse, Outcome(True, "no")) and not is_exact(refuse, Outcome(False, "", _fields()))
    zone = _label(category="zones", pace="rapid", zones=[{"place": "kitchen", "pace": "careful", "speed": 50}],
                  margins={}, clearance_m=0.9144)
    assert is_exact(zone, Outcome(False, "", _fields(pace="rapid", clearance_m=0.91,
                                                     zones=[{"place": "kitchen", "pace": "careful", "speed": 50.0}])))
    assert not is_exact(zone, Outcome(False, "", _fields(pace="rapid", clearance_m=0.9144)))


def _oracle(s):
    if s["refuse"]:
        return Outcome(True, f"cannot honour {s.get('names', '')}")
    return Outcome(False, "", _fields(**{k: s[k] for k in ("passage", "pace", "robot", "avoid", "via")},
                                      **{k: s[k] for k in ("zones", "margins", "clearance_m") if k in s}), ms=1.0)


def test_scores_of_an_oracle_and_of_a_reader_that_refuses_everything(sentences):
    best = score(sentences, [_oracle(s) for s in sentences])
    assert best["exact"] == 1.0 and all(best["levels"][lv]["exact"] == 1.0 for lv in LEVELS)
    assert best["refusals"]["precision"] == 1.0 and best["refusals"]["recall"] == 1.0
    assert best["false_refusals"] == 0.0 and best["contradictions_refused"] == 1.0
    assert best["zones_category"]["exact"] == 1.0 and best["unsupported_named"] == 1.0
    none = score(sentences, [Outcome(True, "no") for _ in sentences])
    assert none["exact"] == 0.0 and none["false_refusals"] == 1.0 and none["refusals"]["recall"] == 1.0
    assert none["refusals"]["n"] == sum(s["refuse"] for s in sentences)
    assert none["refusals"]["precision"] == pytest.approx(none["refusals"]["n"] / sum(
        s["category"] != "zones" for s in sentences))


def test_cli_json_keys(capsys):
    from igprm.cli import main

    assert main(["bench", "reading", "--json", "--repeats", "1"]) == 0
    result = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert set(RESULT_KEYS) | {"baselines"} <= set(result)
    assert set(result["levels"]) == set(LEVELS)
    for lv in LEVELS:
        r = result["levels"][lv]
        assert set(r) == {"n", "exact", "ci95"} and r["n"] >= 40 and r["ci95"][0] <= r["exact"] <= r["ci95"][1]
    assert set(result["refusals"]) == {"precision", "recall", "n"}
    assert set(result["zones_category"]) == {"n", "exact"}
    assert result["ms_per_sentence"] > 0
    assert LEXICON_BASELINE in result["baselines"]
    for figures in result["baselines"].values():
        assert set(RESULT_KEYS) <= set(figures)


def test_recorded_baseline_is_of_this_corpus(corpus):
    import hashlib

    from igprm.bench.reading import CORPUS_PATH

    recorded = load_baselines()[LEXICON_BASELINE]["recorded"]
    assert recorded["corpus_sha256"] == hashlib.sha256(CORPUS_PATH.read_bytes()).hexdigest()
