"""Extra map layers given with a plan (``--layer step_height=FILE``, ``layers=``)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from PIL import Image

from igprm import Grid
from igprm.cli import main
from igprm.dropin import plan_on_map
from igprm.dropin.layers import check_layer, parse_layer_argument, with_layers
from igprm.errors import MapError, ParameterError
from igprm.mapio import save_map

RES = 0.1


def corridor_with_a_step() -> tuple[Grid, np.ndarray]:
    """80 x 60 px at 0.1 m/px: an open floor with a wall in the middle leaving a north and a
    south way round; a high step blocks the short (north) way."""
    occ = np.zeros((60, 80), dtype=bool)
    occ[[0, -1], :] = True
    occ[:, [0, -1]] = True
    occ[12:48, 38:42] = True
    steps = np.zeros(occ.shape, dtype=np.float32)
    steps[1:12, 36:44] = 1.0
    return Grid(occ, RES, (0.0, 0.0, 0.0)), steps


START, GOAL = (20.0, 15.0), (60.0, 15.0)


def _crosses(path_px: np.ndarray, mask: np.ndarray) -> bool:
    pts = np.concatenate([np.linspace(a, b, 50) for a, b in zip(path_px[:-1], path_px[1:])])
    return bool(mask[pts[:, 1].astype(int), pts[:, 0].astype(int)].any())


def test_a_careful_wheeled_plan_keeps_off_the_given_steps():
    grid, steps = corridor_with_a_step()
    args = dict(pixels=True, planner="astar", cost_source="expert")
    rapid = plan_on_map(grid, START, GOAL, "wheeled robot, go fast", layers={"step_height": steps}, **args)
    careful = plan_on_map(grid, START, GOAL, "move the wheeled robot carefully", layers={"step_height": steps},
                          **args)
    assert rapid.success and careful.success
    assert _crosses(rapid.path_pixels, steps > 0) and not _crosses(careful.path_pixels, steps > 0)
    assert careful.notes == []
    plain = plan_on_map(grid, START, GOAL, "move the wheeled robot carefully", **args)
    assert any("no step_height layer" in n for n in plain.notes)


def test_layer_files_read_as_npy_or_grey_images(tmp_path):
    grid, steps = corridor_with_a_step()
    np.save(tmp_path / "s.npy", steps)
    Image.fromarray((steps * 255).astype(np.uint8)).save(tmp_path / "s.png")
    for f in ("s.npy", "s.png"):
        assert np.array_equal(check_layer(tmp_path / f, "step_height", grid.shape), steps)
    assert np.array_equal(with_layers(grid, {"step_height": tmp_path / "s.png"}).layers["step_height"], steps)


@pytest.mark.parametrize("make, match", [
    (lambda p, shape: np.save(p / "bad.npy", np.zeros((shape[0] + 1, shape[1]))), r"has shape \(61, 80\)"),
    (lambda p, shape: np.save(p / "bad.npy", np.full(shape, 2.0)), r"values in \[0, 1\].*got 2\.\.2"),
    (lambda p, shape: np.save(p / "bad.npy", np.full(shape, np.nan)), r"values in \[0, 1\]"),
    (lambda p, shape: Image.new("RGB", shape[::-1]).save(p / "bad.png"), "greyscale"),
    (lambda p, shape: (p / "bad.npy").write_bytes(b"not an array"), "bad.npy"),
])
def test_a_bad_layer_file_is_refused_naming_the_problem(tmp_path, make, match):
    grid, _ = corridor_with_a_step()
    make(tmp_path, grid.shape)
    bad = next(tmp_path.glob("bad.*"))
    with pytest.raises(MapError, match=match):
        with_layers(grid, {"step_height": bad})


def test_unknown_layers_and_bad_arguments_are_refused():
    grid, steps = corridor_with_a_step()
    with pytest.raises(ParameterError, match="unknown layer 'stairs'.*step_height"):
        with_layers(grid, {"stairs": steps})
    with pytest.raises(MapError, match="no file|not found"):
        with_layers(grid, {"step_height": "missing.png"})
    with pytest.raises(ParameterError, match="NAME=FILE"):
        parse_layer_argument("steps.png")
    assert parse_layer_argument(" step_height = s.png ") == ("step_height", "s.png")


def test_cli_layer_flag_plans_with_the_steps_and_refuses_a_repeat(tmp_path, capsys):
    grid, steps = corridor_with_a_step()
    save_map(grid, tmp_path / "m.yaml")
    np.save(tmp_path / "steps.npy", steps)
    s, g = grid.pixel_to_world(np.array([START, GOAL]))
    argv = ["plan", "--map", str(tmp_path / "m.yaml"), "--instruction", "drive the wheelchair carefully",
            "--start", f"{s[0]},{s[1]}", "--goal", f"{g[0]},{g[1]}", "--planner", "astar", "--cost-source", "expert",
            "--layer", f"step_height={tmp_path / 'steps.npy'}", "--json"]
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert out["success"] and out["notes"] == []
    assert not _crosses(np.asarray(out["path"]["pixels"]), steps > 0)
    assert main([*argv, "--layer", f"step_height={tmp_path / 'steps.npy'}"]) == 1
    assert "given twice" in capsys.readouterr().err
