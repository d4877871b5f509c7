"""Coordinates as people type them: negative map_server coordinates need no ``=``."""

from __future__ import annotations

import json

import numpy as np
import pytest
from PIL import Image

from igprm.cli import join_negative_values, main


@pytest.mark.parametrize("argv, joined", [
    (["plan", "--start", "-1.2,-0.4"], ["plan", "--start=-1.2,-0.4"]),
    (["plan", "--goal", "-3,-2.5", "--seed", "1"], ["plan", "--goal=-3,-2.5", "--seed", "1"]),
    (["plan", "--start", "1,2"], ["plan", "--start", "1,2"]),
    (["plan", "--start=-1,-2"], ["plan", "--start=-1,-2"]),
    (["plan", "--pixels", "-v"], ["plan", "--pixels", "-v"]),
    (["plan", "--start", "-1e-3, 2"], ["plan", "--start=-1e-3, 2"]),
    (["plan", "--scale", "-0.5"], ["plan", "--scale=-0.5"]),
])
def test_negative_values_are_joined_to_their_option(argv, joined):
    assert join_negative_values(argv) == joined


def test_plan_takes_negative_world_points_with_a_space(tmp_path, capsys):
    occ = np.zeros((40, 40), dtype=bool)
    occ[20, 5:35] = True
    Image.fromarray(np.where(occ, 0, 254).astype(np.uint8)).save(tmp_path / "m.pgm")
    (tmp_path / "m.yaml").write_text("image: m.pgm\nresolution: 0.1\norigin: [-2.0, -2.0, 0.0]\n"
                                     "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n")
    code = main(["plan", "--map", str(tmp_path / "m.yaml"), "--start", "-1.5,-1.5", "--goal", "-1.5,1.5",
                 "--planner", "prm", "--nodes", "200", "--json"])
    out = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert code == 0 and out["success"]
    assert out["path"]["world"][0] == pytest.approx([-1.5, -1.5])
    assert out["path"]["world"][-1] == pytest.approx([-1.5, 1.5])
