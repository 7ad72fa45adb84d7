"""Fixtures for the ESCET material in ``../shared`` next to the repository root; missing, they fail (they are part of every checkout)."""
from __future__ import annotations

import csv
from pathlib import Path

import pytest

SHARED = Path(__file__).resolve().parents[2].parent / "shared"
TESTS = SHARED / "models" / "cif" / "datasynth-tests"
BENCHMARKS = SHARED / "models" / "cif" / "benchmarks"


@pytest.fixture(scope="session")
def datasynth() -> tuple[Path, list[tuple[str, int]]]:
    """(directory, [(model file, ESCET's controlled-system state count)]) from expected.tsv."""
    tsv = TESTS / "expected.tsv"
    if not tsv.exists():
        pytest.fail(f"{tsv} is missing: the ESCET test models in ../shared are required")
    with tsv.open() as f:
        rows = list(csv.reader(f, delimiter="\t"))[1:]
    return TESTS, [(r[0], int(r[1])) for r in rows]


@pytest.fixture(scope="session")
def benchmarks() -> Path:
    if not BENCHMARKS.exists():
        pytest.fail(f"{BENCHMARKS} is missing: the ESCET benchmark models in ../shared are required")
    return BENCHMARKS
