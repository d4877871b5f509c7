"""``igprm bench serve``: a bounded load test of the web API on 127.0.0.1.

Starts the server on a free port of 127.0.0.1 (``igprm serve`` in a child process, so that
the client and the server do not share one interpreter lock; ``--in-process`` runs uvicorn
in a thread instead), plans once per instruction to fill the roadmap cache (timed apart,
``warmup_ms``), then fires ``--requests`` (200) ``POST
/api/plan`` requests at ``--concurrency`` (8) with httpx's async client, mixing a few
instructions and start/goal pairs on one map. Like the page, the client fetches each roadmap
drawing an answer names once (``GET /api/roadmaps/{id}/drawing``, inside the latency of the
first answer naming it). Reports errors (non-200 answers, failed requests or drawings),
paths not found, latency p50 / p99 / mean / max in ms, throughput in requests/s, the median
answer size and the machine's load average. With ``--json`` the last stdout line is one
JSON object with ``errors``, ``p50_ms``, ``p99_ms`` and the rest.
"""

from __future__ import annotations

import argparse
import asyncio
import contextlib
import json
import os
import socket
import subprocess
import sys
import time
from typing import Any, Iterator, Sequence

import numpy as np

from igprm.support import positive_int

#: Instructions mixed by default (synthetic model: wide, narrow, shortest and one more).
DEFAULT_INSTRUCTIONS: tuple[str, ...] = (
    "aim for wider paths",
    "squeeze through the narrowest gaps you can find",
    "take the shortest route",
    "stay in the broad corridors",
)
DEFAULT_MAP = "synthetic-7"
#: Start/goal pairs drawn per run, and the clearance (px) their cells keep from obstacles.
PAIRS, CLEARANCE_PX = 6, 2.0


def query_pairs(occupancy: np.ndarray, n: int, seed: int) -> list[tuple[list[float], list[float]]]:
    """``n`` (start, goal) pixel pairs at cell centres with at least :data:`CLEARANCE_PX`
    of free space around, at least half the map's diagonal apart (fixed by ``seed``)."""
    from scipy import ndimage

    clear = ndimage.distance_transform_edt(~occupancy) > CLEARANCE_PX
    rows, cols = np.nonzero(clear)
    if len(rows) < 2:
        raise ValueError("the map has too little free space for the load test")
    pts = np.stack([cols + 0.5, rows + 0.5], axis=1)
    rng = np.random.default_rng(seed)
    far = 0.5 * float(np.hypot(*occupancy.shape))
    out: list[tuple[list[float], list[float]]] = []
    for _ in range(1000 * n):
        a, b = pts[rng.integers(len(pts), size=2)]
        if np.hypot(*(a - b)) >= far:
            out.append((a.tolist(), b.tolist()))
            if len(out) == n:
                break
    return out


def _stats(latencies_ms: Sequence[float]) -> dict[str, float | None]:
    if not latencies_ms:
        return {"p50_ms": None, "p99_ms": None, "mean_ms": None, "max_ms": None}
    lat = np.asarray(latencies_ms)
    return {"p50_ms": round(float(np.percentile(lat, 50)), 2), "p99_ms": round(float(np.percentile(lat, 99)), 2),
            "mean_ms": round(float(lat.mean()), 2), "max_ms": round(float(lat.max()), 2)}


