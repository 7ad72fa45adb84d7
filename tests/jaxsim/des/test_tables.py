"""Ψ compiled to a dense table and to a BDD node table agrees with the supervisor evaluated directly."""
from __future__ import annotations

import dd.autoref
import dd.cudd
import jax.numpy as jnp
import numpy as np
import pytest

from jaxsim import des as D
from symsup import synthesize
from symsup.examples.textbook import (dining_philosophers, small_factory, small_factory_chain, transfer_line)
from symsup.model.automaton import Automaton
from symsup.model.problem import Problem
from symsup.symbolic.export import export_nodes


def many_events(n: int = 32) -> Problem:
    """G cycles 0 → 1 → 2 → 0 on any of n controllable events (u: 0 → 1 uncontrollably), E allows e_i from
    state s only where (i + s) mod 3 ≠ 0: with u, 33 events, so Ψ takes two 32-bit words per code (u alone in
    the second)."""
    events = {f"e{i}": True for i in range(n)}
    step = [(s, i) for s in range(3) for i in range(n)]
    g = Automaton.build("G", events | {"u": False}, [(str(s), f"e{i}", str((s + 1) % 3)) for s, i in step]
                        + [("0", "u", "1")], "0", ["0"])
    e = Automaton.build("E", events, [(str(s), f"e{i}", str((s + 1) % 3)) for s, i in step if (i + s) % 3],
                        "0", ["0", "1", "2"])
    return Problem([g], [e])


SMALL = {"small_factory": small_factory, "transfer_line": transfer_line,
         "factory_chain_4_2": lambda: small_factory_chain(4, 2), "philosophers_5": lambda: dining_philosophers(5),
         "many_events_33": many_events}


def explicit_synthesize(problem):
    return synthesize(problem, method="explicit")


def test_component_tables_follow_delta_and_self_loop_foreign_events():
    p = small_factory()
    arrays = D.des_components(p.efa).arrays()
    for c, a in enumerate(p.components):
        for e, ev in enumerate(p.events):
            for q in range(a.num_states):
                got = arrays["next"][c, q, e]
                if ev.name not in a.event_index:
                    assert got == q
                else:
                    d = a.delta(ev.name, a.states[q])
                    assert got == (-1 if d is None else a.states.index(d))
        assert (arrays["next"][c, a.num_states:] == -1).all()
    assert arrays["plant"].tolist() == [True, True, False, False]
    assert arrays["initial"].tolist() == [a.initial for a in p.components]
    for c, a in enumerate(p.components):
        assert arrays["marked"][c].tolist() == [q in a.marked for q in range(a.num_states)] + \
            [False] * (arrays["marked"].shape[1] - a.num_states)
    assert arrays["controllable"].tolist() == [e.controllable for e in p.events]


@pytest.mark.parametrize("module", [dd.cudd, dd.autoref], ids=["cudd", "autoref"])
def test_bdd_export_resolves_complemented_edges(module, des):
    """Random BDDs with negated roots and inner complemented edges: node table = dd on every state."""
    rng = np.random.default_rng(1)
    sizes = np.array([3, 5, 2, 7, 4])
    bdd = module.BDD()
    bits = [tuple(f"x{c}_{j}" for j in range((int(n) - 1).bit_length())) for c, n in enumerate(sizes)]
    for names in bits:
        bdd.declare(*names)
    names = [v for b in bits for v in b]
    functions = [bdd.true, bdd.false]
    for k in range(10):
        f = bdd.false
        for _ in range(6):
            cube = bdd.true
            for v in rng.choice(names, 3, replace=False):
                cube &= bdd.var(v) if rng.random() < 0.5 else ~bdd.var(v)
            f = (f | cube) if rng.random() < 0.6 else bdd.apply("xor", f, cube)
        functions.append(~f if k % 2 else f)
    assert any(f.negated for f in functions[2:])
    nodes = D.node_table(export_nodes(bdd, functions, bits))
    q = des.all_states(sizes)
    expected = np.stack([des.bdd_truth(bdd, f, bits, q) for f in functions], axis=1)
    assert (des.evaluate_nodes(nodes, q) == expected).all()
    dense = D.dense_from_nodes(sizes, nodes)
    for psi in (nodes, dense):
        t = D.DESTables(next=np.zeros((5, 7, len(functions)), np.int32), plant=np.ones(5, bool),
                        marked=np.ones((5, 7), bool), initial=np.zeros(5, np.int32),
                        controllable=np.ones(len(functions), bool), psi=psi)
        assert (des.jax_psi(t, q) == expected).all()


def _supervisor(engine: str, problem):
    if engine == "explicit":
        return explicit_synthesize(problem)
    return synthesize(problem, backend=engine)


