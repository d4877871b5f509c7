"""Web API fuzzing (docs/fuzzing.md): seeded random and malformed requests on every route of
the app (FastAPI TestClient): random and broken JSON, wrong types, huge numbers,
NaN/Infinity, points off the map, mutated and oversized uploads, broken multipart. Every
answer must be a 2xx, or a 4xx JSON ``{"error", "detail"}`` with a message; never a 5xx
and the app keeps answering afterwards."""

from __future__ import annotations

import io
import json
import random
import string
import time
import urllib.parse
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterator

import numpy as np
import pytest
from fastapi.routing import APIRoute
from fastapi.testclient import TestClient
from PIL import Image

import fuzzing
from igprm.envs.synthetic import generate_scene
from igprm.grid import Grid
from igprm.mapio import save_map
from igprm.serve import Settings, create_app
from igprm.serve.engine import PlanEngine, Prepared, roadmap_json

pytestmark = pytest.mark.filterwarnings("ignore:Corrupt EXIF data:UserWarning")

SHORT_REQUESTS = 300
LONG_REQUESTS = 1500
#: Longest a single request may take (s), under the app's own request timeout.
REQUEST_TIME_LIMIT_S = 60.0
SETTINGS = Settings(max_upload_bytes=200_000, max_json_bytes=50_000, max_map_pixels=250_000, timeout_s=120.0,
                    max_nodes=3000, upload_cache=8, result_cache=16, roadmap_cache=8)
SCENE = generate_scene(7)
GOOD: dict[str, Any] = {"map": "synthetic-7", "start": SCENE.start.tolist(), "goal": SCENE.goal.tolist(),
                        "instruction": "aim for wider paths", "model": "synthetic", "nodes": 150, "seed": 0}
CORRIDOR = "avz5floor_closed_corridor_only"
INSTRUCTIONS = ["aim for wider paths", "squeeze through the small gaps", "", " ", "\x00", "é" * 50,
                "a" * 20_000, "hello, how are you?", "go wide\nthen narrow", "🙂" * 10, "avoid the kitchen"]
ODD_NUMBERS = [0, -1, 1, 2**31, 2**63, 2**64 + 1, 10**400, -10**400, 1e308, -1e308, 5e-324, 0.5, -0.0, 63.999,
               64, 64.0001, 1e6, -1e6]
RAW_NUMBERS = ["NaN", "Infinity", "-Infinity", "1e999", "-1e999", "1" * 5000, "0x10", "01", ".5", "+1", "1_0"]
TEXTS = ["", " ", "x", "synthetic-7", CORRIDOR, "../../etc/passwd", "%00", "\x00", "é", "a" * 5000, "null",
         "upload-0000000000000000", "bundled-" + CORRIDOR, "🙂"]


# ------------------------------------------------------------------ random values
def odd_json(rng: random.Random, depth: int = 0) -> Any:
    """A random JSON value: numbers at the edges, strings, nulls, bools, nested things."""
    kind = rng.randrange(8 if depth < 3 else 5)
    if kind == 0:
        return rng.choice(ODD_NUMBERS)
    if kind == 1:
        return rng.choice(TEXTS + INSTRUCTIONS)
    if kind == 2:
        return rng.choice([None, True, False])
    if kind == 3:
        return [rng.uniform(-100, 200), rng.uniform(-100, 200)]
    if kind == 4:
        return rng.choice([[], {}, [1], [1, 2, 3], ["a", "b"], [None, None]])
    if kind == 5:
        return [odd_json(rng, depth + 1) for _ in range(rng.randint(0, 4))]
    if kind == 6:
        return {rng.choice(["map", "x", "start", ""]): odd_json(rng, depth + 1)}
    return rng.choice(list(GOOD.values()))


def plan_body(rng: random.Random, state: "State") -> dict[str, Any]:
    """GOOD with a few fields changed, dropped or added (sometimes a plausible request)."""
    body = dict(GOOD)
    if rng.random() < 0.3:
        body["map"] = rng.choice([CORRIDOR, *state.maps]) if state.maps else CORRIDOR
        if body["map"] == CORRIDOR:
            body["model"] = "indoor"
    for _ in range(rng.randint(0, 3)):
        op = rng.randrange(6)
        key = rng.choice(sorted(body) + ["coordinates", "instructions", "force", "regions"])
        if op == 0:
            body.pop(key, None)
        elif op == 1:
            body[key] = odd_json(rng)
        elif op == 2:  # a point on, near or far off the map
            body[rng.choice(["start", "goal"])] = [rng.choice([rng.uniform(-5, 70), rng.choice(ODD_NUMBERS)]),
                                                   rng.choice([rng.uniform(-5, 70), rng.choice(ODD_NUMBERS)])]
        elif op == 3:
            body["coordinates"] = rng.choice(["world", "pixels", "inches", None, 3])
        elif op == 4:
            body.pop("instruction", None)
            body["instructions"] = rng.sample(INSTRUCTIONS, rng.randint(0, 8) if rng.random() < 0.5 else 2)
        else:
            body["regions"] = rng.choice([*state.region_sets, *TEXTS]) if state.region_sets else rng.choice(TEXTS)
    return body


