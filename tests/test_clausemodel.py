"""The reader's learned layer (igprm.reading.clausemodel): the shipped model loads, is small,
deterministic and calibrated to sum to one; its accuracy on the hand-written dev set holds;
it is fast; and its training data and dev set share no clause with the frozen reading
benchmark (compared without printing any benchmark text)."""

from __future__ import annotations

import json
import os
import re
import time
from pathlib import Path

import numpy as np
import pytest

from igprm.errors import ModelError
from igprm.reading import clausemodel as cm
from igprm.reading.training import clause_corpus as cc

DEV_PATH = Path(cm.__file__).resolve().parent / "data" / "clause_dev.json"
DEV2_PATH = DEV_PATH.with_name("clause_dev2.json")
DEV3_PATH = DEV_PATH.with_name("clause_dev3.json")
#: Dev accuracy measured when the model was trained (0.976, docs/clausemodel.md), minus a margin.
DEV_ACCURACY_MIN = 0.90
#: The later dev batches (76 and 89 clauses, docs/clausemodel.md), measured 0.987 and 0.944,
#: minus a margin.
DEV2_ACCURACY_MIN = 0.85
DEV3_ACCURACY_MIN = 0.85
#: Per-label dev accuracy floor (every label has >= 6 dev clauses).
DEV_LABEL_MIN = 0.6


def dev(path: Path = DEV_PATH) -> list[dict]:
    return json.loads(path.read_text(encoding="utf-8"))["clauses"]


def test_model_file_loads_and_is_small():
    assert cm.MODEL_PATH.stat().st_size <= 5 * 1024 * 1024
    m = cm.ClauseModel.load(cm.MODEL_PATH)
    assert m.labels == cm.LABELS
    assert m.lookup.shape == (cm.BUCKETS,)
    assert m.weights.shape == (int((m.lookup >= 0).sum()), len(cm.LABELS))
    assert m.temperature > 0


def test_labels_match_the_corpus():
    assert set(cc.labels()) == set(cm.LABELS)


def test_a_bad_model_file_raises_model_error_with_its_path(tmp_path):
    bad = tmp_path / "clause_model.npz"
    bad.write_bytes(b"not a model")
    with pytest.raises(ModelError, match=re.escape(str(bad))):
        cm.ClauseModel.load(bad)
    with pytest.raises(ModelError, match="missing.npz"):
        cm.ClauseModel.load(tmp_path / "missing.npz")


def test_guesses_are_deterministic_and_sum_to_one():
    texts = [d["text"] for d in dev()[:40]] + ["", "PLACE", "?"]
    a = cm.guess_many(texts)
    b = [cm.guess(t) for t in texts]
    assert a == b
    for g in a:
        assert g.label in cm.LABELS
        assert set(g.probs) == set(cm.LABELS)
        assert abs(sum(g.probs.values()) - 1.0) < 1e-5
        assert g.prob == max(g.probs.values()) == g.probs[g.label]


def test_features_are_stable():
    # crc32, not Python's salted hash(): the same indices in every process
    assert cm.features("the PLACE floor is still wet") == cm.features("the PLACE floor is still wet")
    assert cm.features("The  PLACE floor is STILL wet!") == cm.features("the PLACE floor is still wet")
    assert cm.words_of("collect it from PLACE") == ["collect", "it", "from", "<P>"]
    assert all(0 <= i < cm.BUCKETS for i in cm.features("anything at all, really?"))


@pytest.mark.parametrize("text,label", [
    ("the PLACE floor is still wet", "avoid_place"),
    ("collect the parcel from PLACE on the way", "via_place"),
    ("PLACE is open again", "place_ok"),
    ("what is the weather like", "offtopic"),
    ("thanks", "filler"),
    ("take the lift to the third floor", "unsupported"),
    ("then head to the goal", "goal"),
])
def test_the_briefs_examples(text, label):
    assert cm.guess(text).label == label


def test_dev_accuracy_holds():
    items = dev()
    assert len(items) >= 150
    guesses = cm.guess_many([d["text"] for d in items])
    right = [g.label == d["label"] for g, d in zip(guesses, items)]
    assert np.mean(right) >= DEV_ACCURACY_MIN
    for label in cm.LABELS:
        mine = [r for r, d in zip(right, items) if d["label"] == label]
        assert mine, label
        assert np.mean(mine) >= DEV_LABEL_MIN, label


