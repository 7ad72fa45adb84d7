"""One suite, every engine: the fixture ``engine`` runs each test on the explicit engine and on the symbolic
engine with each BDD backend, the way dd runs one test body against every backend."""
from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))  # ``engines`` importable under --import-mode=importlib
from engines import ENGINES, Engine  # noqa: E402


@pytest.fixture(params=ENGINES, ids=[e.name for e in ENGINES])
def engine(request: pytest.FixtureRequest) -> Engine:
    return request.param
