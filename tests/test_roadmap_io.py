"""Saved roadmaps: identical answers to a fresh build, recorded provenance, refusal of
other maps and damaged files, and the ``igprm roadmap build|query`` commands."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch

from igprm import Grid, MapError, ParameterError
from igprm.cli import main
from igprm.embed import Projection
from igprm.mapio import save_map
from igprm.model import CostNet
from igprm.model.checkpoint import make_checkpoint, save_checkpoint
from igprm.dropin import build_map_roadmap
from igprm.model.resolve import model_identity as model_fingerprint, resolve_model
from igprm.planning.collision import path_free
from igprm.dropin.storage import load_map_roadmap, save_map_roadmap

from fakes import seeded_embedder

EMBEDDER = "fake-roadmap-io-embedder"


FakeEmbedder = seeded_embedder(EMBEDDER, 8)


@pytest.fixture(scope="module")
def checkpoint(tmp_path_factory):
    torch.manual_seed(5)
    net = CostNet("unet16", 4, layer_names=["step_height"], backbone_kwargs={"base": 4, "depth": 2}).eval()
    payload = make_checkpoint(net, embedder_name=EMBEDDER, embedder_dim=FakeEmbedder.dim,
                              projection_state=Projection(FakeEmbedder.dim, 4, seed=2).to_state(),
                              data={"env": "indoor", "intents": [], "manifest_hash": "t",
                                    "pixel_scale_m": 0.2, "pixel_scale_source": "manifest"},
                              training={"epochs": 0, "best_epoch": 0, "val_loss": 1.0, "seed": 0})
    return str(save_checkpoint(tmp_path_factory.mktemp("m") / "tiny.pt", payload))


def rooms(door: bool = True) -> np.ndarray:
    """bool (120, 160) at 0.05 m/px: border walls, a wall at x = 80..83 with a door."""
    occ = np.zeros((120, 160), dtype=bool)
    occ[:2, :] = occ[-2:, :] = occ[:, :2] = occ[:, -2:] = True
    occ[:, 80:84] = True
    if door:
        occ[50:75, 80:84] = False
    occ[20:30, 30:45] = True
    return occ


@pytest.fixture()
def map_file(tmp_path):
    return save_map(Grid(rooms(), 0.05, (-1.0, 2.0, 0.0)), tmp_path / "rooms.yaml")


QUERIES = [((-0.5, 7.5), (6.5, 2.5)), ((0.5, 3.0), (5.0, 7.0)), ((2.0, 6.0), (-0.6, 2.4))]


def test_saved_roadmap_answers_like_a_fresh_build_with_the_same_seed(tmp_path, map_file, checkpoint):
    built = build_map_roadmap(map_file, "aim for wider paths", model=checkpoint, seed=7)
    path = save_map_roadmap(built, tmp_path / "rm.npz")
    loaded = load_map_roadmap(path, map=map_file)
    fresh = build_map_roadmap(map_file, "aim for wider paths", model=checkpoint, seed=7)
    assert np.array_equal(loaded.cost, fresh.cost)
    grid = loaded.grid
    for start, goal in QUERIES:
        a, b = loaded.query(start, goal), fresh.query(start, goal)
        assert a.success and b.success
        assert np.array_equal(a.path_world, b.path_world)
        assert a.cost == b.cost and a.length_m == b.length_m
        assert path_free(grid.occupancy, grid.world_to_pixel(a.path_world))


def test_saved_roadmap_records_map_instruction_and_model(tmp_path, map_file, checkpoint):
    built = build_map_roadmap(map_file, "  hug the walls ", model=checkpoint, seed=1)
    loaded = load_map_roadmap(save_map_roadmap(built, tmp_path / "rm.npz"))
    model, _ = resolve_model(checkpoint)
    assert loaded.instruction == "hug the walls"
    assert loaded.model_name == checkpoint
    assert loaded.model_hash == model_fingerprint(model) and len(loaded.model_hash) == 64
    assert loaded.map_hash == built.map_hash
    assert loaded.seed == 1 and loaded.nodes == built.roadmap.n_nodes
    assert loaded.grid.origin == (-1.0, 2.0, 0.0) and loaded.grid.resolution == 0.05
    assert loaded.resampling == built.resampling
    assert loaded.default_pixels is False


def _model(seed: int):
    from igprm.model import CostModel
    from igprm.model.checkpoint import build_network

    torch.manual_seed(seed)
    net = CostNet("unet16", 4, backbone_kwargs={"base": 4, "depth": 2}).eval()
    payload = make_checkpoint(net, embedder_name=EMBEDDER, embedder_dim=FakeEmbedder.dim,
                              projection_state=Projection(FakeEmbedder.dim, 4, seed=2).to_state(),
                              data={}, training={})
    return CostModel(build_network(payload), payload, embedder=FakeEmbedder())


def test_model_fingerprint_follows_the_weights():
    assert model_fingerprint(_model(1)) == model_fingerprint(_model(1))
    assert model_fingerprint(_model(1)) != model_fingerprint(_model(2))


def test_roadmap_from_another_map_is_refused(tmp_path, map_file):
    built = build_map_roadmap(map_file, planner="prm", seed=0)
    path = save_map_roadmap(built, tmp_path / "rm.npz")
    edited = rooms()
    edited[100, 100] = True
    other = save_map(Grid(edited, 0.05, (-1.0, 2.0, 0.0)), tmp_path / "edited.yaml")
    with pytest.raises(MapError, match=r"built on another map \(160x120 px at 0.05 m/px.*edited.yaml is 160x120"):
        load_map_roadmap(path, map=other)
    moved = Grid(rooms(), 0.05, (0.0, 0.0, 0.0))
    with pytest.raises(MapError, match="built on another map"):
        load_map_roadmap(path, map=moved)
    assert load_map_roadmap(path, map=Grid(rooms(), 0.05, (-1.0, 2.0, 0.0))).map_hash == built.map_hash
    assert built.cost is None and load_map_roadmap(path).cost is None


def test_damaged_or_foreign_roadmap_files_are_refused(tmp_path, map_file):
    built = build_map_roadmap(map_file, planner="prm", seed=0)
    good = save_map_roadmap(built, tmp_path / "rm.npz")
    with pytest.raises(ParameterError, match="not found"):
        load_map_roadmap(tmp_path / "missing.npz")
    (tmp_path / "junk.npz").write_bytes(b"not a zip file")
    with pytest.raises(ParameterError, match="not a readable roadmap"):
        load_map_roadmap(tmp_path / "junk.npz")
    np.savez(tmp_path / "plain.npz", points=np.zeros((3, 2)))
    with pytest.raises(ParameterError, match="no 'meta' entry"):
        load_map_roadmap(tmp_path / "plain.npz")
    with np.load(good) as data:
        arrays = {k: data[k] for k in data.files}
    meta = json.loads(str(arrays["meta"]))
    np.savez(tmp_path / "v9.npz", **{**arrays, "meta": np.array(json.dumps({**meta, "format_version": 9}))})
    with pytest.raises(ParameterError, match="format version 9"):
        load_map_roadmap(tmp_path / "v9.npz")
    occ = arrays["occupancy"].copy()
    occ[60, 5] ^= 0xFF
    np.savez(tmp_path / "tampered.npz", **{**arrays, "occupancy": occ})
    with pytest.raises(ParameterError, match="recorded hash"):
        load_map_roadmap(tmp_path / "tampered.npz")
    np.savez(tmp_path / "bad_edges.npz", **{**arrays, "edges": arrays["edges"] + 10**6})
    with pytest.raises(ParameterError, match="damaged roadmap file"):
        load_map_roadmap(tmp_path / "bad_edges.npz")


def test_grid_astar_prepared_maps_and_bad_names_cannot_be_saved(tmp_path, map_file):
    with pytest.raises(ParameterError, match="builds no roadmap"):
        save_map_roadmap(build_map_roadmap(map_file, cost=np.zeros((120, 160)), planner="astar"), tmp_path / "a.npz")
    with pytest.raises(ParameterError, match=".npz"):
        save_map_roadmap(build_map_roadmap(map_file, planner="prm"), tmp_path / "a.roadmap")


def _run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_roadmap_commands_build_once_and_query_many(tmp_path, capsys, map_file, checkpoint):
    rm = tmp_path / "rm.npz"
    code, out, _ = _run(capsys, "roadmap", "build", "--map", map_file, "--instruction", "aim for wider paths",
                        "--model", checkpoint, "--seed", "7", "--out", rm)
    assert code == 0
    info = json.loads(out.strip().splitlines()[-1])
    assert info["instruction"] == "aim for wider paths" and info["model"] == checkpoint and info["nodes"] >= 300
    fresh = build_map_roadmap(map_file, "aim for wider paths", model=checkpoint, seed=7)
    for start, goal in QUERIES:
        code, out, _ = _run(capsys, "roadmap", "query", rm, f"--start={start[0]},{start[1]}",
                            f"--goal={goal[0]},{goal[1]}", "--map", map_file, "--json")
        assert code == 0
        summary = json.loads(out.strip().splitlines()[-1])
        assert np.allclose(summary["path"]["world"], fresh.query(start, goal).path_world)
    code, _, err = _run(capsys, "roadmap", "query", rm, "--start=-0.5,7.5", "--goal", "6.5,2.5", "--map",
                        save_map(Grid(rooms(door=False), 0.05, (-1.0, 2.0, 0.0)), tmp_path / "closed.yaml"))
    assert code == 1 and "built on another map" in err


def test_roadmap_query_without_a_path_exits_3(tmp_path, capsys):
    closed = save_map(Grid(rooms(door=False), 0.05, (-1.0, 2.0, 0.0)), tmp_path / "closed.yaml")
    rm = tmp_path / "rm.npz"
    assert _run(capsys, "roadmap", "build", "--map", closed, "--planner", "prm", "--out", rm)[0] == 0
    code, out, _ = _run(capsys, "roadmap", "query", rm, "--start=-0.5,7.5", "--goal", "6.5,2.5")
    assert code == 3 and out.startswith("no path") and len(out.strip().splitlines()) == 1
    code, out, _ = _run(capsys, "roadmap", "query", rm, "--start=-0.5,7.5", "--goal", "6.5,2.5", "--json")
    assert code == 3
    assert json.loads(out.strip().splitlines()[-1])["success"] is False
    code, _, err = _run(capsys, "roadmap", "build", "--map", closed, "--planner", "astar", "--cost", "x.npy",
                        "--out", rm)
    assert code == 1 and "builds no roadmap" in err
