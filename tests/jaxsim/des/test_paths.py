"""Closed-loop shortest paths from compiled tables (jaxsim.des.paths): the enumerated closed loop is the
supervisor's, distances agree with a breadth-first search from each state, and the jitted lookup reads them."""
from __future__ import annotations

from collections import deque

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jaxsim import des as D
from jaxsim.des import paths
from symsup import synthesize
from symsup.examples.textbook import small_factory_chain, transfer_line_chain


def _loop(problem):
    sup = synthesize(problem, method="explicit")
    comps = D.des_components(sup.model, sup)
    return sup, comps, D.compile_supervisor(sup, components=comps)


@pytest.mark.timeout(120)
@pytest.mark.parametrize("problem", [small_factory_chain(2, 2), transfer_line_chain(2)], ids=["factory", "line"])
def test_closed_loop_is_the_supervisor(problem):
    sup, comps, tables = _loop(problem)
    loop = paths.closed_loop(tables, comps.sizes)
    assert loop.states.shape[0] == sup.controlled_states
    assert len(loop.src) == sup.controlled_transitions
    mine = {tuple(q) for q in loop.states.tolist()}
    assert mine == {tuple(q) for q in comps.des_states(sup.state_tuples()).tolist()}


@pytest.mark.timeout(120)
def test_distances_match_breadth_first_search():
    sup, comps, tables = _loop(small_factory_chain(2, 2))
    loop = paths.closed_loop(tables, comps.sizes)
    events = np.flatnonzero(np.asarray(tables.controllable))
    dist = paths.distances_to_enabled(loop, events)
    n = loop.states.shape[0]
    succ = [[] for _ in range(n)]
    for s, d in zip(loop.src.tolist(), loop.dst.tolist()):
        succ[s].append(d)
    for k, e in enumerate(events.tolist()):
        for start in range(0, n, max(1, n // 25)):
            seen, todo, found = {start}, deque([(start, 0)]), paths.UNREACHABLE
            while todo:
                x, d = todo.popleft()
                if loop.allowed[x, e]:
                    found = d
                    break
                for y in succ[x]:
                    if y not in seen:
                        seen.add(y)
                        todo.append((y, d + 1))
            assert dist[start, k] == found, (start, e)
    assert (dist == 0).any() and ((dist > 0) & (dist < paths.UNREACHABLE)).any()


@pytest.mark.timeout(120)
def test_jitted_lookup_reads_successor_distances():
    sup, comps, tables = _loop(small_factory_chain(2, 2))
    g = paths.guide(tables, comps.sizes)
    loop = paths.closed_loop(tables, comps.sizes)
    events = np.flatnonzero(np.asarray(tables.controllable))
    dist = paths.distances_to_enabled(loop, events)
    index = {tuple(q): i for i, q in enumerate(loop.states.tolist())}
    nxt = np.asarray(tables.next)
    every = jnp.arange(nxt.shape[2], dtype=jnp.int32)
    look = jax.jit(lambda q, t: paths.guide_distances(g, tables, q, t, every))
    rng = np.random.default_rng(0)
    for i in rng.choice(loop.states.shape[0], 20, replace=False):
        q = loop.states[i]
        k = int(rng.integers(len(events)))
        d0, d = (np.asarray(x) for x in look(jnp.asarray(q), jnp.int32(events[k])))
        assert d0 == dist[i, k]
        for e in range(nxt.shape[2]):
            t = nxt[np.arange(len(q)), q, e]
            j = index.get(tuple(np.where(t >= 0, t, q).tolist()))
            assert d[e] == (paths.UNREACHABLE if j is None else dist[j, k])
    outside = jnp.asarray(np.asarray(comps.sizes) - 1, jnp.int32)   # the last state of every component
    if tuple(np.asarray(outside).tolist()) not in index:
        assert int(look(outside, jnp.int32(events[0]))[0]) == paths.UNREACHABLE


@pytest.mark.timeout(120)
def test_guide_is_kept_in_the_cache_and_read_back(tmp_path, monkeypatch):
    _, comps, tables = _loop(small_factory_chain(2, 2))
    first = paths.guide(tables, comps.sizes, cache_dir=str(tmp_path))
    files = list(tmp_path.iterdir())
    assert len(files) == 1 and files[0].suffix == ".npz"
    monkeypatch.setattr(paths, "closed_loop", lambda *a, **k: pytest.fail("recomputed despite the cache"))
    again = paths.guide(tables, comps.sizes, cache_dir=str(tmp_path))
    for a, b in zip(jax.tree_util.tree_leaves(first), jax.tree_util.tree_leaves(again)):
        assert np.array_equal(np.asarray(a), np.asarray(b))
    monkeypatch.undo()
    one = np.flatnonzero(np.asarray(tables.controllable))[:1]
    other = paths.guide(tables, comps.sizes, events=one, cache_dir=str(tmp_path))   # another key, another file
    assert len(list(tmp_path.iterdir())) == 2 and other.dist.shape[1] == 1
