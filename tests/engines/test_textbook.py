"""Published figures, on every engine: Wonham's textbook supervisors and their languages against libFAUDES."""
from __future__ import annotations

import faudes  # noqa: F401  (a declared test dependency: its absence fails the suite)
import pytest

from symsup import Automaton, Problem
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


def removal_ladder(k: int) -> Problem:
    """A plant on which supC needs k + 1 rounds of (nonblocking, controllability): the deadlock d0 makes x1
    uncontrollably bad, which leaves y1 blocking (its only way home is through x1), which makes x2 bad, and so
    on up the ladder. What survives is the initial state 0 (marked) and the loop 0 -g-> g -u_g-> 0 (g marked)."""
    transitions = [("0", "g", "g"), ("g", "u_g", "0")]
    for i in range(1, k + 1):
        transitions += [(f"x{i}", f"u{i}", f"y{i - 1}" if i > 1 else "d0"), (f"x{i}", f"back{i}", "0"),
                        (f"y{i}", f"to{i}", f"x{i}"), ("0", f"go{i}", f"y{i}")]
    events = {e: not e.startswith("u") for _, e, _ in transitions}
    return Problem([Automaton.build("Ladder", events, transitions, "0", ["0", "g"])])


@pytest.mark.parametrize("k", [1, 2, 5])
def test_the_fixpoint_iterates_until_stable(engine, k):
    """Hand-computed: only 0 and g survive (a single pass of the fixpoint would keep y1 … yk)."""
    sup = engine.synthesize(removal_ladder(k))
    assert (sup.controlled_states, sup.controlled_transitions) == (2, 2)
    theirs = from_faudes(supcon(removal_ladder(k).plants, []))
    assert distinguishing_string(sup.to_automaton(), theirs) is None
