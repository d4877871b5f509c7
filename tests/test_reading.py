"""Tests of the structured reader (igprm.reading): fields, negation scope, typos, places,
bad input, determinism and the paper intents derived from a reading."""

from __future__ import annotations

from types import SimpleNamespace

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from igprm.embed import MAX_INSTRUCTION_CHARS
from igprm.errors import DatasetError, IgprmError, InstructionError
from igprm.reading import INTENT_READINGS, Reading, intent_of, read, read_many, reading_code
from igprm.understanding.ensemble import paper_intent


def fields(text: str, places: object = None) -> tuple:
    r = read(text, places)
    return r.passage, r.pace, r.robot


@pytest.mark.parametrize("text, want", [
    # passage, plain and beyond the training words
    ("Take the snug corridors", ("narrow", None, None)),
    ("Go by way of the cramped doorways", ("narrow", None, None)),
    ("Move through the spacious doorways only", ("wide", None, None)),
    ("prefer roomy, ample openings", ("wide", None, None)),
    ("thread through the constricted slits", ("narrow", None, None)),
    # pace
    ("hurry, we are late", (None, "rapid", None)),
    ("take it easy, the tray is full", (None, "careful", None)),
    ("amble along leisurely", (None, "careful", None)),
    ("shortest route asap", (None, "rapid", None)),
    # robot
    ("you are a wheelchair", (None, None, "wheeled")),
    ("the quadruped is on duty", (None, None, "legged")),
    ("plan for a robot dog", (None, None, "legged")),
    ("the AGV rolls on casters", (None, None, "wheeled")),
])
def test_each_field_on_plain_sentences(text: str, want: tuple) -> None:
    assert fields(text) == want


@pytest.mark.parametrize("text, want", [
    ("pick tight gaps, not broad ones", ("narrow", None, None)),
    ("don't rush, the tray is full", (None, "careful", None)),
    ("No squeezing through tight spots", ("wide", None, None)),
    ("Under no circumstances should you pass through the spacious gaps.", ("narrow", None, None)),
    ("avoid the wide openings", ("narrow", None, None)),
    ("stay clear of the narrow gaps", ("wide", None, None)),
    ("refrain from using the cramped doors", ("wide", None, None)),
    ("I would rather not take the small gaps", ("wide", None, None)),
    ("the tight gaps are off limits", ("wide", None, None)),
    ("no need to hurry", (None, "careful", None)),
    ("never dawdle", (None, "rapid", None)),
    ("skip the slow route", (None, "rapid", None)),
    ("take the wide gaps rather than the narrow ones", ("wide", None, None)),
    ("the wheelchair must avoid every step", (None, "careful", "wheeled")),
    ("don't worry about the steps, quadruped", (None, "rapid", "legged")),
    ("it has no wheels", (None, None, "legged")),
    ("avoid going fast", (None, "careful", None)),
    ("speed isn't important, take the narrow gaps", ("narrow", None, None)),
    ("the width doesn't matter", (None, None, None)),
    ("keep your distance from the walls", ("wide", None, None)),
    ("hug the walls", ("narrow", None, None)),
])
def test_negation_flips_what_it_governs(text: str, want: tuple) -> None:
    assert fields(text) == want


@pytest.mark.parametrize("text, want", [
    # a negation in one clause leaves the next clause alone
    ("don't rush, and take the wide gaps", ("wide", "careful", None)),
    ("avoid the narrow gaps but go fast", ("wide", "rapid", None)),
    ("no hurry; use the tight openings", ("narrow", "careful", None)),
    ("take the narrow gaps, not the wide ones", ("narrow", None, None)),
    ("please don't go too fast through the narrow corridors", ("narrow", "careful", None)),
    ("try not to brush the walls", ("wide", None, None)),
    ("never mind the width, just get there", (None, None, None)),
    # composites: several clauses each fill their field
    ("wheeled robot, carefully, and keep to the wide corridors", ("wide", "careful", "wheeled")),
    ("quadruped, sprint through the narrow gaps", ("narrow", "rapid", "legged")),
    ("slowly through the roomy doors, cart", ("wide", "careful", "wheeled")),
])
def test_scope_and_composites(text: str, want: tuple) -> None:
    assert fields(text) == want


