"""The quantity parser (issue 23): units, number words, bounds, nonsense refused, spans, the
held-out corpus (src/igprm/bench/data/quantity_benchmark.json, frozen before the parser)."""

from __future__ import annotations

import hashlib
import json
import math
import statistics
import time
from importlib import resources

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from igprm.errors import InstructionError
from igprm.reading.quantities import (MAX_CLEARANCE_M, MAX_DISTANCE_M, MAX_PERCENT, MIN_DISTANCE_M,
                                      Quantity, QuantityError, find_quantities, scan, to_percent)

FT, IN, YD = 0.3048, 0.0254, 0.9144


def one(text: str) -> Quantity:
    found = find_quantities(text)
    assert len(found) == 1, (text, found)
    q = found[0]
    assert text[q.start:q.end] == q.text
    return q


# ------------------------------------------------------------------ units and word forms
@pytest.mark.parametrize("text, metres, span", [
    ("keep 1.5 m from the walls", 1.5, "1.5 m"),
    ("keep 1.5m from the walls", 1.5, "1.5m"),
    ("keep 1m", 1.0, "1m"),
    ("keep 2 metres", 2.0, "2 metres"),
    ("keep 1 metre", 1.0, "1 metre"),
    ("keep 0.5 meters", 0.5, "0.5 meters"),
    ("keep 1 meter", 1.0, "1 meter"),
    ("keep 50 cm", 0.5, "50 cm"),
    ("keep 50cm", 0.5, "50cm"),
    ("keep 75 centimetres", 0.75, "75 centimetres"),
    ("keep 40 centimeters", 0.4, "40 centimeters"),
    ("keep 300 mm", 0.3, "300 mm"),
    ("keep 250 millimetres", 0.25, "250 millimetres"),
    ("keep 3 feet", 3 * FT, "3 feet"),
    ("keep a foot", FT, "a foot"),
    ("keep 2 ft", 2 * FT, "2 ft"),
    ("keep 3' from the wall", 3 * FT, "3'"),
    ("keep 18 inches", 18 * IN, "18 inches"),
    ("keep an inch", IN, "an inch"),
    ("keep 6 in. from the walls", 6 * IN, "6 in."),
    ("keep 6 in from the walls", 6 * IN, "6 in"),
    ('keep 6" from the walls', 6 * IN, '6"'),
    ("keep a yard", YD, "a yard"),
    ("keep 2 yards", 2 * YD, "2 yards"),
    ("keep 0.02 km", 20.0, "0.02 km"),
    ("keep .5 m", 0.5, ".5 m"),
    ("keep 1,5 m", 1.5, "1,5 m"),
    ("keep 1,25 m", 1.25, "1,25 m"),
    ("a 2-metre berth", 2.0, "2-metre"),
    ("keep a metre", 1.0, "a metre"),
    ("keep a good metre", 1.0, "a good metre"),
    ("keep two metres", 2.0, "two metres"),
    ("keep Two Metres", 2.0, "Two Metres"),
    ("keep twenty-five centimetres", 0.25, "twenty-five centimetres"),
    ("keep twenty five cm", 0.25, "twenty five cm"),
    ("keep ninety-nine cm", 0.99, "ninety-nine cm"),
    ("keep eighteen inches", 18 * IN, "eighteen inches"),
    ("keep half a metre", 0.5, "half a metre"),
    ("keep a half-metre", 0.5, "a half-metre"),
    ("keep a quarter of a metre", 0.25, "a quarter of a metre"),
    ("keep three quarters of a metre", 0.75, "three quarters of a metre"),
    ("keep one and a half metres", 1.5, "one and a half metres"),
    ("keep 2 and a half m", 2.5, "2 and a half m"),
    ("keep a metre and a half", 1.5, "a metre and a half"),
    ("keep zero point five metres", 0.5, "zero point five metres"),
    ("keep 1 1/2 m", 1.5, "1 1/2 m"),
    ("keep 1/2 m", 0.5, "1/2 m"),
    ("keep 1\u00bd m", 1.5, "1\u00bd m"),
    ("keep forty-two metres", 42.0, "forty-two metres"),
])
def test_distance_units_and_words(text, metres, span):
    q = one(text)
    assert q.kind == "distance"
    assert q.value == pytest.approx(metres, abs=1e-9)
    assert q.text == span


