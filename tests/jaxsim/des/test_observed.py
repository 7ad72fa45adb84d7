"""A supervisor under partial observation compiled by ``jaxsim.des.observed.compile_observed``: the observer's
state y is one more component, moved by observable events only; Ψ is a table over y alone.

The closed loop of the tables (``jaxsim.des.paths.closed_loop``, plant ∧ Ψ stepped exhaustively) is compared
with an explicit product G ‖ E ‖ S computed here in Python (S = ``ObservedSupervisor.to_automaton()``): the same
reachable states, and the same language and marking as K (a product with K's recognizer); Ψ reads y only. The
full-observation supervisor fed with observations only (``naive_supervisor``) is the control: on a problem
whose K* is not observable its loop violates the specification, so the checks can fail."""
from __future__ import annotations

import numpy as np
import pytest

from jaxsim import des as D
from jaxsim.des import paths
from jaxsim.des.observed import (LOST, OBSERVER, compile_observed, naive_supervisor, observed_components,
                                 observed_tables, observer_table)
from symsup.examples.random_models import random_problem
from symsup.model.automaton import Automaton
from symsup.model.problem import Problem
from symsup.observation import supervise


def hidden_fault() -> Problem:
    """u (uncontrollable) may happen first; c (controllable) must not follow it. With u unobservable the
    supervisor cannot tell ε from u, so it must disable c after both; K* (full observation) allows c after ε."""
    g = Automaton.build("G", {"u": False, "c": True, "d": True},
                        [("0", "u", "1"), ("0", "c", "2"), ("1", "c", "3"), ("0", "d", "4"), ("1", "d", "4")],
                        "0", ["0", "1", "2", "3", "4"])
    e = Automaton.build("E", {"u": False, "c": True}, [("0", "u", "1"), ("0", "c", "2")], "0", ["0", "1", "2"])
    return Problem([g], [e])


def product(problem: Problem, s: Automaton) -> tuple[set[tuple[int, ...]], int]:
    """The reachable states of G ‖ E ‖ S (every component restricting its own events) and its transition count."""
    autos = list(problem.components) + [s]
    tables = [a.table() for a in autos]
    cols = [[a.event_index.get(e.name, -1) for e in problem.events] for a in autos]
    start = tuple(a.initial for a in autos)
    seen, todo, edges = {start}, [start], 0
    while todo:
        x = todo.pop()
        for e in range(len(problem.events)):
            nxt = []
            for a, t, c in zip(x, tables, cols):
                if c[e] < 0:
                    nxt.append(a)
                elif t[a, c[e]] >= 0:
                    nxt.append(int(t[a, c[e]]))
                else:
                    break
            else:
                edges += 1
                y = tuple(nxt)
                if y not in seen:
                    seen.add(y)
                    todo.append(y)
    return seen, edges


def loop_of(observed, form="auto"):
    comps, tables = observed_tables(observed, form)
    return comps, tables, paths.closed_loop(tables, comps.sizes)


def same_language_as_k(observed, comps, tables, loop) -> None:
    """The loop, as a DFA (allowed events, marking = every component marked), and K's recognizer accept the same
    strings and mark the same: the pair product from the initial states agrees at every reachable pair."""
    k = observed.recognizer
    ktab = k.successor_table()
    index = observed.problem.event_index
    cols = np.array([index[n] for n in comps.events])
    marked = np.asarray(tables.marked)[np.arange(loop.states.shape[1]), loop.states].all(axis=1)
    succ = {(int(a), int(e)): int(b) for a, e, b in zip(loop.src, loop.event, loop.dst)}
    init = int(np.flatnonzero((loop.states == np.asarray(tables.initial)).all(axis=1))[0])
    seen, todo = {(init, k.initial)}, [(init, k.initial)]
    while todo:
        i, x = todo.pop()
        allowed = loop.allowed[i]
        kallowed = ktab[x, cols] >= 0
        assert np.array_equal(allowed, kallowed), f"loop and K differ at {loop.states[i]}: " \
            f"{[comps.events[e] for e in np.flatnonzero(allowed != kallowed)]}"
        assert marked[i] == bool(k.marked[x]), f"marking differs at {loop.states[i]}"
        for e in np.flatnonzero(allowed):
            p = (succ[(i, int(e))], int(ktab[x, cols[e]]))
            if p not in seen:
                seen.add(p)
                todo.append(p)


def psi_reads_y_only(observed, comps, tables, seed=0) -> None:
    """Ψ at random plant states with y fixed is Ψ's row for y: enabled[y] on Σc, 1 on Σu."""
    rng = np.random.default_rng(seed)
    _, allowed, _ = observer_table(observed, comps.events)
    ctrl = np.asarray(comps.controllable)
    want = allowed | ~ctrl[None, :]
    n = 64
    for y in range(allowed.shape[0]):
        q = np.stack([rng.integers(0, int(s), n) for s in comps.sizes[:-1]] + [np.full(n, y)], axis=1)
        got = np.asarray(paths._psi_rows(tables, q.astype(np.int32)))
        assert (got == want[y]).all(), f"Ψ depends on more than y (class {y})"


def check(observed, form="auto") -> tuple:
    comps, tables, loop = loop_of(observed, form)
    assert comps.names[-1] == OBSERVER and comps.locations[-1][-1] == LOST
    n_y = int(comps.sizes[-1])
    assert (loop.states[:, -1] < n_y - 1).all(), "the closed loop reached LOST"
    states, edges = product(observed.problem, observed.to_automaton())
    assert {tuple(int(v) for v in r) for r in loop.states} == states
    assert len(loop.src) == edges
    nxt = np.asarray(tables.next)
    plant = np.asarray(tables.plant)
    c = np.arange(loop.states.shape[1])
    for a, e in zip(loop.src, loop.event):  # no specification refuses a transition of the loop
        t = nxt[c, loop.states[a], e]
        assert (t[~plant] >= 0).all()
    same_language_as_k(observed, comps, tables, loop)
    psi_reads_y_only(observed, comps, tables)
    return comps, tables, loop


