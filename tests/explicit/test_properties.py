"""The supervisor's defining properties, checked independently of how the fixpoint computed it."""
from __future__ import annotations

import numpy as np
import pytest

from symsup import Automaton, Problem
from symsup.examples.random_models import random_problem, varied_parameters
from symsup.examples.textbook import small_factory
from symsup.explicit import (accessible, coaccessible, is_controllable, is_nonblocking, synchronous_product,
                             synthesize, trim)
from symsup.explicit.product import global_table


def test_accessible_coaccessible_trim():
    a = Automaton.build("A", {"a": True, "b": True},
                        [("0", "a", "1"), ("1", "b", "2"), ("3", "a", "0"), ("1", "a", "4")], "0", ["2"],
                        states=["0", "1", "2", "3", "4"])
    assert accessible(a).tolist() == [True, True, True, False, True]
    assert coaccessible(a).tolist() == [True, True, True, True, False]
    assert trim(a).states == ("0", "1", "2")
    assert not is_nonblocking(a) and is_nonblocking(trim(a))


def test_controllability_check():
    plant = Automaton.build("G", {"c": True, "u": False}, [("0", "c", "1"), ("1", "u", "2")], "0", ["0"])
    forbids_u = Automaton.build("E", {"u": False}, [], "0", ["0"])
    allows_u_once = Automaton.build("E", {"u": False}, [("0", "u", "1")], "0", ["0"])
    assert not is_controllable([plant], [forbids_u])
    assert is_controllable([plant], [allows_u_once])


def test_global_table_self_loops_outside_the_alphabet():
    p = small_factory()
    m1 = p.plants[0]
    t = global_table(m1, p.events)
    assert t.dtype == np.int32 and t.shape == (m1.num_states, len(p.events))
    for e, ev in enumerate(p.events):
        if ev.name in m1.event_index:
            assert t[:, e].tolist() == m1.table()[:, m1.event_index[ev.name]].tolist()
        else:
            assert t[:, e].tolist() == list(range(m1.num_states))


def test_synchronous_product_counts():
    p = small_factory()
    g = synchronous_product(p.plants)
    assert g.num_states == 9 and g.num_transitions == 24
    assert g.name == "product" and synchronous_product(p.plants, "M").name == "M"
    assert g.states[g.initial] == "I.I" and set(g.states) == {f"{a}.{b}" for a in "IWD" for b in "IWD"}
    assert [g.states[q] for q in sorted(g.marked)] == ["I.I"] and g.events == p.events


def test_synchronous_product_names_states_apart_when_dotted_names_collide():
    a = Automaton.build("A", {"e": True}, [("p.q", "e", "p")], "p.q", ["p"], states=["p.q", "p"])
    b = Automaton.build("B", {"e": True}, [("r", "e", "q.r")], "r", ["q.r"], states=["r", "q.r"])
    g = synchronous_product([a, b])  # "p.q" + "r" and "p" + "q.r" would both read "p.q.r"
    assert g.states == ("x0", "x1") and g.num_transitions == 1 and g.marked == frozenset({1})


SEEDS = range(150)


def test_random_cases_are_mostly_nonempty():
    empty = sum(synthesize(random_problem(seed, **varied_parameters(seed))).empty for seed in SEEDS)
    assert empty <= 0.2 * len(SEEDS), f"{empty} of {len(SEEDS)} random cases have an empty supervisor"


@pytest.mark.parametrize("seed", SEEDS)
def test_supervisor_is_controllable_nonblocking_and_within_spec(seed):
    problem = random_problem(seed, **varied_parameters(seed))
    sup = synthesize(problem)
    if sup.empty:  # supC = ∅ only if E ∩ L(G) itself is not controllable or not nonblocking
        closed = synchronous_product(problem.plants + problem.specs)
        assert not (is_controllable(problem.plants, problem.specs) and is_nonblocking(closed)), seed
        return
    s = sup.to_automaton()
    assert is_nonblocking(s) and np.all(accessible(s))
    events = problem.events
    plants = [global_table(a, events) for a in problem.plants]
    specs = [global_table(a, events) for a in problem.specs]
    k = len(problem.plants)
    src, ev_of, _ = sup.transitions()
    has_edge = {(int(x), int(e)) for x, e in zip(src, ev_of)}
    for x, row in enumerate(sup.state_tuples()):
        for e, ev in enumerate(events):
            plant_ok = all(t[row[c], e] >= 0 for c, t in enumerate(plants))
            spec_ok = all(t[row[k + c], e] >= 0 for c, t in enumerate(specs))
            in_s = (x, e) in has_edge
            assert sup.plant_enables(ev.name, row) == plant_ok
            assert sup.psi(ev.name, row) == (not sup.disabled[x, e])
            assert not in_s or (plant_ok and spec_ok)           # L(S/G) ⊆ E ∩ L(G)
            if plant_ok and not ev.controllable:
                assert in_s                                      # controllable: Σu never disabled
            assert sup.disabled[x, e] == (ev.controllable and plant_ok and not in_s)  # Ψ


def test_empty_supervisor():
    plant = Automaton.build("G", {"u": False}, [("0", "u", "1")], "0", ["0", "1"])
    spec = Automaton.build("E", {"u": False}, [], "0", ["0"])
    sup = synthesize(Problem([plant], [spec]))
    assert sup.empty and sup.controlled_transitions == 0 and sup.to_automaton().num_transitions == 0
