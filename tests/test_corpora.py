"""The instruction corpora: sizes, splits, overlap rules, templates and loader errors."""

from __future__ import annotations

import dataclasses
import json
import re
from collections import Counter
from importlib import resources

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from igprm.envs import ENVS, INTENTS
from igprm.errors import DatasetError, IgprmError
from igprm.instructions import (
    CORPORA,
    Corpus,
    Sentence,
    all_sentences,
    corpus_stats,
    load_corpus,
    load_corpus_file,
    load_instruction_file,
    load_unrelated,
    max_jaccard,
    normalise,
    overlap_stats,
    robot_types,
    token_jaccard,
)
import runpy
from pathlib import Path
from types import SimpleNamespace

#: The corpus template generator is an authoring tool (tools/), not part of the wheel.
templates = SimpleNamespace(**runpy.run_path(str(Path(__file__).resolve().parents[1] / "tools" / "corpus_templates.py")))
from igprm.instructions.corpus import has_negation_cue


def raw(env: str, corpus: str) -> dict:
    path = resources.files("igprm.instructions").joinpath("data", f"{env}_{corpus}.json")
    return json.loads(path.read_text(encoding="utf-8"))


def counts(corpus: Corpus) -> Counter:
    return Counter((s.intent, s.split) for s in corpus.sentences)


# ------------------------------------------------------------------ sizes and splits
def test_paper_synthetic_has_132_sentences_44_per_intent():
    corpus = load_corpus("synthetic", "paper")
    assert len(corpus) == 132
    per_intent = Counter(s.intent for s in corpus.sentences)
    assert per_intent == {"narrow": 44, "wide": 44, "shortest": 44}


def test_paper_indoor_has_90_sentences_22_or_23_per_intent():
    corpus = load_corpus("indoor", "paper")
    assert len(corpus) == 90
    per_intent = Counter(s.intent for s in corpus.sentences)
    assert set(per_intent) == set(INTENTS["indoor"])
    assert all(n in (22, 23) for n in per_intent.values())


@pytest.mark.parametrize("env", ENVS)
def test_paper_unseen_share_is_about_a_quarter(env):
    corpus = load_corpus(env, "paper")
    share = len(corpus.split("unseen")) / len(corpus)
    assert 0.2 <= share <= 0.3


@pytest.mark.parametrize("env,seen_min,unseen_min", [("synthetic", 150, 40), ("indoor", 60, 20)])
def test_extended_minimums_per_intent_and_split(env, seen_min, unseen_min):
    c = counts(load_corpus(env, "extended"))
    for intent in INTENTS[env]:
        assert c[intent, "seen"] >= seen_min, intent
        assert c[intent, "unseen"] >= unseen_min, intent


@pytest.mark.parametrize("env", ENVS)
@pytest.mark.parametrize("name", CORPORA)
def test_every_intent_in_both_splits(env, name):
    c = counts(load_corpus(env, name))
    for intent in INTENTS[env]:
        assert c[intent, "seen"] > 0 and c[intent, "unseen"] > 0, (intent, c)


def test_default_corpus_is_extended():
    assert load_corpus("synthetic") is load_corpus("synthetic", "extended")


@pytest.mark.parametrize("env", ENVS)
@pytest.mark.parametrize("name", CORPORA)
def test_no_duplicates_within_a_corpus(env, name):
    keys = [normalise(s.text) for s in load_corpus(env, name).sentences]
    assert len(keys) == len(set(keys))


@pytest.mark.parametrize("env", ENVS)
def test_no_unseen_sentence_in_any_seen_split(env):
    seen = {normalise(s.text) for name in CORPORA for s in load_corpus(env, name).split("seen")}
    unseen = {normalise(s.text) for name in CORPORA for s in load_corpus(env, name).split("unseen")}
    assert seen and unseen
    assert not seen & unseen


@pytest.mark.parametrize("env", ENVS)
def test_no_near_duplicates_across_splits(env):
    seen = [s.text for s in all_sentences(env, "seen")]
    unseen = [s.text for s in all_sentences(env, "unseen")]
    scores = max_jaccard(unseen, seen)
    worst = int(np.argmax(scores))
    assert max(scores) <= 0.8, (unseen[worst], max(scores))


@pytest.mark.parametrize("env", ENVS)
def test_stats_agree_with_the_corpus(env):
    corpus = load_corpus(env, "extended")
    stats = corpus_stats(corpus)
    assert sum(v["seen"] + v["unseen"] for v in stats.values()) == len(corpus)
    assert sum(v["negation_seen"] + v["negation_unseen"] for v in stats.values()) == \
        sum(s.negation for s in corpus.sentences)
    overlap = overlap_stats(env)
    assert sum(overlap["histogram"]) == overlap["unseen"] == len(all_sentences(env, "unseen"))
    assert overlap["min"] <= overlap["median"] <= overlap["max"] <= 0.8
    assert overlap["histogram"][-1] == 0


