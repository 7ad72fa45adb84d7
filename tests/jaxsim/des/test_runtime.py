"""The DES runtime: enabled = plant-enabled ∧ Ψ matches S, apply/step semantics, counters, no recompilation."""
from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jaxsim import des as D
from symsup import synthesize
from symsup.examples.textbook import buffer, machine, small_factory, small_factory_chain
from symsup.model.automaton import Automaton
from symsup.model.problem import Problem


def explicit_synthesize(problem: Problem):
    return synthesize(problem, method="explicit")


def _state(q) -> D.DESState:
    return D.DESState(q=jnp.asarray(q, jnp.int32), mismatches=jnp.int32(0), violations=jnp.int32(0))


def _ev(problem, name: str) -> int:
    return problem.event_index[name]


@pytest.mark.parametrize("form", ["dense", "nodes"])
def test_enabled_is_xi_on_every_controlled_state(form, des):
    """At every x ∈ X the closed loop allows exactly the events ξ(·, x) defines."""
    sup = explicit_synthesize(small_factory_chain(4, 2))
    t = D.compile_supervisor(sup, form=form)
    states = jax.vmap(_state)(jnp.asarray(sup.state_tuples(), jnp.int32))
    got = np.asarray(jax.jit(jax.vmap(D.enabled, in_axes=(None, 0)))(t, states))
    assert (got == des.has_edge(sup)).all()
    assert sup.disabled_counts(), "Ψ disables nothing: the check could not fail"


def test_enabled_matches_symbolic_supervisor():
    sup = synthesize(small_factory_chain(3, 2))
    t = D.compile_supervisor(sup)
    tuples = sup.state_tuples()
    got = np.asarray(jax.vmap(D.enabled, in_axes=(None, 0))(t, jax.vmap(_state)(jnp.asarray(tuples, jnp.int32))))
    expected = np.array([[sup.enabled(e.name, x) for e in sup.problem.events] for x in tuples.tolist()])
    assert (got == expected).all()


def test_apply_moves_components_and_counts_mismatch_and_violation():
    p = small_factory()  # components M1, M2, BUF, BR
    t = D.compile_supervisor(explicit_synthesize(p))
    s = D.init(t)
    assert np.asarray(s.q).tolist() == [0, 0, 0, 0]
    s = D.apply(t, s, jnp.int32(_ev(p, "a1")))  # M1 starts
    assert np.asarray(s.q).tolist() == [1, 0, 0, 0] and int(s.mismatches) == int(s.violations) == 0
    s = D.apply(t, s, jnp.int32(_ev(p, "a1")))  # M1 is working: the plant forbids a1, nothing moves
    assert np.asarray(s.q).tolist() == [1, 0, 0, 0] and int(s.mismatches) == 1
    s = D.apply(t, s, jnp.int32(_ev(p, "a2")))  # M2 starts on an empty buffer: BUF forbids a2
    assert np.asarray(s.q).tolist() == [1, 1, 0, 0] and int(s.violations) == 1 and int(s.mismatches) == 1
    s2 = D.apply(t, s, jnp.int32(D.NO_EVENT))
    assert all((np.asarray(a) == np.asarray(b)).all() for a, b in zip(jax.tree.leaves(s), jax.tree.leaves(s2)))


def test_violated_names_the_specifications_apply_counts():
    """violated(q, σ) is the specifications that refuse a plant-enabled σ: BUF for a2 on the empty buffer, none
    for a mismatch or −1; apply counts one violation exactly where any is (random states and events)."""
    p = small_factory()  # components M1, M2, BUF, BR
    t = D.compile_supervisor(explicit_synthesize(p))
    names = lambda v: [c for c, x in zip(("M1", "M2", "BUF", "BR"), np.asarray(v)) if x]  # noqa: E731
    s = D.init(t)
    assert names(D.violated(t, s, jnp.int32(_ev(p, "a2")))) == ["BUF"]
    assert names(D.violated(t, s, jnp.int32(_ev(p, "a1")))) == []
    assert names(D.violated(t, s, jnp.int32(_ev(p, "b1")))) == []           # a mismatch: M1 is idle
    assert names(D.violated(t, s, jnp.int32(D.NO_EVENT))) == []
    rng = np.random.default_rng(0)
    sizes = np.asarray([3, 3, 2, 2])
    for _ in range(200):
        q = _state(rng.integers(0, sizes))
        e = jnp.int32(rng.integers(-1, len(p.events)))
        assert bool(D.violated(t, q, e).any()) == (int(D.apply(t, q, e).violations) == 1)