@pytest.mark.parametrize("path,bound", [(DEV2_PATH, DEV2_ACCURACY_MIN), (DEV3_PATH, DEV3_ACCURACY_MIN)])
def test_later_dev_batches_accuracy_holds(path, bound):
    items = dev(path)
    guesses = cm.guess_many([d["text"] for d in items])
    assert np.mean([g.label == d["label"] for g, d in zip(guesses, items)]) >= bound


def test_speed():
    texts = [d["text"] for d in dev()]
    cm.guess_many(texts)  # warm
    t0 = time.perf_counter()
    for _ in range(3):
        cm.guess_many(texts)
    per = (time.perf_counter() - t0) / (3 * len(texts))
    assert per < 2e-3  # target 0.3 ms warm; generous for loaded CI machines
    t0 = time.perf_counter()
    cm.ClauseModel.load(cm.MODEL_PATH)
    assert time.perf_counter() - t0 < 1.0  # target 50 ms


def test_generator_is_deterministic():
    a = cc.generate(3000, 7)
    assert a == cc.generate(3000, 7)
    assert a != cc.generate(3000, 8)
    assert len({t for t, _, _ in a}) == len(a)
    assert {lab for _, lab, _ in a} == set(cm.LABELS)
    assert all(t == t.strip() and "{" not in t and "(" not in t for t, _, _ in a)


# --- the frozen benchmark never appears in the training data or the dev set ------------

#: Benchmark clauses shorter than this many words are stock phrases ("please", "thanks",
#: "hurry up") that any two corpora share; longer ones, and whole sentences, must not be shared.
MIN_WORDS = 4


def test_no_benchmark_clause_in_training_data_or_dev():
    """Every benchmark sentence and every clause of it (>= MIN_WORDS words), as written and
    with its map's place names written "place" (as the model reads them), is neither a
    generated training clause (every corpus the training tool uses), nor a crude clause of
    one, nor a dev clause. Only counts are shown. With IGPRM_WRITE_CLAUSE_BLOCKLIST=1 the
    digests of our clauses that collide are written to the generator's blocklist (never the
    texts), so that the generator drops them."""
    from igprm.bench import reading as bench
    from igprm.regions import load_regions

    corpus = bench.load_corpus()
    names: set[str] = set()
    for key in corpus["maps"]:
        for name, aliases in load_regions(bench.regions_file(corpus, key)).place_names().items():
            names |= {cc.overlap_form(n) for n in (name, *aliases) if cc.overlap_form(n)}
    pattern = re.compile(r"\b(?:" + "|".join(re.escape(n) for n in sorted(names, key=len, reverse=True)) + r")\b")

    ours: set[str] = set()
    for rows in cc.training_corpora().values():
        ours |= {cc.overlap_form(t) for t, _, _ in rows}
    ours |= {cc.overlap_form(d["text"]) for p in (DEV_PATH, DEV2_PATH, DEV3_PATH) for d in dev(p)}
    ours |= {c for t in ours for c in cc.overlap_clauses(t)}

    counts = {"plain": [0, 0], "places": [0, 0]}
    shared: set[str] = set()
    for s in corpus["sentences"]:
        whole = cc.overlap_form(s["text"])
        clauses = [c for c in cc.overlap_clauses(s["text"]) if len(c.split()) >= MIN_WORDS]
        for kind, f in (("plain", lambda x: x), ("places", lambda x: pattern.sub("place", x))):
            hits = {f(c) for c in clauses if f(c) in ours} | ({f(whole)} & ours)
            counts[kind][0] += sum(f(c) in ours for c in clauses)
            counts[kind][1] += f(whole) in ours
            shared |= hits
    if os.environ.get("IGPRM_WRITE_CLAUSE_BLOCKLIST") == "1" and shared:
        old = cc.blocklist()
        digests = sorted(old | {cc.digest(x) for x in shared})
        cc.BLOCKLIST_PATH.write_text("# digests (igprm.reading.training.clause_corpus.digest) of generated or dev "
                                     "clauses found in the frozen reading benchmark; texts never shown\n"
                                     + "\n".join(digests) + "\n")
    assert counts == {"plain": [0, 0], "places": [0, 0]}  # counts only: no benchmark text is shown
