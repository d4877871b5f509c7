"""Understand or say so (issue 22): implied commands per category, and the one refusal on the
library, the CLI and the web API. Sentences written for these tests, not taken from any corpus."""

from __future__ import annotations

import functools
import json
import tempfile
from pathlib import Path

import numpy as np
import pytest

from igprm import Grid, IgprmError, NotUnderstoodError, RegionError, save_map
from igprm.cli import main
from igprm.costs import make_request
from igprm.costs.gating import gate, refusal
from igprm.reading import read

PLACES = {"kitchen": [], "lobby": ["foyer"], "reception": ["front desk"], "lab": ["laboratory"],
          "print room": [], "security": ["security desk"], "atrium": []}


def r(text: str):
    return read(text, PLACES)


@pytest.mark.parametrize("text, place", [
    ("the kitchen floor is still wet", "kitchen"),
    ("heads up: the print room is locked", "print room"),
    ("there is a meeting going on in the lab", "lab"),
    ("the atrium is being mopped right now", "atrium"),
    ("the foyer is packed with visitors", "lobby"),
])
def test_a_state_of_a_place_makes_it_one_to_avoid(text, place):
    got = r(text)
    assert got.avoid == (place,) and got.via == () and got.not_understood == ()
    assert refusal(make_request(text, regions=None)) is not None  # no regions: refused by name
    assert place in (refusal(make_request(text, regions=None)) or "") or got.place_spans


@pytest.mark.parametrize("text", [
    "the kitchen is open again",
    "the lab is no longer busy",
    "you may cross the lobby now",
    "the atrium floor is dry now",
])
def test_reversals_and_permissions_are_understood_and_set_nothing(text):
    got = r(text)
    assert got.avoid == () and got.via == () and got.not_understood == () and got.about_route
    assert got.passage is None  # "open" is the place's state, not a wide passage


@pytest.mark.parametrize("text, via", [
    ("collect the parcel from reception on the way", ("reception",)),
    ("leave the keys with security first, then go to the lab", ("security", "lab")),
    ("go to the lab, then the lobby, then the goal", ("lab", "lobby")),
    ("go to the lobby after collecting the keys at reception", ("reception", "lobby")),
    ("before the lab, stop at reception", ("reception", "lab")),
])
def test_errands_are_via_points_in_the_order_of_time(text, via):
    got = r(text)
    assert got.via == via and got.avoid == ()
    places = gate(make_request(text, regions=_regions())).places
    assert places.via == via and places.ordered == (len(via) > 1)


def test_instead_of_a_place_avoids_it():
    got = r("pass by the lobby instead of the kitchen")
    assert got.via == ("lobby",) and got.avoid == ("kitchen",)
    got = r("go through the foyer rather than the atrium")
    assert got.via == ("lobby",) and got.avoid == ("atrium",)


@pytest.mark.parametrize("text, field, value", [
    ("the tray is full of hot soup", "pace", "careful"),
    ("careful, these are glass samples", "pace", "careful"),
    ("the surgeon needs this now", "pace", "rapid"),
    ("it's an emergency delivery", "pace", "rapid"),
    ("the crate is wider than the cart", "passage", "wide"),
])
def test_loads_and_urgency_imply_a_manner(text, field, value):
    got = r(text)
    assert getattr(got, field) == value and got.avoid == () and got.via == ()


def test_a_place_named_by_relation_is_refused_by_name_never_mapped():
    text = "the room next to the lab is off limits"
    got = r(text)
    assert "lab" not in got.avoid and got.relative_places == ("the room next to the lab",)
    with pytest.raises(RegionError, match="the room next to the lab"):
        gate(make_request(text, regions=_regions()))


@pytest.mark.parametrize("text", [
    "what's the weather like?",
    "is the lab open?",
    "fast food is unhealthy",
    "how many legs does a spider have?",
    "my cat has four legs",
    "thanks!",
])
def test_sentences_not_about_the_route_are_refused_for_every_model(text):
    request = make_request(text, regions=_regions())
    with pytest.raises(NotUnderstoodError, match="nothing about the route"):
        gate(request)
    assert request.reading.fields() == {"passage": None, "pace": None, "robot": None}
    assert request.reading.avoid == () and request.reading.via == ()


@pytest.mark.parametrize("text, clause", [
    ("keep to the left side of the corridor", "keep to the left side of the corridor"),
    ("take the wide corridors and keep to the left side", "keep to the left side"),
])
def test_a_route_clause_not_understood_is_refused_naming_it(text, clause):
    with pytest.raises(NotUnderstoodError, match=clause) as info:
        gate(make_request(text, regions=_regions()))
    assert clause in info.value.clauses
    forced = gate(make_request(text, regions=_regions(), force=True))
    assert any("forced" in n and clause in n for n in forced.notes)


@pytest.mark.parametrize("text", ["please take the wide corridors, thanks", "avoid the kitchen if you can",
                                  "kindly go through the lobby, cheers"])