@pytest.mark.parametrize("text, want", [
    ("narow coridors plz", ("narrow", None, None)),
    ("Prefer teh wider corridors.", ("wide", None, None)),
    ("go quikly", (None, "rapid", None)),
    ("wiiide gaps please", ("wide", None, None)),
    ("Whelchair, go slowly", (None, "careful", "wheeled")),
    ("dont squeeze through tight gaps", ("wide", None, None)),
    ("nevr take the wide gaps", ("narrow", None, None)),
])
def test_typos_are_forgiven(text: str, want: tuple) -> None:
    r = read(text)
    assert (r.passage, r.pace, r.robot) == want


@pytest.mark.parametrize("text, want", [
    ("shoot the arrow", (None, None, None)),           # "arrow" is a word, not "narrow" misspelt
    ("push the cart", (None, None, "wheeled")),        # "cart" is not "careful" or "care"
    ("the carts are here", (None, None, "wheeled")),
    ("go to the end of the hall", (None, None, None)),
])
def test_ordinary_words_are_not_corrected(text: str, want: tuple) -> None:
    assert fields(text) == want


def test_contradiction_inside_one_field_is_ambiguous() -> None:
    r = read("take the narrow gaps, stay in wide corridors")
    assert "passage" in r.ambiguous and r.passage is None
    assert read("take the narrow gaps").ambiguous == ()


def test_evidence_and_confidence() -> None:
    r = read("pick tight gaps, not broad ones")
    assert r.evidence["passage"] == ["tight", "not broad"]
    assert all(0.0 <= c <= 1.0 for c in r.confidence.values())
    assert r.confidence["passage"] > 0.8
    assert r.confidence["pace"] == 1.0  # nothing said about it
    weak = read("take the wide gaps, or maybe the narrow ones, the wide please")
    assert weak.confidence["passage"] < r.confidence["passage"]


def test_to_dict_has_exactly_the_design_keys() -> None:
    d = read("stay out of the kitchen, wheelchair").to_dict()
    assert set(d) == {"passage", "pace", "robot", "avoid", "via", "confidence", "evidence",
                      "ambiguous", "unknown_places", "not_understood", "clearance_m", "margins", "zones"}
    assert d["avoid"] == ["kitchen"] and d["robot"] == "wheeled"
    assert reading_code(d).sum() == 3.0  # usable as the building model's conditioning code


# --------------------------------------------------------------------------- places
def test_places_without_known_names_are_the_spans() -> None:
    r = read("stay out of the kitchen and the server room, then go through the lobby")
    assert r.avoid == ("kitchen", "server room") and r.via == ("lobby",)
    assert r.place_spans == ("kitchen", "server room", "lobby")
    assert read("the server room is off limits today").avoid == ("server room",)
    assert read("go through the narrow gaps").via == ()  # route parts are not places
    assert read("keep away from the walls").avoid == ()
    assert read("avoid zone A, then go through gate 3").avoid == ("zone A",)
    assert read("avoid zone A, then go through gate 3").via == ("gate 3",)
    assert read("do not go near the kitchen").avoid == ("kitchen",)
    assert read("avoid the narrow corridor near the kitchen").avoid == ()
    r = read("avoid the lobby quickly")  # the avoid cue's scope ends with its object
    assert (r.avoid, r.pace) == (("lobby",), "rapid")


PLACES = {"kitchen": ["kitchenette"], "server room": ["data room"], "lobby": ["foyer"]}


@pytest.mark.parametrize("text, avoid, via", [
    ("Stay out of the KITCHENS", ("kitchen",), ()),
    ("avoid the kitchn", ("kitchen",), ()),
    ("go thorugh the foyer", (), ("lobby",)),
    ("go through the foyer", (), ("lobby",)),
    ("never enter the data room", ("server room",), ()),
    ("don't go through the lobby", ("lobby",), ()),
    ("go via the lobby but stay away from the kitchenette", ("kitchen",), ("lobby",)),
])
def test_known_places_are_matched_to_canonical_names(text: str, avoid: tuple, via: tuple) -> None:
    r = read(text, PLACES)
    assert (r.avoid, r.via, r.unknown_places) == (avoid, via, ())


def test_unknown_places_are_reported_not_dropped() -> None:
    r = read("stay away from the gym and the kitchen", PLACES)
    assert r.avoid == ("kitchen",) and r.unknown_places == ("gym",)
    assert read("stay away from the gym").unknown_places == ()  # no table: the span is the place


