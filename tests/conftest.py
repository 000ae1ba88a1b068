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


def full(*values, id=None):
    """A parameter set of a test's long form only: marked ``full`` (pyproject.toml), which
    ``make test`` and ``make check`` leave out and ``make test-full`` runs."""
    return pytest.param(*values, marks=pytest.mark.full, id=id)