def test_pleasantries_are_neither_read_nor_refused(text):
    got = r(text)
    assert got.not_understood == () and refusal(make_request(text, regions=_regions())) is None


def test_a_remark_beside_an_instruction_is_noted_not_refused():
    got = r("take the wide corridors, my cat has four legs")
    assert got.passage == "wide" and got.robot is None
    assert got.not_understood == ("my cat has four legs",) and got.off_route == ("my cat has four legs",)
    assert refusal(make_request("take the wide corridors, my cat has four legs", regions=_regions())) is None


@pytest.mark.parametrize("text", ["fats are bad for you", "hurray, we won"])
def test_typo_correction_never_turns_a_real_word_into_a_field_word(text):
    got = r(text)
    assert got.fields() == {"passage": None, "pace": None, "robot": None}


# ----------------------------------------------------------------- one verdict everywhere
@pytest.fixture(scope="module")
def files(tmp_path_factory):
    folder = tmp_path_factory.mktemp("understand")
    occ = np.zeros((60, 80), dtype=bool)
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = True
    save_map(Grid(occ, 0.1), folder / "m.yaml")
    (folder / "rooms.yaml").write_text(_REGIONS_YAML)
    return folder


def test_cli_refuses_with_exit_1_naming_the_clause_and_force_plans(files, capsys):
    argv = ["plan", "--map", str(files / "m.yaml"), "--regions", str(files / "rooms.yaml"), "--cost-source", "expert",
            "--start", "1,1", "--goal", "6,4", "--instruction", "keep to the left side of the corridor"]
    assert main(argv) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "could not understand 'keep to the left side of the corridor'" in err[0]
    assert main([*argv, "--force", "--json"]) == 0
    summary = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert summary["refusal"] is None and any("forced" in n for n in summary["notes"])
    assert summary["reading"]["not_understood"] == ["keep to the left side of the corridor"]


def test_cli_interpret_gives_the_refusal_beside_the_reading(files, capsys):
    assert main(["interpret", "--model", "building", "--regions", str(files / "rooms.yaml"), "--json",
                 "the kitchen floor is wet", "what's the weather like?"]) == 0
    rows = json.loads(capsys.readouterr().out.strip().splitlines()[-1])["sentences"]
    assert rows[0]["refusal"] is None and rows[0]["reading"]["avoid"] == ["kitchen"]
    assert "nothing about the route" in rows[1]["refusal"]


def test_the_library_raises_an_igprm_error(files):
    from igprm.dropin import plan_on_map

    with pytest.raises(IgprmError, match="nothing about the route"):
        plan_on_map(str(files / "m.yaml"), (1, 1), (6, 4), "what's the weather like?", cost_source="expert",
                    regions=str(files / "rooms.yaml"))


def test_absolute_speeds_need_the_maximum(files):
    with pytest.raises(NotUnderstoodError, match="--max-speed"):
        gate(make_request("no faster than 0.3 m/s", regions=_regions()))
    request = make_request("no faster than 0.3 m/s", regions=_regions(), max_speed=0.6)
    assert [z.to_dict() for z in request.reading.zones] == [{"place": None, "pace": "careful", "speed": 50.0}]
    assert refusal(request) is None


_REGIONS_YAML = """regions:
  - {name: kitchen, polygon: [[0.5, 0.5], [2.5, 0.5], [2.5, 2.5], [0.5, 2.5]]}
  - {name: lobby, aliases: [foyer], polygon: [[3, 0.5], [5, 0.5], [5, 2.5], [3, 2.5]]}
  - {name: reception, aliases: [front desk], polygon: [[5.5, 0.5], [7.5, 0.5], [7.5, 2.5], [5.5, 2.5]]}
  - {name: lab, aliases: [laboratory], polygon: [[0.5, 3.5], [2.5, 3.5], [2.5, 5.5], [0.5, 5.5]]}
  - {name: print room, polygon: [[3, 3.5], [5, 3.5], [5, 5.5], [3, 5.5]]}
  - {name: security, aliases: [security desk], polygon: [[5.5, 3.5], [7.5, 3.5], [7.5, 5], [5.5, 5]]}
  - {name: atrium, polygon: [[2.6, 2.6], [2.9, 2.6], [2.9, 3.4], [2.6, 3.4]]}
"""


@functools.lru_cache(maxsize=1)
def _regions():
    from igprm.regions import load_regions

    path = Path(tempfile.mkdtemp(prefix="igprm-understand-")) / "rooms.yaml"
    path.write_text(_REGIONS_YAML)
    return load_regions(path)


def test_a_refusal_carries_the_reading_it_was_made_from(files):
    from igprm.dropin import build_map_roadmap
    from igprm.errors import RefusedInstructionError

    with pytest.raises(RefusedInstructionError) as info:
        build_map_roadmap(str(files / "m.yaml"), "keep to the left side of the corridor", cost_source="expert",
                          regions=str(files / "rooms.yaml"))
    assert info.value.reading.not_understood == ("keep to the left side of the corridor",)
