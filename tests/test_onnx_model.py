"""ONNX exports of cost networks: equal to torch (bundled models, any size, tiled), fresh
bundled exports, stale exports refused, the file format's checks, ``igprm model export-onnx``."""

from __future__ import annotations

import argparse
import json
import logging
import shutil
import zlib

import numpy as np
import pytest
import torch

from igprm import Grid, ModelError, ParameterError
from igprm.embed import Projection
from igprm.model import CostModel, CostNet
from igprm.hashing import file_sha256
from igprm.model.checkpoint import make_checkpoint, read_checkpoint, save_checkpoint
from igprm.model.export import (
    bundled_checkpoints,
    export_onnx,
    export_status,
    exported_path,
    read_exported,
)
from igprm.model.onnxrt import OnnxCostNet, onnxruntime_available
from igprm.model.resolve import model_identity as model_fingerprint
from igprm.costs import LearnedCost, make_request

pytestmark = pytest.mark.skipif(not onnxruntime_available(), reason="onnxruntime is not installed")

REGENERATE = "igprm model export-onnx --bundled"
SENTENCES = ["keep away from the walls", "take the shortest route", "avoid the big steps"]


@pytest.fixture(autouse=True)
def one_torch_thread():
    """Torch's reference predictions on one thread: on two shared, busy cores two threads are
    several times slower (docs/dropin.md); ONNX Runtime keeps its own setting."""
    before = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(before)


class FakeEmbedder:
    """Deterministic unit vectors seeded by the text, posing as the model's embedder."""

    def __init__(self, name: str, dim: int) -> None:
        self.name, self.dim = name, dim

    def embed(self, texts):
        rows = [np.random.default_rng(zlib.crc32(t.encode())).normal(size=self.dim) for t in texts]
        out = np.asarray(rows, dtype=np.float32).reshape(len(texts), self.dim)
        return out / np.linalg.norm(out, axis=1, keepdims=True)


def _random_grid(model: CostModel, h: int, w: int, seed: int) -> Grid:
    rng = np.random.default_rng(seed)
    layers = {name: rng.random((h, w)).astype(np.float32) for name in model.layer_names}
    return Grid(rng.random((h, w)) < 0.25, resolution=model.pixel_scale, layers=layers)


def _pair(name: str) -> tuple[CostModel, CostModel]:
    """(torch model, model from the bundled ONNX export) of bundled ``name``, fake embedder."""
    ref = CostModel.pretrained(name)
    fake = FakeEmbedder(ref.embedder_name, ref.embedder_dim)
    return CostModel.pretrained(name, embedder=fake), CostModel.pretrained(name, embedder=fake, runtime="auto")


def _tiny_checkpoint(path, seed: int = 0, val_loss: float = 1.0, layers=("step_height",)):
    torch.manual_seed(seed)
    net = CostNet("unet16", 4, layer_names=list(layers), backbone_kwargs={"base": 4, "depth": 2}).eval()
    payload = make_checkpoint(net, embedder_name="fake-onnx", embedder_dim=6,
                              projection_state=Projection(6, 4, seed=1).to_state(),
                              data={"env": "indoor", "intents": ["a", "b"], "manifest_hash": "t",
                                    "pixel_scale_m": 0.25, "pixel_scale_source": "manifest"},
                              training={"epochs": 1, "best_epoch": 1, "val_loss": val_loss, "seed": seed})
    return save_checkpoint(path, payload)


# ---------------------------------------------------------------- bundled exports
def test_bundled_models_ship_a_fresh_onnx_export():
    have = bundled_checkpoints()
    assert have, "no bundled .pt models found"
    for name, pt in have.items():
        status = export_status(pt)
        assert status == "fresh", (f"bundled {name}.onnx is {status} for {name}.pt: regenerate the bundled "
                                   f"exports with `{REGENERATE}`")


