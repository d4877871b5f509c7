"""The FastAPI app of ``igprm serve``: one page (``/``) and a JSON API under ``/api``
(documented in docs/web.md).

Blocking work (model inference, planning, image decoding and encoding) runs in worker
threads through one bounded :class:`anyio.CapacityLimiter`, under a per-request timeout
(504 when exceeded, the event loop keeps serving). Every refusal is JSON
``{"error": code, "detail": sentence, ...}`` with a 4xx status.
"""

from __future__ import annotations

import dataclasses
import functools
import json
import logging
from pathlib import Path
from typing import Any, Callable, Literal, TypeVar

import anyio
import anyio.to_thread
from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import FileResponse, JSONResponse, Response
from fastapi.staticfiles import StaticFiles
from pydantic import BaseModel, ConfigDict, Field
from starlette.datastructures import UploadFile
from starlette.exceptions import HTTPException as StarletteHTTPException

from igprm import __version__
from igprm.serve.engine import PlanEngine, PlanQuery
from igprm.serve.http_errors import ApiError
from igprm.serve.limits import BodyLimitMiddleware
from igprm.serve.maps import MapStore
from igprm.serve.regions import MAX_REGION_FILES, RegionStore
from igprm.serve.results import ResultStore
from igprm.serve.settings import Settings

logger = logging.getLogger(__name__)

STATIC_DIR = Path(__file__).resolve().parent / "static"
#: Caching of a roadmap drawing (its URL names its content).
DRAWING_CACHE_CONTROL = "public, max-age=31536000, immutable"
T = TypeVar("T")
EngineFactory = Callable[[Settings, MapStore, ResultStore], PlanEngine]


class PlanBody(BaseModel):
    """``POST /api/plan`` body: start and goal in pixels (x, y) of the map image by default."""

    model_config = ConfigDict(extra="forbid")

    map: str = Field(min_length=1, max_length=200)
    start: tuple[float, float]
    goal: tuple[float, float]
    coordinates: Literal["pixels", "world"] = "pixels"
    instruction: str | None = None
    instructions: list[str] | None = None
    nodes: int | None = None
    model: str | None = Field(None, min_length=1, max_length=100)
    seed: int = Field(0, ge=0, le=2**32 - 1)
    force: bool = False
    regions: str | None = Field(None, min_length=1, max_length=200)
    max_speed: float | None = Field(None, gt=0, le=100)

    def query(self) -> PlanQuery:
        if (self.instruction is None) == (self.instructions is None):
            raise ApiError(422, "invalid_instruction",
                           "give either 'instruction' (one sentence) or 'instructions' (a list, compare mode)")
        texts = [self.instruction] if self.instruction is not None else list(self.instructions or [])
        if not texts:
            raise ApiError(422, "invalid_instruction", "'instructions' is empty: give at least one sentence")
        return PlanQuery(self.map, self.start, self.goal, tuple(texts),  # type: ignore[arg-type]
                         self.coordinates == "pixels", self.nodes, self.model, self.seed, self.force,
                         max_speed=self.max_speed)


def _validation_detail(errors: list[dict[str, Any]]) -> str:
    parts = []
    for err in errors[:5]:
        loc = ".".join(str(p) for p in err.get("loc", ()) if p != "body") or "body"
        parts.append(f"{loc}: {err.get('msg', 'invalid')}")
    return "; ".join(parts) or "the request is malformed"


def _error_response(exc: ApiError) -> JSONResponse:
    return JSONResponse(exc.body(), status_code=exc.status)


