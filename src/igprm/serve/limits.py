"""Request body caps as a plain ASGI middleware: a body above its cap gets a 413 JSON
error, checked from ``Content-Length`` before reading and counted while streaming (for
chunked bodies), so an oversized upload is never held in memory."""

from __future__ import annotations

import json
from typing import Any, Awaitable, Callable

Scope = dict[str, Any]
Message = dict[str, Any]
Receive = Callable[[], Awaitable[Message]]
Send = Callable[[Message], Awaitable[None]]
ASGIApp = Callable[[Scope, Receive, Send], Awaitable[None]]


class BodyTooLarge(Exception):
    """Raised from ``receive`` once a body passes its cap (turned into a 413)."""


def _mib(n: int) -> str:
    return f"{n / (1024 * 1024):.3g} MiB"


async def send_json(send: Send, status: int, body: dict[str, Any]) -> None:
    """Send a complete JSON response on a raw ASGI ``send``."""
    data = json.dumps(body).encode()
    await send({"type": "http.response.start", "status": status,
                "headers": [(b"content-type", b"application/json"), (b"content-length", str(len(data)).encode())]})
    await send({"type": "http.response.body", "body": data})


class BodyLimitMiddleware:
    """Refuse request bodies larger than ``limit_for(scope)`` bytes with 413 JSON
    ``{"error": "too_large", "detail": ...}``."""

    def __init__(self, app: ASGIApp, limit_for: Callable[[Scope], int]) -> None:
        self.app = app
        self.limit_for = limit_for

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        limit = int(self.limit_for(scope))
        detail = f"request body is larger than the limit of {limit:,} bytes ({_mib(limit)})"
        length = dict(scope.get("headers") or []).get(b"content-length")
        if length is not None:
            try:
                declared = int(length)
            except ValueError:
                await send_json(send, 400, {"error": "bad_request", "detail": "Content-Length is not a number"})
                return
            if declared > limit:
                await send_json(send, 413, {"error": "too_large", "detail": detail})
                return
        received = 0
        started = False

        async def counting_receive() -> Message:
            nonlocal received
            message = await receive()
            if message["type"] == "http.request":
                received += len(message.get("body", b""))
                if received > limit:
                    raise BodyTooLarge(detail)
            return message

        async def tracking_send(message: Message) -> None:
            nonlocal started
            if message["type"] == "http.response.start":
                started = True
            await send(message)

        try:
            await self.app(scope, counting_receive, tracking_send)
        except BodyTooLarge:
            if started:
                raise
            await send_json(send, 413, {"error": "too_large", "detail": detail})
