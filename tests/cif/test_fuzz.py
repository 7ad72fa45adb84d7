"""Fuzzing the CIF front end, every engine and the writer with structure-aware mutants of ESCET's test models.

Comments are stripped and the text is cut into CIF tokens; a mutant deletes, duplicates, swaps or inserts
tokens, renames an identifier to another of the same file, changes a number, or exchanges a keyword or
operator for a sibling (plant/requirement, controllable/uncontrollable, and/or, = / != / < …). Every mutant
must either be rejected with a clean :class:`InputError` or load; a loaded one must give the same supervisor
counts on every engine of ``tests/engines/engines.py`` (explicit, symbolic-cudd, symbolic-autoref; unless a
budget ends one), and its written controlled system (symbolic-cudd's) must load again and produce exactly the
controlled states (``cif_oracles.check_written_guards``). Seeded: derandomised under CI.
"""
from __future__ import annotations

import os
import re
import sys
from collections import Counter
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from symsup.cif import load
from symsup.errors import BudgetExceeded, InputError

import fuzzing
from cif_oracles import check_written_guards

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "engines"))  # as tests/engines/conftest.py does
from engines import ENGINES  # noqa: E402

COMMENT = re.compile(r"//[^\n]*|/\*.*?\*/", re.S)
TOKEN = re.compile(r'"(?:[^"\\\n]|\\.)*"|\d+\.\d+(?:[eE][-+]?\d+)?|\d+|\$?[A-Za-z_][A-Za-z0-9_]*'
                   r"|:=|\.\.|<=>|=>|<=|>=|!=|->|[^\s]")
IDENT = re.compile(r"\$?[A-Za-z_][A-Za-z0-9_]*")
SIBLINGS = [("plant", "requirement", "supervisor"), ("controllable", "uncontrollable", "event"), ("initial", "marked"),
            ("and", "or", "=>"), ("=", "!=", "<", "<=", ">", ">="), ("+", "-", "*"), ("true", "false"),
            ("div", "mod"), ("when", "do"), ("int", "bool")]
INSERTS = ["not", "(", ")", ";", ",", "0", "1", "true", "edge", "location", ":", "..", "[", "]", "goto",
           "marked", "initial", "disc", "end", "needs", "if", "else", "elif", "switch"]
NUMBERS = ["0", "1", "2", "3", "-1", "100", "1000000"]
CIF = fuzzing.Grammar(is_name=IDENT.fullmatch, is_number=str.isdigit, renumber=lambda t, j: NUMBERS[j % len(NUMBERS)],
                      siblings=SIBLINGS, inserts=INSERTS)
LIMITS = {"explicit": dict(max_states=20_000, time_limit=5), "symbolic": dict(max_nodes=200_000, time_limit=5)}
WRITTEN_CHECK_LIMIT = 5_000  # controlled systems up to this size are re-explored under the written guards


def tokens(text: str) -> list[str]:
    """The CIF tokens of ``text``, comments removed."""
    return TOKEN.findall(COMMENT.sub(" ", text))


def mutate(toks: list[str], ops: list[tuple[int, int, int]]) -> str:
    return fuzzing.mutate(toks, ops, CIF)


def check(text: str, path: Path, tally: Counter) -> None:
    """One mutant: a clean rejection, or every engine (explicit, symbolic with each backend) agrees and the
    written supervisor (of symbolic-cudd) is right."""
    path.write_text(text)
    try:
        model = load(path)
    except InputError:
        tally["rejected"] += 1
        return
    tally["loaded"] += 1
    sups = {}
    for engine in ENGINES:
        try:
            sups[engine.name] = engine.synthesize(model, **LIMITS[engine.method])
        except BudgetExceeded:
            tally["over budget"] += 1
            return
        except InputError:  # e.g. an update out of range that only synthesis detects
            tally["rejected by synthesis"] += 1
            return
    ex, sy = sups["explicit"], sups["symbolic-cudd"]
    for name, sup in sups.items():
        assert (sup.controlled_states, sup.controlled_transitions) == (ex.controlled_states,
                                                                       ex.controlled_transitions), name
    tally["engines agree"] += 1
    if ex.controlled_states <= WRITTEN_CHECK_LIMIT:
        problem = check_written_guards(model, sy, path.with_suffix(".ctrlsys.cif"))
        assert problem is None, problem
        tally["written guards checked"] += 1


# fuzzing.mutate's edit kinds; the semantic edits (rename, number, sibling) weigh more
KINDS = [0, 1, 2, 3, 4, 4, 4, 5, 5, 5, 6, 6, 6, 6]
OPS = st.lists(st.tuples(st.sampled_from(KINDS), st.integers(0, 10**6), st.integers(0, 10**6)), min_size=1,
               max_size=3)