def json_bytes(body: Any, rng: random.Random) -> bytes:
    """``body`` as JSON, sometimes with a number token replaced by NaN, Infinity, a huge
    literal or other text json.dumps never writes."""
    text = json.dumps(body, allow_nan=True)
    if rng.random() < 0.3:
        numbers = [i for i, ch in enumerate(text) if ch.isdigit() and (i == 0 or not text[i - 1].isalnum())]
        if numbers:
            i = rng.choice(numbers)
            j = i
            while j < len(text) and (text[j].isdigit() or text[j] in ".e-+"):
                j += 1
            text = text[:i] + rng.choice(RAW_NUMBERS) + text[j:]
    return text.encode()


def broken_json(rng: random.Random) -> bytes:
    op = rng.randrange(6)
    good = json.dumps(GOOD).encode()
    if op == 0:
        return good[:rng.randrange(len(good))]
    if op == 1:
        return fuzzing.flip_bits(good, rng)
    if op == 2:
        depth = rng.choice([100, 1000, 20_000])
        return b'{"map": ' + b"[" * depth + b"]" * depth + b"}"
    if op == 3:
        return rng.choice([b"", b"null", b"[]", b"42", b'"text"', b"\xff\xfe\x00", b"{}", b"{\"map\": }"])
    if op == 4:
        return b'{"map": "synthetic-7", ' * rng.randint(1, 50) + b"}"
    return bytes(rng.randrange(256) for _ in range(rng.randint(1, 200)))


# ------------------------------------------------------------------ files for uploads
@dataclass
class Seeds:
    """Valid files the upload mutations start from."""

    images: dict[str, bytes]
    yamls: dict[str, bytes]
    regions: dict[str, bytes]


def make_seeds(folder: Path) -> Seeds:
    occ = np.zeros((30, 40), dtype=bool)
    occ[:, 20] = True
    occ[20:, 20] = False
    yml = save_map(Grid(occ, 0.1, (-1.0, 2.0, 0.0)), folder / "room.yaml")
    buf = io.BytesIO()
    Image.fromarray(np.where(occ, 0, 254).astype(np.uint8)).save(buf, format="PNG")
    images = {"room.pgm": yml.with_suffix(".pgm").read_bytes(), "room.png": buf.getvalue()}
    region_dir = folder / "regions"
    region_dir.mkdir()
    region_files = fuzzing.seeds_regions(region_dir) if "regions" in fuzzing.KINDS else []
    regions = {p.name: p.read_bytes() for p in region_files if p.suffix in (".yaml", ".geojson")}
    return Seeds(images, {"room.yaml": yml.read_bytes()}, regions)


def mutated(data: bytes, rng: random.Random, mutators: tuple[fuzzing.Mutator, ...]) -> bytes:
    if rng.random() < 0.4:
        return data
    pool = fuzzing.BYTE_MUTATORS + mutators
    for _ in range(rng.randint(1, 2)):
        try:
            data = rng.choice(pool)(data, rng)
        except Exception:
            data = fuzzing.flip_bits(data, rng)
    return data


