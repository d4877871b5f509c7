"""Instruction relevance: unrelated sentences refused, ambiguous ones flagged, calibration
tied to its reader, and the wiring into plan_on_map and the CLI.

The verdict tests use the bundled readers and calibrations (the adapted MiniLM through ONNX
Runtime); calibration mechanics run on a small reader over a fake embedder.
"""

from __future__ import annotations

import json
import logging

import numpy as np
import pytest
import torch
from hypothesis import given, settings
from hypothesis import strategies as st

import igprm
from igprm.cli import main
from igprm.embed import Projection, get_embedder
from igprm.envs import ENVS, INTENTS
from igprm.errors import (
    AmbiguousInstructionError,
    DatasetError,
    InstructionError,
    IrrelevantInstructionError, NotUnderstoodError,
    ModelError,
    ParameterError,
)
from igprm.instructions import CORPORA, load_corpus, load_unrelated, normalise
from igprm.model import CostModel, CostNet
from igprm.model.checkpoint import build_network, make_checkpoint, save_checkpoint
from igprm.dropin import build_map_roadmap, plan_on_map
from igprm.understanding import bundled_reader
from igprm.understanding import relevance as rel
from igprm.understanding.reader import Reader
from igprm.understanding.registry import adapted_name
from igprm.understanding.relevance import lookup as rel_lookup

from fakes import seeded_embedder

UNRELATED = ["what's the weather like tomorrow", "asdf qwer", "please charge your battery"]
PARAPHRASES = {
    "synthetic": ["aim for wider paths", "find the shortest route", "keep to the broad corridors",
                  "squeeze through the tight gaps"],
    "indoor": ["drive the cart slowly and avoid every step", "robot dog, hurry up",
               "the quadruped may climb the low steps but not the high ones"],
}
AMBIGUOUS = {"synthetic": "take the wide and the narrow passages", "indoor": "Go fast but be careful, cart."}
FAKE = "fake-relevance-embedder"


FakeEmbedder = seeded_embedder(FAKE, 16)


def small_reader(per_intent: int = 12, offset: int = 0) -> Reader:
    """A reader over the fake embedder, fitted on a few seen synthetic sentences."""
    by_intent = load_corpus("synthetic").by_intent("seen")
    pairs = [(t, i) for i, ts in by_intent.items() for t in ts[offset:offset + per_intent]]
    return Reader.fit("synthetic", FakeEmbedder(), sentences=pairs)


def tiny_payload(env: str = "synthetic") -> dict:
    """Checkpoint of a random-init network on the bundled adapted embedder of ``env``."""
    embedder = get_embedder(adapted_name(env))
    torch.manual_seed(0)
    layers = ["step_height"] if env == "indoor" else []
    net = CostNet("unet16", 4, layer_names=layers, backbone_kwargs={"base": 4, "depth": 2}).eval()
    payload = make_checkpoint(net, embedder_name=embedder.name, embedder_dim=embedder.dim,
                              projection_state=Projection(embedder.dim, 4, seed=1).to_state(),
                              data={"env": env, "intents": list(INTENTS[env]), "manifest_hash": "test",
                                    "pixel_scale_m": 1.0, "pixel_scale_source": "manifest"},
                              training={"epochs": 0, "best_epoch": 0, "val_loss": 1.0, "seed": 0})
    return payload


def tiny_model(env: str = "synthetic") -> CostModel:
    payload = tiny_payload(env)
    return CostModel(build_network(payload), payload, embedder=get_embedder(adapted_name(env)))


@pytest.fixture(scope="module")
def model() -> CostModel:
    return tiny_model()


def room() -> np.ndarray:
    occ = np.zeros((40, 40), dtype=bool)
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = True
    return occ