@pytest.mark.parametrize("env", ENVS)
def test_unseen_sentences_share_no_template_frame(env):
    for s in all_sentences(env, "unseen"):
        frame = templates.matching_frame(s.text, env)
        assert frame is None, (s.text, frame)


@pytest.mark.parametrize("env", ENVS)
def test_extended_unseen_is_hand_written(env):
    for entry in raw(env, "extended")["sentences"]:
        if entry["split"] == "unseen":
            assert entry.get("source", "hand") == "hand", entry


@pytest.mark.parametrize("env", ENVS)
def test_paper_corpus_is_hand_written_and_inside_the_extended_one(env):
    assert all(e.get("source", "hand") == "hand" for e in raw(env, "paper")["sentences"])
    extended = {(normalise(s.text), s.intent, s.split) for s in load_corpus(env, "extended").sentences}
    for s in load_corpus(env, "paper").sentences:
        assert (normalise(s.text), s.intent, s.split) in extended, s.text


# ------------------------------------------------------------------ negations and robot words
def test_synthetic_negation_counts():
    c = Counter((s.intent, s.split) for s in load_corpus("synthetic", "extended").sentences if s.negation)
    for intent in INTENTS["synthetic"]:
        assert c[intent, "seen"] + c[intent, "unseen"] >= 15, intent
        assert c[intent, "seen"] >= 5 and c[intent, "unseen"] >= 5, intent
    paper = Counter(s.intent for s in load_corpus("synthetic", "paper").sentences if s.negation)
    assert all(paper[i] >= 3 for i in INTENTS["synthetic"])


def test_indoor_negations_in_every_intent_and_split():
    c = Counter((s.intent, s.split) for s in load_corpus("indoor", "extended").sentences if s.negation)
    for intent in INTENTS["indoor"]:
        assert c[intent, "seen"] >= 3 and c[intent, "unseen"] >= 3, intent


@pytest.mark.parametrize("env", ENVS)
@pytest.mark.parametrize("name", CORPORA)
def test_negation_entries_contain_a_negation_cue(env, name):
    for s in load_corpus(env, name).sentences:
        if s.negation:
            assert has_negation_cue(s.text), s.text


@pytest.mark.parametrize("name", CORPORA)
def test_indoor_sentences_name_exactly_their_robot_type(name):
    for s in load_corpus("indoor", name).sentences:
        expected = s.intent.split("_")[0]
        assert robot_types(s.text) == {expected}, (s.text, robot_types(s.text))


def test_robot_types_keyword_examples():
    assert robot_types("Send the AGV over there") == {"wheeled"}
    assert robot_types("the four-legged robot should hurry") == {"legged"}
    assert robot_types("a wheelchair and a robot dog") == {"wheeled", "legged"}
    assert robot_types("go to the kitchen carefully") == set()


# ------------------------------------------------------------------ templates
@pytest.mark.parametrize("env", ENVS)
def test_every_frame_fills_for_its_intents(env):
    rng = np.random.default_rng(0)
    for intent, frames in templates.FRAMES[env].items():
        for frame in frames:
            text = templates.fill(frame, env, intent, rng)
            assert "{" not in text and normalise(text)
            assert frame.negation is False or has_negation_cue(text), text


@pytest.mark.parametrize("env", ENVS)
def test_generator_is_deterministic(env):
    a = templates.generate(env, seed=7, per_intent=20)
    b = templates.generate(env, seed=7, per_intent=20)
    c = templates.generate(env, seed=8, per_intent=20)
    assert a == b
    assert a != c
    assert Counter(s.intent for s in a) == {i: 20 for i in INTENTS[env]}
    assert all(s.split == "seen" for s in a)


def test_generator_respects_exclusions():
    first = templates.generate("synthetic", seed=3, per_intent=10)
    again = templates.generate("synthetic", seed=3, per_intent=10, exclude=[s.text for s in first])
    assert not {normalise(s.text) for s in first} & {normalise(s.text) for s in again}
    away = ["take the narrow passages"]
    kept = templates.generate("synthetic", seed=3, per_intent=30, keep_away=away, threshold=0.5)
    assert all(token_jaccard(s.text, away[0]) <= 0.5 for s in kept)


def test_generator_rejects_bad_arguments():
    with pytest.raises(IgprmError):
        templates.generate("synthetic", per_intent=-1)
    with pytest.raises(IgprmError):
        templates.generate("synthetic", threshold=1.5)
    with pytest.raises(DatasetError):
        templates.generate("mars")


