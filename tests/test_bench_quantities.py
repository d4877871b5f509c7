"""igprm bench quantities: the reader's numbers and zones on issue 23's frozen corpus."""

from __future__ import annotations

import json

from igprm.bench.quantities import judge, run
from igprm.cli import main
from igprm.reading import Zone, read


def test_the_reader_reads_the_frozen_quantity_corpus_at_its_measured_share(capsys):
    result = run()
    assert result["n"] >= 80 and result["refusals"]["n"] >= 20
    # measured 0.861 on 2026-12-23 (docs/reading.md); a drop below this bound is a regression
    assert result["exact"] >= 0.84
    assert result["refusals"]["right"] == result["refusals"]["n"]
    assert main(["bench", "quantities", "--json"]) == 0
    out = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert set(out) >= {"bench", "exact", "n", "refusals", "ms_per_sentence", "misses", "corpus"}


def test_judge_compares_every_constraint_key():
    label = {"refuse": False, "clearance_m": 1.0, "margins": {"lab": 2.0}, "avoid": ["lab"], "pace": "rapid",
             "zones": [{"place": "kitchen", "pace": "careful", "speed": 50.0}]}
    good = read("hurry, keep a metre from the walls, two metres from the lab, and slow down in the kitchen",
                ["lab", "kitchen"])
    assert good.zones == (Zone("kitchen", "careful", 50.0),)
    assert judge(label, good, False) == []
    assert judge(label, read("hurry", ["lab", "kitchen"]), False) == ["clearance_m", "margins", "zones", "avoid"]
    assert judge({**label, "refuse": True}, good, False) == ["refusal"]
