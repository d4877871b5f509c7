"""``igprm bench quantities``: distances, speeds and zones read exactly, on a frozen corpus.

The corpus (``igprm/bench/data/quantity_benchmark.json``, issue 23) was written by hand before
the quantity parser and the reader's attachment of numbers existed, and is frozen. Each
sentence is read as a plan reads it (``igprm.costs.make_request(text, regions=places,
max_speed=...)`` with the corpus's place names, then the gate); a raised
:class:`~igprm.errors.IgprmError` is a refusal.

A sentence is **exact** when the refusal verdict is right and, for a sentence to plan,
``clearance_m``, ``margins`` (within 0.01 m), ``zones`` (as a set of ``{place, pace,
speed}``, speeds within 0.01 %), the route's ``pace`` and ``avoid`` (as a set) all match.

``--json`` prints one JSON object last: ``exact`` (share), ``n``, ``refusals`` ({right, n}),
``ms_per_sentence`` (median), ``misses`` (count per kind of label missed) and ``corpus``
(path, sha256).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import statistics
import time
from pathlib import Path
from typing import Any

from igprm.support import print_json_line

CORPUS_PATH = Path(__file__).resolve().parent / "data" / "quantity_benchmark.json"
TOL = 0.01


def _places(names: list[str]) -> Any:
    """A regions-like object naming ``names`` (the reader needs only the names)."""

    class _Names:
        def __init__(self, names: list[str]) -> None:
            self.names = tuple(names)

        def place_names(self) -> dict[str, list[str]]:
            return {n: [] for n in self.names}

        def get(self, name: str) -> Any:
            class _Region:
                pass

            region = _Region()
            region.name = name  # type: ignore[attr-defined]
            return region

    return _Names(names)


def _close(a: float | None, b: float | None, tol: float = TOL) -> bool:
    if a is None or b is None:
        return a is None and b is None
    return abs(float(a) - float(b)) <= tol


def _zone_key(z: dict[str, Any]) -> tuple:
    speed = z.get("speed")
    return (z.get("place") or "", z.get("pace") or "", -1.0 if speed is None else round(float(speed), 1))


def judge(label: dict[str, Any], reading: Any, refused: bool) -> list[str]:
    """The names of the labels ``reading`` misses (empty: exact)."""
    if label["refuse"] or refused:
        return [] if label["refuse"] == refused else ["refusal"]
    missed = []
    if not _close(reading.clearance_m, label.get("clearance_m")):
        missed.append("clearance_m")
    got, want = dict(reading.margins), dict(label.get("margins") or {})
    if set(got) != set(want) or not all(_close(got[k], want[k]) for k in want):
        missed.append("margins")
    if sorted(map(_zone_key, [z.to_dict() for z in reading.zones])) != sorted(map(_zone_key, label.get("zones") or [])):
        missed.append("zones")
    if reading.pace != label.get("pace"):
        missed.append("pace")
    if set(reading.avoid) != set(label.get("avoid") or []):
        missed.append("avoid")
    return missed


def run(corpus_path: Path | str | None = None) -> dict[str, Any]:
    """Score the reader on the corpus; the benchmark's JSON object."""
    from igprm.costs import make_request
    from igprm.costs.gating import gate
    from igprm.errors import IgprmError

    path = Path(corpus_path or CORPUS_PATH)
    corpus = json.loads(path.read_text(encoding="utf-8"))
    places = _places(list(corpus["places"]))
    exact, times, misses = 0, [], {}
    refusals = [0, 0]
    for s in corpus["sentences"]:
        t0 = time.perf_counter()
        reading, refused = None, False
        try:
            request = make_request(s["text"], regions=places, max_speed=s.get("max_speed"))
            reading = request.reading
            gate(request)
        except IgprmError:
            refused = True
        times.append((time.perf_counter() - t0) * 1e3)
        missed = judge(s, reading, refused)
        if s["refuse"]:
            refusals[1] += 1
            refusals[0] += int(refused)
        exact += int(not missed)
        for m in missed:
            misses[m] = misses.get(m, 0) + 1
    n = len(corpus["sentences"])
    return {"bench": "quantities", "exact": round(exact / n, 4) if n else None, "n": n,
            "refusals": {"right": refusals[0], "n": refusals[1]},
            "ms_per_sentence": round(statistics.median(times), 3) if times else None, "misses": misses,
            "corpus": {"path": str(path), "sha256": hashlib.sha256(path.read_bytes()).hexdigest()}}


def add_parser(topics: argparse._SubParsersAction) -> None:
    p = topics.add_parser("quantities", help="distances, speeds and zones read exactly (issue 23's frozen corpus)")
    p.add_argument("--corpus", help="another corpus of the same schema")
    p.add_argument("--json", action="store_true", help="print one JSON object as the last line")
    p.set_defaults(func=main)


def main(args: argparse.Namespace) -> int:
    result = run(args.corpus)
    print(f"quantity reading: {result['exact']:.3f} exact over {result['n']} sentences; refusals "
          f"{result['refusals']['right']}/{result['refusals']['n']} right; {result['ms_per_sentence']} ms per "
          f"sentence; misses {result['misses']}")
    if args.json:
        print_json_line(result)
    return 0
