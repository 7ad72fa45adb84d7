"""Closed-loop random walks: thousands of vmapped walkers choose uniformly among the enabled events.

Supervised (plant-enabled ∧ Ψ), every visited state is in X and can still reach a marked state, and no
specification is ever violated; with Ψ ignored (plant-enabled only) the same walk leaves X, so the check can fail.
"""
from __future__ import annotations

import functools

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jaxsim import des as D
from symsup import synthesize
from symsup.examples.manipulation import manipulation_problem
from symsup.examples.textbook import dining_philosophers, small_factory_chain, transfer_line_chain
from symsup.symbolic.export import export_nodes

WALKERS = 2048


@functools.partial(jax.jit, static_argnames="steps")
def walk(tables: D.DESTables, key: jax.Array, steps: int, supervised: jax.Array):
    """Visited states int32[W, steps, C], events drawn int32[W, steps], final states."""

    def one(key):
        def body(s, k):
            allowed = D.plant_enabled(tables, s.q) & (D.psi(tables, s.q) | ~supervised)
            e = D.sample_event(k, allowed)
            s = D.apply(tables, s, e)
            return s, (s.q, e)

        return jax.lax.scan(body, D.init(tables), jax.random.split(key, steps))

    final, (qs, es) = jax.vmap(one)(jax.random.split(key, WALKERS))
    return qs, es, final


def _run(tables, steps, supervised, seed=0):
    qs, es, final = walk(tables, jax.random.key(seed), steps=steps, supervised=jnp.bool_(supervised))
    return np.asarray(qs).reshape(-1, qs.shape[-1]), np.asarray(es), final


EXPLICIT_MODELS = {"seed_manipulation_4": manipulation_problem,
                   "factory_chain_4_2": lambda: small_factory_chain(4, 2),
                   "philosophers_6": lambda: dining_philosophers(6),
                   "transfer_line_2": lambda: transfer_line_chain(2)}
SLOW = pytest.mark.slow
CASES = [("seed_manipulation_4", "nodes"), ("factory_chain_4_2", "dense"),
         pytest.param("factory_chain_4_2", "nodes", marks=SLOW), pytest.param("philosophers_6", "dense", marks=SLOW),
         pytest.param("transfer_line_2", "nodes", marks=SLOW)]


@pytest.mark.parametrize("model,form", CASES)
def test_supervised_walk_stays_in_controlled_nonblocking_behaviour(model, form, des):
    sup = synthesize(EXPLICIT_MODELS[model](), method="explicit")
    t = D.compile_supervisor(sup, form=form)
    index = des.row_index(sup)
    coreachable = des.closed_loop_coreachable(sup)
    steps = 100 if model.startswith("seed") else 200
    qs, es, final = _run(t, steps=steps, supervised=True)
    x = index(qs)
    assert (x >= 0).all(), "left the controlled behaviour"
    assert coreachable[x].all(), "reached a blocking state"
    assert int(final.violations.sum()) == 0 and int(final.mismatches.sum()) == 0
    stuck = es == D.NO_EVENT
    if stuck.any():
        assert sup.marked_rows()[x.reshape(es.shape)[stuck]].all()
    assert len(np.unique(x)) > min(50, sup.controlled_states // 2)

    qs_u, _, final_u = _run(t, steps=steps, supervised=False)
    left = index(qs_u) < 0
    assert left.any(), "the unsupervised walk never left X: the check could not fail"
    assert int(final_u.mismatches.sum()) == 0


@pytest.mark.parametrize("model", ["seed_manipulation_6", pytest.param("factory_chain_10_3", marks=SLOW)])
def test_symbolic_walk_beyond_dense_tables(model, des):
    """Symbolic supervisors too large for dense tables (3.5·10^7 and 3·10^9 controlled states): membership
    in X checked on the controlled-behaviour BDD (exported and walked in numpy for every visited state, and
    with dd itself on a sample)."""
    problem = manipulation_problem(6) if model == "seed_manipulation_6" else small_factory_chain(10, 3)
    sup = synthesize(problem)
    assert D.dense_bytes(des.state_sizes(problem), len(problem.events)) > 1 << 32
    t = D.compile_supervisor(sup, form="nodes")
    behaviour = D.node_table(export_nodes(sup.backend.bdd, [sup.controlled], sup.state_bits))
    rng = np.random.default_rng(0)
    for supervised in (True, False):
        qs, _, final = _run(t, steps=60, supervised=supervised)
        visited = np.unique(qs, axis=0)
        inside = des.evaluate_nodes(behaviour, visited)[:, 0]
        sample = rng.choice(len(visited), 500, replace=False)
        assert [sup.contains(q) for q in visited[sample].tolist()] == inside[sample].tolist()
        if supervised:
            assert inside.all() and int(final.violations.sum()) == 0
            assert len(visited) > 1000
        else:
            assert not inside.all() and int(final.violations.sum()) > 0
