"""Shared fixtures: where ../shared is, and how a missing part of the test environment is reported.

Under CI (``.ci/run`` sets ``SYMSUP_CI=1``) ../shared and every declared test dependency are part of the
environment, so a missing one fails the run; elsewhere the test is skipped with the reason.
"""
from __future__ import annotations

import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SHARED = REPO.parent / "shared"


def require(present: bool, reason: str) -> None:
    """Fail (under CI) or skip (elsewhere, with ``reason``) unless ``present``."""
    if present:
        return
    if os.environ.get("SYMSUP_CI"):
        pytest.fail(f"missing from the CI environment: {reason}")
    pytest.skip(reason)


@pytest.fixture(name="require")
def require_fixture():
    """:func:`require` for tests (test modules cannot import this conftest under --import-mode=importlib)."""
    return require


@pytest.fixture
def shared_dir() -> Path:
    require(SHARED.is_dir(), "../shared is not present")
    return SHARED