@pytest.mark.parametrize("text, kind, value, span", [
    ("30 % speed", "speed_percent", 30.0, "30 %"),
    ("at 30% in the lab", "speed_percent", 30.0, "30%"),
    ("30 percent", "speed_percent", 30.0, "30 percent"),
    ("30 per cent", "speed_percent", 30.0, "30 per cent"),
    ("sixty percent", "speed_percent", 60.0, "sixty percent"),
    ("half speed in the lobby", "speed_fraction", 50.0, "half speed"),
    ("half-speed", "speed_fraction", 50.0, "half-speed"),
    ("quarter speed", "speed_fraction", 25.0, "quarter speed"),
    ("a third of full speed", "speed_fraction", 100 / 3, "a third of full speed"),
    ("two thirds of max speed", "speed_fraction", 200 / 3, "two thirds of max speed"),
    ("half the speed", "speed_fraction", 50.0, "half the speed"),
    ("half as fast", "speed_fraction", 50.0, "half as fast"),
    ("0.3 m/s", "speed_abs", 0.3, "0.3 m/s"),
    ("0.3m/s", "speed_abs", 0.3, "0.3m/s"),
    ("0.3 metres per second", "speed_abs", 0.3, "0.3 metres per second"),
    ("0.3 meters a second", "speed_abs", 0.3, "0.3 meters a second"),
    ("30 cm/s", "speed_abs", 0.3, "30 cm/s"),
    ("1 km/h", "speed_abs", 1 / 3.6, "1 km/h"),
    ("1 kph", "speed_abs", 1 / 3.6, "1 kph"),
    ("one kilometre per hour", "speed_abs", 1 / 3.6, "one kilometre per hour"),
    ("2 mph", "speed_abs", 2 * 1609.344 / 3600, "2 mph"),
    ("a mile an hour", "speed_abs", 1609.344 / 3600, "a mile an hour"),
    ("18 metres a minute", "speed_abs", 0.3, "18 metres a minute"),
])
def test_speeds(text, kind, value, span):
    q = one(text)
    assert (q.kind, q.text) == (kind, span)
    assert q.value == pytest.approx(value, abs=1e-9)
    assert q.is_speed


def test_several_quantities_in_text_order():
    text = "Hurry, keep half a metre from the walls, 2 m from the lab, and 30 % in the kitchen at 0.3 m/s."
    found = find_quantities(text)
    assert [(q.kind, q.text) for q in found] == [
        ("distance", "half a metre"), ("distance", "2 m"), ("speed_percent", "30 %"), ("speed_abs", "0.3 m/s")]
    assert all(text[q.start:q.end] == q.text for q in found)


@pytest.mark.parametrize("text", [
    "slow down in the kitchen", "Two robots share the lobby", "take the narrow one from the lab",
    "go to room 2 from the lab", "Go to Kitchen 2 from here", "an hour ago", "a couple of minutes",
    "speed up in the lobby", "take the 2nd corridor", "the 3 robots in the lab", "",
])
def test_no_quantity(text):
    assert scan(text) == scan(text) and scan(text).quantities == () and scan(text).problems == ()


