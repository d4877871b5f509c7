"""Cost network, backbones, checkpoints and the CostModel API (tiny inputs, fake embedder)."""

from __future__ import annotations

import zlib

import numpy as np
import pytest
import torch
from hypothesis import given, settings
from hypothesis import strategies as st

from igprm import Grid, InstructionError, MapError, ModelError
from igprm.embed import Projection
from igprm.model import CostModel, CostNet, available_backbones, create_backbone
from igprm.model.channels import grid_channels
from igprm.model.backbones import DEFAULT_BACKBONE
from igprm.model.checkpoint import make_checkpoint, read_checkpoint, save_checkpoint

EMBED_DIM = 4


class FakeEmbedder:
    """Deterministic stand-in for a sentence model: a unit vector seeded by the text."""

    def __init__(self, name: str = "fake", dim: int = 12) -> None:
        self.name, self.dim, self.calls = name, dim, 0

    def embed(self, texts):
        self.calls += 1
        rows = [np.random.default_rng(zlib.crc32(t.encode())).normal(size=self.dim) for t in texts]
        out = np.asarray(rows, dtype=np.float32).reshape(len(texts), self.dim)
        return out / np.linalg.norm(out, axis=1, keepdims=True)


def _net(backbone: str = DEFAULT_BACKBONE, layers=(), seed: int = 0, **kw) -> CostNet:
    torch.manual_seed(seed)
    return CostNet(backbone, EMBED_DIM, layer_names=layers, backbone_kwargs=kw or None).eval()


def _save(tmp_path, net: CostNet, embedder: FakeEmbedder, name: str = "m.pt", env: str = "synthetic"):
    proj = Projection(embedder.dim, EMBED_DIM, seed=3)
    payload = make_checkpoint(net, embedder_name=embedder.name, embedder_dim=embedder.dim,
                              projection_state=proj.to_state(),
                              data={"env": env, "intents": ["narrow", "wide"], "manifest_hash": "abc",
                                    "pixel_scale_m": 1.0, "pixel_scale_source": "default"},
                              training={"epochs": 0, "best_epoch": 0, "val_loss": 1.0, "seed": 0})
    return save_checkpoint(tmp_path / name, payload), proj


def _occupancy(h: int, w: int, seed: int = 0) -> np.ndarray:
    return np.random.default_rng(seed).random((h, w)) < 0.3


# ---------------------------------------------------------------- backbones and network
@pytest.mark.parametrize("backbone", available_backbones())
def test_every_backbone_keeps_odd_sizes(backbone):
    net = _net(backbone)
    maps = torch.from_numpy(_occupancy(37, 51).astype(np.float32))[None, None].repeat(2, 1, 1, 1)
    with torch.inference_mode():
        out = net(maps, torch.randn(2, EMBED_DIM))
    assert out.shape == (2, 1, 37, 51)
    assert torch.isfinite(out).all()


@pytest.mark.parametrize("backbone", available_backbones())
def test_every_backbone_channels_last_matches_default_layout(backbone):
    net = _net(backbone)
    maps = torch.from_numpy(_occupancy(24, 40).astype(np.float32))[None, None]
    emb = torch.randn(1, EMBED_DIM)
    with torch.inference_mode():
        ref = net(maps, emb)
        net.set_channels_last(True)
        fast = net(maps.contiguous(memory_format=torch.channels_last), emb)
    assert torch.allclose(ref, fast, atol=1e-4)


@pytest.mark.parametrize("backbone", available_backbones())
def test_fused_stem_equals_plain_concatenation(backbone):
    net = _net(backbone, layers=("step_height",))
    assert net.fused_stem
    maps, emb = torch.rand(2, 2, 21, 30), torch.randn(2, EMBED_DIM)
    with torch.inference_mode():
        fused = net(maps, emb)
        net.fused_stem = False
        plain = net(maps, emb)
    assert torch.allclose(fused, plain, atol=1e-5)


@settings(max_examples=12, deadline=None)
@given(h=st.integers(1, 40), w=st.integers(1, 40))
def test_light_unet_output_matches_any_input_size(h, w):
    net = _net("unet16", layers=("step_height",), base=4)
    maps = torch.rand(1, 2, h, w)
    with torch.inference_mode():
        assert net(maps, torch.randn(1, EMBED_DIM)).shape == (1, 1, h, w)


