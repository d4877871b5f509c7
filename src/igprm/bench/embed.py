"""``igprm bench embed``: MiniLM embedding speed of the ONNX and torch backends.

For each backend it reports, as medians:

* ``one_ms``: embedding one sentence not seen before, model warm (no cache);
* ``batch100_ms``: embedding 100 distinct sentences in one call;
* ``cold_s``: a fresh Python process importing ``igprm.embed``, loading the model and
  embedding one sentence (timed inside the process), and ``process_s``, the same process's
  whole wall time including interpreter start-up;
* ``cached_us``: a repeated sentence through ``get_embedder`` (served by the cache).

Each backend runs in its own child processes (so neither one's thread pool disturbs the
other); the ONNX export is made (once) before anything is timed, so no timing includes it.
"""

from __future__ import annotations

import argparse
import json
import logging
import statistics
import subprocess
import sys
import time
from typing import Any, Callable, Sequence

from tqdm import tqdm

from igprm.support import positive_int

logger = logging.getLogger(__name__)

BACKENDS = ("onnx", "torch")

_COLD_SCRIPT = """
import json, sys, time
start = time.perf_counter()
from igprm.embed import MiniLMEmbedder
embedder = MiniLMEmbedder(backend=sys.argv[1])
embedder.embed(["aim for wider paths"])
print(json.dumps({"cold_s": time.perf_counter() - start, "backend": embedder.backend,
                  "torch_imported": "torch" in sys.modules}))
"""


def _sentence(i: int) -> str:
    return f"keep about {i} cm away from the walls and prefer wide corridors"


def _median_ms(call: Callable[[], Any], runs: int) -> float:
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        call()
        times.append((time.perf_counter() - start) * 1e3)
    return statistics.median(times)


def measure_warm(backend: str, runs: int = 50, batch_runs: int = 5,
                 progress: Callable[[], None] = lambda: None) -> dict[str, Any]:
    """Warm timings of one backend in this process: ``{"one_ms", "batch100_ms",
    "cached_us"}`` (medians). Loads the model (and makes the ONNX export, once) first."""
    from igprm.embed import MiniLMEmbedder, get_embedder

    counter = iter(range(10**9))
    embedder = MiniLMEmbedder(backend=backend)
    embedder.embed(["warm up the sentence model"])
    for _ in range(5):
        embedder.embed([_sentence(next(counter))])

    def one() -> None:
        embedder.embed([_sentence(next(counter))])
        progress()

    def hundred() -> None:
        embedder.embed([_sentence(next(counter)) for _ in range(100)])
        progress()

    row: dict[str, Any] = {"one_ms": _median_ms(one, runs),
                           "batch100_ms": _median_ms(hundred, batch_runs)}
    cached = get_embedder("minilm", backend=backend)
    cached.embed(["aim for wider paths"])
    row["cached_us"] = _median_ms(lambda: cached.embed(["aim for wider paths"]), runs) * 1e3
    return row


def _child(argv: list[str]) -> dict[str, Any]:
    proc = subprocess.run([sys.executable, "-c", *argv], capture_output=True, text=True,
                          timeout=600)
    if proc.returncode != 0:
        raise RuntimeError(f"benchmark child process failed: {proc.stderr[-800:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def run_embed_benchmark(*, backends: Sequence[str] = BACKENDS, runs: int = 50,
                        batch_runs: int = 5, cold_runs: int = 3) -> dict[str, Any]:
    """Timings per backend (see the module docstring), each backend in its own processes
    so that neither's thread pools disturb the other:
    ``{"backends": {backend: {"one_ms", "batch100_ms", "cached_us", "cold_s", "process_s",
    "backend_used", "torch_imported"}}, "settings": {...}}``."""
    results: dict[str, Any] = {}
    with tqdm(total=len(backends) * (1 + cold_runs), desc="bench embed", unit="run",
              leave=False) as bar:
        for backend in backends:
            warm = ("import json; from igprm.bench.embed import measure_warm; "
                    f"print(json.dumps(measure_warm({backend!r}, {runs}, {batch_runs})))")
            row = _child([warm])
            bar.update()
            colds = []
            for _ in range(cold_runs):
                start = time.perf_counter()
                cold = _child([_COLD_SCRIPT, backend])
                cold["process_s"] = time.perf_counter() - start
                colds.append(cold)
                bar.update()
            row["cold_s"] = statistics.median(c["cold_s"] for c in colds)
            row["process_s"] = statistics.median(c["process_s"] for c in colds)
            row["backend_used"] = colds[0]["backend"]
            row["torch_imported"] = colds[0]["torch_imported"]
            results[backend] = row
            logger.info("%s: %s", backend, row)
    return {"backends": results, "settings": {"runs": runs, "batch_runs": batch_runs,
                                              "cold_runs": cold_runs}}


_positive_int = positive_int


def _run(args: argparse.Namespace) -> int:
    result = run_embed_benchmark(backends=args.backend or BACKENDS, runs=args.runs,
                                 batch_runs=args.batch_runs, cold_runs=args.cold_runs)
    print("MiniLM (all-MiniLM-L6-v2) embedding, medians")
    print(f"{'backend':<8} {'1 new (ms)':>11} {'100 (ms)':>9} {'cold (s)':>9} "
          f"{'process (s)':>12} {'cached (us)':>12}")
    for name, row in result["backends"].items():
        print(f"{name:<8} {row['one_ms']:>11.2f} {row['batch100_ms']:>9.1f} {row['cold_s']:>9.2f} "
              f"{row['process_s']:>12.2f} {row['cached_us']:>12.1f}")
    if args.json:
        from igprm.support import print_json_line

        print_json_line(result)
    return 0


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    """Register ``igprm bench embed``."""
    p = subparsers.add_parser("embed", help="MiniLM embedding speed, ONNX vs torch backend")
    p.add_argument("--backend", action="append", choices=BACKENDS,
                   help="only this backend (repeatable; default both)")
    p.add_argument("--runs", type=_positive_int, default=50,
                   help="timed single-sentence calls (default 50)")
    p.add_argument("--batch-runs", type=_positive_int, default=5,
                   help="timed 100-sentence calls (default 5)")
    p.add_argument("--cold-runs", type=_positive_int, default=3,
                   help="fresh processes timed (default 3)")
    p.add_argument("--json", action="store_true", help="print one JSON object as the last line")
    p.set_defaults(func=_run)
