"""Tests of igprm.understanding: adapters, the reader, the report, interpret and its CLI."""

from __future__ import annotations

import dataclasses
import json
import zlib
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from igprm import cli
from igprm.embed import MAX_INSTRUCTION_CHARS, Embedder, registry
from igprm.errors import DatasetError, InstructionError, ModelError, ParameterError
from igprm.instructions import load_corpus, normalise
from igprm.understanding import api
from igprm.understanding.adapter import Adapter, AdaptedEmbedder, AdapterConfig, check_base, train_adapter
from igprm.understanding.reader import Reader
from igprm.understanding.registry import (ADAPTER_FILE, READER_FILE, adapted_embedder, bundled_dir,
                                          bundled_envs, split_ref)
from igprm.understanding.report import build_report, leakage_check

TINY = [("take the narrow gap", "narrow"), ("squeeze through small openings", "narrow"),
        ("use the tight passage", "narrow"), ("prefer slim gaps", "narrow"),
        ("take the wide gap", "wide"), ("go through big openings", "wide"),
        ("use the roomy passage", "wide"), ("prefer broad gaps", "wide"),
        ("take the shortest route", "shortest"), ("go fast", "shortest"),
        ("hurry to the goal", "shortest"), ("direct path please", "shortest")]
TINY_CONFIG = AdapterConfig(rank=2, top_layers=1, steps=3, per_intent=2, seed=0)


class BagOfWords(Embedder):
    """Deterministic embedder: the sum of a fixed random vector per word, normalised."""

    name = "test-bow"
    dim = 32

    def _embed(self, texts: list[str]) -> np.ndarray:
        out = np.zeros((len(texts), self.dim))
        for row, text in enumerate(texts):
            for word in normalise(text).split():
                out[row] += np.random.default_rng(zlib.crc32(word.encode())).normal(size=self.dim)
        out[:, 0] += 1e-3  # no all-zero rows
        return out


@pytest.fixture(scope="module")
def tiny_adapter() -> Adapter:
    return train_adapter("synthetic", sentences=TINY, config=TINY_CONFIG, progress=False)


_CACHE: dict[str, Reader] = {}


def _shared_bow_reader() -> Reader:
    if "bow" not in _CACHE:
        _CACHE["bow"] = Reader.fit("synthetic", BagOfWords())
    return _CACHE["bow"]


@pytest.fixture(scope="module")
def bow_reader() -> Reader:
    return _shared_bow_reader()


@pytest.fixture
def bow_registered(monkeypatch: pytest.MonkeyPatch) -> None:
    """The bag-of-words embedder is registered for this test only."""
    monkeypatch.setattr(registry, "_FACTORIES", dict(registry._FACTORIES))
    monkeypatch.setattr(registry, "_SHARED", {})
    registry.register_embedder(BagOfWords.name, BagOfWords)


# ------------------------------------------------------------------------ adapter
def test_adapter_config_rejects_bad_values() -> None:
    for bad in ({"rank": 0}, {"steps": -1}, {"lr": 0}, {"temperature": "x"}, {"dropout": 1.0},
                {"seed": -2}, {"per_intent": 1.5}):
        with pytest.raises(ParameterError):
            AdapterConfig(**bad)


def test_training_refuses_unknown_intents_and_tiny_intents() -> None:
    with pytest.raises(ParameterError, match="intent 'fast'"):
        train_adapter("synthetic", sentences=[*TINY, ("zoom", "fast")], config=TINY_CONFIG, progress=False)
    with pytest.raises(ParameterError, match="at least 2"):
        train_adapter("synthetic", sentences=TINY[:9], config=TINY_CONFIG, progress=False)


def test_same_seed_gives_the_same_adapter(tiny_adapter: Adapter) -> None:
    again = train_adapter("synthetic", sentences=TINY, config=TINY_CONFIG, progress=False)
    assert again.hash == tiny_adapter.hash
    assert all(np.array_equal(again.tensors[k], v) for k, v in tiny_adapter.tensors.items())
    other = train_adapter("synthetic", sentences=TINY, config=dataclasses.replace(TINY_CONFIG, seed=1),
                          progress=False)
    assert other.hash != tiny_adapter.hash