@pytest.mark.parametrize("env", ENVS)
def test_json_template_entries_equal_the_generator_output(env):
    data = raw(env, "extended")
    hand = [e for e in data["sentences"] if e["source"] == "hand"]
    stored = [(e["text"], e["intent"], e.get("negation", False))
              for e in data["sentences"] if e["source"] == "template"]
    unseen = [e["text"] for e in hand if e["split"] == "unseen"]
    unseen += [s.text for s in load_corpus(env, "paper").split("unseen")]
    made = templates.extended_templates(env, [e["text"] for e in hand if e["split"] == "seen"], unseen,
                                        seed=data["generator"]["seed"],
                                        per_intent=data["generator"]["per_intent"])
    assert stored == [(s.text, s.intent, s.negation) for s in made]
    assert len(stored) == templates.TEMPLATES_PER_INTENT[env] * len(INTENTS[env])


def test_rebuild_reproduces_the_packaged_file(tmp_path):
    src = resources.files("igprm.instructions").joinpath("data", "indoor_extended.json")
    copy = tmp_path / "indoor_extended.json"
    copy.write_text(src.read_text(encoding="utf-8"), encoding="utf-8")
    n = templates.rebuild_extended_file(copy, "indoor")
    assert n == templates.TEMPLATES_PER_INTENT["indoor"] * 4
    assert copy.read_text(encoding="utf-8") == src.read_text(encoding="utf-8")


def test_matching_frame_finds_template_sentences():
    s = templates.generate("indoor", seed=1, per_intent=5)
    # sentences without a typo fit their frame
    hits = [templates.matching_frame(x.text, "indoor") for x in s]
    assert sum(h is not None for h in hits) >= len(s) - 3
    assert templates.matching_frame("Prance daintily to the lab, robot dog.", "indoor") is None


# ------------------------------------------------------------------ normalise and similarity
def test_normalise_examples():
    assert normalise("Don't  squeeze-through!") == "dont squeeze through"
    assert normalise("  Prefer TEH wider corridors... ") == "prefer teh wider corridors"
    assert normalise("¿Dónde está?") == "dónde está"


_text = st.text(alphabet=st.characters(min_codepoint=32, max_codepoint=0x24F), max_size=60)


@settings(max_examples=200, deadline=None)
@given(_text)
def test_normalise_is_idempotent_and_clean(text):
    out = normalise(text)
    assert normalise(out) == out
    assert out == out.strip() and "  " not in out
    assert not re.search(r"[!\"#$%&()*+,./:;<=>?@\[\]^_{|}~'-]", out)


@settings(max_examples=100, deadline=None)
@given(st.lists(st.text(alphabet="abcdefghij", min_size=1, max_size=6), min_size=1, max_size=6))
def test_normalise_ignores_case_and_punctuation(words):
    plain = " ".join(words)
    noisy = ",  ".join(w.upper() for w in words) + "?!"
    assert normalise(noisy) == normalise(plain)
    assert token_jaccard(noisy, plain) == 1.0


def test_token_jaccard_values():
    assert token_jaccard("take the narrow gap", "take the wide gap") == pytest.approx(3 / 5)
    assert token_jaccard("a b", "c d") == 0.0
    assert max_jaccard(["a b"], []) == [0.0]


# ------------------------------------------------------------------ Corpus API
def test_corpus_api():
    corpus = load_corpus("indoor", "paper")
    assert corpus.env == "indoor" and corpus.name == "paper"
    assert all(isinstance(s, Sentence) for s in corpus.sentences)
    seen = corpus.split("seen")
    assert len(seen) + len(corpus.split("unseen")) == len(corpus)
    grouped = corpus.by_intent("seen")
    assert list(grouped) == list(INTENTS["indoor"])
    assert sum(map(len, grouped.values())) == len(seen)
    assert sum(map(len, corpus.by_intent().values())) == len(corpus)
    with pytest.raises(DatasetError, match="unknown split"):
        corpus.split("train")
    with pytest.raises(DatasetError, match="unknown split"):
        corpus.by_intent("test")
    with pytest.raises(dataclasses.FrozenInstanceError):
        corpus.sentences[0].text = "x"  # type: ignore[misc]


def test_corpus_hash_is_stable_and_content_based(tmp_path):
    corpus = load_corpus("synthetic", "paper")
    assert re.fullmatch(r"[0-9a-f]{64}", corpus.hash)
    data = raw("synthetic", "paper")
    path = tmp_path / "copy.json"
    path.write_text(json.dumps(data), encoding="utf-8")
    assert load_corpus_file(path, "synthetic").hash == corpus.hash
    data["sentences"][0]["text"] += " now"
    path.write_text(json.dumps(data), encoding="utf-8")
    assert load_corpus_file(path, "synthetic").hash != corpus.hash
    assert load_corpus("synthetic", "extended").hash != corpus.hash


def test_unknown_env_and_corpus():
    with pytest.raises(DatasetError, match="unknown environment"):
        load_corpus("mars")
    with pytest.raises(DatasetError, match="unknown corpus"):
        load_corpus("synthetic", "gpt")