# ------------------------------------------------------------------ verdicts
@pytest.mark.parametrize("env", ENVS)
@pytest.mark.parametrize("text", UNRELATED)
def test_unrelated_sentences_are_refused_naming_the_closest_intents(env, text):
    with pytest.raises(IrrelevantInstructionError) as info:
        rel.check_relevance(text, env)
    message = str(info.value)
    assert "does not look like a planning instruction" in message and "--force" in message
    verdict = info.value.relevance
    assert verdict.verdict == "unrelated" and not verdict.ok
    assert verdict.score < verdict.threshold
    assert f"{verdict.score:.2f} < {verdict.threshold:.2f}" in message
    assert "closest supported intents" in message
    for intent in verdict.closest_intents[:2]:
        assert intent in message
        assert rel.intent_examples(env)[intent] in message
    assert isinstance(info.value, InstructionError) and isinstance(info.value, igprm.IgprmError)


@pytest.mark.parametrize("env", ENVS)
def test_seen_sentences_and_paraphrases_pass(env):
    seen = [texts[0] for texts in load_corpus(env, "paper").by_intent("seen").values()]
    for text in seen + PARAPHRASES[env]:
        verdict = rel.check_relevance(text, env)
        assert verdict.ok and verdict.verdict == "relevant", (text, verdict.message)
        assert verdict.score >= verdict.threshold
        assert verdict.intent == verdict.closest_intents[0]
        assert sorted(verdict.closest_intents) == sorted(INTENTS[env])
        assert verdict.message.startswith(f"understood as {verdict.intent}")
    assert rel.assess_relevance(seen[0], env).score == pytest.approx(1.0, abs=1e-4)  # itself


@pytest.mark.parametrize("env", ENVS)
def test_a_sentence_between_opposite_intents_is_flagged(env):
    text = AMBIGUOUS[env]
    verdict = rel.assess_relevance(text, env)
    assert verdict.verdict == "ambiguous" and not verdict.ok
    assert verdict.score >= verdict.threshold  # on topic, just contradictory
    with pytest.raises(AmbiguousInstructionError, match="sits between opposite intents") as info:
        rel.check_relevance(text, env)
    named = [i for i in INTENTS[env] if i in str(info.value)]
    assert any(rel.are_opposite(env, a, b) for a in named for b in named)


def test_force_returns_the_verdict_instead_of_raising(caplog):
    with caplog.at_level(logging.WARNING, logger="igprm.understanding.relevance"):
        verdict = rel.check_relevance("asdf qwer", "synthetic", force=True)
    assert verdict.verdict == "unrelated"
    assert "planning anyway" in caplog.text
    assert rel.check_relevance(AMBIGUOUS["synthetic"], "synthetic", force=True).verdict == "ambiguous"


@pytest.mark.parametrize("bad, match", [("", "empty"), ("   ", "empty"), (None, "string"),
                                        ("x" * 1001, "limit")])
def test_bad_instructions_raise_instruction_error_even_with_force(bad, match):
    with pytest.raises(InstructionError, match=match):
        rel.assess_relevance(bad, "synthetic")
    with pytest.raises(InstructionError, match=match):
        rel.check_relevance(bad, "synthetic", force=True)


def test_unknown_model_is_refused():
    with pytest.raises(ParameterError, match="environment name, a reader"):
        rel.assess_relevance("aim for wider paths", 42)
    with pytest.raises(ModelError):
        rel.assess_relevance("aim for wider paths", "no-such-env")


def test_a_reader_and_a_cost_model_on_that_reader_give_the_same_verdict(model):
    text = "keep to the broad corridors"
    by_name = rel.assess_relevance(text, "synthetic")
    by_reader = rel.assess_relevance(text, bundled_reader("synthetic"))
    by_model = rel.assess_relevance(text, model)
    assert by_name == by_reader
    assert by_model.score == pytest.approx(by_name.score) and by_model.verdict == by_name.verdict


def test_to_dict_is_plain_json():
    verdict = rel.assess_relevance("hello", "indoor")
    d = json.loads(json.dumps(verdict.to_dict()))
    assert d["verdict"] == verdict.verdict and d["ok"] is verdict.ok and d["env"] == "indoor"
    assert set(verdict.summary()) == {"verdict", "score", "threshold", "message"}


@settings(max_examples=25, deadline=None)
@given(st.text(min_size=1, max_size=120).filter(lambda t: t.strip()))
def test_score_lies_in_its_documented_range_for_any_text(text):
    verdict = rel.assess_relevance(text, "synthetic")
    low, high = rel.SCORE_RANGE
    assert low <= verdict.score <= high
    assert verdict.verdict in rel.VERDICTS
    assert sorted(verdict.closest_intents) == sorted(INTENTS["synthetic"])
    assert (verdict.verdict == "unrelated") == (verdict.score < verdict.threshold)