def test_training_moves_the_lora_weights(tiny_adapter: Adapter) -> None:
    assert tiny_adapter.layers == (5,)
    lora_b = [v for k, v in tiny_adapter.tensors.items() if "lora_B" in k]
    assert lora_b and any(np.abs(b).max() > 0 for b in lora_b)  # B starts at zero


def test_adapter_save_load_gives_identical_embeddings(tiny_adapter: Adapter, tmp_path: Path) -> None:
    path = tiny_adapter.save(tmp_path / "a.npz")
    loaded = Adapter.load(path, base="minilm", expect_hash=tiny_adapter.hash[:12])
    assert loaded.hash == tiny_adapter.hash and loaded.meta() == tiny_adapter.meta()
    texts = ["take the narrow gap", "Avoid the wide openings."]
    first = AdaptedEmbedder(tiny_adapter, str(path), backend="torch").embed(texts)
    second = AdaptedEmbedder(loaded, str(path), backend="torch").embed(texts)
    np.testing.assert_array_equal(first, second)
    assert first.shape == (2, 384)
    np.testing.assert_allclose(np.linalg.norm(first, axis=1), 1.0, atol=1e-5)


def test_adapter_of_another_base_encoder_is_refused(tiny_adapter: Adapter, tmp_path: Path) -> None:
    foreign = dataclasses.replace(tiny_adapter, base="all-mpnet-base-v2")
    path = foreign.save(tmp_path / "mpnet.npz")
    with pytest.raises(ModelError, match="trained on base encoder 'all-mpnet-base-v2', not 'all-MiniLM-L6-v2'"):
        Adapter.load(path, base="minilm")
    with pytest.raises(ModelError, match="trained on base encoder"):
        adapted_embedder("minilm", str(path))
    other_weights = dataclasses.replace(tiny_adapter, base_fingerprint="0" * 16)
    with pytest.raises(ModelError, match="fingerprint 0000000000000000; the installed all-MiniLM-L6-v2 has"):
        check_base(other_weights)


def test_adapter_hash_mismatch_is_refused(tiny_adapter: Adapter, tmp_path: Path) -> None:
    path = tiny_adapter.save(tmp_path / "a.npz")
    embedder = adapted_embedder("minilm", str(path))
    assert embedder.name == f"minilm+adapter:{path}@{tiny_adapter.hash[:12]}"
    with pytest.raises(ModelError, match="but deadbeef0000 was asked for"):
        adapted_embedder("minilm", f"{path}@deadbeef0000")
    with pytest.raises(ModelError, match="expected deadbeef"):
        Adapter.load(path, expect_hash="deadbeef")


def test_bad_adapter_files(tmp_path: Path) -> None:
    with pytest.raises(ModelError, match="does not exist"):
        Adapter.load(tmp_path / "missing.npz")
    junk = tmp_path / "junk.npz"
    junk.write_bytes(b"not a zip")
    with pytest.raises(ModelError, match="cannot be read"):
        Adapter.load(junk)
    with pytest.raises(ModelError, match="neither a bundled environment"):
        adapted_embedder("minilm", str(tmp_path / "nope.npz"))


def test_split_ref() -> None:
    assert split_ref("synthetic@0123456789ab") == ("synthetic", "0123456789ab")
    assert split_ref("synthetic") == ("synthetic", None)
    assert split_ref("/a/b@c.npz") == ("/a/b@c.npz", None)


