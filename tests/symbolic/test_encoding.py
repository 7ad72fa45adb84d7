"""Encoding, orders and backend primitives of the symbolic engine."""
from __future__ import annotations

import pytest

from symsup.examples.textbook import small_factory_chain
from symsup.symbolic.backend import make_backend
from symsup.symbolic.encoding import Encoding
from symsup.symbolic.ordering import ORDERS, incidence, model_order, span, variable_order

from symbolic_helpers import random_problem


@pytest.mark.parametrize("backend", ["cudd", "autoref"])
def test_codes_roundtrip_and_valid(backend):
    p = random_problem(7)
    enc = Encoding(p.efa, variable_order(p.efa, "force"))
    b = make_backend(backend, enc.variables)
    enc.bind(b)
    for cv in enc.components:
        assert b.count(enc.valid(cv.index), list(cv.current)) == cv.num_states
        for q in range(cv.num_states):
            state = [0] * len(enc.components)
            state[cv.index] = q
            assert enc.decode(enc.assignment(state))[cv.index] == q
            assert b.evaluate(enc.code(cv.index, q), enc.assignment(state))
    # interleaving: each next variable directly below its current variable
    for cur, nxt in zip(enc.current_vars, enc.next_vars):
        assert b.level(nxt) == b.level(cur) + 1


@pytest.mark.parametrize("method", ORDERS)
def test_orders_are_permutations(method):
    p = small_factory_chain(6, 2)
    order = variable_order(p.efa, method)
    assert sorted(order) == list(range(len(p.components)))


def test_force_does_not_increase_span():
    p = small_factory_chain(8, 2)
    model = model_order(p.efa)
    assert model == list(range(len(p.components)))  # a problem's model order: plants, then specifications
    inc = incidence(p.efa, model)
    assert span(inc, variable_order(p.efa, "force")) <= span(inc, model)


def test_restrict_agrees_on_care_set():
    names = ["a", "b", "c", "d"]
    for backend in ("cudd", "autoref"):
        b = make_backend(backend, names)
        a, bb, c, d = (b.var(n) for n in names)
        f = (a & bb) | (~a & c & d)
        care = a | d
        g = b.restrict(f, care)
        assert (g & care) == (f & care)