def test_padding_treats_outside_as_obstacle_and_repeats_layers():
    net = _net("unet16", layers=("step_height",))
    maps = torch.zeros(1, 2, 5, 6)
    maps[0, 1] = torch.arange(30, dtype=torch.float32).reshape(5, 6)
    padded = net.pad(maps)
    assert padded.shape == (1, 2, 8, 8)
    assert torch.equal(padded[0, 0, :5, :6], torch.zeros(5, 6))
    assert bool((padded[0, 0, 5:, :] == 1).all()) and bool((padded[0, 0, :, 6:] == 1).all())
    assert torch.equal(padded[0, 1, 7, :6], maps[0, 1, 4])  # bottom rows repeat the last row
    assert torch.equal(padded[0, 1, :5, 7], maps[0, 1, :, 5])


def test_vgg16_has_the_parameter_count_of_smp_unet_vgg16():
    model = create_backbone("vgg16", 129, classes=1)
    assert sum(p.numel() for p in model.parameters()) == 23_820_817


def test_in_channels_are_map_channels_plus_embedding():
    net = CostNet("unet16", 128, layer_names=("step_height",))
    assert net.config["in_channels"] == 2 + 128
    assert net.backbone.down[0][0][0].in_channels == 130


def test_unknown_backbone_lists_known_names():
    with pytest.raises(ModelError, match="unknown backbone 'resnet9'.*unet16.*vgg16"):
        create_backbone("resnet9", 5)


def test_bad_backbone_arguments_raise_model_error():
    with pytest.raises(ModelError, match="unet16"):
        create_backbone("unet16", 5, width=3)
    with pytest.raises(ModelError, match="in_channels"):
        create_backbone("unet16", 0)


def test_wrong_input_shapes_raise_model_error():
    net = _net("unet16")
    with pytest.raises(ModelError, match="maps must be"):
        net(torch.zeros(1, 2, 8, 8), torch.zeros(1, EMBED_DIM))
    with pytest.raises(ModelError, match="embedding must be"):
        net(torch.zeros(1, 1, 8, 8), torch.zeros(1, EMBED_DIM + 1))


# ---------------------------------------------------------------- checkpoints
def test_save_load_gives_identical_predictions(tmp_path):
    fake = FakeEmbedder()
    net = _net("unet16")
    path, proj = _save(tmp_path, net, fake)
    occ = _occupancy(20, 27)
    text = "keep to the wide corridors"
    with torch.inference_mode():
        emb = torch.from_numpy(proj.apply(fake.embed([text])))
        expected = torch.sigmoid(net(torch.from_numpy(occ.astype(np.float32))[None, None], emb))[0, 0].numpy()
    # the network on the sentence's own embedding (the paper's conditioning, named explicitly)
    first = CostModel.load(path, embedder=fake).predict(occ, text, conditioning="sentence")
    second = CostModel.load(path, embedder=FakeEmbedder()).predict(Grid(occ), text, conditioning="sentence")
    assert first.dtype == np.float32 and first.shape == (20, 27)
    assert np.array_equal(first, second)
    np.testing.assert_allclose(first, expected, atol=1e-5)
    assert float(first.min()) >= 0.0 and float(first.max()) <= 1.0


def test_loaded_model_reports_its_metadata(tmp_path):
    path, _ = _save(tmp_path, _net("unet16"), FakeEmbedder())
    model = CostModel.load(path, embedder=FakeEmbedder())
    assert model.env == "synthetic"
    assert model.intents == ("narrow", "wide")
    assert model.config["backbone"] == "unet16"
    assert model.config["embed_dim"] == EMBED_DIM
    assert model.embed(["a", "b"]).shape == (2, EMBED_DIM)


def test_checkpoint_with_other_embedder_is_refused(tmp_path):
    path, _ = _save(tmp_path, _net("unet16"), FakeEmbedder(name="fake"))
    with pytest.raises(ModelError, match="embedder.*'fake'.*'other'"):
        CostModel.load(path, embedder=FakeEmbedder(name="other"))
    with pytest.raises(ModelError, match="embedder dim"):
        CostModel.load(path, embedder=FakeEmbedder(dim=7))


