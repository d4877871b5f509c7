"""``igprm regions`` (check, convert, keepout), driven through its own argparse parser."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import pytest

from igprm.commands import regions as command
from igprm.errors import RegionError
from igprm.mapio import bundled_map_path, load_map
from igprm.regions import bundled_regions_path, load_regions

MAP = "willow-full"


def run(*argv: str) -> int:
    parser = argparse.ArgumentParser(prog="igprm")
    command.add_parser(parser.add_subparsers(dest="command"))
    args = parser.parse_args(["regions", *argv])
    return args.func(args)


def test_check_lists_regions_on_the_map(capsys: pytest.CaptureFixture) -> None:
    assert run("check", str(bundled_regions_path(MAP)), "--map", MAP, "--json") == 0
    out = capsys.readouterr().out.strip().splitlines()
    assert out[0].endswith(f"10 region(s) on {MAP}")
    doc = json.loads(out[-1])
    grid = load_map(bundled_map_path(MAP))
    masks = load_regions(bundled_regions_path(MAP)).masks(grid)
    assert [r["name"] for r in doc["regions"]] == list(masks)
    assert all(r["cells"] == int(masks[r["name"]].sum()) for r in doc["regions"])


def test_convert_round_trips(tmp_path: Path) -> None:
    out = tmp_path / "willow.geojson"
    assert run("convert", str(bundled_regions_path(MAP)), str(out)) == 0
    assert load_regions(out) == load_regions(bundled_regions_path(MAP))


def test_keepout_writes_a_mask_of_the_named_regions(tmp_path: Path) -> None:
    out = tmp_path / "keepout.yaml"
    assert run("keepout", str(bundled_regions_path(MAP)), "--map", MAP, "--names", "Kitchen", "lobby",
               "-o", str(out)) == 0
    grid = load_map(bundled_map_path(MAP))
    masks = load_regions(bundled_regions_path(MAP)).masks(grid)
    np.testing.assert_array_equal(load_map(out).occupancy, masks["kitchen"] | masks["lobby"])
    assert load_regions(out, grid).names == ("kitchen", "lobby")


def test_bad_input_raises_the_library_error(tmp_path: Path) -> None:
    with pytest.raises(RegionError, match="unknown place 'garage'"):
        run("keepout", str(bundled_regions_path(MAP)), "--map", MAP, "--names", "garage", "-o",
            str(tmp_path / "k.yaml"))
    with pytest.raises(RegionError, match="lies outside the map"):
        run("check", str(bundled_regions_path(MAP)), "--map", "avz5floor_closed_corridor_only")