def test_registered_names_resolve(tiny_adapter: Adapter, tmp_path: Path,
                                  monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(registry, "_FACTORIES", dict(registry._FACTORIES))
    monkeypatch.setattr(registry, "_SHARED", {})
    path = tiny_adapter.save(tmp_path / "a.npz")
    from igprm.embed import get_embedder

    emb = get_embedder(f"minilm+adapter:{path}", backend="torch")
    assert emb.name == f"minilm+adapter:{path}@{tiny_adapter.hash[:12]}"
    assert get_embedder(emb.name, backend="torch").name == emb.name  # a checkpoint's name finds it


# ------------------------------------------------------------------------ reader
def test_reader_probabilities_and_nearest(bow_reader: Reader) -> None:
    seen = load_corpus("synthetic").split("seen")
    assert bow_reader.texts == tuple(s.text for s in seen)
    out = bow_reader.read([seen[0].text, "  Go the quick way.  "])
    assert out[0].nearest == seen[0].text and out[0].similarity == pytest.approx(1.0, abs=1e-5)
    assert out[1].text == "Go the quick way."
    for r in out:
        assert set(r.probabilities) == {"narrow", "wide", "shortest"}
        assert sum(r.probabilities.values()) == pytest.approx(1.0)
        assert r.intent == max(r.probabilities, key=r.probabilities.get)
        d = r.to_dict()
        assert json.loads(json.dumps(d)) == d
        assert d["embedder"] == "test-bow" and d["env"] == "synthetic"


@settings(max_examples=40, deadline=None)
@given(st.text(alphabet=st.characters(blacklist_categories=("Cs",)), min_size=1, max_size=60)
       .filter(lambda t: t.strip()))
def test_reader_probabilities_are_a_distribution(text: str) -> None:
    reader = _shared_bow_reader()
    r = reader.read([text])[0]
    assert sum(r.probabilities.values()) == pytest.approx(1.0)
    assert min(r.probabilities.values()) >= 0 and -1.0 <= r.similarity <= 1.0
    assert r.nearest in reader.texts and r.text == text.strip()


def test_reader_save_load_round_trip(bow_reader: Reader, tmp_path: Path) -> None:
    path = bow_reader.save(tmp_path / "r.npz")
    loaded = Reader.load(path, embedder=BagOfWords())
    text = ["Please squeeze through the small gaps."]
    assert loaded.read(text)[0].to_dict() == bow_reader.read(text)[0].to_dict()
    other = BagOfWords()
    other.name = "another"
    with pytest.raises(ModelError, match="reads embeddings of 'test-bow', not 'another'"):
        Reader.load(path, embedder=other)
    with pytest.raises(ModelError, match="does not exist"):
        Reader.load(tmp_path / "none.npz")


def test_reader_fit_is_deterministic_and_checks_labels(bow_reader: Reader) -> None:
    again = Reader.fit("synthetic", BagOfWords())
    np.testing.assert_array_equal(again.coef, bow_reader.coef)
    with pytest.raises(ParameterError, match="missing"):
        Reader.fit("synthetic", BagOfWords(), sentences=TINY[:8])
    with pytest.raises(ParameterError, match="C must be"):
        Reader.fit("synthetic", BagOfWords(), C=0)


@pytest.mark.parametrize("bad, message", [
    ("", "empty"), ("   \n", "empty"), (3, "string"),
    ("x" * (MAX_INSTRUCTION_CHARS + 1), "limit is"),
])
def test_interpret_rejects_bad_text(bow_reader: Reader, bad: object, message: str) -> None:
    with pytest.raises(InstructionError, match=message):
        api.interpret(bad, bow_reader)  # type: ignore[arg-type]
    with pytest.raises(InstructionError, match=message):
        api.interpret(["fine", bad], bow_reader)  # type: ignore[list-item]


def test_interpret_one_and_many(bow_reader: Reader) -> None:
    one = api.interpret("go fast", bow_reader)
    many = api.interpret(["go fast", "take the wide gap"], bow_reader)
    assert one.to_dict() == many[0].to_dict()
    with pytest.raises(InstructionError, match="no instructions"):
        api.interpret([], bow_reader)
    with pytest.raises(ModelError, match="unknown instruction model"):
        api.load_reader("no-such-model")


# ------------------------------------------------------------------------ bundled readers
def _bundled_torch_reader(env: str) -> Reader:
    adapter = Adapter.load(bundled_dir(env) / ADAPTER_FILE, base="minilm")
    return Reader.load(bundled_dir(env) / READER_FILE,
                       embedder=AdaptedEmbedder(adapter, env, backend="torch"))


INDOOR_FIXED = {
    "wheeled_careful": ["Drive the wheelchair slowly and avoid all steps.", "Cart, don't cross any step."],
    "wheeled_rapid": ["Drive the AGV to the goal as fast as you can.", "Rover, ignore the steps and hurry."],
    "legged_careful": ["Walk the robot dog carefully around the high steps.",
                       "Quadruped, no need to hurry, avoid the tall steps."],
    "legged_rapid": ["Quadruped, run to the goal quickly.", "Robot dog, don't worry about the steps, just run."],
}
#: Fixed sentences (none of them a corpus sentence) with the intent the bundled readers give
#: them; the negations among them are ones the readers get right (docs/instructions.md lists
#: the kinds they still miss).
FIXED = {
    "synthetic": {
        "narrow": ["Take the narrow passages.", "Slip through the tight gaps.", "Avoid the wide gaps.",
                   "Stay away from the big openings."],
        "wide": ["Go through the wide openings.", "Prefer roomy corridors.", "No narrow passages, please."],
        "shortest": ["Take the shortest route.", "Hurry, we are late.",
                     "Never mind the width, just get there fast."],
    },
    "indoor": INDOOR_FIXED,
}


@pytest.mark.parametrize("env", ["synthetic", "indoor"])
def test_bundled_readout_of_fixed_sentences(env: str) -> None:
    if env not in bundled_envs():
        pytest.skip(f"no bundled adapter for {env}")
    reader = _bundled_torch_reader(env)
    texts = [t for ts in FIXED[env].values() for t in ts]
    want = [k for k, ts in FIXED[env].items() for _ in ts]
    got = [r.intent for r in reader.read(texts)]
    assert got == want


@pytest.mark.parametrize("env", ["synthetic", "indoor"])
def test_bundled_files_are_small_and_never_saw_an_unseen_sentence(env: str) -> None:
    if env not in bundled_envs():
        pytest.skip(f"no bundled adapter for {env}")
    folder = bundled_dir(env)
    assert sum(p.stat().st_size for p in folder.iterdir()) <= 10 * 2**20
    adapter = Adapter.load(folder / ADAPTER_FILE, base="minilm")
    reader = Reader.load(folder / READER_FILE)
    seen = [(s.text, s.intent) for s in load_corpus(env).split("seen")]
    from igprm.understanding.adapter import sentences_hash

    assert adapter.corpus_hash == sentences_hash(seen)
    assert reader.embedder_name == f"minilm+adapter:{env}@{adapter.hash[:12]}"
    unseen = {normalise(s.text) for s in load_corpus(env, "extended").split("unseen")}
    unseen |= {normalise(s.text) for s in load_corpus(env, "paper").split("unseen")}
    assert not unseen & {normalise(t) for t in reader.texts}


# ------------------------------------------------------------------------ report
def test_report_counts_and_leakage(bow_reader: Reader) -> None:
    extra = {"wide": ["Go big or go home."], "narrow": ["Tiny holes only."]}
    report = build_report(bow_reader, extra=extra, extra_name="mine.json")
    corpus = load_corpus("synthetic")
    for split in ("seen", "unseen"):
        result = report.split(split)
        assert len(result.rows) == len(corpus.split(split))
        assert sum(sum(row.values()) for row in result.confusion.values()) == len(result.rows)
        diag = sum(result.confusion[k][k] for k in result.confusion)
        assert result.accuracy == pytest.approx(diag / len(result.rows))
    assert len(report.split("mine.json").rows) == 2
    lk = report.leakage
    assert lk["unseen"] == len(corpus.split("unseen")) and lk["normalised_duplicates"] == 0
    assert sum(lk["histogram"]) == lk["unseen"] and lk["min"] <= lk["median"] <= lk["max"]
    md = report.to_markdown()
    assert "| unseen |" in md and "Confusion, mine.json" in md
    json.dumps(report.to_dict())


def test_leakage_check_finds_a_duplicate() -> None:
    v = np.eye(3, dtype=np.float32)
    out = leakage_check(["A b.", "c"], v[:2], ["a B", "z"], v[[0, 2]])
    assert out["normalised_duplicates"] == 1
    assert out["max"] == pytest.approx(1.0) and out["closest"][0]["unseen"] == "A b."


# ------------------------------------------------------------------------ CLI
@pytest.fixture
def bow_reader_file(bow_reader: Reader, tmp_path: Path, bow_registered: None) -> Path:
    return bow_reader.save(tmp_path / "reader.npz")


def _last_json(out: str) -> dict:
    return json.loads(out.strip().splitlines()[-1])


def test_cli_interpret_texts_json(bow_reader_file: Path, capsys: pytest.CaptureFixture) -> None:
    assert cli.main(["interpret", "--model", str(bow_reader_file), "--json", "go fast", "take the wide gap"]) == 0
    payload = _last_json(capsys.readouterr().out)
    assert [s["text"] for s in payload["sentences"]] == ["go fast", "take the wide gap"]
    assert payload["accuracy"] is None
    assert set(payload["sentences"][0]) >= {"text", "intent", "probabilities", "nearest", "similarity"}


def test_cli_interpret_files(bow_reader_file: Path, tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    lines = tmp_path / "s.txt"
    lines.write_text("go fast\n\n  take the wide gap \n")
    assert cli.main(["interpret", "--model", str(bow_reader_file), "--file", str(lines), "--json"]) == 0
    assert len(_last_json(capsys.readouterr().out)["sentences"]) == 2
    labelled = tmp_path / "s.json"
    labelled.write_text(json.dumps({"wide": ["take the wide gap", "prefer broad gaps"], "shortest": "go fast"}))
    assert cli.main(["interpret", "--model", str(bow_reader_file), "--file", str(labelled), "--json"]) == 0
    payload = _last_json(capsys.readouterr().out)
    assert [s["expected"] for s in payload["sentences"]] == ["wide", "wide", "shortest"]
    assert payload["accuracy"] == pytest.approx(
        np.mean([s["intent"] == s["expected"] for s in payload["sentences"]]), abs=1e-4)


@pytest.mark.parametrize("content, message", [
    ("", "no sentences"), ("\n \n", "no sentences"),
    ('{"fast": ["go"]}', "unknown intent 'fast'"), ('{"wide": []}', "has no sentences"),
    ("{not json", "not valid JSON"),
])
def test_cli_interpret_bad_files(bow_reader_file: Path, tmp_path: Path, capsys: pytest.CaptureFixture,
                                 content: str, message: str) -> None:
    path = tmp_path / "bad.txt"
    path.write_text(content)
    assert cli.main(["interpret", "--model", str(bow_reader_file), "--file", str(path)]) == 1
    assert message in capsys.readouterr().err


def test_cli_interpret_bad_arguments(bow_reader_file: Path, capsys: pytest.CaptureFixture) -> None:
    assert cli.main(["interpret", "--model", str(bow_reader_file)]) == 1
    assert "at least one instruction" in capsys.readouterr().err
    assert cli.main(["interpret", "--model", str(bow_reader_file), "   "]) == 1
    assert "empty" in capsys.readouterr().err
    assert cli.main(["interpret", "--model", str(bow_reader_file), "--file", "x.txt", "go"]) == 1
    assert "not both" in capsys.readouterr().err


def test_cli_instructions_report(bow_reader_file: Path, tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    extra = tmp_path / "extra.json"
    extra.write_text(json.dumps({"narrow": ["thin gaps"]}))
    md = tmp_path / "r.md"
    assert cli.main(["instructions", "report", "--env", "synthetic", "--model", str(bow_reader_file),
                     "--instructions", str(extra), "--markdown", str(md), "--json"]) == 0
    payload = _last_json(capsys.readouterr().out)
    assert [s["name"] for s in payload["splits"]] == ["seen", "unseen", "extra.json"]
    assert md.read_text().startswith("### synthetic")
    assert cli.main(["instructions", "report", "--env", "indoor", "--model", str(bow_reader_file)]) == 1
    assert "reads synthetic instructions, not indoor" in capsys.readouterr().err
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"legged_rapid": ["run"]}))
    assert cli.main(["instructions", "report", "--env", "synthetic", "--model", str(bow_reader_file),
                     "--instructions", str(bad)]) == 1
    assert "unknown intent 'legged_rapid'" in capsys.readouterr().err