@pytest.mark.parametrize("name", sorted(bundled_checkpoints()))
def test_bundled_onnx_predicts_like_torch_and_describes_the_same_model(name):
    ref, fast = _pair(name)
    assert ref.runtime == "torch" and fast.runtime == "onnx" and isinstance(fast.net, OnnxCostNet)
    for attr in ("config", "data", "training", "env", "intents", "layer_names", "pixel_scale",
                 "embedder_name", "embedder_dim", "embed_dim"):
        assert getattr(fast, attr) == getattr(ref, attr), attr
    np.testing.assert_array_equal(fast.projection.matrix, ref.projection.matrix)
    assert fast.fingerprint == ref.fingerprint == model_fingerprint(ref) == model_fingerprint(fast)
    assert fast.net.size_multiple == ref.net.size_multiple
    grids = [_random_grid(ref, 61, 83, 1), _random_grid(ref, 16, 16, 2), _random_grid(ref, 7, 40, 3)]
    for a, b in zip(ref.predict_batch(grids, SENTENCES), fast.predict_batch(grids, SENTENCES)):
        assert b.shape == a.shape and b.dtype == np.float32
        np.testing.assert_allclose(b, a, atol=1e-4)
    np.testing.assert_allclose(fast.predict(grids[0], SENTENCES[0]), ref.predict(grids[0], SENTENCES[0]), atol=1e-4)


@pytest.mark.parametrize("name", sorted(bundled_checkpoints()))
def test_tiled_prediction_over_a_map_larger_than_the_tile_matches_torch(name):
    ref, fast = _pair(name)
    grid = _random_grid(ref, 130, 150, 7)  # 3 x 4 windows
    request = make_request(SENTENCES[1])
    a = LearnedCost(ref, tile=80, margin=16).cost(grid, request)
    b = LearnedCost(fast, tile=80, margin=16).cost(grid, request)
    assert a.shape == b.shape == (130, 150)
    np.testing.assert_allclose(b, a, atol=1e-4)


# ---------------------------------------------------------------- export and freshness
def test_export_writes_one_self_describing_file(tmp_path):
    pt = _tiny_checkpoint(tmp_path / "tiny.pt")
    out = export_onnx(pt)
    assert out == exported_path(pt) == tmp_path / "tiny.onnx"
    opened = read_exported(out)
    assert opened.meta["source_sha256"] == file_sha256(pt) and opened.meta["source_name"] == "tiny.pt"
    assert opened.meta["fingerprint"] == CostModel.load(pt).fingerprint
    assert opened.payload["config"] == dict(read_checkpoint(pt)["config"])
    assert export_status(pt) == "fresh"
    model = CostModel.load_onnx(out, embedder=FakeEmbedder("fake-onnx", 6))
    grid = Grid(np.zeros((9, 13), bool), resolution=0.25, layers={"step_height": np.zeros((9, 13), np.float32)})
    np.testing.assert_allclose(model.predict(grid, "go"), CostModel.load(pt, embedder=FakeEmbedder("fake-onnx", 6))
                               .predict(grid, "go"), atol=1e-4)


def test_stale_export_is_ignored_with_a_warning_and_torch_answers(tmp_path, caplog):
    pt = _tiny_checkpoint(tmp_path / "m.pt", seed=0)
    export_onnx(pt)
    _tiny_checkpoint(tmp_path / "m.pt", seed=1)  # retrained: same name, other weights
    assert export_status(pt) == "stale"
    with caplog.at_level(logging.WARNING, logger="igprm.model.costmodel"):
        model = CostModel.load(pt, runtime="auto")
    assert model.runtime == "torch" and hasattr(model.net, "state_dict")
    assert "stale" in caplog.text and "export-onnx" in caplog.text
    assert model.fingerprint != read_exported(exported_path(pt)).meta["fingerprint"]


def test_missing_export_means_torch_without_a_warning(tmp_path, caplog):
    pt = _tiny_checkpoint(tmp_path / "m.pt")
    assert export_status(pt) == "missing"
    with caplog.at_level(logging.WARNING):
        assert CostModel.load(pt, runtime="auto").runtime == "torch"
    assert not caplog.records


def test_runtime_onnx_prefers_the_fresh_file_and_exports_in_memory_otherwise(tmp_path):
    pt = _tiny_checkpoint(tmp_path / "m.pt")
    in_memory = CostModel.load(pt, runtime="onnx")
    assert in_memory.runtime == "onnx" and hasattr(in_memory.net, "state_dict")
    export_onnx(pt)
    from_file = CostModel.load(pt, runtime="onnx")
    assert isinstance(from_file.net, OnnxCostNet)


def test_export_checks_survive_a_mismatched_request(tmp_path):
    pt = _tiny_checkpoint(tmp_path / "m.pt")
    export_onnx(pt)
    with pytest.raises(ModelError, match="embedder: .* was trained with 'fake-onnx', asked for 'other'"):
        CostModel.load(pt, runtime="auto", embedder=FakeEmbedder("other", 6))
    with pytest.raises(ModelError, match="backbone: .* has 'unet16', asked for 'vgg16'"):
        CostModel.load_onnx(exported_path(pt), expect={"backbone": "vgg16"})