def test_step_applies_a_batch_serially_in_order():
    p = small_factory()
    t = D.compile_supervisor(explicit_synthesize(p))
    a1, b1, a2 = (_ev(p, n) for n in ("a1", "b1", "a2"))
    s = jax.jit(D.step)(t, D.init(t), jnp.array([a1, D.NO_EVENT, b1, a2], jnp.int32))
    assert np.asarray(s.q).tolist() == [0, 1, 0, 0] and int(s.violations) == int(s.mismatches) == 0
    s = jax.jit(D.step)(t, D.init(t), jnp.array([a2, a1, b1, D.NO_EVENT], jnp.int32))  # a2 first: violation
    assert int(s.violations) == 1 and np.asarray(s.q).tolist() == [0, 1, 1, 0]


def test_is_marked():
    p = small_factory()
    t = D.compile_supervisor(explicit_synthesize(p))
    assert bool(D.is_marked(t, D.init(t)))
    assert not bool(D.is_marked(t, D.apply(t, D.init(t), jnp.int32(_ev(p, "a1")))))


def test_sample_event_is_uniform_over_allowed():
    allowed = jnp.array([False, True, False, True, True])
    keys = jax.random.split(jax.random.key(0), 6000)
    draws = np.asarray(jax.vmap(D.sample_event, in_axes=(0, None))(keys, allowed))
    counts = np.bincount(draws, minlength=5)
    assert counts[[0, 2]].sum() == 0 and (np.abs(counts[[1, 3, 4]] - 2000) < 200).all()
    assert int(D.sample_event(keys[0], jnp.zeros(5, bool))) == D.NO_EVENT


def _factory_with_priority(first: int, second: int) -> Problem:
    """Small factory whose repair-priority spec favours machine ``first``; same shapes for either order."""
    m1, m2 = machine(1), machine(2)
    buf = buffer("BUF", ["b1"], ["a2"], 1, {"b1": False, "a2": True})
    br = Automaton.build("BR", {f"l{first}": False, f"m{first}": True, f"m{second}": True},
                         [("0", f"l{first}", "1"), ("1", f"m{first}", "0"), ("0", f"m{second}", "0")], "0",
                         ["0", "1"])
    return Problem([m1, m2], [buf, br])


@pytest.mark.parametrize("form", ["dense", "nodes"])
def test_new_supervisor_with_same_shapes_does_not_recompile(form, des):
    sups = [explicit_synthesize(_factory_with_priority(2, 1)), explicit_synthesize(_factory_with_priority(1, 2))]
    tabs = [D.compile_supervisor(s, form=form, care="all") for s in sups]
    if form == "nodes":
        n = max(t.psi.num_nodes for t in tabs)
        v = max(t.psi.num_vars for t in tabs)
        tabs = [D.DESTables(**{**t.__dict__, "psi": D.pad_nodes(t.psi, n, v)}) for t in tabs]
    assert jax.tree.structure(tabs[0]) == jax.tree.structure(tabs[1])
    assert [x.shape for x in jax.tree.leaves(tabs[0])] == [x.shape for x in jax.tree.leaves(tabs[1])]
    traces = []

    def enabled_all(tables, q):
        traces.append(1)
        return jax.vmap(D.enabled, in_axes=(None, 0))(tables, jax.vmap(_state)(q))

    fn = jax.jit(enabled_all)
    q = des.all_states(des.state_sizes(sups[0].problem))
    results = [np.asarray(fn(t, jnp.asarray(q, jnp.int32))) for t in tabs]
    assert len(traces) == 1
    assert (results[0] != results[1]).any()
    for sup, t, r in zip(sups, tabs, results):
        plant = np.asarray(jax.vmap(D.plant_enabled, in_axes=(None, 0))(t, jnp.asarray(q, jnp.int32)))
        assert (r == (plant & des.explicit_psi(sup, q))).all()
