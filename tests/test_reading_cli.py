"""The structured reading through ``igprm interpret`` and the reading corpora."""

from __future__ import annotations

import json
import runpy
import sys
from pathlib import Path

import pytest

from igprm import cli
from igprm.errors import DatasetError
from igprm.instructions.corpus import normalise, token_jaccard
from igprm.reading.corpus import load_reading_corpus, parse_reading_corpus
from igprm.reading import read
from igprm.understanding.evaluate import reading_scores

ROOT = Path(__file__).resolve().parents[1]


def _last_json(out: str) -> dict:
    return json.loads(out.strip().splitlines()[-1])


REGIONS = """regions:
  - name: kitchen
    polygon: [[0, 0], [2, 0], [2, 2], [0, 2]]
    aliases: [galley]
  - name: server room
    polygon: [[3, 0], [5, 0], [5, 2], [3, 2]]
"""


def test_cli_building_json_equals_python_read(capsys: pytest.CaptureFixture) -> None:
    texts = ["wheeled robot, carefully, and keep to the wide corridors", "stay out of the kitchen"]
    assert cli.main(["interpret", "--model", "building", "--json", *texts]) == 0
    payload = _last_json(capsys.readouterr().out)
    assert payload["accuracy"] is None
    assert [s["reading"] for s in payload["sentences"]] == [read(t).to_dict() for t in texts]
    assert all(set(s) == {"text", "intent", "reading", "refusal"} for s in payload["sentences"])
    assert [s["refusal"] for s in payload["sentences"]] == [None, "the sentence names places (kitchen); give a "
                                                            "regions file (--regions FILE, regions=...) that "
                                                            "defines them"]
    assert [s["intent"] for s in payload["sentences"]] == ["wide+careful+wheeled", "none"]  # the reading keys