# ------------------------------------------------------------------ clauses and data
def test_clauses_split_at_conjunctions_and_drop_negated_or_robot_only_pieces():
    assert rel.clauses("take the wide and the narrow passages") == ["take the wide", "the narrow passages"]
    assert rel.clauses("Don't squeeze through, take the big one") == ["take the big one"]
    assert rel.clauses("Quick, quick, but mind every bump") == ["Quick", "quick", "mind every bump"]
    assert rel.clauses("Rush the cart over, but slowly.") == ["Rush the cart over", "slowly"]
    # pieces that only name the robot say who moves, not how
    assert rel.clauses("Okay robot dog, hurry up, trolley") == ["hurry up"]
    assert rel.clauses("Legged robot, climb the steps slowly") == ["climb the steps slowly"]
    assert rel.clauses("Wheel over at full speed") == ["Wheel over at full speed"]
    assert rel.clauses(" , ; ") == []


def test_unrelated_file_split_is_the_seeded_stratified_split():
    cal, held = rel.split_unrelated(0)
    assert cal == load_unrelated("calibration") and held == load_unrelated("heldout")
    categories = rel.unrelated_categories()
    assert len(load_unrelated()) >= 120 and len(categories) >= 8
    assert all(len(texts) >= 6 for texts in categories.values())
    for texts in categories.values():  # every category sits in both halves
        assert set(texts) & set(cal) and set(texts) & set(held)
    assert rel.split_unrelated(1) == rel.split_unrelated(1)
    assert rel.split_unrelated(1) != (cal, held)


@settings(max_examples=30, deadline=None)
@given(st.dictionaries(st.text(min_size=1, max_size=3), st.integers(0, 9), min_size=1, max_size=6),
       st.integers(0, 2**31))
def test_stratified_halves_cover_every_text_once_and_differ_by_at_most_one(sizes, seed):
    groups = {g: [f"{g}-{i}" for i in range(n)] for g, n in sizes.items()}
    first, second = rel.stratified_halves(groups, seed)
    every = [t for ts in groups.values() for t in ts]
    assert sorted(first + second) == sorted(every) and not set(first) & set(second)
    assert abs(len(first) - len(second)) <= 1
    assert (first, second) == rel.stratified_halves(groups, seed)


def test_ambiguous_data_is_new_text_with_valid_opposites():
    corpus = {normalise(s.text) for env in ENVS for name in CORPORA for s in load_corpus(env, name).sentences}
    unrelated = {normalise(t) for t in load_unrelated()}
    for env in ENVS:
        texts = rel.ambiguous_sentences(env)
        assert len(texts) >= 20
        keys = [normalise(t) for t in texts]
        assert len(set(keys)) == len(keys) and not set(keys) & (corpus | unrelated)
        for a, b in rel.opposites(env):
            assert rel.are_opposite(env, a[0], b[0]) and rel.are_opposite(env, b[0], a[0])
            assert not rel.are_opposite(env, a[0], a[0])
    assert not rel.are_opposite("synthetic", "shortest", "wide")
    assert not rel.are_opposite("indoor", "wheeled_rapid", "legged_rapid")
    cal, held = rel.split_ambiguous("indoor", 0)
    assert sorted(cal + held) == sorted(rel.ambiguous_sentences("indoor"))
    with pytest.raises(DatasetError):
        rel.opposites("outdoor")


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(-1, 1), min_size=1, max_size=30),
       st.lists(st.floats(-1, 1), min_size=1, max_size=30))
def test_best_threshold_maximises_balanced_accuracy(pos, neg):
    pos, neg = np.array(pos), np.array(neg)
    t = rel.best_threshold(pos, neg)
    bal = lambda x: ((pos >= x).mean() + (neg < x).mean()) / 2  # noqa: E731
    for x in np.concatenate([pos, neg, [-2.0, 2.0]]):
        assert bal(t) >= bal(x) - 1e-12