def test_foreign_or_damaged_files_are_refused(tmp_path):
    bad = tmp_path / "bad.onnx"
    bad.write_bytes(b"not a graph")
    with pytest.raises(ModelError, match="cannot load ONNX file"):
        read_exported(bad)
    with pytest.raises(ModelError, match="does not exist"):
        read_exported(tmp_path / "none.onnx")
    plain = tmp_path / "plain.onnx"  # a valid graph without igprm metadata
    pt = _tiny_checkpoint(tmp_path / "m.pt")
    import onnx

    graph = onnx.load(export_onnx(pt))
    del graph.metadata_props[:]
    plain.write_bytes(graph.SerializeToString())
    with pytest.raises(ModelError, match="not an igprm cost-model export"):
        read_exported(plain)
    with pytest.raises(ParameterError, match="must be a .onnx file"):
        export_onnx(pt, tmp_path / "m.pt")
    with pytest.raises(ModelError, match="does not exist"):
        export_status(tmp_path / "none.pt")


def test_unreadable_export_beside_a_checkpoint_falls_back_to_torch(tmp_path, caplog):
    pt = _tiny_checkpoint(tmp_path / "m.pt")
    exported_path(pt).write_bytes(b"junk")
    assert export_status(pt) == "stale"
    with caplog.at_level(logging.WARNING, logger="igprm.model.costmodel"):
        assert CostModel.load(pt, runtime="auto").runtime == "torch"
    assert "ignoring" in caplog.text


def test_onnx_model_refuses_torch_runtime_and_cuda(tmp_path):
    pt = _tiny_checkpoint(tmp_path / "m.pt")
    opened = read_exported(export_onnx(pt))
    with pytest.raises(ModelError, match="runs with runtime 'onnx'"):
        CostModel(opened.net, opened.payload, runtime="torch")
    with pytest.raises(ModelError, match="runs on the CPU"):
        CostModel(opened.net, opened.payload, runtime="onnx", device="cuda")


# ---------------------------------------------------------------- the command
def _model_command(argv):
    from igprm.commands import model as command

    parser = argparse.ArgumentParser(prog="igprm")
    command.add_parser(parser.add_subparsers(dest="command"))
    args = parser.parse_args(argv)
    return args.func(args)


def test_export_command_writes_beside_the_checkpoint_or_to_out(tmp_path, capsys):
    pt = _tiny_checkpoint(tmp_path / "m.pt")
    assert _model_command(["model", "export-onnx", str(pt)]) == 0
    assert json.loads(capsys.readouterr().out.strip().splitlines()[-1]) == {"written": [str(tmp_path / "m.onnx")]}
    out = tmp_path / "elsewhere" / "x.onnx"
    assert _model_command(["model", "export-onnx", str(pt), "--out", str(out)]) == 0
    assert export_status(pt, out) == "fresh"
    with pytest.raises(ParameterError, match="either a CHECKPOINT or --bundled"):
        _model_command(["model", "export-onnx"])
    with pytest.raises(ParameterError, match="either a CHECKPOINT or --bundled"):
        _model_command(["model", "export-onnx", str(pt), "--bundled"])


def test_bundled_export_regenerates_what_is_shipped(tmp_path, monkeypatch):
    """--bundled rewrites each bundled .onnx from its .pt (run on copies in a temp folder)."""
    from igprm.model import export as export_module

    copies = {}
    for name, pt in bundled_checkpoints().items():
        copies[name] = shutil.copy(pt, tmp_path / pt.name)
    monkeypatch.setattr(export_module, "bundled_checkpoints", lambda: {n: tmp_path / f"{n}.pt" for n in copies})
    written = export_module.export_bundled()
    assert sorted(p.name for p in written) == sorted(f"{n}.onnx" for n in copies)
    assert all(export_status(tmp_path / f"{n}.pt") == "fresh" for n in copies)
    with pytest.raises(ModelError, match="no bundled cost model named 'nope'"):
        export_module.export_bundled(["nope"])


def test_model_command_is_wired_into_the_cli(capsys):
    from igprm.cli import main

    with pytest.raises(SystemExit) as stop:
        main(["model", "export-onnx", "--help"])
    assert stop.value.code == 0 and "--bundled" in capsys.readouterr().out
