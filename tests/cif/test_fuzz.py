"""Fuzzing the front end and synthesis with mutated test models: only clean errors, never another exception."""
from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from symsup import synthesize
from symsup.cif import load
from symsup.errors import BudgetExceeded, InputError

TOKENS = [" ", ";", ":", ",", "(", ")", "[", "]", "{", "}", "..", ".", "=", ":=", "+", "-", "*", "div", "mod",
          "and", "or", "not", "true", "false", "0", "1", "7", "x", "p", "e", "plant", "requirement", "location",
          "edge", "when", "do", "goto", "initial", "marked", "disc", "int", "bool", "end", "needs", "disables",
          "controllable", "uncontrollable", "in any", "if", "else", "switch", "case", "$", "@", "\"", "\n"]


def _mutate(text: str, ops: list[tuple[int, int, int, int]]) -> str:
    for kind, a, b, tok in ops:
        n = max(len(text), 1)
        i, j = sorted((a % n, b % n))
        j = min(j, i + 12)
        if kind == 0:
            text = text[:i] + text[j:]
        elif kind == 1:
            text = text[:i] + TOKENS[tok % len(TOKENS)] + text[i:]
        elif kind == 2:
            text = text[:i] + TOKENS[tok % len(TOKENS)] + text[j:]
        else:
            text = text[:i] + text[i:j] + text[i:j] + text[j:]
    return text


def _check(source: Path, ops, tmp_path: Path) -> None:
    f = tmp_path / "fuzz.cif"
    f.write_text(_mutate(source.read_text(), ops))
    try:
        model = load(f)
        synthesize(model, method="symbolic", max_nodes=200_000, time_limit=5)
    except (InputError, BudgetExceeded):
        pass


OPS = st.lists(st.tuples(st.integers(0, 3), st.integers(0, 10**6), st.integers(0, 10**6), st.integers(0, 99)),
               min_size=1, max_size=4)


def _run(datasynth, tmp_path_factory, examples: int) -> None:
    tests, rows = datasynth
    sources = [tests / name for name, _ in rows if (tests / name).stat().st_size]

    @settings(max_examples=examples, deadline=None, suppress_health_check=list(HealthCheck))
    @given(st.sampled_from(sources), OPS)
    def inner(source: Path, ops) -> None:
        _check(source, ops, tmp_path_factory.mktemp("fuzz"))

    inner()


def test_fuzz_short(datasynth, tmp_path_factory) -> None:
    _run(datasynth, tmp_path_factory, 150)


@pytest.mark.slow
def test_fuzz_long(datasynth, tmp_path_factory) -> None:
    _run(datasynth, tmp_path_factory, 5000)