def test_best_threshold_separates_separable_scores():
    t = rel.best_threshold(np.array([0.8, 0.9, 0.95]), np.array([0.1, 0.3, 0.5]))
    assert 0.5 < t < 0.8
    metrics = rel.detection_metrics(np.array([0.8, 0.9, 0.4]), np.array([0.1, 0.3, 0.9]), t)
    for key in ("unrelated_recall", "unrelated_precision", "relevant_recall", "relevant_precision"):
        assert metrics[key] == pytest.approx(2 / 3, abs=1e-4)


# ------------------------------------------------------------------ calibration
def test_calibration_is_deterministic_for_a_seed():
    reader = small_reader()
    a = rel.calibrate(reader, seed=0).to_dict()
    b = rel.calibrate(reader, seed=0).to_dict()
    assert a == b
    c = rel.calibrate(reader, seed=3).to_dict()
    assert c["hashes"]["unrelated_heldout"] != a["hashes"]["unrelated_heldout"]
    assert rel.SCORE_RANGE[0] <= a["threshold"] <= rel.SCORE_RANGE[1]
    assert a["embedder"] == FAKE and a["reader_hash"] == rel.reader_hash(reader)
    assert a["clause_confidence"] in rel.CLAUSE_CONFIDENCES and a["whole_confidence"] in rel.WHOLE_CONFIDENCES
    with pytest.raises(ParameterError, match="seed"):
        rel.calibrate(reader, seed=-1)


@pytest.mark.parametrize("env", ENVS)
def test_bundled_calibration_belongs_to_the_bundled_reader(env):
    cal = rel.load_calibration(rel.bundled_calibration_path(env), bundled_reader(env))
    assert cal.env == env and cal.embedder == bundled_reader(env).embedder_name
    assert cal.info["adapter_hash"].startswith(cal.embedder.rsplit("@", 1)[1])
    assert rel.calibration_for(env) == cal
    for key in ("unrelated_precision", "unrelated_recall", "relevant_precision", "relevant_recall",
                "ambiguous_recall", "clear_flagged_rate"):
        assert 0 <= cal.info["heldout"][key] <= 1


def test_a_calibration_of_another_adapter_or_reader_is_refused(tmp_path):
    reader = bundled_reader("synthetic")
    data = json.loads(rel.bundled_calibration_path("synthetic").read_text())
    other = dict(data, embedder="minilm+adapter:synthetic@0123456789ab")
    (tmp_path / "other.json").write_text(json.dumps(other))
    with pytest.raises(ModelError, match="another adapter.*igprm instructions calibrate --env synthetic"):
        rel.load_calibration(tmp_path / "other.json", reader)
    refit = dict(data, reader_hash="0" * 64)
    (tmp_path / "refit.json").write_text(json.dumps(refit))
    with pytest.raises(ModelError, match="refitted readout"):
        rel.load_calibration(tmp_path / "refit.json", reader)
    rel.load_calibration(tmp_path / "refit.json")  # without a reader nothing is compared
    (tmp_path / "bad.json").write_text("{not json")
    with pytest.raises(ModelError, match="cannot be read"):
        rel.load_calibration(tmp_path / "bad.json")
    (tmp_path / "old.json").write_text(json.dumps(dict(data, format=99)))
    with pytest.raises(ModelError, match="format 99"):
        rel.load_calibration(tmp_path / "old.json")
    with pytest.raises(ModelError, match="does not exist"):
        rel.load_calibration(tmp_path / "missing.json")


def test_a_reader_without_calibration_is_calibrated_once_and_cached_on_disk(monkeypatch, tmp_path, caplog):
    monkeypatch.setenv("IGPRM_CACHE_DIR", str(tmp_path))
    reader = small_reader(offset=12)
    first = rel.calibration_for(reader)
    assert first.reader_hash == rel.reader_hash(reader)
    assert list((tmp_path / "relevance").glob("calibration-*.json"))
    rel_lookup._CALIBRATIONS.clear()
    assert rel.calibration_for(reader) == first  # read back from the disk cache
    # A bundled file made for another reader of the same embedder: a warning, then calibration.
    rel_lookup._CALIBRATIONS.clear()
    monkeypatch.setattr(rel_lookup, "bundled_calibration_path", lambda env: tmp_path / "bundled.json")
    rel.calibrate(small_reader(offset=24), seed=0).save(tmp_path / "bundled.json")
    with caplog.at_level(logging.WARNING, logger="igprm.understanding.relevance"):
        assert rel.calibration_for(reader) == first
    assert "refitted readout" in caplog.text


