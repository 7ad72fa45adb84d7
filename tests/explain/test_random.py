"""Random problems: both engines give the same answers, and every witness is checked on its own terms."""
from __future__ import annotations

import itertools

import numpy as np
import pytest
from explain_helpers import runs

from symsup.examples.random_models import random_problem
from symsup.explain import Explainer, why_blocking
from symsup.explain.system import ProductSystem
from symsup.explicit import synthesize as explicit_synthesize
from symsup.explicit.analysis import coaccessible
from symsup.explicit.product import synchronous_product
from symsup.model.automaton import Automaton
from symsup.symbolic import synthesize as symbolic_synthesize


def _pair(seed: int):
    p = random_problem(seed, plants=2, specs=2, max_states=4, events=5)
    return p, explicit_synthesize(p), symbolic_synthesize(p)


def _check_continuation(system: ProductSystem, sup, ex, start: int) -> None:
    """The run exists in G ‖ E, its continuation is uncontrollable and outside X, and it ends in a violation
    (a plant-enabled uncontrollable event that a specification forbids) or at a state with no way into X."""
    x = {tuple(r) for r in sup.state_tuples().tolist()}
    names = [dict(s) for s in ex.trace.states]
    states = [tuple(c.states.index(n[c.name]) for c in system.components) for n in names]
    for k, ev in enumerate(ex.trace.events):
        assert system.step(states[k], system.event(ev)) == states[k + 1]
        if k >= start:
            assert not system.events[system.event(ev)].controllable
    assert all(q not in x for q in states[start:])
    end = states[-1]
    if ex.kind == "violation":
        assert (ex.violation["event"], ex.violation["specifications"]) in system.violations(end)
    else:
        assert ex.kind == "blocking" and not system.marked(end)
        assert all(d not in x for _, d in system.successors(end))


def _tree(rng: np.random.Generator, system: ProductSystem, name: str) -> Automaton:
    """A small random prefix-closed A: two random walks through G ‖ E with one random event appended."""
    trans, count = set(), [0]
    ids = {(): "r"}
    for _ in range(2):
        q, word = system.initial, ()
        for _ in range(int(rng.integers(1, 6))):
            succ = system.successors(q)
            if not succ or rng.random() < 0.2:
                e = int(rng.integers(len(system.events)))
                nq = None
            else:
                e, nq = succ[int(rng.integers(len(succ)))]
            ev = system.events[e].name
            new = word + (ev,)
            if new not in ids:
                count[0] += 1
                ids[new] = f"n{count[0]}"
            trans.add((ids[word], ev, ids[new]))
            word = new
            if nq is None:
                break
            q = nq
    flags = {e.name: e.controllable for e in system.events}
    used = {ev for _, ev, _ in trans}
    return Automaton.build(name, {e: flags[e] for e in sorted(used)}, sorted(trans), "r", list(ids.values()))


@pytest.mark.parametrize("seed", range(25))
def test_disabled_same_and_valid(seed):
    p, sx, sy = _pair(seed)
    ex, ey = Explainer(p, sx), Explainer(p, sy)
    system = ex.system
    if sx.empty:
        a, b = ex.why_disabled(None, None), ey.why_disabled(None, None)
        assert a == b and sy.empty
        _check_continuation(system, sx, a, 0)
        return
    for x in range(sx.controlled_states):
        q = tuple(int(v) for v in sx.state_tuples()[x])
        for ev in sx.disabled_events(q):
            a, b = ex.why_disabled(q, ev), ey.why_disabled(q, ev)
            assert a == b
            if system.step(q, system.event(ev)) is None:
                assert a.kind == "specification"
            else:
                assert a.kind in ("violation", "blocking")
                _check_continuation(system, sx, a, 1)


@pytest.mark.parametrize("seed", range(25))
def test_minimal_same_and_valid(seed):
    p, sx, sy = _pair(seed)
    ex, ey = Explainer(p, sx), Explainer(p, sy)
    rng = np.random.default_rng(seed)
    closed = sx.to_automaton()
    for k in range(3):
        a = _tree(rng, ex.system, f"A{k}")
        rx, ry = ex.check_minimal([a]), ey.check_minimal([a])
        assert rx == ry
        words = [w for n in range(7) for w in itertools.product([e.name for e in a.events], repeat=n)
                 if runs(a, w)]
        if rx.admitted:
            assert all(runs(closed, w) for w in words)
            continue
        cex = rx.counterexample
        assert runs(a, cex) and (sx.empty or not runs(closed, cex))
        assert sx.empty or all(runs(closed, cex[:n]) for n in range(len(cex)))
        assert all(runs(closed, w) for w in words if len(w) < len(cex)) or sx.empty  # shortest
        if rx.reason_kind == "disabled":
            _check_continuation(ex.system, sx, rx.explanation, 0)


@pytest.mark.parametrize("seed", range(40))
def test_blocking_witness(seed):
    p = random_problem(seed)
    w = why_blocking(p)
    prod = synchronous_product(p.components)
    nonblocking = bool(coaccessible(prod).all())
    assert (w.kind == "nonblocking") == nonblocking
    if nonblocking:
        return
    system = ProductSystem(p)
    states = [tuple(c.states.index(dict(s)[c.name]) for c in system.components) for s in w.trace.states]
    assert states[0] == system.initial
    for k, ev in enumerate(w.trace.events):
        assert system.step(states[k], system.event(ev)) == states[k + 1]
    end = prod.states.index(system.label(states[-1]))
    assert not coaccessible(prod)[end]
    if w.kind == "deadlock":
        assert not system.successors(states[-1])
    else:
        assert w.kind == "livelock" and states[w.loop_from] == states[-1] and w.loop_from < len(states) - 1