@pytest.mark.parametrize("engine", ["explicit", "cudd", "autoref"])
@pytest.mark.parametrize("model", sorted(SMALL))
def test_dense_nodes_direct_agree_on_every_state(model, engine, des):
    """care="all" (Σc disabled off X): one function on every product state."""
    sup = _supervisor(engine, SMALL[model]())
    assert not sup.empty
    q = des.all_states(des.state_sizes(sup.problem))
    expected = des.direct_psi(sup, q, care="all")
    controllable = np.array([e.controllable for e in sup.problem.events])
    assert (~expected[:, controllable]).any() and expected[:, controllable].any()
    for form in ("dense", "nodes"):
        t = D.compile_supervisor(sup, form=form, care="all")
        assert isinstance(t.psi, {"dense": D.DenseTable, "nodes": D.NodeTable}[form])
        assert (des.jax_psi(t, q) == expected).all(), form


@pytest.mark.parametrize("engine", ["explicit", "cudd"])
@pytest.mark.parametrize("model", sorted(SMALL))
def test_controlled_care_is_exact_on_x(model, engine, des):
    """care="controlled": both forms equal Ψ on X (symbolic: the guards on every state); the explicit node
    table restricted to X is no larger than the exact one."""
    sup = _supervisor(engine, SMALL[model]())
    sizes = des.state_sizes(sup.problem)
    x = sup.state_tuples()
    q = x if engine == "explicit" else des.all_states(sizes)
    expected = des.direct_psi(sup, q)
    for form in ("dense", "nodes"):
        assert (des.jax_psi(D.compile_supervisor(sup, form=form), q) == expected).all(), form
    if engine == "explicit":
        small = D.compile_supervisor(sup, form="nodes").psi
        exact = D.compile_supervisor(sup, form="nodes", care="all").psi
        assert small.num_nodes <= exact.num_nodes and int(small.depth) <= int(exact.depth)


@pytest.mark.parametrize("engine", ["explicit", pytest.param("cudd", marks=pytest.mark.slow)])
def test_large_supervisor_agrees_on_random_states(engine, des):
    """10^5 random product states plus every state of X, both forms (explicit: care="all", whose 22 MB full
    product table is over the ``auto`` limit; symbolic: the guards, dense over the components they read)."""
    sup = _supervisor(engine, small_factory_chain(6, 2))
    sizes = des.state_sizes(sup.problem)
    x = sup.state_tuples()
    q = np.concatenate([des.random_states(sizes, 100_000, seed=2), x])
    care = "all" if engine == "explicit" else "controlled"
    expected = des.direct_psi(sup, q)
    for form in ("nodes", "dense"):
        assert (des.jax_psi(D.compile_supervisor(sup, form=form, care=care), q) == expected).all(), form
    if engine == "explicit":
        assert isinstance(D.compile_supervisor(sup, care="all").psi, D.NodeTable)
        assert (des.jax_psi(D.compile_supervisor(sup), x) == des.direct_psi(sup, x)).all()


def test_symbolic_beyond_dense_agrees_on_random_states(des):
    """10 machines, 3·10^9 controlled states: no dense table exists; node table = dd on 10^5 states."""
    sup = synthesize(small_factory_chain(10, 3))
    sizes = des.state_sizes(sup.problem)
    assert D.dense_bytes(sizes, len(sup.problem.events)) > 1 << 40
    q = des.random_states(sizes, 100_000, seed=3)
    t = D.compile_supervisor(sup)
    assert isinstance(t.psi, D.NodeTable)
    assert (des.jax_psi(t, q) == des.direct_psi(sup, q)).all()


def test_explicit_node_table_beyond_dense(des):
    """Philosophers(8): 4·10^8 product codes, node tables from the explicit supervisor's states."""
    sup = explicit_synthesize(dining_philosophers(8))
    sizes = des.state_sizes(sup.problem)
    x = sup.state_tuples()
    q = np.concatenate([des.random_states(sizes, 100_000, seed=4), x])
    t = D.compile_supervisor(sup, care="all")
    assert isinstance(t.psi, D.NodeTable)
    assert (des.jax_psi(t, q) == des.explicit_psi(sup, q)).all()
    assert (des.jax_psi(D.compile_supervisor(sup), x) == des.explicit_psi(sup, x)).all()


def test_auto_form_threshold():
    sup = explicit_synthesize(small_factory())
    assert isinstance(D.compile_supervisor(sup).psi, D.DenseTable)
    assert isinstance(D.compile_supervisor(sup, dense_max_bytes=16).psi, D.NodeTable)
    # the threshold is on the dense words' exact size (dense_bytes): at it dense, one byte under it nodes
    words = int(D.compile_supervisor(sup, form="dense").psi.words.nbytes)
    assert isinstance(D.compile_supervisor(sup, dense_max_bytes=words).psi, D.DenseTable)
    assert isinstance(D.compile_supervisor(sup, dense_max_bytes=words - 1).psi, D.NodeTable)
    assert D.dense_bytes(np.array([3, 5, 2]), 33) == 3 * 5 * 2 * 2 * 4  # 33 events: two 32-bit words a code
    assert D.dense_bytes(np.array([], dtype=np.int64), 32) == 4
    with pytest.raises(ValueError):
        D.compile_supervisor(sup, form="sparse")
    with pytest.raises(ValueError):
        D.compile_supervisor(sup, care="some")