def fuzz(sources: list[list[str]], grammar: fuzzing.Grammar, where: Path, examples: int) -> Counter:
    """``examples`` structural mutants of the token lists ``sources`` (seeded; derandomised under SYMSUP_CI), each
    checked by :func:`check`; the tally of outcomes."""
    tally: Counter = Counter()

    @settings(max_examples=examples, deadline=None, derandomize=bool(os.environ.get("SYMSUP_CI")),
              database=None, suppress_health_check=[HealthCheck.too_slow])
    @given(st.sampled_from(range(len(sources))), OPS)
    def inner(source: int, ops) -> None:
        check(fuzzing.mutate(sources[source], ops, grammar), where, tally)

    inner()
    return tally


def run(datasynth, tmp_path_factory, examples: int) -> Counter:
    tests, rows = datasynth
    sources = [tokens((tests / name).read_text()) for name, _ in rows]
    return fuzz([s for s in sources if s], CIF, tmp_path_factory.mktemp("fuzz") / "mutant.cif", examples)


def test_tokens_drop_comments_and_keep_the_model():
    text = "// a comment\nplant p: /* block\n comment */ disc int[0..3] x := 1; location: initial; end\n"
    toks = tokens(text)
    assert "comment" not in toks and "block" not in toks and toks[:4] == ["plant", "p", ":", "disc"]
    assert ".." in toks and ":=" in toks


def test_mutations_are_structural():
    toks = tokens("plant p: controllable c; location: initial; edge c when 1 = 1; end")
    assert mutate(toks, [(6, toks.index("plant"), 0)]).startswith("requirement p")
    assert "uncontrollable c" in mutate(toks, [(6, toks.index("controllable"), 0)])
    assert mutate(toks, [(5, toks.index("1"), 2)]).count(" 2 ") == 1
    assert mutate(toks, [(0, 0, 0)]) == " ".join(toks[1:])
    names = [t for t in toks if IDENT.fullmatch(t) and t not in CIF.sibling]
    assert mutate(toks, [(4, toks.index("p"), names.index("c"))]).startswith("plant c :")


def test_fuzz_short(datasynth, tmp_path_factory) -> None:
    tally = run(datasynth, tmp_path_factory, 500)
    assert tally["loaded"] >= 60, tally  # structure-aware: a good share of the mutants are models (≈ 22%)
    assert tally["engines agree"] >= 50 and tally["written guards checked"] >= 40, tally


@pytest.mark.slow
@pytest.mark.timeout(4 * 3600)  # 10^5 inputs: far past the suite's 600 s per test
def test_fuzz_long(datasynth, tmp_path_factory) -> None:
    tally = run(datasynth, tmp_path_factory, 100_000)
    print(f"fuzz (CIF, datasynth models): {dict(tally)}")  # the slow run's figures (pytest -s)
    assert tally["loaded"] >= 12_000, tally


# -- the constructs of issue 16 (tests/cif/models): channels, equations, functions, namespaces ------------------
NEW_MODELS = Path(__file__).with_name("models")
NEW_INSERTS = INSERTS + ["!", "?", "equation", "alg", "func", "return", "while", "break", "namespace", "void",
                         "event", "int", "'"]
NEW_SIBLINGS = SIBLINGS + [("!", "?"), ("break", "continue"), ("while", "if")]
CIF_NEW = fuzzing.Grammar(is_name=IDENT.fullmatch, is_number=str.isdigit,
                          renumber=lambda t, j: NUMBERS[j % len(NUMBERS)], siblings=NEW_SIBLINGS,
                          inserts=NEW_INSERTS)


def run_new(tmp_path_factory, examples: int) -> Counter:
    sources = [tokens(p.read_text()) for p in sorted(NEW_MODELS.glob("*.cif"))]
    assert len(sources) >= 10
    return fuzz(sources, CIF_NEW, tmp_path_factory.mktemp("fuzz_new") / "mutant.cif", examples)


def test_fuzz_new_constructs_short(tmp_path_factory) -> None:
    """Mutants of the channel, equation, function and namespace models: a clean rejection, or every
    engine agrees and the written guards produce the controlled states."""
    tally = run_new(tmp_path_factory, 500)
    # ≈ 5 % of the mutants load (22 of 500 derandomised): the bound leaves room for the random draws elsewhere
    assert tally["loaded"] >= 12 and tally["written guards checked"] >= 10, tally


@pytest.mark.slow
@pytest.mark.timeout(4 * 3600)  # 10^5 inputs: far past the suite's 600 s per test
def test_fuzz_new_constructs_long(tmp_path_factory) -> None:
    tally = run_new(tmp_path_factory, 20_000)
    print(f"fuzz (CIF, construct models): {dict(tally)}")
    assert tally["loaded"] >= 600, tally
