"""One suite, every engine: the fixture ``engine`` runs each test on the explicit engine and on the symbolic
engine with each BDD backend, the way dd runs one test body against every backend."""
from __future__ import annotations

import csv
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))  # ``engines`` importable under --import-mode=importlib
from engines import ENGINES, Engine  # noqa: E402

SHARED = Path(__file__).resolve().parents[2].parent / "shared"
DATASYNTH = SHARED / "models" / "cif" / "datasynth-tests"


@pytest.fixture(params=ENGINES, ids=[e.name for e in ENGINES])
def engine(request: pytest.FixtureRequest) -> Engine:
    return request.param


@pytest.fixture(scope="session")
def datasynth() -> tuple[Path, list[tuple[str, int]]]:
    """(directory, [(model file, ESCET's controlled-system state count)]) from expected.tsv; ../shared is part
    of every checkout this suite runs in (CI included), so its absence is a failure, not a skip."""
    tsv = DATASYNTH / "expected.tsv"
    assert tsv.exists(), f"{tsv} is missing: the ESCET test models in ../shared are required"
    with tsv.open() as f:
        rows = list(csv.reader(f, delimiter="\t"))[1:]
    return DATASYNTH, [(r[0], int(r[1])) for r in rows]
