"""Run the app with uvicorn in a background thread on 127.0.0.1 (for the end-to-end test
and the load test): ``with serving(app) as url: ...``."""

from __future__ import annotations

import contextlib
import logging
import socket
import threading
import time
from typing import Any, Iterator


logger = logging.getLogger(__name__)


@contextlib.contextmanager
def serving(app: Any, host: str = "127.0.0.1", *, startup_timeout_s: float = 30.0,
            log_level: str = "warning") -> Iterator[str]:
    """Serve ``app`` on a free port of ``host`` while the block runs; yields the base URL
    (``http://127.0.0.1:PORT``). The socket is bound before the server starts, so the port
    cannot be taken in between."""
    import uvicorn

    sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    sock.bind((host, 0))
    port = sock.getsockname()[1]
    server = uvicorn.Server(uvicorn.Config(app, host=host, port=port, log_level=log_level, lifespan="off"))
    thread = threading.Thread(target=server.run, kwargs={"sockets": [sock]}, name="igprm-serve", daemon=True)
    thread.start()
    deadline = time.monotonic() + startup_timeout_s
    while not server.started:
        if not thread.is_alive() or time.monotonic() > deadline:
            server.should_exit = True
            sock.close()
            raise RuntimeError(f"the server did not start on {host}:{port} within {startup_timeout_s:g} s")
        time.sleep(0.02)
    logger.info("serving on http://%s:%d", host, port)
    try:
        yield f"http://{host}:{port}"
    finally:
        server.should_exit = True
        thread.join(timeout=10)
        sock.close()