# ------------------------------------------------------------------ nonsense
@pytest.mark.parametrize("text, span, words", [
    ("keep -3 m from the walls", "-3 m", "negative"),
    ("keep \u22123 m from the walls", "\u22123 m", "negative"),
    ("stay minus three metres", "minus three metres", "negative"),
    ("drive at negative 20 percent", "negative 20 percent", "negative"),
    ("keep 0 m", "0 m", "zero"),
    ("stay zero metres from obstacles", "zero metres", "zero"),
    ("0 % speed", "0 %", "zero"),
    ("keep a million metres", "a million metres", "more than"),
    ("keep one hundred and fifty metres", "one hundred and fifty metres", "more than"),
    ("keep 1,000 m", "1,000 m", "more than"),
    ("keep 1000 feet", "1000 feet", "more than"),
    ("keep 2 mm", "2 mm", "below"),
    ("go at 150 % speed", "150 %", "more than"),
    ("drive at 20 m/s", "20 m/s", "more than"),
    ("keep 2 from the walls", "2", "without a unit"),
    ("keep five from the lab", "five", "without a unit"),
    ("at a speed of 50", "50", "without a unit"),
    ("keep a couple of metres", "a couple of metres", "vague"),
    ("stay a few feet away", "a few feet", "vague"),
    ("several metres", "several metres", "vague"),
    ("stay 2-3 m from the walls", "2-3 m", "range"),
    ("two to three metres", "two to three metres", "range"),
    ("between 1 and 2 m", "1 and 2 m", "range"),
])
def test_nonsense_refused_naming_the_span(text, span, words):
    with pytest.raises(QuantityError) as err:
        find_quantities(text)
    assert isinstance(err.value, InstructionError)
    message = str(err.value)
    assert f'"{span}"' in message and words in message and "\n" not in message
    problem, = err.value.problems
    assert text[problem.start:problem.end] == problem.text == span


def test_bounds_are_module_constants():
    assert (MIN_DISTANCE_M, MAX_DISTANCE_M, MAX_CLEARANCE_M, MAX_PERCENT) == (0.01, 50.0, 10.0, 100.0)
    assert one(f"keep {MAX_DISTANCE_M:g} m").value == MAX_DISTANCE_M
    assert one("100 %").value == 100.0
    assert one("1 cm").value == pytest.approx(MIN_DISTANCE_M)


def test_scan_keeps_good_quantities_beside_problems():
    found = scan("keep a metre from the walls and -2 m from the lab")
    assert [q.text for q in found.quantities] == ["a metre"]
    assert [p.text for p in found.problems] == ["-2 m"]


def test_not_a_string():
    with pytest.raises(InstructionError):
        scan(3)  # type: ignore[arg-type]


# ------------------------------------------------------------------ to_percent
def test_to_percent():
    assert to_percent(one("0.3 m/s"), 0.6) == pytest.approx(50.0)
    assert to_percent(one("1 km/h"), 0.5) == pytest.approx(55.556, abs=1e-3)
    assert to_percent(one("30 %"), None) == 30.0
    assert to_percent(one("half speed"), None) == 50.0
    assert to_percent(one("0.6 m/s"), 0.6) == 100.0
    with pytest.raises(InstructionError, match="--max-speed"):
        to_percent(one("0.3 m/s"), None)
    with pytest.raises(InstructionError, match="--max-speed"):
        to_percent(one("5 m/s"), 0.6)
    for bad in (0.0, -1.0, float("nan"), float("inf"), "fast", True):
        with pytest.raises(InstructionError):
            to_percent(one("0.3 m/s"), bad)  # type: ignore[arg-type]
    with pytest.raises(InstructionError, match="not a speed"):
        to_percent(one("2 m"), 1.0)


# ------------------------------------------------------------------ properties
_DISTANCE_UNITS = [("m", 1.0), ("metres", 1.0), ("meters", 1.0), ("metre", 1.0), ("cm", 0.01),
                   ("centimetres", 0.01), ("centimeters", 0.01), ("mm", 0.001), ("feet", FT),
                   ("ft", FT), ("foot", FT), ("inches", IN), ("inch", IN), ("yards", YD), ("yd", YD)]
_WORDS = ("zero one two three four five six seven eight nine ten eleven twelve thirteen fourteen "
          "fifteen sixteen seventeen eighteen nineteen").split()
_TENS_WORDS = "twenty thirty forty fifty sixty seventy eighty ninety".split()
_PREFIXES = ["", "keep ", "Please stay ", "stay at least ", "give the walls ", "hurry, but keep "]
_SUFFIXES = ["", " from the walls", " away from the lab.", " clear of everything, please", "!"]


