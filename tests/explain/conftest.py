"""Make ``explain_helpers`` importable under ``--import-mode=importlib``; the engine fixture."""
import pathlib
import sys

import pytest

sys.path.insert(0, str(pathlib.Path(__file__).parent))


@pytest.fixture(scope="module", params=["explicit", "symbolic"])
def engine(request):
    return request.param