def test_cli_regions_give_canonical_names_and_unknown_places(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    regions = tmp_path / "rooms.yaml"
    regions.write_text(REGIONS)
    assert cli.main(["interpret", "--model", "building", "--regions", str(regions), "--json",
                     "avoid the galley and the gym"]) == 0
    out = capsys.readouterr().out
    reading = _last_json(out)["sentences"][0]["reading"]
    assert reading["avoid"] == ["kitchen"] and reading["unknown_places"] == ["gym"]
    assert "unknown places: gym" in out
    assert reading == read("avoid the galley and the gym", {"kitchen": ["galley"], "server room": []}).to_dict()


def test_cli_labelled_building_file_counts_reading_keys(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    labelled = tmp_path / "s.json"
    labelled.write_text(json.dumps({"wide+careful": ["slowly through the roomy gaps"], "narrow": ["tight gaps"]}))
    assert cli.main(["interpret", "--model", "building", "--file", str(labelled), "--json"]) == 0
    payload = _last_json(capsys.readouterr().out)
    assert payload["accuracy"] == 1.0


@pytest.mark.parametrize("argv, message", [
    (["--regions", "/no/such/rooms.yaml", "go"], "not found"),
    (["--file", "EMPTY"], "no sentences"),
    (["   "], "empty"),
])
def test_cli_bad_input(tmp_path: Path, capsys: pytest.CaptureFixture, argv: list[str], message: str) -> None:
    empty = tmp_path / "empty.txt"
    empty.write_text("\n  \n")
    argv = [str(empty) if a == "EMPTY" else a for a in argv]
    assert cli.main(["interpret", "--model", "building", *argv]) == 1
    assert message in capsys.readouterr().err


@pytest.mark.slow  # loads the bundled encoder and its relevance calibration (~80 s on 2 cores)
def test_cli_paper_model_derives_the_intent_from_the_reading(capsys: pytest.CaptureFixture) -> None:
    assert cli.main(["interpret", "--model", "synthetic", "--json", "pick tight gaps, not broad ones"]) == 0
    row = _last_json(capsys.readouterr().out)["sentences"][0]
    assert row["intent"] == "narrow" and row["intent_source"] == "reading"
    assert row["reading"] == read("pick tight gaps, not broad ones").to_dict()
    assert set(row["probabilities"]) == {"narrow", "wide", "shortest"}


# --------------------------------------------------------------------------- corpora
def test_unseen_reading_corpus_meets_its_brief() -> None:
    rows = load_reading_corpus("unseen").sentences
    assert len(rows) >= 150
    assert sum(s.negation for s in rows) >= len(rows) / 3
    assert sum(s.composite for s in rows) >= len(rows) / 5
    assert sum(s.typo for s in rows) >= 10 and sum(bool(s.avoid or s.via) for s in rows) >= 20
    assert any(s.unknown_places for s in rows) and any(s.with_places for s in rows)


def test_seen_and_unseen_share_no_sentence_or_near_duplicate() -> None:
    seen = load_reading_corpus("seen").sentences
    unseen = load_reading_corpus("unseen").sentences
    assert {normalise(s.text) for s in seen}.isdisjoint({normalise(s.text) for s in unseen})
    assert max(token_jaccard(a.text, b.text) for a in seen for b in unseen) <= 0.8
    for field in ("passage", "pace", "robot"):
        assert {getattr(s, field) for s in seen} >= {None, *{getattr(s, field) for s in unseen} - {None}}


def test_seen_corpus_is_reproduced_by_its_generator(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    tool = runpy.run_path(str(ROOT / "tools" / "build_reading_corpus.py"))
    out = tmp_path / "reading_seen.json"
    monkeypatch.setitem(tool["main"].__globals__, "OUT", out)
    stored = json.loads((ROOT / "src/igprm/instructions/data/reading_seen.json").read_text())
    gen = stored["generator"]
    monkeypatch.setattr(sys, "argv", ["x", "--seed", str(gen["seed"]), "--per-frame", str(gen["per_frame"])])
    tool["main"]()
    assert json.loads(out.read_text()) == stored


@pytest.mark.parametrize("raw, message", [
    ({"sentences": []}, "non-empty"),
    ({"sentences": [{"text": "go", "split": "seen"}]}, "missing key"),
    ({"sentences": [{"text": "go", "split": "seen", "passage": "huge", "pace": None, "robot": None,
                     "avoid": [], "via": []}]}, "passage"),
    ({"sentences": [{"text": "go", "split": "seen", "passage": None, "pace": None, "robot": None,
                     "avoid": "kitchen", "via": []}]}, "avoid must be a list"),
])
def test_bad_reading_corpus_is_refused(raw: dict, message: str) -> None:
    with pytest.raises(DatasetError, match=message):
        parse_reading_corpus(raw, "bad.json")


def test_reader_meets_the_targets_on_the_unseen_split() -> None:
    scores = reading_scores("unseen")
    assert scores["acc"] >= 0.95
    assert scores["negation_acc"] >= 0.90 and scores["composite_acc"] >= 0.90


@pytest.mark.slow  # needs WordNet (apt wordnet-base wordnet-sense-index) and nltk; ~40 s
def test_lexicon_is_reproduced_by_its_build_script(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    pytest.importorskip("nltk")
    if not Path("/usr/share/wordnet/index.sense").is_file():
        pytest.skip("WordNet is not installed")
    tool = runpy.run_path(str(ROOT / "tools" / "build_lexicon.py"))
    data = ROOT / "src/igprm/reading/data"
    for name, filename in (("OUT", "lexicon.json"), ("KNOWN_OUT", "known_words.txt.gz"),
                           ("VERBS_OUT", "verbs.txt.gz")):
        monkeypatch.setitem(tool["main"].__globals__, name, tmp_path / filename)
    tool["main"]()
    for filename in ("lexicon.json", "known_words.txt.gz", "verbs.txt.gz"):
        assert (tmp_path / filename).read_bytes() == (data / filename).read_bytes(), filename
