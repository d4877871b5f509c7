"""Training loop: loss goes down, determinism, resuming, checkpoints it writes (tiny data)."""

from __future__ import annotations

import json
import zlib
from types import SimpleNamespace

import numpy as np
import pytest
import torch
from scipy import ndimage

from igprm import DatasetError, ModelError, ParameterError
from igprm.model import CostModel, CostNet, train
from igprm.model.checkpoint import read_checkpoint

TEXTS = {"narrow": ["take the narrow gaps", "squeeze through tight spots"],
         "wide": ["prefer wide passages", "keep to broad corridors"]}


class FakeEmbedder:
    """Deterministic stand-in for a sentence model: a unit vector seeded by the text."""

    name, dim = "fake", 12

    def embed(self, texts):
        rows = [np.random.default_rng(zlib.crc32(t.encode())).normal(size=self.dim) for t in texts]
        out = np.asarray(rows, dtype=np.float32).reshape(len(texts), self.dim)
        return out / np.linalg.norm(out, axis=1, keepdims=True)


def _split(n: int, seed: int, size: int = 16, layers: bool = False) -> SimpleNamespace:
    """Random blobs; expert cost near obstacles for "wide", far from them for "narrow"."""
    rng = np.random.default_rng(seed)
    occ = ndimage.binary_dilation(rng.random((n, size, size)) < 0.04, structure=np.ones((1, 3, 3)))
    dist = np.stack([ndimage.distance_transform_edt(~o) for o in occ])
    near = np.exp(-dist / 2.0).astype(np.float32)
    intents = [("narrow", "wide")[i % 2] for i in range(n)]
    cost = np.stack([np.where(o, 1.0, c if i == "wide" else 1 - c) for o, c, i in zip(occ, near, intents)])
    texts = [TEXTS[i][rng.integers(2)] for i in intents]
    extra = rng.random((n, 1, size, size)).astype(np.float32) if layers else np.zeros((n, 0, size, size), np.float32)
    return SimpleNamespace(occupancy=occ, layers=extra, layer_names=("step_height",) if layers else (),
                           expert_cost=cost.astype(np.float32), instruction=texts, intent=intents,
                           manifest={"env": "synthetic", "intents": ["narrow", "wide", "shortest"],
                                     "seed": seed, "pixel_scale_m": 0.05})


@pytest.fixture(scope="module")
def data():
    return _split(8, 0), _split(4, 1)


def _run(out, data, **kw):
    args = dict(out_dir=out, backbone="unet16", backbone_kwargs={"base": 4}, embed_dim=6, epochs=1,
                batch_size=4, seed=0, embedder=FakeEmbedder(), progress=False, device="cpu")
    args.update(kw)
    return train(data[0], data[1], **args)


def _weights(path):
    return read_checkpoint(path)["state_dict"]


def _same(a, b):
    return a.keys() == b.keys() and all(torch.equal(a[k], b[k]) for k in a)


def test_a_few_steps_lower_the_loss_on_a_fixed_batch():
    split = _split(6, 2)
    torch.manual_seed(0)
    net = CostNet("unet16", 6, backbone_kwargs={"base": 4})
    maps = torch.from_numpy(split.occupancy.astype(np.float32))[:, None]
    target = torch.from_numpy(split.expert_cost)[:, None]
    emb = torch.randn(6, 6)
    opt = torch.optim.Adam(net.parameters(), lr=1e-2)
    losses = []
    for _ in range(20):
        loss = torch.nn.functional.binary_cross_entropy_with_logits(net(maps, emb), target)
        opt.zero_grad()
        loss.backward()
        opt.step()
        losses.append(float(loss.detach()))
    # BCE against soft targets cannot go below the targets' own entropy: compare the excess
    t = np.clip(split.expert_cost.astype(np.float64), 1e-7, 1 - 1e-7)
    floor = float(-np.mean(t * np.log(t) + (1 - t) * np.log(1 - t)))
    assert losses[-1] - floor < 0.6 * (losses[0] - floor)


def test_same_seed_gives_identical_weights_and_another_seed_does_not(tmp_path, data):
    a = _run(tmp_path / "a", data)  # 8 maps, batch 4 -> 2 steps
    b = _run(tmp_path / "b", data)
    c = _run(tmp_path / "c", data, seed=1)
    assert _same(_weights(a.last_path), _weights(b.last_path))
    assert not _same(_weights(a.last_path), _weights(c.last_path))
    assert a.history == [dict(h, seconds=a.history[0]["seconds"]) for h in b.history]