def words_for(n: int, hyphen: bool) -> str:
    if n < 20:
        return _WORDS[n]
    tens, rest = divmod(n, 10)
    return _TENS_WORDS[tens - 2] + (("-" if hyphen else " ") + _WORDS[rest] if rest else "")


@st.composite
def distance_phrases(draw):
    unit, factor = draw(st.sampled_from(_DISTANCE_UNITS))
    thousandths = draw(st.integers(math.ceil(MIN_DISTANCE_M / factor * 1000),
                                   math.floor(MAX_DISTANCE_M / factor * 1000)))
    number = thousandths / 1000
    digits = f"{number:.3f}".rstrip("0").rstrip(".")
    glue = "" if unit in ("m", "cm", "mm", "ft") and draw(st.booleans()) else " "
    return digits + glue + unit, number * factor


@given(distance_phrases(), st.sampled_from(_PREFIXES), st.sampled_from(_SUFFIXES))
@settings(max_examples=300, deadline=None)
def test_property_digits_with_units_parse_back(phrase_metres, prefix, suffix):
    phrase, metres = phrase_metres
    text = prefix + phrase + suffix
    q = one(text)
    assert q.kind == "distance"
    assert q.value == pytest.approx(metres, abs=1e-6)
    assert (q.start, q.text) == (len(prefix), phrase)


@given(st.integers(1, 99), st.sampled_from([("metres", 1.0), ("cm", 0.01), ("centimetres", 0.01),
                                            ("feet", FT), ("inches", IN), ("meters", 1.0)]),
       st.booleans(), st.sampled_from(_PREFIXES), st.sampled_from(_SUFFIXES))
@settings(max_examples=300, deadline=None)
def test_property_number_words_parse_back(n, unit_factor, hyphen, prefix, suffix):
    unit, factor = unit_factor
    if not MIN_DISTANCE_M <= n * factor <= MAX_DISTANCE_M:
        return
    phrase = f"{words_for(n, hyphen)} {unit}"
    text = prefix + phrase + suffix
    q = one(text)
    assert q.value == pytest.approx(n * factor, abs=1e-6)
    assert (q.start, q.text) == (len(prefix), phrase)


@given(st.integers(1, 100), st.sampled_from(["%", " %", " percent", " per cent"]), st.booleans())
@settings(max_examples=200, deadline=None)
def test_property_percents_parse_back(n, unit, as_words):
    phrase = (words_for(n, True) if as_words and n < 100 else str(n)) + unit
    q = one(f"go at {phrase} in the lobby")
    assert (q.kind, q.value, q.text) == ("speed_percent", float(n), phrase)


@given(st.floats(0.01, 9.99), st.sampled_from([(" m/s", 1.0), ("m/s", 1.0), (" metres per second", 1.0),
                                                (" km/h", 1 / 3.6), (" cm/s", 0.01)]))
@settings(max_examples=200, deadline=None)
def test_property_absolute_speeds_parse_back(number, unit_factor):
    unit, factor = unit_factor
    number = round(number, 2)
    phrase = f"{number:g}{unit}"
    q = one(f"no faster than {phrase}, please")
    assert q.kind == "speed_abs" and q.text == phrase
    assert q.value == pytest.approx(number * factor, abs=1e-9)


@given(st.text(max_size=80))
@settings(max_examples=300, deadline=None)
def test_property_any_text_spans_point_at_the_text(text):
    found = scan(text)
    for item in (*found.quantities, *found.problems):
        assert text[item.start:item.end] == item.text
    assert list(found.quantities) == sorted(found.quantities, key=lambda q: q.start)


@given(distance_phrases())
@settings(max_examples=100, deadline=None)
def test_property_negated_distances_refused(phrase_metres):
    phrase, _ = phrase_metres
    with pytest.raises(QuantityError, match="negative"):
        find_quantities(f"keep -{phrase} from the walls")


# ------------------------------------------------------------------ the held-out corpus
CORPUS_SHA256 = "e4c005dd8b953d58c10fdc53e1118ecf4edb0df2a61a24cf5ef0d24058094c5b"


