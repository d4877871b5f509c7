"""Limits and knobs of the web server, checked once when the app is built."""

from __future__ import annotations

import math
from dataclasses import dataclass

from igprm.errors import ParameterError

MIB = 1024 * 1024


@dataclass(frozen=True)
class Settings:
    """What ``igprm serve`` may accept and how much work it runs at once.

    Attributes:
        max_upload_bytes: largest request body of a map upload (bytes); bigger ones get 413.
        max_map_pixels: largest map (H * W pixels) uploaded or planned on; bigger ones get 413.
        timeout_s: wall-clock limit of one plan request (seconds); slower ones get 504.
        worker_threads: plan computations run at once in worker threads (the rest wait).
        max_json_bytes: largest JSON request body (bytes).
        max_instructions: instructions per plan request (compare mode).
        max_nodes: largest roadmap size a request may ask for.
        max_draw_edges: roadmap edges sent back for drawing (a deterministic subset above it).
        roadmap_cache: prepared roadmaps kept, keyed by (map, instruction, model, nodes, seed).
        result_cache: planned results kept for downloads (least recently used dropped).
        upload_cache: uploaded maps kept (least recently used dropped).
    """

    max_upload_bytes: int = 16 * MIB
    max_map_pixels: int = 4_000_000
    timeout_s: float = 60.0
    worker_threads: int = 4
    max_json_bytes: int = 1 * MIB
    max_instructions: int = 6
    max_nodes: int = 20_000
    max_draw_edges: int = 6_000
    roadmap_cache: int = 32
    result_cache: int = 64
    upload_cache: int = 32

    def __post_init__(self) -> None:
        for name in ("max_upload_bytes", "max_map_pixels", "worker_threads", "max_json_bytes",
                     "max_instructions", "max_nodes", "max_draw_edges", "roadmap_cache",
                     "result_cache", "upload_cache"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ParameterError(f"setting {name} must be a positive integer, got {value!r}")
        try:
            timeout = float(self.timeout_s)
        except (TypeError, ValueError):
            raise ParameterError(f"setting timeout_s must be a positive number of seconds, "
                                 f"got {self.timeout_s!r}") from None
        if not math.isfinite(timeout) or timeout <= 0:
            raise ParameterError(f"setting timeout_s must be a positive number of seconds, got {self.timeout_s!r}")
        object.__setattr__(self, "timeout_s", timeout)

    def limits(self) -> dict[str, float | int]:
        """The limits a client may want to know (served by ``GET /api/health``)."""
        return {"max_upload_bytes": self.max_upload_bytes, "max_map_pixels": self.max_map_pixels,
                "timeout_s": self.timeout_s, "max_instructions": self.max_instructions,
                "max_nodes": self.max_nodes, "worker_threads": self.worker_threads}