def test_checkpoint_with_other_config_is_refused(tmp_path):
    path, _ = _save(tmp_path, _net("unet16"), FakeEmbedder())
    with pytest.raises(ModelError, match="backbone: .*'unet16', asked for 'vgg16'.*embed_dim"):
        CostModel.load(path, embedder=FakeEmbedder(), expect={"backbone": "vgg16", "embed_dim": 128})
    with pytest.raises(ModelError, match="unknown config key"):
        CostModel.load(path, embedder=FakeEmbedder(), expect={"colour": "red"})
    model = CostModel.load(path, embedder=FakeEmbedder(), expect={"backbone": "unet16", "layer_names": []})
    assert model.config["backbone"] == "unet16"


def test_truncated_checkpoint_raises_model_error(tmp_path):
    path, _ = _save(tmp_path, _net("unet16"), FakeEmbedder())
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(ModelError, match="truncated, corrupted"):
        CostModel.load(path)


def test_garbage_and_foreign_files_raise_model_error(tmp_path):
    garbage = tmp_path / "garbage.pt"
    garbage.write_bytes(np.random.default_rng(0).bytes(4096))
    with pytest.raises(ModelError, match="truncated, corrupted"):
        read_checkpoint(garbage)
    foreign = tmp_path / "foreign.pt"
    torch.save({"weights": torch.zeros(3)}, foreign)
    with pytest.raises(ModelError, match="not an igprm cost-model checkpoint"):
        read_checkpoint(foreign)
    pickled = tmp_path / "pickled.pt"
    torch.save({"format": "igprm.costmodel", "thing": FakeEmbedder()}, pickled)
    with pytest.raises(ModelError, match="objects other than tensors"):
        read_checkpoint(pickled)
    with pytest.raises(ModelError, match="does not exist"):
        read_checkpoint(tmp_path / "missing.pt")


def test_weights_that_do_not_fit_raise_model_error(tmp_path):
    path, _ = _save(tmp_path, _net("unet16"), FakeEmbedder())
    payload = read_checkpoint(path)
    payload["config"]["backbone_kwargs"] = {"base": 8}
    save_checkpoint(path, payload)
    with pytest.raises(ModelError, match="do not fit backbone"):
        CostModel.load(path, embedder=FakeEmbedder())


def test_newer_format_version_is_refused(tmp_path):
    path, _ = _save(tmp_path, _net("unet16"), FakeEmbedder())
    payload = read_checkpoint(path)
    payload["format_version"] = 99
    save_checkpoint(path, payload)
    with pytest.raises(ModelError, match="format version 99"):
        read_checkpoint(path)


# ---------------------------------------------------------------- CostModel inputs
def test_missing_layers_read_as_zeros_and_extra_layers_are_ignored(tmp_path):
    """One rule for every model: a map without the model's layer (a floor plan has no
    steps) reads it as zeros, layers the model does not read (``unknown``) are ignored."""
    path, _ = _save(tmp_path, _net("unet16", layers=("step_height",)), FakeEmbedder(), env="indoor")
    model = CostModel.load(path, embedder=FakeEmbedder())
    occ = _occupancy(16, 16)
    flat_floor = Grid(occ, layers={"step_height": np.zeros((16, 16), np.float32)})
    assert np.array_equal(model.predict(occ, "go"), model.predict(flat_floor, "go"))
    with_unknown = Grid(occ, layers={"unknown": np.ones((16, 16), np.float32)})
    assert np.array_equal(model.predict(with_unknown, "go"), model.predict(flat_floor, "go"))
    assert model.map_channels(with_unknown)[1] == ("step_height",)

    flat_path, _ = _save(tmp_path, _net("unet16"), FakeEmbedder(), name="flat.pt")
    flat = CostModel.load(flat_path, embedder=FakeEmbedder())
    assert np.array_equal(flat.predict(flat_floor, "go"), flat.predict(occ, "go"))
    with pytest.raises(ModelError, match=r"expects map layers \[\] \(0\).*\['step_height'\] \(1\)"):
        grid_channels(flat_floor, (), missing="error")


