"""A plain-automata problem written as CIF (symsup.cif.problem): loading the text gives the same supervisor
(counts and language), locations that are not identifiers are renamed apart, names CIF cannot take are refused."""
from __future__ import annotations

from pathlib import Path

import pytest

from symsup import synthesize
from symsup.cif import load
from symsup.cif.problem import _identifiers, problem_cif
from symsup.errors import InputError
from symsup.examples.bundled import load_manipulation4
from symsup.examples.random_models import random_problem, varied_parameters
from symsup.examples.textbook import small_factory
from symsup.model.automaton import Automaton
from symsup.model.problem import Problem


def _cif_supervisor(problem: Problem, tmp_path: Path, **options):
    path = tmp_path / "model.cif"
    path.write_text(problem_cif(problem, "a test\nof two lines"), encoding="ascii")
    return synthesize(load(path), **options)


@pytest.mark.parametrize("case", ["small-factory", "manipulation4"] + [f"random-{s}" for s in range(12)])
def test_the_cif_form_has_the_problem_s_supervisor(case, tmp_path) -> None:
    if case == "small-factory":
        problem = small_factory()
    elif case == "manipulation4":
        problem = load_manipulation4()          # RELOC_4 has the states 2* and 1*: renamed
    else:
        seed = int(case.split("-")[1])
        problem = random_problem(seed, **varied_parameters(seed))
    ours = synthesize(problem, method="explicit")
    theirs = _cif_supervisor(problem, tmp_path, method="explicit")
    assert (theirs.controlled_states, theirs.controlled_transitions) == (ours.controlled_states,
                                                                          ours.controlled_transitions)


def test_an_event_without_transitions_stays_disabled(tmp_path) -> None:
    """E declares b and never takes it: CIF needs the alphabet declared, or b would be free."""
    g = Automaton.build("G", {"a": True, "b": True}, [("0", "a", "1"), ("0", "b", "2")], "0", ["1", "2"])
    e = Automaton.build("E", {"b": True}, [], "x", ["x"])
    sup = _cif_supervisor(Problem([g], [e]), tmp_path, method="explicit")
    assert (sup.controlled_states, sup.controlled_transitions) == (2, 1)
    text = problem_cif(Problem([g], [e]))
    assert "requirement E:\n  alphabet b;\n  location x:\n    initial;\n    marked;\nend" in text
    assert text.startswith("controllable a, b;\n\nplant G:")


def test_identifiers_are_made_distinct() -> None:
    """Valid names stay; the others become s + the name with _ for each other character, numbered apart from
    every name taken (a keyword is not a name)."""
    assert _identifiers(["a", "2*", "2+", "s2_", "plant", "b c"]) == ["a", "s2__2", "s2__3", "s2_", "splant", "sb_c"]


def test_names_cif_cannot_take_are_refused() -> None:
    g = Automaton.build("G", {"go on": True}, [("0", "go on", "0")], "0", ["0"])
    with pytest.raises(InputError, match="not CIF identifiers: 'go on'"):
        problem_cif(Problem([g]))
