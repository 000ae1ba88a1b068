"""Shared pytest fixtures and paths."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

TESTS = Path(__file__).resolve().parent
ROOT = TESTS.parent
BUNNY = ROOT.parent / "shared" / "scenes" / "bunny.ply"

if str(TESTS) not in sys.path:
    sys.path.insert(0, str(TESTS))


@pytest.fixture(scope="session")
def bunny_path() -> Path:
    """Path of the shared Stanford bunny; skips the test (saying why) when it is missing."""
    if not BUNNY.exists():
        pytest.skip(f"bunny not found at {BUNNY} (shared test data, not part of the project)")
    return BUNNY