async def _fire(url: str, bodies: list[dict[str, Any]], concurrency: int, timeout_s: float,
                progress: bool) -> dict[str, Any]:
    """Fire ``bodies`` as plan requests, ``concurrency`` at once, as the page does: each
    roadmap drawing an answer names is fetched once (its first answer's latency includes
    the fetch; later answers naming it wait for that fetch). Returns latencies (ms), error
    texts, answers with a path not found, wall time (s), drawings fetched and the median
    answer size (bytes)."""
    import httpx
    from tqdm import tqdm

    sem = asyncio.Semaphore(concurrency)
    latencies: list[float] = []
    errors: list[str] = []
    sizes: list[int] = []
    drawings: dict[str, asyncio.Task[None]] = {}
    no_path = 0
    bar = tqdm(total=len(bodies), desc="plan requests", unit="req", disable=not progress)
    limits = httpx.Limits(max_connections=concurrency, max_keepalive_connections=concurrency)
    async with httpx.AsyncClient(base_url=url, timeout=timeout_s, limits=limits) as client:
        async def drawing(ref: dict[str, Any]) -> None:
            res = await client.get(ref["url"])
            if res.status_code != 200 or res.json().get("id") != ref["id"]:
                raise RuntimeError(f"drawing {ref['url']}: HTTP {res.status_code}: {res.text[:200]}")

        async def one(body: dict[str, Any]) -> None:
            nonlocal no_path
            async with sem:
                t = time.perf_counter()
                try:
                    res = await client.post("/api/plan", json=body)
                    if res.status_code != 200:
                        errors.append(f"HTTP {res.status_code}: {res.text[:200]}")
                    else:
                        sizes.append(len(res.content))
                        results = res.json()["results"]
                        for ref in (r["roadmap"] for r in results):
                            if ref["id"] not in drawings:
                                drawings[ref["id"]] = asyncio.ensure_future(drawing(ref))
                        await asyncio.gather(*(drawings[r["roadmap"]["id"]] for r in results))
                        if not all(r["success"] for r in results):
                            no_path += 1
                except (httpx.HTTPError, RuntimeError) as exc:
                    errors.append(f"{type(exc).__name__}: {exc}")
                else:
                    latencies.append((time.perf_counter() - t) * 1e3)
                bar.update()

        t0 = time.perf_counter()
        await asyncio.gather(*(one(b) for b in bodies))
        wall = time.perf_counter() - t0
    bar.close()
    return {"latencies": latencies, "errors": errors, "no_path": no_path, "wall": wall,
            "drawings_fetched": len(drawings), "answer_bytes": int(np.median(sizes)) if sizes else None}


@contextlib.contextmanager
def child_server(worker_threads: int | None, startup_timeout_s: float = 120.0) -> Iterator[str]:
    """``igprm serve`` in a child process on a free 127.0.0.1 port; yields its base URL and
    stops the child afterwards."""
    import httpx

    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        port = sock.getsockname()[1]
    cmd = [sys.executable, "-m", "igprm.cli", "serve", "--host", "127.0.0.1", "--port", str(port),
           "--log-level", "warning"]
    if worker_threads is not None:
        cmd += ["--workers-threads", str(worker_threads)]
    child = subprocess.Popen(cmd, stdout=subprocess.DEVNULL)
    url = f"http://127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + startup_timeout_s
        while True:
            if child.poll() is not None:
                raise RuntimeError(f"igprm serve exited with code {child.returncode} before answering")
            try:
                if httpx.get(url + "/api/health", timeout=2).status_code == 200:
                    break
            except httpx.HTTPError:
                pass
            if time.monotonic() > deadline:
                raise RuntimeError(f"igprm serve did not answer on {url} within {startup_timeout_s:g} s")
            time.sleep(0.2)
        yield url
    finally:
        child.terminate()
        try:
            child.wait(timeout=15)
        except subprocess.TimeoutExpired:
            child.kill()
            child.wait()


