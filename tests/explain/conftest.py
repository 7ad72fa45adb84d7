"""Make ``explain_helpers`` importable under ``--import-mode=importlib``; the engine fixture."""
import pathlib
import sys

import pytest

sys.path.insert(0, str(pathlib.Path(__file__).parent))
sys.path.insert(0, str(pathlib.Path(__file__).parents[1] / "engines"))  # the suite's ENGINES (tests/engines/engines.py)
import explain_helpers  # noqa: E402
from engines import ENGINES  # noqa: E402


@pytest.fixture(scope="module", params=ENGINES, ids=[e.name for e in ENGINES])
def engine(request):
    """Every engine and BDD backend of the suite. The tests hand the engine's method name to
    ``explain_helpers.synthesize(problem, engine)``, which calls ``explain_helpers.explicit_synthesize`` or
    ``symbolic_synthesize`` with the engine's defaults; for this module's tests both go through the engine (its
    backend and options)."""
    e = request.param
    with pytest.MonkeyPatch.context() as patch:
        for name in ("explicit_synthesize", "symbolic_synthesize"):
            patch.setattr(explain_helpers, name, lambda problem, **options: e.synthesize(problem, **options))
        yield e.method