def test_outputs_history_and_best_checkpoint(tmp_path, data):
    result = _run(tmp_path / "run", data, epochs=3)
    assert result.best_path.exists() and result.last_path.exists() and result.history_path.exists()
    doc = json.loads(result.history_path.read_text())
    vals = [e["val_loss"] for e in doc["epochs"]]
    assert [e["epoch"] for e in doc["epochs"]] == [1, 2, 3]
    assert result.best_epoch == 1 + int(np.argmin(vals)) == doc["best_epoch"]
    assert result.best_val_loss == pytest.approx(min(vals))
    best = read_checkpoint(result.best_path)
    assert "resume" not in best
    assert best["training"]["best_epoch"] == result.best_epoch
    assert best["data"]["pixel_scale_m"] == 0.05 and best["data"]["pixel_scale_source"] == "manifest"
    assert len(best["data"]["manifest_hash"]) == 64
    model = CostModel.load(result.best_path, embedder=FakeEmbedder())
    assert model.env == "synthetic" and model.intents == ("narrow", "wide", "shortest")
    cost = model.predict(data[1].occupancy[0], "prefer wide passages")
    assert cost.shape == (16, 16) and cost.dtype == np.float32


def test_best_checkpoint_reproduces_the_recorded_validation_loss(tmp_path, data):
    result = _run(tmp_path / "run", data, epochs=2)
    model = CostModel.load(result.best_path, embedder=FakeEmbedder())
    val = data[1]
    # validation conditions on each sentence's own embedding, as training does
    costs = np.stack(model.predict_batch(list(val.occupancy), val.instruction, conditioning="sentence"))
    p = np.clip(costs.astype(np.float64), 1e-7, 1 - 1e-7)
    bce = -np.mean(val.expert_cost * np.log(p) + (1 - val.expert_cost) * np.log(1 - p))
    assert bce == pytest.approx(result.best_val_loss, rel=1e-3)


def test_resuming_continues_to_the_same_weights_and_a_finished_run_is_a_no_op(tmp_path, data):
    straight = _run(tmp_path / "straight", data, epochs=2)
    first = _run(tmp_path / "resumed", data, epochs=1)
    assert first.resumed_from == 0
    second = _run(tmp_path / "resumed", data, epochs=2)
    assert second.resumed_from == 1 and second.epochs == 2
    assert _same(_weights(straight.last_path), _weights(second.last_path))
    stamp = second.last_path.stat().st_mtime_ns
    again = _run(tmp_path / "resumed", data, epochs=2)
    assert again.resumed_from == 2 and again.best_epoch == second.best_epoch
    assert second.last_path.stat().st_mtime_ns == stamp
    fresh = _run(tmp_path / "resumed", data, epochs=1, resume=False)
    assert fresh.resumed_from == 0


def test_resuming_with_other_settings_is_refused(tmp_path, data):
    _run(tmp_path / "run", data)
    with pytest.raises(ModelError, match=r"other settings \(lr: saved 0.001, now 0.01\)"):
        _run(tmp_path / "run", data, epochs=2, lr=1e-2)


def test_extra_layers_are_trained_as_channels(tmp_path):
    result = _run(tmp_path / "run", (_split(4, 0, layers=True), _split(2, 1, layers=True)))
    assert read_checkpoint(result.best_path)["config"]["layer_names"] == ["step_height"]


def test_identity_projection_keeps_the_embedder_dimension(tmp_path, data):
    result = _run(tmp_path / "run", data, embed_dim=FakeEmbedder.dim, projection="identity")
    model = CostModel.load(result.best_path, embedder=FakeEmbedder())
    assert model.embed_dim == FakeEmbedder.dim
    np.testing.assert_allclose(model.embed(["go"]), FakeEmbedder().embed(["go"]), atol=1e-6)
    with pytest.raises(ParameterError, match="identity projection keeps the embedder's 12 dimensions"):
        _run(tmp_path / "other", data, embed_dim=6, projection="identity")


def test_bf16_autocast_trains(tmp_path, data):
    result = _run(tmp_path / "run", data, bf16=True)
    assert np.isfinite(result.best_val_loss)


def test_bad_parameters_raise_parameter_error(tmp_path, data):
    for kw in ({"epochs": 0}, {"batch_size": 2.5}, {"lr": -1.0}, {"seed": -1}, {"embedder": 42},
               {"projection": "pca"}):
        with pytest.raises(ParameterError):
            _run(tmp_path / "run", data, **kw)