def run_serve_benchmark(*, requests: int = 200, concurrency: int = 8, map_id: str = DEFAULT_MAP,
                        model: str = "synthetic", instructions: Sequence[str] = DEFAULT_INSTRUCTIONS,
                        nodes: int | None = 300, seed: int = 0, worker_threads: int | None = None,
                        in_process: bool = False, progress: bool = False) -> dict[str, Any]:
    """Run the load test and return the benchmark's JSON object (module docstring)."""
    import httpx

    from igprm.serve import Settings
    from igprm.serve.maps import MapStore

    settings = Settings() if worker_threads is None else Settings(worker_threads=worker_threads)
    grid = MapStore(settings.max_map_pixels, 1).get(map_id).grid()
    pairs = query_pairs(grid.occupancy, PAIRS, seed)
    base = {"map": map_id, "model": model, "nodes": nodes, "seed": seed}
    bodies = [{**base, "start": pairs[i % len(pairs)][0], "goal": pairs[i % len(pairs)][1],
               "instruction": instructions[(i // len(pairs)) % len(instructions)]} for i in range(requests)]
    load_before = os.getloadavg()
    if in_process:
        from igprm.serve import create_app
        from igprm.serve.background import serving

        server = serving(create_app(settings))
    else:
        server = child_server(worker_threads)
    with server as url:
        t = time.perf_counter()
        with httpx.Client(base_url=url, timeout=settings.timeout_s + 5) as client:
            for text in instructions:  # fill the roadmap cache, one build per instruction
                res = client.post("/api/plan", json={**base, "start": pairs[0][0], "goal": pairs[0][1],
                                                     "instruction": text})
                if res.status_code != 200:
                    raise RuntimeError(f"warm-up request failed: HTTP {res.status_code}: {res.text[:300]}")
        warmup_ms = (time.perf_counter() - t) * 1e3
        fired = asyncio.run(_fire(url, bodies, concurrency, settings.timeout_s + 5, progress))
    load_after = os.getloadavg()
    return {
        "bench": "serve", "requests": requests, "concurrency": concurrency, "map": map_id, "model": model,
        "nodes": nodes, "instructions": len(instructions), "pairs": len(pairs),
        "worker_threads": settings.worker_threads, "server": "thread" if in_process else "child process",
        "errors": len(fired["errors"]), "error_samples": fired["errors"][:5], "no_path": fired["no_path"],
        **_stats(fired["latencies"]),
        "throughput_rps": round(requests / fired["wall"], 2) if fired["wall"] > 0 else None,
        "wall_s": round(fired["wall"], 3), "warmup_ms": round(warmup_ms, 1),
        "answer_bytes": fired["answer_bytes"], "drawings_fetched": fired["drawings_fetched"],
        "loadavg_before": [round(v, 2) for v in load_before], "loadavg_after": [round(v, 2) for v in load_after],
        "cpus": os.cpu_count(),
    }


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    """Register ``igprm bench serve``."""
    p = subparsers.add_parser("serve", help="load test of the web API on 127.0.0.1 (p50/p99 latency)")
    p.add_argument("--requests", type=positive_int, default=200, help="plan requests fired (default 200)")
    p.add_argument("--concurrency", type=positive_int, default=8, help="requests in flight at once (default 8)")
    p.add_argument("--map", default=DEFAULT_MAP, help=f"map id (default {DEFAULT_MAP})")
    p.add_argument("--model", default="synthetic", help="bundled model (default synthetic)")
    p.add_argument("--nodes", type=positive_int, default=300, help="roadmap nodes (default 300)")
    p.add_argument("--seed", type=int, default=0, help="roadmap and start/goal seed (default 0)")
    p.add_argument("--workers-threads", type=positive_int, help="server worker threads (default: the server's)")
    p.add_argument("--in-process", action="store_true",
                   help="run the server in a thread of this process instead of a child process")
    p.add_argument("--json", action="store_true", help="print one JSON object as the last line")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    result = run_serve_benchmark(requests=args.requests, concurrency=args.concurrency, map_id=args.map,
                                 model=args.model, nodes=args.nodes, seed=args.seed,
                                 worker_threads=args.workers_threads, in_process=args.in_process,
                                 progress=True)
    print(f"{result['requests']} plan requests at concurrency {result['concurrency']} on {result['map']} "
          f"({result['model']}, {result['nodes']} nodes), {result['worker_threads']} worker threads, "
          f"server in a {result['server']}")
    print(f"errors {result['errors']}, no path {result['no_path']}")
    print(f"latency ms: p50 {result['p50_ms']}  p99 {result['p99_ms']}  mean {result['mean_ms']}  "
          f"max {result['max_ms']}")
    print(f"throughput {result['throughput_rps']} req/s over {result['wall_s']} s "
          f"(cache warm-up {result['warmup_ms']} ms); load average {result['loadavg_before']} -> "
          f"{result['loadavg_after']} on {result['cpus']} CPUs")
    print(f"answer {result['answer_bytes']} bytes (median), {result['drawings_fetched']} roadmap drawings fetched")
    for sample in result["error_samples"]:
        print(f"  error: {sample}")
    if args.json:
        print(json.dumps(result))
    return 0
