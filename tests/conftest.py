"""Shared fixtures: where ../shared is, and how a missing part of the test environment is reported.

Under CI (``.ci/run`` sets ``SYMSUP_CI=1``) ../shared and every declared test dependency are part of the
environment, so a missing one fails the run; elsewhere the test is skipped with the reason.
"""
from __future__ import annotations

import csv
import os
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))  # the shared test helpers (``fuzzing``) under importlib mode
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


# ESCET's datasynth test models (``expected.tsv``: model file, controlled-system state count). A model that is
# rejected on purpose is named here with the construct and the reason: file -> (construct, reason). Empty: all
# 108 rows load today, and the tests require every one to match.
DATASYNTH_REJECTED: dict[str, tuple[str, str]] = {}


@pytest.fixture(scope="session")
def datasynth() -> tuple[Path, list[tuple[str, int]]]:
    """(directory, [(model file, ESCET's controlled-system state count)]) for every row of expected.tsv that is
    not in DATASYNTH_REJECTED."""
    tests = SHARED / "models" / "cif" / "datasynth-tests"
    require((tests / "expected.tsv").exists(), f"{tests / 'expected.tsv'} (the ESCET test models) is missing")
    with (tests / "expected.tsv").open() as f:
        rows = list(csv.reader(f, delimiter="\t"))[1:]
    return tests, [(r[0], int(r[1])) for r in rows if r[0] not in DATASYNTH_REJECTED]


@pytest.fixture(scope="session")
def datasynth_rejected() -> dict[str, tuple[str, str]]:
    return DATASYNTH_REJECTED


@pytest.fixture(scope="session")
def benchmarks() -> Path:
    """ESCET's benchmark models in ../shared."""
    path = SHARED / "models" / "cif" / "benchmarks"
    require(path.is_dir(), f"{path} (the ESCET benchmark models) is missing")
    return path
