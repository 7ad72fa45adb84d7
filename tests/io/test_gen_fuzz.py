"""Fuzzing the .gen reader and writer with structure-aware mutants of random automata (both of libFAUDES'
formats, token and XML).

A mutant deletes, duplicates or swaps tokens, renames a state or event to another name of the file, changes an
index, or exchanges a section tag or an attribute for a sibling (InitStates/MarkedStates, +C+/+O+ …). Each must
be rejected with a clean :class:`InputError` or read; a read one must write and read back to the same automaton
(states, events, controllability, marking, transitions), and as a plant on its own give the same supervisor
counts on every engine (tests/engines/engines.py: explicit, symbolic with each BDD backend). Seeded:
derandomised under CI.
"""
from __future__ import annotations

import os
import re
import sys
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from symsup.errors import InputError
from symsup.examples.random_models import random_automaton
from symsup.io.faudes_bridge import to_faudes
from symsup.io.gen import format_gen, parse_gen
from symsup.model.automaton import Event
from symsup.model.problem import Problem

import fuzzing

sys.path.insert(0, str(Path(__file__).parents[1] / "engines"))  # the suite's engine list (tests/engines/engines.py)
from engines import ENGINES  # noqa: E402

TOKEN = re.compile(r'"(?:[^"\\\n]|\\.)*"|</?[A-Za-z]+[^>]*>|\+[A-Za-z]+\+|-?\d+|[^\s"<]+')
SIBLINGS = [("<InitStates>", "<MarkedStates>", "<States>"), ("</InitStates>", "</MarkedStates>", "</States>"),
            ("+C+", "+O+", "+F+", "+A+"), ("<TransRel>", "<Alphabet>"), ("</TransRel>", "</Alphabet>")]
GEN = fuzzing.Grammar(is_name=lambda t: t.startswith('"'), is_number=lambda t: t.lstrip("-").isdigit(),
                      renumber=lambda t, j: str((int(t) + 1 + j % 3) % 7), siblings=SIBLINGS,
                      inserts=['"x"', "+C+", "<States>", "</TransRel>", "0"], joiner="\n")


def sources(tmp_path) -> list[list[str]]:
    """Random automata written in our token format and libFAUDES' XML format, as token lists."""
    out = []
    for seed in range(40):
        rng = np.random.default_rng(seed)
        events = [Event(f"e{k}", bool(rng.random() < 0.5)) for k in range(int(rng.integers(1, 6)))]
        a = random_automaton(rng, f"A{seed}", events, int(rng.integers(1, 7)), 0.5, 0.4)
        out.append(TOKEN.findall(format_gen(a)))
        if seed % 4 == 0:
            to_faudes(a).XWrite(str(tmp_path / "x.gen"))
            out.append(TOKEN.findall((tmp_path / "x.gen").read_text()))
    return out


def mutate(toks: list[str], ops: list[tuple[int, int, int]]) -> str:
    return fuzzing.mutate(toks, ops, GEN)


def check(text: str, tally: Counter) -> None:
    try:
        a = parse_gen(text, "mutant.gen")
    except InputError:
        tally["rejected"] += 1
        return
    tally["read"] += 1
    b = parse_gen(format_gen(a), "again.gen")
    assert (b.states, b.events, b.initial, b.marked) == (a.states, a.events, a.initial, a.marked)
    assert set(b.transitions) == set(a.transitions)
    if a.num_states:
        counts = {(s.controlled_states, s.controlled_transitions)
                  for s in (e.synthesize(Problem([a])) for e in ENGINES)}
        assert len(counts) == 1, counts
        tally["engines agree"] += 1


KINDS = [0, 1, 2, 3, 4, 4, 4, 5, 5, 6, 6, 6]  # fuzzing.mutate's edit kinds
OPS = st.lists(st.tuples(st.sampled_from(KINDS), st.integers(0, 10**6), st.integers(0, 10**6)), min_size=1,
               max_size=3)


def run(examples: int, tmp_path) -> Counter:
    base = sources(tmp_path)
    tally: Counter = Counter()

    @settings(max_examples=examples, deadline=None, derandomize=bool(os.environ.get("SYMSUP_CI")),
              database=None, suppress_health_check=[HealthCheck.too_slow])
    @given(st.sampled_from(range(len(base))), OPS)
    def inner(source: int, ops) -> None:
        check(mutate(base[source], ops), tally)

    inner()
    return tally


def test_mutations_are_structural():
    toks = TOKEN.findall('<Alphabet>\n"a" +C+\n"b"\n</Alphabet>\n<InitStates>\n"s0"\n</InitStates>')
    assert toks == ["<Alphabet>", '"a"', "+C+", '"b"', "</Alphabet>", "<InitStates>", '"s0"', "</InitStates>"]
    assert mutate(toks, [(6, 2, 0)]).split("\n")[2] == "+O+"
    assert mutate(toks, [(6, 5, 0)]).split("\n")[5] == "<MarkedStates>"
    assert mutate(toks, [(4, 1, 1)]).split("\n")[1] == '"b"'


def test_fuzz_gen_short(tmp_path):
    tally = run(600, tmp_path)
    assert tally["read"] >= 100 and tally["engines agree"] >= 80, tally  # ≈ 28% of the mutants read


@pytest.mark.slow
@pytest.mark.timeout(4 * 3600)  # 10^5 inputs: far past the suite's 600 s per test
def test_fuzz_gen_long(tmp_path):
    tally = run(100_000, tmp_path)
    print(f"fuzz (.gen): {dict(tally)}")  # the slow run's figures (pytest -s)
    assert tally["read"] >= 25_000, tally
