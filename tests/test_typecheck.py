"""The code checks clean: ``mypy symsup`` under pyproject.toml's ``[tool.mypy]`` and ``ruff check .`` under its
``[tool.ruff]`` exit 0 (both tools are in the test extra: under CI a missing one fails)."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import importlib.util

ROOT = Path(__file__).resolve().parents[1]


def test_mypy_symsup_clean(require) -> None:
    require(importlib.util.find_spec("mypy") is not None, "mypy is in the test extra (pip install -e .[test])")
    proc = subprocess.run([sys.executable, "-m", "mypy", "symsup"], cwd=ROOT, capture_output=True, text=True,
                          timeout=540)
    assert proc.returncode == 0, f"mypy symsup exited {proc.returncode}:\n{proc.stdout}{proc.stderr}"


def test_ruff_clean(require) -> None:
    require(importlib.util.find_spec("ruff") is not None, "ruff is in the test extra (pip install -e .[test])")
    proc = subprocess.run([sys.executable, "-m", "ruff", "check", "."], cwd=ROOT, capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, f"ruff check . exited {proc.returncode}:\n{proc.stdout}{proc.stderr}"