@pytest.mark.parametrize("observation", ["normal", "relative"])
def test_hand_made_hidden_fault(observation):
    p = hidden_fault()
    obs = supervise(p, ["u"], observation)
    assert not obs.empty
    comps, tables, loop = check(obs)
    # c is disabled after ε and after u (the supervisor cannot tell them apart); d is allowed; the observer
    # has the class {ε, u} and the class after d; the loop: (0, E0), (1, E1), (4, E0), (4, E1)
    assert "c" not in obs.psi()[0] and "d" in obs.psi()[0]
    assert len(loop.states) == 4 and int(comps.sizes[-1]) == obs.observer.num_classes + 1
    # y does not move on u, the plant does
    e_u = comps.events.index("u")
    q0 = np.asarray(tables.initial)
    q1 = np.asarray(D.apply(tables, D.init(tables), np.int32(e_u)).q)
    assert q1[-1] == q0[-1] and (q1[:-1] != q0[:-1]).any()


def test_naive_supervisor_violates_and_the_check_sees_it():
    """K* run on observations only enables c after the hidden u: the specification counts the violation, the
    comparison with K fails, and the loop differs from the explicit product."""
    p = hidden_fault()
    naive = naive_supervisor(p, ["u"])
    comps, tables, loop = loop_of(naive)
    spec = np.flatnonzero(~np.asarray(tables.plant))
    nxt = np.asarray(tables.next)
    c = np.arange(loop.states.shape[1])
    refused = [bool((nxt[c, loop.states[a], e][spec] < 0).any()) for a, e in zip(loop.src, loop.event)]
    assert any(refused), "the naive supervisor's loop never violates E"
    with pytest.raises(AssertionError):
        check(naive)
    # stepping the runtime: u, then c — a violation counted by the specification, none by the observer
    s = D.init(tables)
    for name in ("u", "c"):
        s = D.apply(tables, s, np.int32(comps.events.index(name)))
    assert int(s.violations) == 1 and int(s.mismatches) == 0


def test_dense_and_nodes_agree_and_dense_reads_y():
    obs = supervise(hidden_fault(), ["u"], "relative")
    _, dense, loop_d = loop_of(obs, "dense")
    _, nodes, loop_n = loop_of(obs, "nodes")
    assert isinstance(dense.psi, D.DenseTable) and isinstance(nodes.psi, D.NodeTable)
    strides = np.asarray(dense.psi.strides)
    assert (strides[:-1] == 0).all() and strides[-1] == 1
    assert np.array_equal(loop_d.states, loop_n.states) and np.array_equal(loop_d.allowed, loop_n.allowed)
    with pytest.raises(ValueError, match="unknown table form"):
        compile_observed(obs, form="sparse")


def test_empty_and_mismatched_components():
    obs = supervise(hidden_fault(), ["u"], "relative")
    other = supervise(hidden_fault(), [], "relative")
    with pytest.raises(ValueError, match="observer has"):
        compile_observed(obs, components=observed_components(other)) if \
            other.observer.num_classes != obs.observer.num_classes else pytest.fail("same sizes")
    with pytest.raises(ValueError, match="do not end with the observer"):
        compile_observed(obs, components=D.des_components(obs.problem.efa))


def test_padded_observer_has_the_same_closed_loop():
    obs = supervise(hidden_fault(), ["u"], "relative")
    comps, tables, loop = loop_of(obs, "dense")
    big_c, big_t = observed_tables(obs, "dense", size=int(comps.sizes[-1]) + 5)
    assert big_c.locations[-1][-6:] == (LOST,) + tuple(f"pad{k}" for k in range(5))
    big = paths.closed_loop(big_t, big_c.sizes)
    assert np.array_equal(big.states, loop.states) and np.array_equal(big.allowed, loop.allowed)
    assert np.asarray(big_t.psi.words).shape[0] == int(comps.sizes[-1]) + 5
    with pytest.raises(ValueError, match="more than size"):
        observed_tables(obs, size=1)


RANDOM = [(seed, obs) for seed in range(24) for obs in ("normal", "relative")]


@pytest.mark.parametrize("seed,observation", RANDOM)
def test_random_problems(seed, observation):
    p = random_problem(seed, plants=2, specs=1, max_states=4, events=5)
    rng = np.random.default_rng(seed)
    names = [e.name for e in p.events]
    hidden = [n for n in names if rng.random() < 0.4]
    obs = supervise(p, hidden, observation)
    if obs.empty:
        with pytest.raises(ValueError, match="empty"):
            compile_observed(obs)
        return
    comps, _, loop = check(obs)
    assert int(comps.sizes[-1]) == obs.observer.num_classes + 1
    assert len(loop.states) >= 1


def test_random_problems_are_not_trivial():
    """Enough of the random cases hide something, keep a nonempty K, and have an observer of several classes."""
    interesting = 0
    for seed in range(24):
        p = random_problem(seed, plants=2, specs=1, max_states=4, events=5)
        rng = np.random.default_rng(seed)
        hidden = [e.name for e in p.events if rng.random() < 0.4]
        obs = supervise(p, hidden, "relative")
        interesting += bool(hidden) and not obs.empty and obs.observer.num_classes > 1
    assert interesting >= 8
