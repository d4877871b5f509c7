"""Test-session set-up: deterministic property tests, and every igprm cache (``$IGPRM_CACHE_DIR``: ONNX encoder exports,
relevance calibrations, default datasets) lives in a fresh temporary folder, so tests
never read or write the user's ``~/.cache/igprm`` and never depend on what an earlier run
left there. Set ``IGPRM_TEST_CACHE_DIR`` to reuse one folder across runs (faster locally)."""

from __future__ import annotations

import os
import shutil
import tempfile

import pytest
from hypothesis import settings

_MADE: list[str] = []

# Property tests draw the same examples on every run (as every seeded generator in igprm
# does), so a run that passed in review passes in CI; IGPRM_HYPOTHESIS_RANDOM=1 explores
# new examples locally.
settings.register_profile("igprm", derandomize=not os.environ.get("IGPRM_HYPOTHESIS_RANDOM"), database=None)
settings.load_profile("igprm")


def pytest_configure(config: pytest.Config) -> None:
    keep = os.environ.get("IGPRM_TEST_CACHE_DIR")
    if keep:
        os.environ["IGPRM_CACHE_DIR"] = keep
        return
    folder = tempfile.mkdtemp(prefix="igprm-test-cache-")
    _MADE.append(folder)
    os.environ["IGPRM_CACHE_DIR"] = folder


def pytest_unconfigure(config: pytest.Config) -> None:
    for folder in _MADE:
        shutil.rmtree(folder, ignore_errors=True)
