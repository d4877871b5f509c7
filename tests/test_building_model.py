"""The building cost model end to end on a tiny dataset: label conditioning, the derived
clearance channel, a map without its step layer, interpret, ONNX and the JSON config."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from igprm.errors import ModelError
from igprm.grid import Grid
from igprm.reading.fields import parse_reading_key, reading_code


def fake_read(text: str) -> dict:
    """A stand-in for the structured reader: keys and a few sentences."""
    table = {"keep to the wide corridors": "wide", "go direct": "rapid"}
    return parse_reading_key(table.get(text.lower(), text))


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    import torch

    from igprm.dataset import build_dataset, load_dataset
    from igprm.model.train import train

    torch.set_num_threads(2)
    root = tmp_path_factory.mktemp("building")
    build_dataset("building", root / "data", seed=1, counts={"train": 12, "val": 4, "test": 1}, progress=False)
    result = train(load_dataset(root / "data", "train"), load_dataset(root / "data", "val"),
                   out_dir=root / "run", epochs=1, batch_size=6, backbone_kwargs={"base": 4}, progress=False,
                   derived={"clearance_px": 8})  # the optional derived channel, so torch and ONNX are checked with it
    return result.best_path


def test_building_defaults():
    from igprm.model.train import ENV_DEFAULTS

    assert ENV_DEFAULTS["building"] == {"condition": "label", "missing_layers": "zeros", "derived": {},
                                        "embedder": "reading", "projection": "identity"}


def test_checkpoint_records_the_building_conditioning(trained):
    from igprm.model.checkpoint import read_checkpoint

    payload = read_checkpoint(trained)
    assert payload["embedder"] == {"name": "reading", "dim": 9}
    assert payload["config"]["derived"] == {"clearance_px": 8}
    assert payload["config"]["in_channels"] == 1 + 1 + 1 + 9  # occupancy, step_height, clearance, code
    assert payload["data"]["condition"] == "label" and payload["data"]["missing_layers"] == "zeros"
    assert payload["data"]["pixel_scale_m"] == pytest.approx(0.1)


def test_predict_on_a_map_without_steps_and_interpret(trained, monkeypatch):
    import igprm.embed.reading as reading

    from igprm.model.costmodel import CostModel

    monkeypatch.setattr(reading, "_reader", lambda: fake_read)
    model = CostModel.load(trained, embedder=reading.ReadingEmbedder())
    occ = np.zeros((70, 90), dtype=bool)
    occ[30:33, :60] = True
    grid = Grid(occ, 0.1)  # no step_height layer: read as flat floor
    cost = model.predict(grid, "Keep to the wide corridors")
    assert cost.shape == (70, 90) and cost.dtype == np.float32 and 0 <= cost.min() <= cost.max() <= 1
    # the embedding is the reading's code, so a sentence and its key predict the same cost
    assert np.array_equal(cost, model.predict(grid, "wide"))
    assert not np.array_equal(cost, model.predict(grid, "Go direct"))
    np.testing.assert_allclose(model.embed("wide")[0], reading_code({"passage": "wide"}) / np.sqrt(3), rtol=1e-6)
    got = model.interpret("Go direct").to_dict()
    assert got["intent"] == "rapid" and got["reading"]["pace"] == "rapid"
    # extra layers (map_server's "unknown") are ignored; a given step layer is read
    extra = Grid(occ, 0.1, layers={"unknown": np.ones(occ.shape, np.float32)})
    assert np.array_equal(model.predict(extra, "wide"), cost)
    assert model.map_channels(grid)[1] == ("step_height",)
    with pytest.raises(ModelError, match="policy"):
        from igprm.model.channels import grid_channels

        grid_channels(grid, ["step_height"], missing="guess")


def test_onnx_export_and_config_match_torch(trained, monkeypatch):
    import igprm.embed.reading as reading

    from igprm.model.costmodel import CostModel
    from igprm.model.export import export_config, export_onnx

    monkeypatch.setattr(reading, "_reader", lambda: fake_read)
    export_onnx(trained)
    torch_model = CostModel.load(trained, embedder=reading.ReadingEmbedder())
    onnx_model = CostModel.load(trained, embedder=reading.ReadingEmbedder(), runtime="onnx")
    occ = np.random.default_rng(0).random((50, 77)) < 0.2
    np.testing.assert_allclose(onnx_model.predict(occ, "narrow+careful"), torch_model.predict(occ, "narrow+careful"),
                               atol=1e-4)
    doc = json.loads(export_config(trained).read_text())
    assert doc["embedder"]["name"] == "reading" and doc["data"]["condition"] == "label"
    assert doc["config"]["derived"] == {"clearance_px": 8}


def test_clearance_channel_counts_pixels_to_the_nearest_obstacle():
    import torch

    from igprm.model.network import clearance_channel

    occ = torch.zeros(1, 1, 21, 21)
    occ[0, 0, 10, 10] = 1.0
    got = clearance_channel(occ, 8)[0, 0] * 8
    # pixels a cell stays free while the obstacle grows: the centre distance minus one
    assert got[10, 10] == 0 and got[10, 11] == 0
    assert got[10, 12] == pytest.approx(1.0) and got[10, 14] == pytest.approx(3.0)
    assert got[10, 20] == pytest.approx(8.0)                                # clipped at K
    diag = float(got[14, 14])  # Euclidean 5.66 px - 1; the octagonal metric is within a pixel
    assert abs(diag - (np.hypot(4, 4) - 1)) <= 1.0


def test_predict_resamples_a_fine_map_to_the_model_scale(trained, monkeypatch):
    import igprm.embed.reading as reading

    from igprm.model.costmodel import CostModel

    monkeypatch.setattr(reading, "_reader", lambda: fake_read)
    model = CostModel.load(trained, embedder=reading.ReadingEmbedder())
    occ = np.zeros((60, 80), dtype=bool)
    occ[28:32, :50] = True
    coarse = model.predict(Grid(occ, 0.1), "wide")
    fine = model.predict(Grid(np.repeat(np.repeat(occ, 2, 0), 2, 1), 0.05), "wide")
    assert fine.shape == (120, 160)
    # the 0.05 m/px map is halved to the model's 0.1 m/px: each fine cell takes its coarse cell's cost
    np.testing.assert_allclose(fine[::2, ::2], coarse, atol=1e-5)


def test_every_bundled_model_ships_a_fresh_plain_json_config():
    """``<name>.json`` beside each bundled checkpoint records that checkpoint's SHA-256 (a
    retrained model with a stale config fails here: rerun igprm.model.export.export_config)."""
    from igprm.hashing import file_sha256
    from igprm.model.costmodel import PRETRAINED_DIR
    from importlib import resources

    folder = Path(str(resources.files("igprm").joinpath(PRETRAINED_DIR)))
    checkpoints = sorted(folder.glob("*.pt"))
    assert {p.stem for p in checkpoints} >= {"building", "indoor", "synthetic"}
    for pt in checkpoints:
        doc = json.loads(pt.with_suffix(".json").read_text())
        assert doc["source_sha256"] == file_sha256(pt), pt.name
        assert doc["config"]["backbone"] and doc["data"]["env"] == pt.stem
