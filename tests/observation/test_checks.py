"""Normality and observability checks against a brute-force oracle, and the synthesized supervisors' defining
properties, on hand-made and seeded random problems.

The oracle enumerates every string of L(G) up to a length, groups them by projection and tests the definitions
directly on the automata (no twin plant, no observer): a violation the twin search misses within that length,
or a reported counterexample that is not one, fails."""
from __future__ import annotations

import itertools

import pytest

from symsup.explicit import synthesize
from symsup.explicit.language import distinguishing_string
from symsup.model.automaton import Automaton
from symsup.model.problem import Problem
from symsup.observation import (is_normal, is_observable, normality_counterexample, observability_counterexample,
                                supervise)
from symsup.observation.sensors import select_sensors

from observation.cases import case


def _run(a: Automaton, s) -> int | None:
    """The state of ``a`` after ``s`` (events outside Σ_a are self-loops), None if undefined."""
    q = a.initial
    for ev in s:
        if ev not in a.event_index:
            continue
        q = next((d for x, e, d in a.transitions if x == q and a.events[e].name == ev), None)
        if q is None:
            return None
    return q


def _in(components, s) -> bool:
    return all(_run(a, s) is not None for a in components)


def _marked(components, s) -> bool:
    return all((q := _run(a, s)) is not None and q in a.marked for a in components)


def _strings(problem: Problem, depth: int):
    names = [e.name for e in problem.events]
    frontier = [()]
    for _ in range(depth + 1):
        yield from frontier
        frontier = [s + (e,) for s in frontier for e in names if _in(problem.plants, s + (e,))]


def _project(s, hidden):
    return tuple(e for e in s if e not in hidden)


def oracle(problem: Problem, hidden, kind: str, depth: int = 4) -> bool:
    """True if a violation of ``kind`` exists among strings of length ≤ ``depth``."""
    plant, both = problem.plants, problem.plants + problem.specs
    groups: dict[tuple, list] = {}
    for s in _strings(problem, depth):
        groups.setdefault(_project(s, hidden), []).append(s)
    names = [e.name for e in problem.events]
    for strings in groups.values():
        inside = [s for s in strings if _in(both, s)]
        for s, t in itertools.product(inside, strings):
            if kind == "normal" and not _in(both, t):
                return True
            if kind == "observable" and _in(both, t):
                for ev in names:
                    if _in(both, s + (ev,)) and _in(plant, t + (ev,)) and not _in(both, t + (ev,)):
                        return True
                if _marked(both, s) and _marked(plant, t) and not _marked(both, t):
                    return True
    return False


def _check_lookalikes(problem, hidden, cex, kind):
    both = problem.plants + problem.specs
    assert _project(cex.s, hidden) == _project(cex.s_prime, hidden)
    assert _in(both, cex.s)
    if cex.reason == "marking":
        assert _marked(both, cex.s) and _marked(problem.plants, cex.s_prime) and not _marked(both, cex.s_prime)
    elif kind == "normal" and cex.event in hidden:
        assert _in(both, cex.s_prime) and _in(problem.plants, cex.s_prime + (cex.event,))
        assert not _in(both, cex.s_prime + (cex.event,))
    else:
        assert _in(both, cex.s + (cex.event,)) and _in(problem.plants, cex.s_prime + (cex.event,))
        assert not _in(both, cex.s_prime + (cex.event,))


G = Automaton.build("G", {"c": True, "a": False, "b": True},
                    [("0", "c", "1"), ("1", "a", "2"), ("0", "b", "3"), ("1", "b", "3"), ("2", "b", "4")],
                    "0", ["0", "1", "2", "3", "4"])
E = Automaton.build("E", {"c": True, "a": False, "b": True},
                    [("0", "c", "1"), ("1", "a", "2"), ("0", "b", "3"), ("1", "b", "3")], "0", ["0", "1", "2", "3"])
HAND = Problem([G], [E])


def test_hand_counterexample_is_shortest():
    cex = observability_counterexample(HAND, ["a"])
    assert (cex.s, cex.s_prime, cex.event) == (("c",), ("c", "a"), "b")
    assert normality_counterexample(HAND, ["a"]) is not None
    assert is_observable(HAND, []) and is_normal(HAND, [])


def test_hand_supervisors():
    normal, relative = supervise(HAND, ["a"], "normal"), supervise(HAND, ["a"], "relative")
    for sup in (normal, relative):  # b must go after c: the supervisor cannot tell c from c·a
        assert not sup.empty
        assert "b" not in sup.psi()[int(sup.observer.next[0, HAND.event_index["c"]])]
        closed = Problem([G], [sup.to_automaton()])
        assert is_observable(closed, ["a"]) and is_normal(closed, ["a"])
    assert select_sensors(HAND, ["a", "b"]).cheapest.observed == ("a",)


@pytest.mark.parametrize("seed", range(24))
def test_checks_against_oracle(seed):
    problem, hidden = case(seed)
    for kind, find in (("normal", normality_counterexample), ("observable", observability_counterexample)):
        cex = find(problem, hidden)
        if cex is None:
            assert not oracle(problem, hidden, kind), f"{kind}: a violation the twin search missed"
        else:
            _check_lookalikes(problem, hidden, cex, kind)


@pytest.mark.parametrize("seed", range(40))
def test_supervisors_have_their_properties(seed):
    """S ‖ G is observable (normal for the normal one), and K ⊆ E is controllable and nonblocking: supC of
    K ∩ E over G is K itself."""
    problem, hidden = case(seed)
    for observation in ("normal", "relative"):
        sup = supervise(problem, hidden, observation)
        if sup.empty:
            continue
        closed = Problem(problem.plants, [sup.to_automaton()])
        assert is_observable(closed, hidden)
        if observation == "normal":
            assert is_normal(closed, hidden)
        again = synthesize(Problem(problem.plants, list(problem.specs) + [sup.closed_loop()]))
        assert distinguishing_string(again.to_automaton(), sup.closed_loop()) is None


def test_sensor_sets_against_every_subset():
    """The minimal sensor sets are the complements of the maximal droppable sets, each droppable set tested
    on its own (``is_observable`` of K* with it hidden); the cheapest comes first. Some cases have
    several minimal sets (so the search beyond the greedy pass is tested)."""
    several = 0
    for seed in range(40):
        problem, _ = case(seed)
        names = [e.name for e in problem.events][:6]
        costs = {n: 1.0 + (i * 7 % 5) for i, n in enumerate(names)}
        full = synthesize(problem)
        closed = Problem(problem.plants, [full.to_automaton()]) if not full.empty else None
        droppable = [frozenset(d) for k in range(len(names) + 1) for d in itertools.combinations(names, k)
                     if closed is None or is_observable(closed, d)]
        maximal = {d for d in droppable if not any(d < other for other in droppable)}
        report = select_sensors(problem, names, costs)
        assert report.exhaustive
        assert {frozenset(c.unobserved) for c in report.choices} == maximal, seed
        assert report.cheapest.cost == min(sum(costs[n] for n in names if n not in d) for d in maximal)
        short = select_sensors(problem, names, costs, max_tests=len(names))  # the greedy pass only
        assert frozenset(short.choices[0].unobserved) in maximal
        several += len(maximal) > 1
    assert several >= 1