def load_corpus() -> dict:
    with resources.files("igprm.bench").joinpath("data/quantity_benchmark.json").open() as f:
        return json.load(f)


def expected_numbers(entry: dict) -> tuple[list[float], list[float], int]:
    """From a corpus entry's labels: the distances (metres: the clearance and every margin),
    the speeds said with a number (percent: zone speeds), and how many careful zones have the
    default 50 % (said or not: "slow down in the kitchen" has no number in the text)."""
    distances = ([entry["clearance_m"]] if entry["clearance_m"] is not None else []) \
        + list(entry["margins"].values())
    speeds, optional = [], 0
    for zone in entry["zones"]:
        if zone["speed"] is None:
            continue
        if zone["pace"] == "careful" and zone["speed"] == 50.0:
            optional += 1
        else:
            speeds.append(zone["speed"])
    return distances, speeds, optional


def corpus_hit(entry: dict) -> bool:
    """Whether the parser reads the numbers of one corpus entry right (attachment aside).

    A sentence to plan: no problem, the distances found equal the labelled ones (1e-6 m), and
    the speeds found (in percent, absolute ones through ``to_percent`` with the entry's
    ``max_speed``) equal the labelled zone speeds (0.01 %), a careful 50 % zone being matched
    by a found 50 or by the default. A refused sentence: ``refused_by`` "quantities" needs a
    problem, "speed" an absolute speed that ``to_percent`` refuses, "reader" no problem.
    """
    found = scan(entry["text"])
    if entry["refuse"]:
        how = entry["refused_by"]
        if how == "quantities":
            return bool(found.problems)
        if found.problems:
            return False
        if how == "speed":
            for q in found.quantities:
                if q.kind == "speed_abs":
                    try:
                        to_percent(q, entry["max_speed"])
                    except InstructionError:
                        return True
            return False
        return how == "reader"
    if found.problems:
        return False
    distances, speeds, optional = expected_numbers(entry)
    got_d = sorted(q.value for q in found.quantities if q.kind == "distance")
    if len(got_d) != len(distances) or any(abs(a - b) > 1e-6 for a, b in zip(got_d, sorted(distances), strict=True)):
        return False
    try:
        got_s = [to_percent(q, entry["max_speed"]) for q in found.quantities if q.is_speed]
    except InstructionError:
        return False
    for want in speeds:
        match = next((g for g in got_s if abs(g - want) <= 0.01), None)
        if match is None:
            return False
        got_s.remove(match)
    return len(got_s) <= optional and all(abs(g - 50.0) <= 0.01 for g in got_s)


def test_corpus_is_frozen_and_well_formed():
    raw = resources.files("igprm.bench").joinpath("data/quantity_benchmark.json").read_bytes()
    assert hashlib.sha256(raw).hexdigest() == CORPUS_SHA256, "the held-out corpus is frozen: do not edit it"
    corpus = load_corpus()
    assert corpus["frozen"] == "2026-12-23" and corpus["readme"]
    sentences = corpus["sentences"]
    assert len(sentences) >= 90
    places = set(corpus["places"])
    for e in sentences:
        assert set(e) >= {"text", "clearance_m", "margins", "zones", "pace", "avoid", "max_speed", "refuse", "why"}
        assert set(e["margins"]) <= set(e["avoid"]) and set(e["avoid"]) <= places
        assert all(z["place"] is None or z["place"] in places for z in e["zones"])
        assert not e["refuse"] or e["refused_by"] in ("quantities", "speed", "reader")


def test_corpus_numbers_read_at_095():
    sentences = load_corpus()["sentences"]
    misses = [e["text"] for e in sentences if not corpus_hit(e)]
    score = 1 - len(misses) / len(sentences)
    assert score >= 0.95, (score, misses)


def test_fast_on_the_corpus():
    texts = [e["text"] for e in load_corpus()["sentences"]]
    times = []
    for text in texts:
        best = float("inf")
        for _ in range(5):
            t0 = time.perf_counter()
            scan(text)
            best = min(best, time.perf_counter() - t0)
        times.append(best)
    assert statistics.median(times) < 0.2e-3, statistics.median(times)