def upload_request(rng: random.Random, seeds: Seeds) -> dict[str, Any]:
    op = rng.randrange(10)
    name = rng.choice(list(seeds.images))
    image = mutated(seeds.images[name], rng, fuzzing.IMAGE_MUTATORS)
    if op == 0:  # oversized body
        return {"files": {"image": (name, image + b"\x00" * (SETTINGS.max_upload_bytes + 10), "image/png")}}
    if op == 1:  # oversized, streamed without Content-Length
        def chunks() -> Iterator[bytes]:
            yield b"--zz\r\nContent-Disposition: form-data; name=\"image\"; filename=\"a.png\"\r\n\r\n"
            for _ in range(SETTINGS.max_upload_bytes // 4096 + 2):
                yield b"\x00" * 4096
            yield b"\r\n--zz--\r\n"
        return {"content": chunks(), "headers": {"content-type": "multipart/form-data; boundary=zz"}}
    if op == 2:  # broken multipart
        body = rng.choice([b"--zz\r\nContent-Disposition: form-data; name=\"image\"\r\n\r\nabc",
                           b"garbage", b"", b"--zz--\r\n", b"--zz\r\n\r\n\r\n--zz--",
                           b"--zz\r\nContent-Disposition: form-data; name=\"image\"; filename=\"a.png\"\r\n"])
        ctype = rng.choice(["multipart/form-data; boundary=zz", "multipart/form-data", "multipart/form-data; boundary=",
                            "application/x-www-form-urlencoded", "text/plain", "multipart/mixed; boundary=zz"])
        return {"content": body, "headers": {"content-type": ctype}}
    if op == 3:  # too many files or fields
        return {"files": [("image", (f"{i}.png", image, "image/png")) for i in range(rng.randint(3, 6))]}
    if op == 4:  # JSON or form fields instead of files
        return rng.choice([{"json": {"image": "abc"}}, {"data": {"image": "abc", "yaml": "image: a.png"}}])
    files: dict[str, Any] = {rng.choice(["image", "image", "image", "picture", ""]): (
        rng.choice([name, "", "../../x.png", "a" * 300 + ".png", "noext", "x.yaml", "é.pgm"]), image,
        rng.choice(["image/png", "application/octet-stream", "text/plain"]))}
    if rng.random() < 0.5:
        text = mutated(seeds.yamls["room.yaml"], rng, fuzzing.YAML_MUTATORS)
        if rng.random() < 0.5:
            files["yaml"] = ("room.yaml", text, "application/yaml")
        else:
            return {"files": files, "data": {"yaml": text.decode("utf-8", "replace")}}
    data = {"resolution": rng.choice(["0.05", "", "0", "-1", "nan", "inf", "1e400", "fast", "1" * 400])} \
        if rng.random() < 0.3 else None
    return {"files": files, **({"data": data} if data else {})}


def regions_request(rng: random.Random, seeds: Seeds) -> dict[str, Any]:
    if not seeds.regions or rng.random() < 0.2:
        return upload_request(rng, seeds)
    names = list(seeds.regions)
    files = []
    for _ in range(rng.choice([1, 1, 1, 2, 4])):
        name = rng.choice(names)
        files.append(("file", (rng.choice([name, name, "x.txt", "", "a.png"]),
                               mutated(seeds.regions[name], rng, fuzzing.YAML_MUTATORS + fuzzing.JSON_MUTATORS),
                               "application/octet-stream")))
    return {"files": files}


# ------------------------------------------------------------------ the loop
@dataclass
class State:
    """Ids the fuzzer has seen answered, to aim later requests at real objects."""

    maps: list[str] = field(default_factory=list)
    results: list[str] = field(default_factory=list)
    region_sets: list[str] = field(default_factory=list)

    def learn(self, url: str, body: Any) -> None:
        if not isinstance(body, dict):
            return
        if url == "/api/maps" and isinstance(body.get("id"), str):
            self.maps.append(body["id"])
        for result in body.get("results") or []:
            if isinstance(result, dict) and isinstance(result.get("id"), str):
                self.results.append(result["id"])
        if url.endswith("/regions") and isinstance(body.get("id"), str):
            self.region_sets.append(body["id"])


def path_value(name: str, rng: random.Random, state: State) -> str:
    known = {"map_id": ["synthetic-7", CORRIDOR, *state.maps[-4:]], "result_id": state.results[-4:],
             "regions_id": [f"bundled-{CORRIDOR}", *state.region_sets[-4:]]}.get(name, [])
    if known and rng.random() < 0.6:
        return rng.choice(known)
    return rng.choice(TEXTS[:-1] + ["".join(rng.choice(string.printable) for _ in range(rng.randint(1, 30)))])


def routes(app: Any) -> list[tuple[str, str]]:
    """(method, path template) of every API route and the page."""
    out = []
    for route in app.routes:
        if isinstance(route, APIRoute):
            out += [(m, route.path) for m in sorted(route.methods)]
    return out + [("GET", "/static/{name}"), ("GET", "/api/{name}")]


def random_request(rng: random.Random, app: Any, state: State, seeds: Seeds) -> tuple[str, str, dict[str, Any], str]:
    """(method, url, request arguments, route template) of one random request."""
    pick = rng.random()  # the routes that take bodies get most of the requests
    if pick < 0.4:
        method, template = "POST", "/api/plan"
    elif pick < 0.6:
        method, template = "POST", "/api/maps"
    elif pick < 0.7:
        method, template = "POST", "/api/maps/{map_id}/regions"
    else:
        method, template = rng.choice(routes(app))
    if rng.random() < 0.05:
        method = rng.choice(["PUT", "DELETE", "PATCH", "POST", "GET", "OPTIONS"])
    url = template
    while "{" in url:
        a, b = url.index("{"), url.index("}")
        value = path_value(url[a + 1:b], rng, state)
        url = url[:a] + urllib.parse.quote(value, safe="") + url[b + 1:]
    if rng.random() < 0.1:
        url += "?" + rng.choice(["a=1", "nodes=-1", "x=" + "y" * 3000, "%ff=%fe"])
    kwargs: dict[str, Any] = {}
    if method == "POST" and template == "/api/plan":
        op = rng.random()
        if op < 0.6:
            kwargs = {"content": json_bytes(plan_body(rng, state), rng),
                      "headers": {"content-type": "application/json"}}
        elif op < 0.85:
            kwargs = {"content": broken_json(rng), "headers": {"content-type": rng.choice(
                ["application/json", "application/json", "text/plain", "multipart/form-data; boundary=x", ""])}}
        else:
            big = {**GOOD, "instruction": "wide " * (SETTINGS.max_json_bytes // 4)}
            kwargs = {"content": json.dumps(big).encode(), "headers": {"content-type": "application/json"}}
    elif method == "POST" and template == "/api/maps":
        kwargs = upload_request(rng, seeds)
    elif method == "POST" and template.endswith("/regions"):
        kwargs = regions_request(rng, seeds)
    elif method in ("POST", "PUT", "PATCH"):
        kwargs = {"content": broken_json(rng), "headers": {"content-type": "application/json"}}
    return method, url, kwargs, template


@dataclass
class ApiReport:
    requests: int = 0
    statuses: Counter = field(default_factory=Counter)
    by_route: dict[str, Counter] = field(default_factory=dict)
    failures: list[dict[str, Any]] = field(default_factory=list)
    slowest_s: float = 0.0


def check_answer(res: Any) -> str | None:
    """Why ``res`` is not an acceptable answer, or None."""
    if res.status_code >= 500:
        return f"status {res.status_code}: {res.text[:300]}"
    if res.status_code < 400:
        return None
    if "application/json" not in res.headers.get("content-type", ""):
        return f"status {res.status_code} without JSON: {res.headers.get('content-type')} {res.text[:200]!r}"
    try:
        body = res.json()
    except ValueError:
        return f"status {res.status_code} with a body that is not JSON: {res.text[:200]!r}"
    if not isinstance(body, dict) or not isinstance(body.get("error"), str) or not isinstance(body.get("detail"), str) \
            or not body["detail"].strip():
        return f"status {res.status_code} without error/detail: {str(body)[:300]}"
    return None


def fuzz_api(client: TestClient, seeds: Seeds, requests: int, seed: int) -> ApiReport:
    report = ApiReport()
    state = State()
    for i in range(requests):
        rng = random.Random(f"{seed}:api:{i}")
        method, url, kwargs, template = random_request(rng, client.app, state, seeds)
        t = time.perf_counter()
        try:
            res = client.request(method, url, **kwargs)
        except Exception as exc:  # the client itself failing counts as a broken answer
            report.failures.append({"i": i, "method": method, "url": url[:120], "why": f"{type(exc).__name__}: {exc}"})
            report.requests += 1
            continue
        elapsed = time.perf_counter() - t
        report.slowest_s = max(report.slowest_s, elapsed)
        report.requests += 1
        report.statuses[res.status_code] += 1
        report.by_route.setdefault(f"{method} {template}", Counter())[res.status_code] += 1
        why = check_answer(res)
        if why is None and elapsed > REQUEST_TIME_LIMIT_S:
            why = f"took {elapsed:.1f} s"
        if why is not None:
            report.failures.append({"i": i, "method": method, "url": url[:120], "why": why})
        elif res.status_code < 300 and "application/json" in res.headers.get("content-type", ""):
            state.learn(url.split("?")[0], res.json())
    return report


@pytest.fixture(scope="module")
def seeds(tmp_path_factory: pytest.TempPathFactory) -> Seeds:
    return make_seeds(tmp_path_factory.mktemp("api-fuzz-seeds"))


class ModelFreeEngine(PlanEngine):
    """The app's plan engine with the cost network left out: roadmaps are plain PRMs
    (planner "prm", no cost map) and no relevance check runs, so the short fuzz run needs
    no model files or sentence encoders (a cold start of those takes a minute). Every
    check of the request, the map, the points and the instructions, and the JSON built
    from the result, are the real engine's."""

    def relevance(self, text: str, model: str) -> None:
        return None

    def prepare(self, entry: Any, text: str, model_name: str, nodes: int | None, seed: int,
                force: bool, *args: Any, **kwargs: Any) -> tuple[Prepared, bool, float]:
        # the real engine's further arguments (regions, ...) do not change a plain PRM
        from igprm.dropin import build_map_roadmap

        def build() -> Prepared:
            roadmap = build_map_roadmap(entry.grid(), planner="prm", nodes=nodes or 200, seed=seed)
            return Prepared(roadmap, roadmap_json(roadmap, self.settings.max_draw_edges))

        t = time.perf_counter()
        prepared, hit = self.roadmaps.get_or_build((entry.id, model_name, nodes, seed), build)
        return prepared, hit, (time.perf_counter() - t) * 1e3


def _run(seeds: Seeds, requests: int, seed: int, engine: Any = PlanEngine) -> ApiReport:
    with TestClient(create_app(SETTINGS, engine_factory=engine), raise_server_exceptions=False) as client:
        warm = client.post("/api/plan", json=GOOD)  # loads the models once, outside the fuzz loop
        assert warm.status_code == 200, warm.text[:500]
        report = fuzz_api(client, seeds, requests, seed)
        health = client.get("/api/health")
        assert health.status_code == 200 and health.json()["status"] == "ok"
        good = client.post("/api/plan", json=GOOD)
        assert good.status_code == 200 and good.json()["results"][0]["success"], good.text[:500]
    return report


def test_short_api_fuzz_run_never_answers_5xx(seeds: Seeds) -> None:
    report = _run(seeds, SHORT_REQUESTS, seed=0, engine=ModelFreeEngine)
    assert report.requests == SHORT_REQUESTS
    assert not report.failures, json.dumps(report.failures[:8], indent=1)
    assert sum(n for s, n in report.statuses.items() if 200 <= s < 300) > 0  # some requests do get through
    assert sum(n for s, n in report.statuses.items() if 400 <= s < 500) > SHORT_REQUESTS // 3


@pytest.mark.slow
def test_long_api_fuzz_run_never_answers_5xx(seeds: Seeds) -> None:
    report = _run(seeds, LONG_REQUESTS, seed=1)
    assert report.requests == LONG_REQUESTS
    assert not report.failures, json.dumps(report.failures[:8], indent=1)


def test_check_answer_refuses_500s_and_bare_4xx() -> None:
    from starlette.responses import JSONResponse, PlainTextResponse

    class Res:
        def __init__(self, response: Any) -> None:
            self.status_code = response.status_code
            self.headers = {k.decode(): v.decode() for k, v in response.raw_headers}
            self.text = response.body.decode()

        def json(self) -> Any:
            return json.loads(self.text)

    assert check_answer(Res(JSONResponse({"error": "x", "detail": "why"}, status_code=422))) is None
    assert check_answer(Res(JSONResponse({"ok": 1}, status_code=200))) is None
    assert "status 500" in check_answer(Res(JSONResponse({"error": "x", "detail": "y"}, status_code=500)))
    assert "without JSON" in check_answer(Res(PlainTextResponse("Bad Request", status_code=400)))
    assert "without error/detail" in check_answer(Res(JSONResponse({"detail": ""}, status_code=400)))


def main(argv: list[str] | None = None) -> int:
    """``python tests/test_fuzz_api.py --requests N --seed S [--model-free]``: one fuzz run,
    its status counts and failures as one JSON line (the numbers in docs/fuzzing.md)."""
    import argparse
    import tempfile

    parser = argparse.ArgumentParser(description="fuzz the igprm web API")
    parser.add_argument("--requests", type=int, default=LONG_REQUESTS)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--model-free", action="store_true", help="plan without the cost network (ModelFreeEngine)")
    args = parser.parse_args(argv)
    t = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        report = _run(make_seeds(Path(tmp)), args.requests, args.seed,
                      engine=ModelFreeEngine if args.model_free else PlanEngine)
    statuses = dict(sorted(report.statuses.items()))
    print(json.dumps({"requests": report.requests, "statuses": statuses,
                      "2xx": sum(n for s, n in statuses.items() if 200 <= s < 300),
                      "4xx": sum(n for s, n in statuses.items() if 400 <= s < 500),
                      "5xx": sum(n for s, n in statuses.items() if s >= 500), "failures": report.failures[:20],
                      "by_route": {k: dict(sorted(v.items())) for k, v in sorted(report.by_route.items())},
                      "slowest_s": round(report.slowest_s, 3), "wall_s": round(time.perf_counter() - t, 1)}))
    return 1 if report.failures else 0


if __name__ == "__main__":
    raise SystemExit(main())