def test_places_as_list_mapping_or_regions_object() -> None:
    regions = SimpleNamespace(place_names=lambda: {"Lab": ("laboratory",)})
    assert read("skip the laboratory", regions).avoid == ("Lab",)
    assert read("skip the lab", ["Lab", "Office"]).avoid == ("Lab",)
    with pytest.raises(InstructionError, match="places must be"):
        read("skip the lab", "lab")
    with pytest.raises(InstructionError, match="place name"):
        read("skip the lab", [""])


# --------------------------------------------------------------------------- input
@pytest.mark.parametrize("bad, message", [
    ("", "empty"), ("   \n", "empty"), (None, "must be a string"), (42, "must be a string"),
    ("x" * (MAX_INSTRUCTION_CHARS + 1), "limit"),
])
def test_bad_text_is_refused(bad: object, message: str) -> None:
    with pytest.raises(InstructionError, match=message):
        read(bad)  # type: ignore[arg-type]
    with pytest.raises(InstructionError, match=message):
        read_many(["go fast", bad])  # type: ignore[list-item]
    with pytest.raises(InstructionError, match="single string"):
        read_many("go fast")


@settings(max_examples=200, deadline=None)
@given(st.text(max_size=300))
def test_read_never_raises_anything_but_instruction_error(text: str) -> None:
    try:
        r = read(text)
    except InstructionError:
        assert not text.strip() or len(text.strip()) > MAX_INSTRUCTION_CHARS
        return
    assert isinstance(r, Reading)
    assert r.passage in (None, "wide", "narrow") and r.pace in (None, "careful", "rapid")
    assert all(0.0 <= c <= 1.0 for c in r.confidence.values())


@settings(max_examples=60, deadline=None)
@given(st.lists(st.sampled_from(["avoid", "the", "narrow", "not", "wide", ",", "kitchen", "fast",
                                 "and", "through", "steps", "cart", "never", "mind", "off limits"]),
                min_size=1, max_size=12))
def test_read_is_deterministic(words: list[str]) -> None:
    text = " ".join(words)
    assert read(text) == read(text) == read_many([text])[0]


# --------------------------------------------------------------------------- intents
def test_intent_of_follows_the_documented_rules() -> None:
    assert intent_of(read("take the narrow gaps"), "synthetic")[0] == "narrow"
    assert intent_of(read("take the wide gaps quickly"), "synthetic")[0] == "wide"  # passage wins
    assert intent_of(read("hurry"), "synthetic")[0] == "shortest"
    assert intent_of(read("hello there"), "synthetic")[0] == "shortest"
    assert intent_of(read("quadruped, hurry"), "indoor")[0] == "legged_rapid"
    assert intent_of(read("quadruped"), "indoor")[0] == "legged_careful"   # pace null -> careful
    assert intent_of(read("go fast"), "indoor")[0] == "wheeled_rapid"       # robot null -> wheeled
    for env in INTENT_READINGS:
        intent, probs = intent_of(read("the cart should go slowly through wide gaps"), env)
        assert set(probs) == set(INTENT_READINGS[env]) and sum(probs.values()) == pytest.approx(1, abs=1e-3)
        assert probs[intent] == max(probs.values())
    with pytest.raises(DatasetError, match="no paper intents"):
        intent_of(read("go"), "building")
    with pytest.raises(InstructionError):
        intent_of("go", "synthetic")  # type: ignore[arg-type]


def test_paper_intent_falls_back_only_for_unsaid_fields() -> None:
    def fallback(intent: str, probs: dict) -> object:
        return lambda text: SimpleNamespace(intent=intent, probabilities=probs)

    said = paper_intent(read("take the narrow gaps"), "synthetic", fallback("wide", {"wide": 1.0}))
    assert said[0] == "narrow" and said[2] == "reading"
    unsaid = paper_intent(read("you are greeting guests"), "synthetic",
                          fallback("wide", {"narrow": 0.1, "wide": 0.8, "shortest": 0.1}))
    assert unsaid[0] == "wide" and unsaid[2] == "embedding"
    probs = {"wheeled_careful": 0.1, "wheeled_rapid": 0.6, "legged_careful": 0.1, "legged_rapid": 0.2}
    partial = paper_intent(read("quadruped, the meeting starts soon"), "indoor", fallback("wheeled_rapid", probs))
    assert partial[0] == "legged_rapid"  # robot from the reading, pace from the fallback
    assert partial[1]["wheeled_rapid"] == 0.0 and sum(partial[1].values()) == pytest.approx(1, abs=1e-3)


def test_errors_are_library_errors() -> None:
    with pytest.raises(IgprmError):
        read("")
