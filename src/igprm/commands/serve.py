"""``igprm serve``: the operator web page and JSON API (FastAPI app run by uvicorn).

Open http://127.0.0.1:8000/ after starting it; docs/web.md describes the page and the API.
"""

from __future__ import annotations

import argparse

from igprm.support import positive_int
from igprm.errors import ParameterError
from igprm.serve.settings import MIB, Settings


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = 0.0
    if not value > 0 or value == float("inf"):
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}")
    return value


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    """Register ``igprm serve``."""
    d = Settings()
    p = subparsers.add_parser("serve", help="start the web page and JSON API (FastAPI + uvicorn)",
                              description="Serve the operator page: pick or upload a map, click start and "
                                          "goal, type an instruction, see cost map, roadmap and path.")
    p.add_argument("--host", default="127.0.0.1", help="address to listen on (default 127.0.0.1)")
    p.add_argument("--port", type=int, default=8000, help="port (default 8000)")
    p.add_argument("--max-upload-mb", type=_positive_float, default=d.max_upload_bytes / MIB,
                   help=f"largest map upload in MiB (default {d.max_upload_bytes / MIB:g})")
    p.add_argument("--max-map-pixels", type=positive_int, default=d.max_map_pixels,
                   help=f"largest map in pixels, H x W (default {d.max_map_pixels:,})")
    p.add_argument("--timeout-s", type=_positive_float, default=d.timeout_s,
                   help=f"time limit of one plan request in seconds (default {d.timeout_s:g})")
    p.add_argument("--workers-threads", type=positive_int, default=d.worker_threads,
                   help=f"plan computations run at once in worker threads (default {d.worker_threads})")
    p.add_argument("--log-level", default="info", choices=("critical", "error", "warning", "info", "debug"),
                   help="uvicorn log level (default info)")
    p.set_defaults(func=run)


def settings_from_args(args: argparse.Namespace) -> Settings:
    """The :class:`Settings` the command-line flags ask for."""
    return Settings(max_upload_bytes=max(1, int(args.max_upload_mb * MIB)), max_map_pixels=args.max_map_pixels,
                    timeout_s=args.timeout_s, worker_threads=args.workers_threads)


def run(args: argparse.Namespace) -> int:
    if not 0 <= args.port <= 65535:
        raise ParameterError(f"--port must lie in 0..65535, got {args.port}")
    try:
        import uvicorn
    except ModuleNotFoundError:
        raise ParameterError("igprm serve needs the packages fastapi, uvicorn and python-multipart: "
                             "pip install fastapi uvicorn python-multipart") from None
    from igprm.serve import create_app

    app = create_app(settings_from_args(args))
    print(f"igprm serve: http://{args.host}:{args.port}/ (Ctrl+C stops it)", flush=True)
    uvicorn.run(app, host=args.host, port=args.port, log_level=args.log_level)
    return 0
