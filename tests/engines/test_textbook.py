"""Published figures, on every engine: Wonham's textbook supervisors and their languages against libFAUDES."""
from __future__ import annotations

import faudes  # noqa: F401  (a declared test dependency: its absence fails the suite)
import pytest

from symsup.examples.textbook import dining_philosophers, small_factory, transfer_line
from symsup.explicit.language import distinguishing_string
from symsup.io.faudes_bridge import from_faudes, supcon


@pytest.mark.parametrize("make, expected", [(small_factory, (12, 24)), (transfer_line, (28, 65))],
                         ids=["small-factory", "transfer-line"])
def test_wonham_supervisors(engine, make, expected):
    problem = make()
    sup = engine.synthesize(problem)
    assert (sup.controlled_states, sup.controlled_transitions) == expected
    theirs = from_faudes(supcon(problem.plants, problem.specs))
    assert distinguishing_string(sup.to_automaton(), theirs) is None


@pytest.mark.parametrize("n", range(2, 7))
def test_dining_philosophers(engine, n):
    assert engine.synthesize(dining_philosophers(n)).controlled_states == 3 ** n - 2


def test_small_factory_feedback_map(engine):
    """Ψ at x0 of the Small Factory: M2 may not take from the empty buffer (a2 disabled), nothing else."""
    sup = engine.synthesize(small_factory())
    x0 = tuple(sup.state_tuples()[0])
    assert sup.disabled_events(x0) == ["a2"]
    assert sup.enabled("a1", x0) and not sup.enabled("a2", x0) and not sup.enabled("b1", x0)