# ------------------------------------------------------------------ user corpus files
def write(tmp_path, obj, name="user.json"):
    path = tmp_path / name
    path.write_text(obj if isinstance(obj, str) else json.dumps(obj), encoding="utf-8")
    return path


def good_entries():
    return [{"text": "Go wide.", "intent": "wide", "split": "seen"},
            {"text": "Go narrow.", "intent": "narrow", "split": "unseen", "negation": False}]


def test_load_corpus_file_reads_a_list_or_an_object(tmp_path):
    corpus = load_corpus_file(write(tmp_path, good_entries()), "synthetic")
    assert corpus.name == "user" and len(corpus) == 2
    assert corpus.sentences[0] == Sentence("Go wide.", "wide", "seen", False)
    obj = load_corpus_file(write(tmp_path, {"env": "synthetic", "sentences": good_entries()}), "synthetic")
    assert obj.sentences == corpus.sentences


@pytest.mark.parametrize("change,message", [
    (lambda e: e[0].update(intent="wheeled_careful"), "unknown intent"),
    (lambda e: e.append({"text": "go   WIDE!", "intent": "wide", "split": "seen"}), "duplicate sentence"),
    (lambda e: e[0].update(text=" ?! "), "empty text"),
    (lambda e: e[0].update(text=3), "text must be a string"),
    (lambda e: e[0].pop("split"), "missing key"),
    (lambda e: e[0].pop("text"), "missing key"),
    (lambda e: e[0].update(negaton=True), "unknown key"),
    (lambda e: e[0].update(split="train"), "unknown split"),
    (lambda e: e[0].update(negation="yes"), "negation must be"),
    (lambda e: e[0].update(source="gpt"), "unknown source"),
    (lambda e: e.append("just a string"), "must be an object"),
])
def test_load_corpus_file_errors(tmp_path, change, message):
    entries = good_entries()
    change(entries)
    with pytest.raises(DatasetError, match=message):
        load_corpus_file(write(tmp_path, entries), "synthetic")


@pytest.mark.parametrize("content,message", [
    ("{not json", "not valid JSON"),
    ([], "no sentences"),
    ({"sentences": []}, "no sentences"),
    ({"env": "indoor", "sentences": good_entries()}, "environment 'indoor'"),
    ({"texts": []}, "'sentences' list"),
    ("42", "expected a list"),
])
def test_load_corpus_file_bad_files(tmp_path, content, message):
    with pytest.raises(DatasetError, match=message):
        load_corpus_file(write(tmp_path, content), "synthetic")


def test_load_corpus_file_missing_file_and_env(tmp_path):
    with pytest.raises(DatasetError, match="not found"):
        load_corpus_file(tmp_path / "nope.json", "synthetic")
    with pytest.raises(DatasetError, match="unknown environment"):
        load_corpus_file(write(tmp_path, good_entries()), "outdoor")


# ------------------------------------------------------------------ instruction files
def test_load_instruction_file(tmp_path):
    path = write(tmp_path, {"legged_rapid": ["Run, robot dog!"],
                            "wheeled_careful": ["Gently, AGV.", "Slow cart."]})
    out = load_instruction_file(path, "indoor")
    assert list(out) == ["wheeled_careful", "legged_rapid"]  # environment order
    assert out["wheeled_careful"] == ["Gently, AGV.", "Slow cart."]


@pytest.mark.parametrize("content,message", [
    ("[1, 2", "not valid JSON"),
    ({}, "no sentences"),
    (["Go wide"], "expected an object"),
    ({"wider": ["Go wide"]}, "unknown intent"),
    ({"wide": []}, "has no sentences"),
    ({"wide": ["  "]}, "empty text"),
    ({"wide": [7]}, "must be a string"),
    ({"wide": {"a": 1}}, "list of sentences"),
    ({"wide": ["Go big"], "narrow": ["go big!"]}, "both"),
])
def test_load_instruction_file_errors(tmp_path, content, message):
    with pytest.raises(DatasetError, match=message):
        load_instruction_file(write(tmp_path, content), "synthetic")


# ------------------------------------------------------------------ unrelated sentences
def test_unrelated_sentences():
    both = load_unrelated()
    cal, held = load_unrelated("calibration"), load_unrelated("heldout")
    assert len(both) >= 120
    assert abs(len(cal) - len(held)) <= 1 and len(cal) + len(held) == len(both)
    assert not set(cal) & set(held)
    corpus_keys = {normalise(s.text) for env in ENVS for name in CORPORA
                   for s in load_corpus(env, name).sentences}
    assert not {normalise(t) for t in both} & corpus_keys
    with pytest.raises(DatasetError, match="unknown split"):
        load_unrelated("seen")
