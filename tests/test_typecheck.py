"""symsup type-checks: ``mypy symsup`` under the ``[tool.mypy]`` configuration of pyproject.toml exits 0."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def test_mypy_symsup_clean() -> None:
    pytest.importorskip("mypy", reason="mypy is in the test extra (pip install -e .[test])")
    proc = subprocess.run([sys.executable, "-m", "mypy", "symsup"], cwd=ROOT, capture_output=True, text=True,
                          timeout=540)
    assert proc.returncode == 0, f"mypy symsup exited {proc.returncode}:\n{proc.stdout}{proc.stderr}"