def test_cli_report_with_an_embedder_name(bow_registered: None, capsys: pytest.CaptureFixture) -> None:
    assert cli.main(["instructions", "report", "--env", "indoor", "--model", "test-bow", "--json"]) == 0
    payload = _last_json(capsys.readouterr().out)
    assert payload["embedder"] == "test-bow" and payload["env"] == "indoor"


# ------------------------------------------------------------------------ bench fixture
def test_fixture_rule_and_fraction() -> None:
    from igprm.bench import instructions as bench

    occ, masks = bench.fixture_masks()
    assert occ.shape == (64, 64) and masks["narrow"].sum() < masks["wide"].sum()
    assert not (occ & (masks["narrow"] | masks["wide"])).any()
    assert bench.fixture_pass("narrow", 0.1, 0.9) and not bench.fixture_pass("narrow", 0.9, 0.1)
    assert bench.fixture_pass("wide", 0.9, 0.1) and bench.fixture_pass("shortest", 0.2, 0.3)
    assert not bench.fixture_pass("shortest", 0.2, 0.6)

    class Oracle:
        """Costs the disfavoured gap of each sentence's written intent at 1."""

        def __init__(self, zero: bool = False) -> None:
            self.zero = zero
            self.intent = {s.text: s.intent for s in load_corpus("synthetic").split("unseen")}

        def predict_batch(self, grids, texts, conditioning=None):
            out = []
            for grid, text in zip(grids, texts):
                cost = np.asarray(grid, dtype=np.float32).copy()
                bad = bench.DISFAVOURED[self.intent[text]]
                if bad and not self.zero:
                    cost[masks[bad]] = 1.0
                out.append(cost)
            return out

    assert bench.fixture_frac(Oracle())["fixture_frac"] == 1.0
    share = np.mean([s.intent == "shortest" for s in load_corpus("synthetic").split("unseen")])
    assert bench.fixture_frac(Oracle(zero=True))["fixture_frac"] == pytest.approx(share, abs=1e-4)