def create_app(settings: Settings | None = None, *, engine_factory: EngineFactory = PlanEngine) -> FastAPI:
    """The web app with ``settings`` (defaults: :class:`Settings`). ``engine_factory``
    builds the planning engine from (settings, maps, results); tests pass a slow one."""
    settings = settings or Settings()
    maps = MapStore(settings.max_map_pixels, settings.upload_cache)
    results = ResultStore(settings.result_cache)
    engine = engine_factory(settings, maps, results)
    region_sets = RegionStore(maps, settings.upload_cache)
    app = FastAPI(title="igprm", version=__version__, description="Instruction-guided path planning")
    app.state.settings, app.state.maps, app.state.results, app.state.engine = settings, maps, results, engine
    app.state.regions = region_sets
    limiter: list[anyio.CapacityLimiter] = []

    def upload_limit(scope: dict[str, Any]) -> int:
        path = scope.get("path", "").rstrip("/")
        is_upload = scope.get("method") == "POST" and (path == "/api/maps" or _is_regions_upload(path))
        return settings.max_upload_bytes if is_upload else settings.max_json_bytes

    app.add_middleware(BodyLimitMiddleware, limit_for=upload_limit)

    async def blocking(fn: Callable[..., T], *args: Any) -> T:
        """Run ``fn(*args)`` in a worker thread within the request timeout (504 after)."""
        if not limiter:
            limiter.append(anyio.CapacityLimiter(settings.worker_threads))
        try:
            with anyio.fail_after(settings.timeout_s):
                return await anyio.to_thread.run_sync(functools.partial(fn, *args), limiter=limiter[0],
                                                      abandon_on_cancel=True)
        except TimeoutError:
            raise ApiError(504, "timeout", f"the request took longer than the server's limit of "
                                           f"{settings.timeout_s:g} s (igprm serve --timeout-s); a repeat "
                                           "may be faster once the roadmap is cached") from None

    # ------------------------------------------------------------------ errors
    @app.exception_handler(ApiError)
    async def _api_error(request: Request, exc: ApiError) -> JSONResponse:
        return _error_response(exc)

    @app.exception_handler(RequestValidationError)
    async def _validation_error(request: Request, exc: RequestValidationError) -> JSONResponse:
        errors = [{k: v for k, v in e.items() if k in ("loc", "msg", "type")} for e in exc.errors()]
        return _error_response(ApiError(422, "invalid_request", _validation_detail(errors), errors=errors))

    @app.exception_handler(StarletteHTTPException)
    async def _http_error(request: Request, exc: StarletteHTTPException) -> JSONResponse:
        code = {404: "not_found", 405: "method_not_allowed"}.get(exc.status_code, "bad_request")
        return JSONResponse({"error": code, "detail": str(exc.detail)}, status_code=exc.status_code)

    @app.exception_handler(Exception)
    async def _internal_error(request: Request, exc: Exception) -> JSONResponse:
        logger.exception("internal error on %s %s", request.method, request.url.path)
        return JSONResponse({"error": "internal_error", "detail": f"{type(exc).__name__}: {exc}"}, status_code=500)

    # ------------------------------------------------------------------ page
    @app.get("/", include_in_schema=False)
    async def index() -> FileResponse:
        return FileResponse(STATIC_DIR / "index.html", media_type="text/html")

    app.mount("/static", StaticFiles(directory=STATIC_DIR), name="static")

    # ------------------------------------------------------------------ API
    @app.get("/api/health")
    async def health() -> dict[str, Any]:
        return {"status": "ok", "version": __version__, "limits": settings.limits(),
                "models": list(engine.models)}

    @app.get("/api/models")
    async def models() -> dict[str, Any]:
        info = await blocking(engine.model_info)
        listed = maps.list()  # the first map's own model (serve.maps: the map-file model or synthetic)
        default = listed[0].model if listed and listed[0].model in engine.models else \
            (engine.models[0] if engine.models else None)
        return {"models": info, "default": default}

    @app.get("/api/maps")
    async def list_maps() -> dict[str, Any]:
        return {"maps": [e.to_dict() for e in maps.list()]}

    @app.get("/api/maps/{map_id}")
    async def get_map(map_id: str) -> dict[str, Any]:
        return maps.get(map_id).to_dict()

    @app.get("/api/maps/{map_id}/image")
    async def map_image(map_id: str) -> Response:
        entry = maps.get(map_id)
        return Response(await blocking(entry.png), media_type="image/png")

    @app.post("/api/maps", status_code=201)
    async def upload_map(request: Request) -> dict[str, Any]:
        form = await request.form(max_files=2, max_fields=8)
        image = form.get("image")
        if not isinstance(image, UploadFile):
            raise ApiError(400, "invalid_map", "send the map as multipart/form-data with a file field 'image' "
                                               "(PGM or PNG) and optionally 'yaml' (its map_server YAML)")
        data = await image.read()
        yaml_field = form.get("yaml")
        yaml_text: bytes | None
        if isinstance(yaml_field, UploadFile):
            yaml_text = await yaml_field.read()
        elif isinstance(yaml_field, str) and yaml_field.strip():
            yaml_text = yaml_field.encode()
        else:
            yaml_text = None
        resolution = _resolution(form.get("resolution"))
        entry = await blocking(maps.add_upload, data, image.filename or "map", yaml_text, resolution)
        return entry.to_dict()

    @app.get("/api/maps/{map_id}/regions")
    async def map_regions(map_id: str) -> dict[str, Any]:
        sets = await blocking(region_sets.for_map, map_id)
        return {"map": map_id, "region_sets": [s.to_dict() for s in sets]}

    @app.post("/api/maps/{map_id}/regions", status_code=201)
    async def upload_regions(map_id: str, request: Request) -> dict[str, Any]:
        form = await request.form(max_files=MAX_REGION_FILES, max_fields=MAX_REGION_FILES + 2)
        uploads = [f for f in form.getlist("file") if isinstance(f, UploadFile)]
        files = {}
        for upload in uploads:
            name = upload.filename or "regions"
            if name in files:
                raise ApiError(400, "invalid_regions", f"two uploaded files are both called {name!r}")
            files[name] = await upload.read()
        found = await blocking(region_sets.add_upload, map_id, files)
        return found.to_dict()

    @app.get("/api/regions/{regions_id}")
    async def get_regions(regions_id: str) -> dict[str, Any]:
        return (await blocking(region_sets.get, regions_id)).to_dict()

    @app.get("/api/regions/{regions_id}/regions.geojson")
    async def regions_geojson(regions_id: str) -> Response:
        found = await blocking(region_sets.get, regions_id)
        grid = maps.get(found.map_id).grid()
        text = json.dumps(await blocking(found.regions.to_geojson, grid))
        return _attachment(text, "application/geo+json", f"regions-{regions_id}.geojson")

    @app.post("/api/plan")
    async def plan(body: PlanBody) -> Response:
        query = body.query()
        if body.regions is not None:
            found = await blocking(region_sets.get, body.regions)
            if found.map_id != body.map:
                raise ApiError(422, "invalid_regions", f"regions {body.regions!r} belong to map {found.map_id!r}, "
                                                       f"not {body.map!r}")
            query = dataclasses.replace(query, regions=found.regions, regions_id=found.id)
        # rendered in the worker thread (engine.plan_json), not by FastAPI's encoder on the event loop
        return Response(await blocking(engine.plan_json, query), media_type="application/json")

    @app.get("/api/roadmaps/{drawing_id}/drawing")
    async def roadmap_drawing(drawing_id: str, request: Request) -> Response:
        # The id is a hash of the drawing's bytes: the same URL always answers the same
        # bytes, so browsers may keep it for good and revalidate with the ETag.
        headers = {"ETag": f'"{drawing_id}"', "Cache-Control": DRAWING_CACHE_CONTROL}
        text = engine.drawing(drawing_id)
        if _etag_matches(request.headers.get("if-none-match"), drawing_id):
            return Response(status_code=304, headers=headers)
        return Response(text, media_type="application/json", headers=headers)

    @app.get("/api/results/{result_id}/cost.png")
    async def result_cost(result_id: str) -> Response:
        stored = results.get(result_id)
        return Response(await blocking(stored.cost_png), media_type="image/png")

    @app.get("/api/results/{result_id}/path.yaml")
    async def result_path_yaml(result_id: str) -> Response:
        text = results.get(result_id).path_yaml()
        return _attachment(text, "application/yaml", f"path-{result_id}.yaml")

    @app.get("/api/results/{result_id}/path.json")
    async def result_path_json(result_id: str) -> Response:
        text = results.get(result_id).path_json()
        return _attachment(text, "application/json", f"path-{result_id}.json")

    @app.get("/api/results/{result_id}/nav2_mask.zip")
    async def result_mask(result_id: str) -> Response:
        stored = results.get(result_id)
        data = await blocking(stored.mask_zip)
        return _attachment(data, "application/zip", f"nav2_mask-{result_id}.zip")

    @app.get("/api/results/{result_id}/speed_mask.zip")
    async def result_speed_mask(result_id: str) -> Response:
        stored = results.get(result_id)
        data = await blocking(stored.speed_mask_zip)
        return _attachment(data, "application/zip", f"speed_mask-{result_id}.zip")

    return app


