"""``igprm bench reading``: how well sentences are understood or refused, on a frozen corpus.

The corpus (``igprm/bench/data/reading_benchmark.json``, issue 22 item 4) was written by hand
before any tuning and is frozen: it must never be used to choose rules or as training data
(its ``readme`` field says how it was written). Each sentence is read against its map's
regions file exactly as a plan reads it, ``igprm.costs.make_request(text, regions=...)``,
then put through the gate ``igprm.costs.gating.gate(request)``; an
:class:`~igprm.errors.IgprmError` raised by either is a refusal.

A sentence is an **exact match** when the refusal verdict is right and, for a sentence that
should be planned, every field is right: ``passage``, ``pace``, ``robot``, ``avoid`` (as a
set) and ``via`` (in order); in the ``zones`` category also issue 23's ``zones`` (as a set of
``{place, pace, speed}``), ``margins`` and ``clearance_m`` (read from the reading's attributes
of those names; absent = none said).

Reports (``--json``: one JSON object as the last line):

* ``levels``: ``{"L0".."L4": {n, exact, ci95}}``, exact-match share of the route commands per
  indirectness level with its Wilson 95 % interval ``[lo, hi]``;
* ``exact``: exact-match share over all route commands;
* ``refusals``: ``{precision, recall, n}`` of refusal over every sentence outside the zones
  category, the sentences that should be refused (not about the route, contradictions,
  unsupported; ``n`` of them) being the positives;
* ``false_refusals``: share of the explicit commands (L0 and L1) refused;
* ``contradictions_refused``: share of the contradictions refused;
* ``ms_per_sentence``: median ms of one warm ``make_request`` + ``gate`` (the median over
  ``--repeats`` runs of each sentence, then over the sentences);
* ``zones_category``: ``{n, exact}`` of the scoped manners and distances (issue 23), reported
  apart until that issue lands;
* ``baselines``: ``{name: the same keys}``, the recorded figures of earlier readers
  (``igprm/bench/data/reading_baselines.json``: the lexicon reader as released before issue
  22), so that a changed reader is compared with what it replaced, and each layer of
  today's reader alone, measured in the same run (``rules layer alone (this run)``: lexicon,
  grammar, implied states and errands, quantities; ``learned layer alone (this run)``: the
  clause classifier on every clause);
* also ``bench``, ``corpus`` (path, version, sha256, sentence count), ``categories``
  (``{category: {n, refused, exact}}``) and ``unsupported_named`` (share of the unsupported
  sentences refused with a message naming the expected clause or place).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import statistics
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

DATA = Path(__file__).resolve().parent / "data"
#: The frozen corpus.
CORPUS_PATH = DATA / "reading_benchmark.json"
#: Recorded figures of earlier readers: {"baselines": {name: {..., result keys}}}.
BASELINES_PATH = DATA / "reading_baselines.json"
#: Where the regions files named by the corpus live, relative to the igprm package.
PACKAGE = Path(__file__).resolve().parents[1]
#: The name of today's reader as a baseline.
LEXICON_BASELINE = "lexicon reader (2026-12-23)"

LEVELS = ("L0", "L1", "L2", "L3", "L4")
CATEGORIES = ("route", "irrelevant", "contradiction", "unsupported", "zones")
FIELDS = ("passage", "pace", "robot")
#: Keys of one reader's figures (the top level and each baseline).
RESULT_KEYS = ("levels", "exact", "refusals", "false_refusals", "contradictions_refused", "ms_per_sentence",
               "zones_category")
#: Tolerance on distances in metres (three feet is 0.9144 m; a reader may round).
METRES_TOL = 0.01
Z95 = 1.959963984540054


def wilson(k: int, n: int, z: float = Z95) -> list[float] | None:
    """Wilson score interval ``[lo, hi]`` of ``k`` successes in ``n`` trials (None for n = 0)."""
    if n <= 0:
        return None
    if not 0 <= k <= n:
        raise ValueError(f"need 0 <= k <= n, got k={k}, n={n}")
    p = k / n
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return [max(0.0, centre - half), min(1.0, centre + half)]


def load_corpus(path: Path | str | None = None) -> dict[str, Any]:
    """The corpus document: ``readme``, ``frozen``, ``version``, ``maps`` ({key: regions file
    relative to the repository's ``src``}), ``sentences``."""
    with open(path or CORPUS_PATH, encoding="utf-8") as f:
        return json.load(f)


def regions_file(corpus: dict[str, Any], key: str) -> Path:
    """The regions file of map ``key`` (paths in the corpus are under ``src/igprm``)."""
    rel = Path(corpus["maps"][key])
    parts = rel.parts
    if "igprm" in parts:
        rel = Path(*parts[parts.index("igprm") + 1:])
    return PACKAGE / rel


@dataclass
class Outcome:
    """One sentence read: the refusal verdict, its message, and the fields read."""

    refused: bool
    message: str = ""
    fields: dict[str, Any] = field(default_factory=dict)
    ms: float = 0.0


def _reading_fields(reading: Any) -> dict[str, Any]:
    out = {f: getattr(reading, f, None) for f in FIELDS}
    out["avoid"] = list(getattr(reading, "avoid", ()) or ())
    out["via"] = list(getattr(reading, "via", ()) or ())
    zones = getattr(reading, "zones", None) or []
    out["zones"] = [z if isinstance(z, dict) else {k: getattr(z, k, None) for k in ("place", "pace", "speed")}
                    for z in zones]
    out["margins"] = dict(getattr(reading, "margins", None) or {})
    out["clearance_m"] = getattr(reading, "clearance_m", None)
    return out


def lexicon_reader(text: str, regions: Any) -> Outcome:
    """Today's reader: the one reading and the one gate, as a plan makes them."""
    from igprm.costs import make_request
    from igprm.costs.gating import gate
    from igprm.errors import IgprmError

    try:
        request = make_request(text, regions=regions)
        gate(request)
    except IgprmError as exc:
        return Outcome(True, str(exc))
    return Outcome(False, "", _reading_fields(request.reading))


def layer_reader(layers: str) -> Callable[[str, Any], Outcome]:
    """Today's reader with one layer alone (:func:`igprm.reading.reader.reading_layers`):
    "rules" or "learned"."""
    from igprm.reading.reader import reading_layers

    def read_with(text: str, regions: Any) -> Outcome:
        with reading_layers(layers):
            return lexicon_reader(text, regions)

    return read_with


#: Each layer of today's reader alone, measured in the same run: {baseline name: layers}.
LAYER_BASELINES = {"rules layer alone (this run)": "rules", "learned layer alone (this run)": "learned"}


def _zone_key(z: dict[str, Any]) -> tuple:
    speed = z.get("speed")
    return (z.get("place"), z.get("pace"), None if speed is None else round(float(speed)))


def _metres_equal(a: Any, b: Any) -> bool:
    if a is None or b is None:
        return a is None and b is None
    return abs(float(a) - float(b)) <= METRES_TOL


def is_exact(label: dict[str, Any], out: Outcome) -> bool:
    """Whether ``out`` matches the sentence's label (module docstring)."""
    if bool(label["refuse"]) != out.refused:
        return False
    if out.refused:
        return True
    got = out.fields
    if any(got.get(f) != label.get(f) for f in FIELDS):
        return False
    if sorted(got.get("avoid", [])) != sorted(label.get("avoid", [])) or list(got.get("via", [])) != list(label["via"]):
        return False
    if label["category"] == "zones":
        if sorted(map(_zone_key, got.get("zones", []))) != sorted(map(_zone_key, label.get("zones", []))):
            return False
        gm, lm = got.get("margins", {}) or {}, label.get("margins", {}) or {}
        if set(gm) != set(lm) or not all(_metres_equal(gm[k], lm[k]) for k in lm):
            return False
        if not _metres_equal(got.get("clearance_m"), label.get("clearance_m")):
            return False
    return True


def _share(k: int, n: int) -> float | None:
    return k / n if n else None


def score(sentences: list[dict[str, Any]], outcomes: list[Outcome]) -> dict[str, Any]:
    """The figures of one reader (:data:`RESULT_KEYS` plus ``categories`` and
    ``unsupported_named``) from the sentences and their outcomes."""
    exact = [is_exact(s, o) for s, o in zip(sentences, outcomes)]
    rows = list(zip(sentences, outcomes, exact))
    levels = {}
    for level in LEVELS:
        sel = [x for s, _, x in rows if s["category"] == "route" and s.get("level") == level]
        levels[level] = {"n": len(sel), "exact": _share(sum(sel), len(sel)), "ci95": wilson(sum(sel), len(sel))}
    route = [x for s, _, x in rows if s["category"] == "route"]
    judged = [(s, o) for s, o, _ in rows if s["category"] != "zones"]
    tp = sum(1 for s, o in judged if s["refuse"] and o.refused)
    refused = sum(1 for _, o in judged if o.refused)
    positives = sum(1 for s, _ in judged if s["refuse"])
    explicit = [o.refused for s, o, _ in rows if s["category"] == "route" and s.get("level") in ("L0", "L1")]
    contra = [o.refused for s, o, _ in rows if s["category"] == "contradiction"]
    zones = [x for s, _, x in rows if s["category"] == "zones"]
    unsupported = [(s, o) for s, o, _ in rows if s["category"] == "unsupported"]
    named = sum(1 for s, o in unsupported if o.refused and s.get("names", "").lower() in o.message.lower())
    categories = {}
    for cat in CATEGORIES:
        sel = [(o, x) for s, o, x in rows if s["category"] == cat]
        categories[cat] = {"n": len(sel), "refused": sum(o.refused for o, _ in sel),
                           "exact": _share(sum(x for _, x in sel), len(sel))}
    ms = [o.ms for o in outcomes]
    return {
        "levels": levels,
        "exact": _share(sum(route), len(route)),
        "refusals": {"precision": _share(tp, refused), "recall": _share(tp, positives), "n": positives},
        "false_refusals": _share(sum(explicit), len(explicit)),
        "contradictions_refused": _share(sum(contra), len(contra)),
        "ms_per_sentence": statistics.median(ms) if ms else None,
        "zones_category": {"n": len(zones), "exact": _share(sum(zones), len(zones))},
        "categories": categories,
        "unsupported_named": _share(named, len(unsupported)),
    }


def run_reader(reader: Callable[[str, Any], Outcome], corpus: dict[str, Any], *, repeats: int = 3) -> list[Outcome]:
    """Each sentence through ``reader`` against its map's regions: one warm-up pass, then
    ``repeats`` timed passes; the outcome of the first timed pass with the median time."""
    from igprm.regions import load_regions

    regions = {key: load_regions(regions_file(corpus, key)) for key in corpus["maps"]}
    sentences = corpus["sentences"]
    for s in sentences:
        reader(s["text"], regions[s["map"]])
    outcomes: list[Outcome] = []
    times: list[list[float]] = [[] for _ in sentences]
    for r in range(max(1, repeats)):
        for i, s in enumerate(sentences):
            t0 = time.perf_counter()
            out = reader(s["text"], regions[s["map"]])
            times[i].append((time.perf_counter() - t0) * 1000.0)
            if r == 0:
                outcomes.append(out)
    for out, ts in zip(outcomes, times):
        out.ms = statistics.median(ts)
    return outcomes


def load_baselines(path: Path | str | None = None) -> dict[str, Any]:
    """Recorded baseline figures ``{name: figures}`` (empty when the file is missing)."""
    where = Path(path or BASELINES_PATH)
    if not where.exists():
        return {}
    with open(where, encoding="utf-8") as f:
        return json.load(f).get("baselines", {})


def run_reading_benchmark(*, corpus_path: Path | str | None = None, repeats: int = 3,
                          reader: Callable[[str, Any], Outcome] | None = None,
                          baselines_path: Path | str | None = None) -> dict[str, Any]:
    """Score ``reader`` (default: the library's reading and gate) on the corpus and return the
    benchmark's JSON object."""
    path = Path(corpus_path or CORPUS_PATH)
    corpus = load_corpus(path)
    outcomes = run_reader(reader or lexicon_reader, corpus, repeats=repeats)
    result: dict[str, Any] = {"bench": "reading"}
    result.update(score(corpus["sentences"], outcomes))
    result["baselines"] = load_baselines(baselines_path)
    if reader is None:  # the product's reader: each of its layers alone beside it
        for name, layers in LAYER_BASELINES.items():
            figures = score(corpus["sentences"], run_reader(layer_reader(layers), corpus, repeats=1))
            result["baselines"][name] = {k: figures[k] for k in RESULT_KEYS}
    result["corpus"] = {"path": str(path), "version": corpus.get("version"), "frozen": corpus.get("frozen"),
                        "sha256": hashlib.sha256(path.read_bytes()).hexdigest(), "n": len(corpus["sentences"])}
    return result


def _fmt(x: Any) -> str:
    return "-" if x is None else f"{x:.3f}"


def table_lines(result: dict[str, Any]) -> list[str]:
    """The human-readable table: this run beside each baseline."""
    rows = [("this run", result)] + list(result.get("baselines", {}).items())
    head = ["reader"] + list(LEVELS) + ["exact", "ref P", "ref R", "false ref", "contra", "zones", "ms"]
    lines = ["  ".join(f"{h:>9}" if i else f"{h:<30}" for i, h in enumerate(head))]
    for name, r in rows:
        cells = [_fmt(r["levels"][lv]["exact"]) for lv in LEVELS]
        cells += [_fmt(r["exact"]), _fmt(r["refusals"]["precision"]), _fmt(r["refusals"]["recall"]),
                  _fmt(r["false_refusals"]), _fmt(r["contradictions_refused"]), _fmt(r["zones_category"]["exact"]),
                  "-" if r["ms_per_sentence"] is None else f"{r['ms_per_sentence']:.2f}"]
        lines.append("  ".join([f"{name[:30]:<30}"] + [f"{c:>9}" for c in cells]))
    return lines


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser("reading", help="understanding and refusal on the frozen reading benchmark")
    p.add_argument("--corpus", metavar="FILE", help="benchmark corpus (default: the bundled frozen one)")
    p.add_argument("--repeats", type=int, default=3, help="timed passes per sentence (3)")
    p.add_argument("--record-baseline", metavar="NAME",
                   help="store this run's figures as baseline NAME in the recorded baselines file")
    p.add_argument("--json", action="store_true", help="print one JSON object as the last line")
    p.set_defaults(func=run)


def record_baseline(result: dict[str, Any], name: str, path: Path | str | None = None) -> Path:
    """Store ``result``'s figures as baseline ``name`` (with the date, the corpus's sha256 and
    the machine) in the recorded baselines file; returns its path."""
    import datetime
    import subprocess

    from igprm.experiments.timing import machine_info

    where = Path(path or BASELINES_PATH)
    doc = json.loads(where.read_text(encoding="utf-8")) if where.exists() else {
        "readme": "Recorded figures of earlier readers on the frozen reading benchmark (igprm bench reading "
                  "--record-baseline NAME); ms_per_sentence is of the machine named in 'recorded'."}
    try:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=PACKAGE, capture_output=True, text=True,
                                timeout=10).stdout.strip() or None
    except (OSError, subprocess.SubprocessError):
        commit = None
    entry = {k: result[k] for k in (*RESULT_KEYS, "categories", "unsupported_named")}
    machine = machine_info()
    entry["recorded"] = {"date": datetime.date.today().isoformat(), "commit": commit,
                         "corpus_sha256": result["corpus"]["sha256"], "cpu": machine["cpu"],
                         "cpu_count": machine["cpu_count"], "python": machine["python"]}
    doc.setdefault("baselines", {})[name] = entry
    where.write_text(json.dumps(doc, indent=1) + "\n", encoding="utf-8")
    return where


def run(args: argparse.Namespace) -> int:
    from igprm.errors import ParameterError
    from igprm.support import print_json_line

    if args.repeats < 1:
        raise ParameterError(f"--repeats must be a positive integer, got {args.repeats}")
    result = run_reading_benchmark(corpus_path=args.corpus, repeats=args.repeats)
    if args.record_baseline:
        where = record_baseline(result, args.record_baseline)
        result["baselines"] = load_baselines(where)
        print(f"recorded baseline {args.record_baseline!r} in {where}")
    c = result["corpus"]
    print(f"reading benchmark v{c['version']} (frozen {c['frozen']}): {c['n']} sentences")
    for line in table_lines(result):
        print(line)
    for lv in LEVELS:
        r = result["levels"][lv]
        ci = r["ci95"]
        print(f"{lv}: {r['n']} commands, exact {_fmt(r['exact'])} (95 % CI {_fmt(ci[0])}-{_fmt(ci[1])})")
    print("categories: " + ", ".join(f"{k} {v['refused']}/{v['n']} refused" for k, v in result["categories"].items()))
    if args.json:
        print_json_line(result)
    return 0
