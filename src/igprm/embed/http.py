"""Embeddings from an OpenAI-compatible HTTP endpoint (OpenAI, Azure-style proxies, vLLM,
llama.cpp, ...), with the standard library only.

Request: ``POST {base_url}/embeddings`` with JSON ``{"model": ..., "input": [texts]}`` and
``Authorization: Bearer <key>``; response: ``{"data": [{"index": i, "embedding": [...]}]}``.
This is the one embedder that leaves the machine; it is used only when asked for by name.
"""

from __future__ import annotations

import json
import logging
import os
import socket
from typing import Any

import numpy as np

from igprm.embed.base import Embedder
from igprm.errors import ModelError, ParameterError

logger = logging.getLogger(__name__)

DEFAULT_BASE_URL = "https://api.openai.com/v1"
DEFAULT_MODEL = "text-embedding-3-small"
#: Vector lengths of OpenAI's embedding models, so ``dim`` is known without a request.
KNOWN_DIMS = {"text-embedding-ada-002": 1536, "text-embedding-3-small": 1536,
              "text-embedding-3-large": 3072}
#: Text used by ``dim`` to learn the vector length of a model not in KNOWN_DIMS.
PROBE_TEXT = "dimension probe"


def _server_message(body: bytes) -> str:
    """The ``error.message`` of an OpenAI-style error body, else the body's start."""
    text = body.decode("utf-8", errors="replace").strip()
    try:
        payload = json.loads(text)
        error = payload.get("error") if isinstance(payload, dict) else None
        if isinstance(error, dict) and error.get("message"):
            return str(error["message"])
        if isinstance(error, str):
            return error
    except ValueError:
        pass
    return text[:500] or "(empty body)"


class OpenAIEmbedder(Embedder):
    """Embeds through an OpenAI-compatible ``/embeddings`` endpoint.

    Args:
        base_url: API root, e.g. "https://api.openai.com/v1" or "http://127.0.0.1:8000/v1".
        model: the endpoint's model name; the embedder's ``name`` is ``f"openai:{model}"``.
        api_key_env: environment variable holding the API key, read at each request; None
            for servers without authentication (no Authorization header is sent).
        timeout: seconds per request.
        batch_size: texts per request (OpenAI accepts up to 2048).
        dim: expected vector length; default from :data:`KNOWN_DIMS`, else learned from the
            first response (reading ``dim`` before any embed sends one probe request).
    """

    def __init__(self, base_url: str = DEFAULT_BASE_URL, model: str = DEFAULT_MODEL,
                 api_key_env: str | None = "OPENAI_API_KEY", timeout: float = 30,
                 batch_size: int = 256, dim: int | None = None) -> None:
        if not isinstance(base_url, str) or not base_url.startswith(("http://", "https://")):
            raise ParameterError(f"base_url must be an http:// or https:// URL, got {base_url!r}")
        if not isinstance(model, str) or not model.strip():
            raise ParameterError(f"model must be a non-empty string, got {model!r}")
        if not isinstance(timeout, (int, float)) or isinstance(timeout, bool) or timeout <= 0:
            raise ParameterError(f"timeout must be a positive number of seconds, got {timeout!r}")
        if isinstance(batch_size, bool) or not isinstance(batch_size, int) or batch_size < 1:
            raise ParameterError(f"batch_size must be a positive integer, got {batch_size!r}")
        if dim is not None and (isinstance(dim, bool) or not isinstance(dim, int) or dim < 1):
            raise ParameterError(f"dim must be a positive integer or None, got {dim!r}")
        self.base_url = base_url.rstrip("/")
        self.model = model
        self.api_key_env = api_key_env
        self.timeout = float(timeout)
        self.batch_size = batch_size
        self.name = f"openai:{model}"
        self._dim = dim if dim is not None else KNOWN_DIMS.get(model)

    @property
    def url(self) -> str:
        """The endpoint requests go to."""
        return f"{self.base_url}/embeddings"

    @property
    def dim(self) -> int:  # type: ignore[override]
        if self._dim is None:
            self._embed([PROBE_TEXT])
        assert self._dim is not None
        return self._dim

    def _headers(self) -> dict[str, str]:
        headers = {"Content-Type": "application/json", "Accept": "application/json"}
        if self.api_key_env is not None:
            key = os.environ.get(self.api_key_env, "").strip()
            if not key:
                raise ModelError(f"environment variable {self.api_key_env} is not set; it must "
                                 f"hold the API key for {self.url}")
            headers["Authorization"] = f"Bearer {key}"
        return headers

    def _post(self, texts: list[str]) -> Any:
        import urllib.error       # here, not at import: igprm.embed is on every plan's path
        import urllib.request

        body = json.dumps({"model": self.model, "input": texts}).encode("utf-8")
        request = urllib.request.Request(self.url, data=body, headers=self._headers(),
                                         method="POST")
        try:
            with urllib.request.urlopen(request, timeout=self.timeout) as response:
                raw = response.read()
        except urllib.error.HTTPError as exc:
            message = _server_message(exc.read() or b"")
            raise ModelError(f"{self.url} answered HTTP {exc.code}: {message}") from None
        except (urllib.error.URLError, socket.timeout, TimeoutError, ConnectionError) as exc:
            reason = getattr(exc, "reason", exc)
            raise ModelError(f"cannot reach {self.url}: {reason}") from None
        try:
            return json.loads(raw)
        except ValueError:
            raise ModelError(f"{self.url} did not answer JSON: {raw[:200]!r}") from None

    def _parse(self, payload: Any, count: int) -> np.ndarray:
        data = payload.get("data") if isinstance(payload, dict) else None
        if not isinstance(data, list):
            raise ModelError(f"{self.url} answered without a 'data' list")
        if len(data) != count:
            raise ModelError(f"{self.url} returned {len(data)} embeddings for {count} texts")
        try:
            items = sorted(data, key=lambda item: int(item["index"]))
            indices = [int(item["index"]) for item in items]
            vectors = [item["embedding"] for item in items]
        except (TypeError, KeyError, ValueError):
            raise ModelError(f"{self.url} answered items without 'index' and 'embedding'") from None
        if indices != list(range(count)):
            raise ModelError(f"{self.url} returned indices {indices}, expected 0..{count - 1}")
        lengths = {len(v) if isinstance(v, list) else -1 for v in vectors}
        if len(lengths) != 1 or -1 in lengths or 0 in lengths:
            raise ModelError(f"{self.url} returned embeddings of ragged or invalid lengths "
                             f"{sorted(lengths)}")
        try:
            array = np.array(vectors, dtype=np.float32)
        except (TypeError, ValueError):
            raise ModelError(f"{self.url} returned non-numeric embedding values") from None
        if self._dim is None:
            self._dim = array.shape[1]
        elif array.shape[1] != self._dim:
            raise ModelError(f"{self.url} returned {array.shape[1]}-dimensional embeddings for "
                             f"{self.model}; expected {self._dim}")
        return array

    def _embed(self, texts: list[str]) -> np.ndarray:
        parts = []
        for start in range(0, len(texts), self.batch_size):
            chunk = texts[start:start + self.batch_size]
            logger.debug("POST %s (%d texts)", self.url, len(chunk))
            parts.append(self._parse(self._post(chunk), len(chunk)))
        return np.concatenate(parts, axis=0)

    def __repr__(self) -> str:
        return f"OpenAIEmbedder(base_url={self.base_url!r}, model={self.model!r})"