def test_malformed_splits_raise_dataset_error(tmp_path, data):
    bad = SimpleNamespace(**{**vars(data[0]), "expert_cost": data[0].expert_cost * 2})
    with pytest.raises(DatasetError, match="within"):
        _run(tmp_path / "run", (bad, data[1]))
    short = SimpleNamespace(**{**vars(data[0]), "instruction": data[0].instruction[:3]})
    with pytest.raises(DatasetError, match="3 instructions for 8 maps"):
        _run(tmp_path / "run", (short, data[1]))
    with pytest.raises(DatasetError, match="differ from validation layers"):
        _run(tmp_path / "run", (data[0], _split(2, 1, layers=True)))


# ---------------------------------------------------------------- command line
@pytest.fixture(scope="module")
def tiny_dataset(tmp_path_factory):
    from igprm.dataset import build_dataset
    from igprm.embed import Embedder, register_embedder

    class RegisteredFake(Embedder):
        name, dim = "fake-test", 12

        def _embed(self, texts):
            return FakeEmbedder().embed(texts)

    register_embedder("fake-test", RegisteredFake, replace=True)
    folder = tmp_path_factory.mktemp("tiny")
    build_dataset("synthetic", folder, seed=0, counts={"train": 8, "val": 4, "test": 0}, progress=False)
    return folder


def _cli(data, out, *extra):
    from igprm.cli import main

    return main(["train", "--env", "synthetic", "--data", str(data), "--out", str(out), "--epochs", "1",
                 "--batch-size", "4", "--embed-dim", "8", "--backbone", "unet16", "--backbone-kwargs",
                 '{"base": 4}', "--embedder", "fake-test", "--quiet", *extra])


def test_train_command_writes_checkpoints_and_resumes(tiny_dataset, tmp_path, capsys):
    out = tmp_path / "run"
    assert _cli(tiny_dataset, out) == 0
    assert {p.name for p in out.iterdir()} >= {"best.pt", "last.pt", "history.json"}
    assert "best epoch 1" in capsys.readouterr().out
    assert _cli(tiny_dataset, out) == 0
    assert "nothing to do" in capsys.readouterr().out
    model = CostModel.load(out / "best.pt")
    assert model.env == "synthetic" and model.embedder_name == "fake-test"
    assert model.predict(np.zeros((64, 64), bool), "go around").shape == (64, 64)


def test_train_command_rejects_another_environment(tiny_dataset, tmp_path, capsys):
    from igprm.cli import main

    code = main(["train", "--env", "indoor", "--data", str(tiny_dataset), "--out", str(tmp_path / "x"),
                 "--embedder", "fake-test", "--quiet"])
    assert code == 1
    assert "is a 'synthetic' dataset, not 'indoor'" in capsys.readouterr().err


def test_instruction_resampling_draws_only_sentences_of_the_same_intent():
    from igprm.model.train import _intent_pools, _resampled, _Tensors

    split = _split(40, 3)
    distinct = list(dict.fromkeys(split.instruction))
    index = torch.tensor([distinct.index(t) for t in split.instruction])
    data = _Tensors(torch.zeros(40, 1, 2, 2), torch.zeros(40, 1, 2, 2), index)
    pools = _intent_pools(split.intent, index)
    draws = [_resampled(data, pools, torch.Generator().manual_seed(s)).text_index for s in range(5)]
    for drawn in draws:
        for i, row in enumerate(drawn.tolist()):
            assert distinct[row] in TEXTS[split.intent[i]]
    assert any(not torch.equal(draws[0], d) for d in draws[1:])  # the pairs change between epochs
    again = _resampled(data, pools, torch.Generator().manual_seed(0)).text_index
    assert torch.equal(again, draws[0])  # seeded


def test_resampling_run_is_deterministic_recorded_and_resumes_only_with_the_same_setting(tmp_path, data):
    a = _run(tmp_path / "a", data, resample_instructions=True, epochs=2)
    b = _run(tmp_path / "b", data, resample_instructions=True, epochs=2)
    assert _same(_weights(a.best_path), _weights(b.best_path))
    assert read_checkpoint(a.best_path)["training"]["resample_instructions"] is True
    with pytest.raises(ModelError, match="resample_instructions"):
        _run(tmp_path / "a", data, resample_instructions=False, epochs=3)