# ------------------------------------------------------------------ planning and the CLI
def test_plan_on_map_refuses_an_unrelated_instruction_unless_forced(model):
    """The planner's gate is the reader's (the same for every model); the embedding
    relevance check informs and refuses nothing."""
    occ = room()
    with pytest.raises(NotUnderstoodError, match="nothing about the route"):
        plan_on_map(occ, (5.5, 5.5), (30.5, 30.5), "what's the weather like tomorrow", model=model, nodes=40)
    with pytest.raises(AmbiguousInstructionError):
        build_map_roadmap(occ, AMBIGUOUS["synthetic"], model=model, nodes=40)
    forced = plan_on_map(occ, (5.5, 5.5), (30.5, 30.5), "what's the weather like tomorrow", model=model,
                         nodes=40, force=True)
    assert forced.success
    assert any("nothing about the route" in n and "forced" in n for n in forced.notes)
    ok = plan_on_map(occ, (5.5, 5.5), (30.5, 30.5), "keep to the broad corridors", model=model, nodes=40)
    assert "relevance" not in ok.interpretation and not any("forced" in n for n in ok.notes)
    assert ok.interpretation["reading"]["passage"] == "wide" and ok.interpretation["intent"] == "wide"
    assert ok.timings["relevance_ms"] >= 0
    # A cost map instead of an instruction is not judged.
    plain = plan_on_map(occ, (5.5, 5.5), (30.5, 30.5), cost=np.zeros(occ.shape), nodes=40)
    assert plain.interpretation is None


def test_cli_plan_refuses_with_one_line_and_force_plans(tmp_path, capsys):
    checkpoint = save_checkpoint(tmp_path / "tiny.pt", tiny_payload())
    np.save(tmp_path / "room.npy", room())
    argv = ["plan", "--map", str(tmp_path / "room.npy"), "--model", str(checkpoint), "--start", "5.5,5.5",
            "--goal", "30.5,30.5", "--nodes", "40", "--instruction", "asdf qwer"]
    assert main(argv) == 1
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "says nothing about the route: 'asdf qwer'" in err
    assert main(argv + ["--force", "--json"]) == 0
    summary = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert summary["refusal"] is None and any("forced" in n for n in summary["notes"])


def test_cli_model_checkpoint_names_its_reader_and_the_library_refers_to_it(tmp_path, capsys):
    checkpoint = save_checkpoint(tmp_path / "tiny.pt", tiny_payload())
    assert main(["interpret", "--model", str(checkpoint), "--json", "take the wide gap"]) == 0
    out = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert out["env"] == "synthetic" and out["embedder"] == bundled_reader("synthetic").embedder_name
    with pytest.raises(ModelError, match="cost-model checkpoint"):
        rel.assess_relevance("take the wide gap", str(checkpoint))


def test_cli_interpret_shows_the_verdict(capsys):
    assert main(["interpret", "--model", "indoor", "--json", "robot dog, hurry up", "asdf qwer"]) == 0
    out = capsys.readouterr().out.strip().splitlines()
    assert any(line.strip().startswith("embedding relevance relevant:") for line in out)
    assert any(line.strip().startswith("refused: the sentence says nothing about the route") for line in out)
    rows = json.loads(out[-1])["sentences"]
    assert [r["relevance"]["verdict"] for r in rows] == ["relevant", "unrelated"]
    assert rows[0]["refusal"] is None and "asdf qwer" in rows[1]["refusal"]


@pytest.mark.slow
@pytest.mark.parametrize("env", ENVS)
def test_bundled_calibration_is_reproduced_by_calibrate(env):
    fresh = rel.calibrate(env, seed=0).to_dict()
    stored = json.loads(rel.bundled_calibration_path(env).read_text())
    assert fresh == stored