def test_mixed_radix_strides_and_chunked_node_evaluation(des):
    """Strides Π_{c' > c} |Q_c'| as int64 (codes past 2^31 stay exact); node tables evaluated in blocks of
    ``chunk`` rows (the last one padded) give the rows of one pass, as booleans."""
    from jaxsim.des.tables import mixed_radix_strides
    strides = mixed_radix_strides(np.array([3, 5, 2], dtype=np.int32))
    assert strides.tolist() == [10, 2, 1] and strides.dtype == np.int64
    assert mixed_radix_strides(np.array([1 << 20, 1 << 20, 4])).tolist() == [1 << 22, 4, 1]
    sup = explicit_synthesize(small_factory_chain(4, 2))
    t = D.compile_supervisor(sup, form="nodes")
    q = des.all_states(des.state_sizes(sup.problem))[::7][:23]
    whole = D.evaluate_nodes(t.psi, q)
    assert whole.dtype == bool and np.array_equal(whole, des.evaluate_nodes(t.psi, q))
    assert whole.any() and not whole.all()
    for chunk in (1, 4, 8, 64):
        assert np.array_equal(D.evaluate_nodes(t.psi, q, chunk=chunk), whole), chunk


def test_pack_bits_over_any_leading_shape():
    """bool[..., E] → uint32[..., ⌈E/32⌉]: bit e % 32 of word e // 32 is bits[..., e], for one row, a batch of
    rows and a batch of batches."""
    from jaxsim.des.tables import pack_bits
    rng = np.random.default_rng(3)
    for shape in [(33,), (4, 40), (2, 3, 70), (5, 1)]:
        bits = rng.random(shape) < 0.5
        words = pack_bits(bits)
        assert words.dtype == np.uint32 and words.shape == shape[:-1] + (-(-shape[-1] // 32),)
        e = np.arange(shape[-1])
        assert np.array_equal((words[..., e // 32] >> (e % 32).astype(np.uint32)) & 1, bits.astype(np.uint32))


def test_pad_nodes_keeps_the_function(des):
    sup = explicit_synthesize(small_factory_chain(4, 2))
    t = D.compile_supervisor(sup, form="nodes")
    padded = D.pad_nodes(t.psi, t.psi.num_nodes + 17, t.psi.num_vars + 3)
    q = des.all_states(des.state_sizes(sup.problem))
    assert (des.evaluate_nodes(padded, q) == des.evaluate_nodes(t.psi, q)).all()
    assert padded.var.shape == (t.psi.num_nodes + 17,) and padded.var_comp.shape == (t.psi.num_vars + 3,)
    assert all(a.dtype == jnp.int32 for a in (padded.var, padded.low, padded.high, padded.var_comp))
    assert int(padded.depth) == int(t.psi.depth)
    n0, ids = t.psi.num_nodes, np.arange(t.psi.num_nodes, t.psi.num_nodes + 17)
    for a in (padded.low, padded.high):  # the new nodes are idle terminals: both edges to themselves
        assert a.shape == (n0 + 17,) and (np.asarray(a)[n0:] == ids).all()
    assert (np.asarray(padded.var)[n0:] == t.psi.num_vars + 3).all()
    same = D.pad_nodes(t.psi, t.psi.num_nodes, t.psi.num_vars)  # padding to the same size is allowed
    assert (np.asarray(same.var) == np.asarray(t.psi.var)).all()
    for nodes, nvars in ((2, t.psi.num_vars), (t.psi.num_nodes, t.psi.num_vars - 1)):
        with pytest.raises(ValueError, match="^pad_nodes: cannot shrink a node table$"):
            D.pad_nodes(t.psi, nodes, nvars)


def test_node_table_depth_bounds_every_path():
    """Every root reaches a terminal in ``depth`` steps and some root needs all of them."""
    sup = explicit_synthesize(small_factory_chain(4, 2))
    nodes = D.compile_supervisor(sup, form="nodes").psi
    var, low, high = (np.asarray(a) for a in (nodes.var, nodes.low, nodes.high))
    frontier = np.asarray(nodes.roots)
    steps = 0
    while (frontier > 1).any():
        frontier = np.unique(np.concatenate([low[frontier], high[frontier]]))
        steps += 1
    assert steps == int(nodes.depth) <= nodes.num_vars
    assert (var[2:] < var[low[2:]]).all() and (var[2:] < var[high[2:]]).all()
