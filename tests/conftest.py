"""Shared test set-up: the smoke profile and a private result cache for the whole session."""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(autouse=True, scope="session")
def _smoke_profile_and_private_cache(tmp_path_factory: pytest.TempPathFactory):
    """Every test runs under ``THESIS_PROFILE=smoke`` with results cached outside the checkout."""
    patch = pytest.MonkeyPatch()
    patch.setenv("THESIS_PROFILE", "smoke")
    patch.setenv("THESIS_CACHE_DIR", str(tmp_path_factory.mktemp("cache")))
    patch.setenv("THESIS_PROGRESS", "0")
    yield
    patch.undo()