def test_bad_instructions_raise_instruction_error(tmp_path):
    path, _ = _save(tmp_path, _net("unet16"), FakeEmbedder())
    model = CostModel.load(path, embedder=FakeEmbedder())
    occ = _occupancy(8, 8)
    for bad in ("", "   ", None, 3):
        with pytest.raises(InstructionError):
            model.predict(occ, bad)


def test_bad_occupancy_raises_map_error(tmp_path):
    path, _ = _save(tmp_path, _net("unet16"), FakeEmbedder())
    model = CostModel.load(path, embedder=FakeEmbedder())
    with pytest.raises(MapError):
        model.predict(np.zeros((2, 3, 4), bool), "go")


def test_predict_batch_matches_single_predictions(tmp_path):
    path, _ = _save(tmp_path, _net("unet16"), FakeEmbedder())
    model = CostModel.load(path, embedder=FakeEmbedder())
    grids = [_occupancy(16, 16, 1), _occupancy(9, 13, 2), _occupancy(16, 16, 3)]
    texts = ["narrow please", "wide please", "shortest please"]
    batch = model.predict_batch(grids, texts)
    assert [c.shape for c in batch] == [(16, 16), (9, 13), (16, 16)]
    for grid, text, cost in zip(grids, texts, batch):
        np.testing.assert_allclose(cost, model.predict(grid, text), atol=1e-5)
    with pytest.raises(ModelError, match="2 grids but 1 instructions"):
        model.predict_batch(grids[:2], texts[:1])


def test_instruction_changes_the_prediction(tmp_path):
    path, _ = _save(tmp_path, _net("unet16"), FakeEmbedder())
    model = CostModel.load(path, embedder=FakeEmbedder())
    occ = _occupancy(16, 16)
    assert not np.allclose(model.predict(occ, "narrow"), model.predict(occ, "wide"))


def test_unknown_pretrained_name_lists_available():
    with pytest.raises(ModelError, match="no bundled cost model named 'nope'; available: "):
        CostModel.pretrained("nope")


# ---------------------------------------------------------------- ONNX Runtime
def test_unknown_runtime_is_refused(tmp_path):
    path, _ = _save(tmp_path, _net("unet16"), FakeEmbedder())
    with pytest.raises(ModelError, match="unknown runtime 'tensorrt'"):
        CostModel.load(path, embedder=FakeEmbedder(), runtime="tensorrt")


def test_onnx_runtime_matches_torch_for_any_size(tmp_path):
    from igprm.model.onnxrt import onnxruntime_available

    if not onnxruntime_available():
        pytest.skip("onnxruntime is not installed")
    path, _ = _save(tmp_path, _net("unet16", base=4), FakeEmbedder())
    ref = CostModel.load(path, embedder=FakeEmbedder())
    fast = CostModel.load(path, embedder=FakeEmbedder(), runtime="onnx")
    grids = [_occupancy(37, 51, 1), _occupancy(16, 16, 2), _occupancy(5, 70, 3)]  # one export, many sizes
    texts = ["narrow", "wide", "short"]
    for a, b in zip(ref.predict_batch(grids, texts), fast.predict_batch(grids, texts)):
        assert b.shape == a.shape and b.dtype == np.float32
        np.testing.assert_allclose(a, b, atol=1e-5)
    with pytest.raises(ModelError, match="expected maps"):
        fast.predict_embedded(np.zeros((1, 2, 8, 8), np.float32), np.zeros((1, EMBED_DIM), np.float32))


def test_predict_benchmark_reports_every_backbone_and_prints_json_last(capsys):
    import json

    from igprm.bench.predict import run_predict_benchmark
    from igprm.cli import main

    result = run_predict_benchmark(runs=2, warmup=1, size=16, backbones=["unet16"], onnx=False, embedder=None)
    assert result["default_backbone"] == DEFAULT_BACKBONE == "unet16"
    assert result["default_ms"] > 0 and result["vgg16_ms"] is None and result["embed_ms"] is None
    assert result["backbones"]["unet16"]["params"] == 506_145  # 129 input channels
    assert main(["bench", "predict", "--runs", "2", "--warmup", "1", "--size", "16", "--backbone", "unet16",
                 "--no-onnx", "--no-embed", "--json"]) == 0
    last = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert set(last) >= {"default_ms", "vgg16_ms", "embed_ms", "backbones"}
