"""The README's main job: ``igprm demo`` plans every case and writes its figure and summary."""

from __future__ import annotations

import json

from igprm.cli import main


def test_demo_plans_every_case_and_the_building_row_follows_the_sentence(tmp_path, capsys):
    out = tmp_path / "demo.png"
    assert main(["demo", "--out", str(out)]) == 0
    printed = capsys.readouterr().out.strip().splitlines()
    last = json.loads(printed[-1])
    assert sum(line.endswith(" m") and "willow" in line for line in printed) == 3  # map files in metres
    assert sum(line.endswith(" px") for line in printed) == 6
    assert last == {"figure": str(out), "plans": 9, "solved": 9}
    assert out.stat().st_size > 10_000
    rows = json.loads(out.with_suffix(".json").read_text())
    paper = [r for r in rows if r["env"] in ("synthetic", "indoor")]
    assert all(r["understood_as"]["intent"] for r in paper)
    building = {r["instruction"]: r for r in rows if "building model" in r["env"]}
    shortest, wide, avoid = (building[t] for t in ("We're late, take the shortest route.",
                                                   "Keep to the wide corridors.", "Stay out of the west corridor."))
    assert shortest["understood_as"]["pace"] == "rapid" and wide["understood_as"]["passage"] == "wide"
    assert avoid["places"]["avoided"] == ["west corridor"] and avoid["places"]["mode"] == "impassable"
    assert avoid["length_m"] > shortest["length_m"]