def test_model_error_for_missing_bundled_reader(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.setattr(api, "bundled_dir", lambda env: tmp_path / env)
    monkeypatch.setattr(api, "_READERS", {})
    with pytest.raises(ModelError, match="no bundled instruction reader"):
        api.bundled_reader("indoor")
    with pytest.raises(DatasetError):
        api.bundled_reader("moon")


def test_costmodel_interpret_reads_the_models_own_embedding(bow_registered: None,
                                                           monkeypatch: pytest.MonkeyPatch) -> None:
    from types import SimpleNamespace

    from igprm.model.costmodel import CostModel

    monkeypatch.setattr(api, "_READERS", {})
    fake = SimpleNamespace(embedder=BagOfWords(), env="synthetic", data={})  # a custom model: sentence only
    got = CostModel.interpret(fake, "  take the wide gap ")  # type: ignore[arg-type]
    doc = got.to_dict()
    readout = Reader.fit("synthetic", BagOfWords()).read(["take the wide gap"])[0].to_dict()
    assert got.text == "take the wide gap" and doc["embedder"] == "test-bow"
    assert {k: doc[k] for k in readout} == readout  # the embedding readout, as the network sees it
    assert doc["conditioning"] == "sentence" and doc["embedding_intent"] == readout["intent"]
    assert doc["reading"]["passage"] == "wide"       # and the one structured reading beside it
    with pytest.raises(ModelError, match="records no environment"):
        CostModel.interpret(SimpleNamespace(embedder=BagOfWords(), env=None, data={}), "go")  # type: ignore[arg-type]