def _attachment(content: str | bytes, media_type: str, filename: str) -> Response:
    """A download: ``content`` with its media type, saved by the browser as ``filename``."""
    return Response(content, media_type=media_type,
                    headers={"Content-Disposition": f'attachment; filename="{filename}"'})


def _etag_matches(header: str | None, tag: str) -> bool:
    """Whether an ``If-None-Match`` header names the entity tag ``tag`` (or is ``*``)."""
    if not header:
        return False
    tags = [t.strip().removeprefix("W/").strip('"') for t in header.split(",")]
    return "*" in tags or tag in tags


def _is_regions_upload(path: str) -> bool:
    """Whether ``path`` is ``/api/maps/{map_id}/regions`` (a file upload)."""
    parts = path.split("/")
    return len(parts) == 5 and parts[:3] == ["", "api", "maps"] and parts[4] == "regions"


def _resolution(value: Any) -> float | None:
    """The optional ``resolution`` form field (m/px) of a bare-image upload."""
    if value is None or (isinstance(value, str) and not value.strip()):
        return None
    try:
        res = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ApiError(400, "invalid_map", f"resolution must be a number of metres per pixel, got {value!r}") from None
    if not (res > 0 and res < float("inf")):
        raise ApiError(400, "invalid_map", f"resolution must be a positive number of metres per pixel, got {value!r}")
    return res
