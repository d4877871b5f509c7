"""igprm.costs: one reading per plan, carried to the cost, the gate and the result.

The invariant: the cost map is computed from exactly the reading the result reports, and
the library (``CostModel.predict`` / ``interpret``) gives what the planner plans by.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from igprm import Grid
from igprm.costs import (
    ExpertCost,
    GivenCost,
    IntentPrototype,
    LearnedCost,
    ReadingCode,
    Request,
    SentenceEmbedding,
    conditioning_for,
    gate,
    make_request,
)
from igprm.costs.conditioning import compute_prototypes, declared_conditionings, prototypes
from igprm.dropin import build_map_roadmap
from igprm.errors import AmbiguousInstructionError, InstructionError, ModelError, ParameterError, RegionError
from igprm.model.resolve import resolve_model
from igprm.reading.reader import Reading
from igprm.regions import load_regions, regions_from_masks
from igprm.resample import Resampling, cost_to_original, resample_grid

MAPS = Path(__file__).resolve().parents[1] / "src" / "igprm" / "data" / "maps"
#: Place names holding a field word: they must name the place, never set the field.
FIELD_WORD_PLACES = ("wide hall", "quiet corridor", "narrow passage", "fast lane")


def two_rooms(resolution: float = 0.1) -> tuple[Grid, dict[str, np.ndarray]]:
    """80 x 60 px: two halls joined by a wide and a narrow gap; a room in each hall."""
    occ = np.zeros((60, 80), dtype=bool)
    occ[[0, -1], :] = True
    occ[:, [0, -1]] = True
    occ[:, 39:41] = True
    occ[10:26, 39:41] = False   # a wide gap
    occ[44:47, 39:41] = False   # a narrow gap
    west = np.zeros_like(occ)
    west[5:20, 5:20] = True
    east = np.zeros_like(occ)
    east[40:55, 60:75] = True
    return Grid(occ, resolution, (0.0, 0.0, 0.0)), {"west": west, "east": east}


@pytest.fixture(scope="module")
def building():
    return resolve_model("building")[0]


@pytest.fixture(scope="module")
def synthetic():
    return resolve_model("synthetic")[0]


# ------------------------------------------------------------------ the invariant
@pytest.fixture(scope="module")
def wide_hall_regions(tmp_path_factory) -> Path:
    """The bundled avz regions with the atrium renamed "wide hall"."""
    doc = yaml.safe_load((MAPS / "regions" / "avz.regions.yaml").read_text())
    for region in doc["regions"]:
        if region["name"] == "atrium":
            region["name"], region["aliases"] = "wide hall", []
    path = tmp_path_factory.mktemp("regions") / "avz-wide-hall.regions.yaml"
    path.write_text(yaml.safe_dump(doc))
    return path


def test_the_cost_follows_the_reading_the_result_reports_wide_hall(building, wide_hall_regions):
    text = "stay out of the wide hall"
    prepared = build_map_roadmap(MAPS / "avz.yaml", text, regions=wide_hall_regions, nodes=300)
    interp = prepared.interpretation
    reading = interp["reading"]
    assert reading["passage"] is None and reading["avoid"] == ["wide hall"]
    assert interp["intent"] == "none"
    # the cost outside the hall is the network's cost of exactly the reported reading
    reported = Request(text, Reading(text, **{f: reading[f] for f in ("passage", "pace", "robot")}))
    source = LearnedCost(building)
    working = resample_grid(prepared.base_grid, prepared.resampling)  # the map before the hall is blocked
    expected = source.cost(working, reported)
    outside = prepared.cost < 1.0
    np.testing.assert_array_equal(prepared.cost[outside], expected[outside])
    narrow = source.cost(working, make_request("take the narrow passages"))
    assert np.abs(narrow[outside] - prepared.cost[outside]).mean() > 0.01


@settings(max_examples=24, deadline=None)
@given(place=st.sampled_from(FIELD_WORD_PLACES),
       template=st.sampled_from(["stay out of the {}", "go through the {}", "avoid the {}", "pass by the {}",
                                 "please keep out of the {} today"]))
def test_place_names_holding_field_words_never_set_a_field(building, place, template):
    grid, masks = two_rooms()
    regions = regions_from_masks({place: masks["west"], "other room": masks["east"]}, grid)
    text = template.format(place)
    prepared = build_map_roadmap(grid, text, regions=regions, nodes=300, model=building)
    reading = prepared.interpretation["reading"]
    assert (reading["passage"], reading["pace"], reading["robot"]) == (None, None, None), reading
    assert place in reading["avoid"] + reading["via"]
    base = prepared.base_grid if prepared.base_grid is not None else prepared.grid
    plain = LearnedCost(building).cost(resample_grid(base, prepared.resampling), make_request("go to the goal"))
    inside = prepared.cost >= 1.0
    np.testing.assert_array_equal(prepared.cost[~inside], plain[~inside])


# ------------------------------------------------------------------ library = planner
@pytest.mark.parametrize("name, resolution", [("building", 0.05), ("synthetic", 1.0), ("indoor", 0.05)])
def test_costmodel_predict_and_interpret_equal_the_planner(name, resolution):
    if name == "indoor":
        pytest.importorskip("peft", reason="the indoor model's adapter needs igprm[text]")
    model = resolve_model(name)[0]
    grid, masks = two_rooms(resolution)
    regions = regions_from_masks(masks, grid, aliases={"east": ["lab"]})
    for text in ("go through the lab, carefully", "take the narrow gap", "hurry up"):
        prepared = build_map_roadmap(grid, text, model=name, regions=regions, nodes=300)
        planned = cost_to_original(prepared.cost, prepared.resampling, grid.shape)
        got = model.predict(grid, text, places=regions)
        np.testing.assert_allclose(got, planned, atol=1e-6)
        doc = model.interpret(text, places=regions).to_dict()
        assert doc["reading"] == prepared.interpretation["reading"]
        assert doc["intent"] == prepared.interpretation["intent"]
        assert doc["conditioning"] == prepared.interpretation["conditioning"] == "reading"


def test_library_default_reaches_the_planners_paraphrase_figure(synthetic):
    from igprm.bench.instructions import fixture_frac

    assert fixture_frac(synthetic)["fixture_frac"] >= 0.95          # the reading (library default)
    assert fixture_frac(synthetic, "sentence")["fixture_frac"] < 0.95  # the paper's protocol


# ------------------------------------------------------------------ conditioning types
def test_checkpoint_configs_declare_their_conditionings(building, synthetic):
    assert declared_conditionings(building.data) == {"reading": "code"}
    assert declared_conditionings(synthetic.data) == {"reading": "prototype", "sentence": "sentence"}
    assert isinstance(building.conditioning(), ReadingCode)
    assert isinstance(synthetic.conditioning(), IntentPrototype)
    assert isinstance(synthetic.conditioning("sentence"), SentenceEmbedding)
    with pytest.raises(ModelError, match="not conditioned on the sentence"):
        building.conditioning("sentence")
    with pytest.raises(ModelError, match="unknown conditioning"):
        conditioning_for(synthetic.data, "vibes")
    with pytest.raises(ModelError, match="declares unknown"):
        declared_conditionings({"conditionings": {"reading": "telepathy"}})
    assert declared_conditionings({"env": "custom"}) == {"sentence": "sentence"}


def test_shipped_prototypes_equal_a_fresh_computation(synthetic):
    shipped = prototypes(synthetic)
    assert set(shipped) == {"narrow", "wide", "shortest"}
    assert shipped == compute_prototypes(synthetic)


@pytest.mark.parametrize("text, intent", [
    ("Go by way of the cramped doorways", "narrow"),
    ("Move through the spacious doorways only", "wide"),
    ("Take the snug corridors", "narrow"),
    ("Under no circumstances should you pass through the spacious gaps.", "narrow"),
    ("we're late, go direct", "shortest"),
])
def test_a_paper_model_is_conditioned_on_the_prototype_of_its_read_intent(synthetic, text, intent):
    protos = prototypes(synthetic)
    vec = IntentPrototype().vectors(synthetic, [make_request(text)])
    np.testing.assert_allclose(vec, synthetic.embed(protos[intent]), atol=1e-6)
    occ = np.zeros((32, 32), dtype=bool)
    occ[16, 4:28] = True
    np.testing.assert_allclose(synthetic.predict(occ, text), synthetic.predict(occ, protos[intent]), atol=1e-6)
    assert synthetic.interpret(text).to_dict()["conditioned_on"] == protos[intent]


def test_sentence_conditioning_embeds_the_sentence_itself(synthetic):
    text = "Go by way of the cramped doorways"
    vec = SentenceEmbedding().vectors(synthetic, [make_request(text)])
    np.testing.assert_allclose(vec, synthetic.embed(text), atol=1e-6)
    doc = synthetic.interpret(text, conditioning="sentence").to_dict()
    assert doc["conditioning"] == "sentence" and doc["intent"] == doc["embedding_intent"]


# ------------------------------------------------------------------ the gate
def test_gate_refuses_ambiguity_unless_forced_and_places_by_name():
    grid, masks = two_rooms()
    regions = regions_from_masks(masks, grid)
    with pytest.raises(AmbiguousInstructionError, match="passage"):
        gate(make_request("take the narrow gaps, stay in wide corridors"))
    assert gate(make_request("take the narrow gaps, stay in wide corridors", force=True)).places.empty
    with pytest.raises(RegionError, match="unknown place"):
        gate(make_request("avoid the kitchen", regions=regions))
    with pytest.raises(RegionError, match="give a regions file"):
        gate(make_request("avoid the kitchen"))
    verdict = gate(make_request("go through the east, then the west", regions=regions))
    assert verdict.places.via == ("east", "west") and verdict.places.ordered
    note = gate(make_request("legged robot, go", layers=())).notes
    assert note and "step_height" in note[0]
    assert not gate(make_request("legged robot, go", layers=("step_height",))).notes


def test_a_refusal_is_the_same_for_library_and_planner(building):
    grid, _ = two_rooms()
    text = "take the narrow gaps, stay in wide corridors"
    with pytest.raises(AmbiguousInstructionError) as planner:
        build_map_roadmap(grid, text, model=building, nodes=300)
    with pytest.raises(AmbiguousInstructionError) as library:
        LearnedCost(building).gate(make_request(text))
    assert str(planner.value) == str(library.value)


def test_make_request_reads_once_and_refuses_bad_text():
    for bad in ("", "   ", None, 3):
        with pytest.raises(InstructionError):
            make_request(bad)  # type: ignore[arg-type]
    r = make_request("  keep to the wide corridors  ", layers={"step_height": 0})
    assert r.text == "keep to the wide corridors" and r.reading.passage == "wide" and r.layers == ("step_height",)


# ------------------------------------------------------------------ other sources
def test_expert_and_given_sources():
    grid, _ = two_rooms()
    expert = ExpertCost()
    cost = expert.cost(grid, make_request("keep to the wide corridors"), Resampling())
    assert cost.shape == grid.shape and cost.dtype == np.float32 and set(np.unique(cost)) <= {0.0, 1.0}
    with pytest.raises(ParameterError, match="needs an instruction"):
        expert.gate(None)
    given = GivenCost(np.full(grid.shape, 0.25))
    assert given.scale is None and given.gate(None).places.empty
    np.testing.assert_array_equal(given.cost(grid, None, Resampling()), np.full(grid.shape, 0.25, np.float32))
    with pytest.raises(ParameterError, match="not both"):
        given.gate(make_request("go"))
    assert expert.interpretation(make_request("go fast"))["intent"] == "rapid"


def test_costmodel_predict_reads_regions_files(building, tmp_path):
    path = MAPS / "regions" / "avz.regions.yaml"
    grid_text = "stay out of the lab"
    from igprm import load_map

    grid = load_map(MAPS / "avz.yaml")
    a = building.predict(grid, grid_text, places=path)
    b = building.predict(grid, grid_text, places=load_regions(path, grid))
    np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("name", ["building", "synthetic"])
def test_a_plan_reads_its_sentence_exactly_once(name, monkeypatch):
    import igprm.reading.reader as reader

    calls = []
    real = reader._read
    monkeypatch.setattr(reader, "_read", lambda text, table, *rest: calls.append(text) or real(text, table, *rest))
    grid, masks = two_rooms(1.0 if name == "synthetic" else 0.05)
    regions = regions_from_masks(masks, grid)
    r = build_map_roadmap(grid, "go through the east, carefully", model=name, regions=regions, nodes=300)
    assert calls == ["go through the east, carefully"]
    assert r.interpretation["reading"]["via"] == ["east"]
