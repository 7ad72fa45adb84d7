"""A reduced supervisor R (``symsup.reduce``) compiled by ``jaxsim.des.compile_supervisor(sup, reduced=R)``: R's
state y is one more component read alongside the plant's, Ψ a table over y alone.

Vmapped closed-loop walks under R: every visited state is in X, can still reach a marked state, its y is
the cell of that state, no specification is violated, and at every visited state the events R's tables allow are
exactly those S's tables allow (control equivalence, on the walk); without Ψ the walk leaves X (the check can
fail)."""
from __future__ import annotations

import functools

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jaxsim import des as D
from jaxsim.des.compile import with_reduced
from symsup import reduce, synthesize
from symsup.cif import load
from symsup.examples.manipulation import manipulation_problem
from symsup.examples.textbook import dining_philosophers, small_factory, small_factory_chain, transfer_line_chain
from symsup.model.automaton import Automaton
from symsup.model.problem import Problem

WALKERS = 512
MODELS = {"factory_chain_4_2": lambda: small_factory_chain(4, 2), "transfer_line_2": lambda: transfer_line_chain(2),
          "philosophers_5": lambda: dining_philosophers(5), "seed_manipulation_4": manipulation_problem}
CASES = [("factory_chain_4_2", "dense"), ("transfer_line_2", "nodes"),
         pytest.param("philosophers_5", "auto", marks=pytest.mark.slow),
         pytest.param("factory_chain_4_2", "nodes", marks=pytest.mark.slow),
         pytest.param("seed_manipulation_4", "dense", marks=pytest.mark.slow)]


@functools.partial(jax.jit, static_argnames="steps")
def walk(tables: D.DESTables, key: jax.Array, steps: int, supervised: jax.Array):
    def one(key):
        def body(s, k):
            allowed = D.plant_enabled(tables, s.q) & (D.psi(tables, s.q) | ~supervised)
            s = D.apply(tables, s, D.sample_event(k, allowed))
            return s, s.q

        return jax.lax.scan(body, D.init(tables), jax.random.split(key, steps))

    return jax.vmap(one)(jax.random.split(key, WALKERS))


def _walk(tables, seed, supervised):
    final, qs = walk(tables, jax.random.key(seed), steps=100, supervised=jnp.bool_(supervised))
    return np.asarray(qs).reshape(-1, qs.shape[-1]), final


_enabled = jax.jit(jax.vmap(lambda t, q: D.plant_enabled(t, q) & D.psi(t, q), in_axes=(None, 0)))


@pytest.mark.parametrize("model,form", CASES)
def test_reduced_walk_is_the_closed_loop_of_s(model, form, des):
    sup = synthesize(MODELS[model](), method="explicit")
    red = reduce(sup)
    assert red.num_states < sup.controlled_states
    full = D.compile_supervisor(sup, form=form)
    small = D.compile_supervisor(sup, form=form, reduced=red)
    assert small.next.shape[0] == full.next.shape[0] + 1  # R is one more component
    index = des.row_index(sup)
    coreachable = des.closed_loop_coreachable(sup)
    qs, final = _walk(small, 1, True)
    x = index(qs[:, :-1])
    assert (x >= 0).all(), "left the controlled behaviour"
    assert coreachable[x].all(), "reached a blocking state"
    assert np.array_equal(qs[:, -1], red.cells[x]), "R's state is not the cell of the state reached"
    assert int(final.violations.sum()) == 0 and int(final.mismatches.sum()) == 0
    assert len(np.unique(x)) > min(50, sup.controlled_states // 2)
    visited = np.unique(qs, axis=0)
    assert np.array_equal(np.asarray(_enabled(small, jnp.asarray(visited))),
                          np.asarray(_enabled(full, jnp.asarray(visited[:, :-1]))))
    qs_u, _ = _walk(small, 2, False)
    assert (index(qs_u[:, :-1]) < 0).any(), "the unsupervised walk never left X: the check could not fail"


def test_reduced_dense_table_is_over_r_alone():
    sup = synthesize(small_factory_chain(4, 2), method="explicit")
    red = reduce(sup)
    full = D.compile_supervisor(sup, form="dense")
    small = D.compile_supervisor(sup, form="dense", reduced=red)
    strides = np.asarray(small.psi.strides)
    assert (strides[:-1] == 0).all() and strides[-1] == 1  # Ψ reads y only
    assert np.asarray(small.psi.words).shape[0] == red.num_states
    assert D.table_bytes(small.psi) < D.table_bytes(full.psi)
    # the default form is auto (dense while the words fit), a wrong form is named with the choices
    assert isinstance(D.compile_supervisor(sup, reduced=red).psi, D.DenseTable)
    assert isinstance(D.compile_supervisor(sup, reduced=red, dense_max_bytes=1).psi, D.NodeTable)
    with pytest.raises(ValueError, match=r"^unknown table form 'sparse' \(choose from auto, dense, nodes\)$"):
        D.compile_supervisor(sup, form="sparse", reduced=red)


def test_reduced_state_map_and_mismatch():
    sup = synthesize(transfer_line_chain(2), method="explicit")
    red = reduce(sup)
    comps = D.des_components(sup.model, sup)
    c = with_reduced(comps, [n for n, _ in sup.model.events], red)
    q = c.des_states(sup.state_tuples())
    assert np.array_equal(q[:, -1], red.cells) and np.array_equal(c.model_states(q), sup.state_tuples())
    assert (c.des_states(np.full((1, sup.state_tuples().shape[1]), 10 ** 6)) == -1).all()
    other = reduce(synthesize(small_factory_chain(2, 2), method="explicit"))
    with pytest.raises(ValueError, match="reduced supervisor"):
        D.compile_supervisor(sup, reduced=other)


def test_reduced_state_map_marks_states_off_x_row_by_row():
    """In one batch, rows of X get (q, cell) and rows of the plant off X (valid component states, but not in
    supC) get −1 throughout; the others are untouched."""
    sup = synthesize(dining_philosophers(4), method="explicit")
    red = reduce(sup)
    comps = D.des_components(sup.model, sup)
    c = with_reduced(comps, [n for n, _ in sup.model.events], red)
    inside = np.asarray(sup.state_tuples())
    sizes = [v.size for v in sup.model.variables]
    grid = np.stack(np.meshgrid(*[np.arange(s) for s in sizes], indexing="ij"), -1).reshape(-1, len(sizes))
    known = {tuple(r) for r in inside.tolist()}
    outside = np.array([r for r in grid.tolist() if tuple(r) not in known][:5])
    assert len(outside) == 5 and (comps.des_states(outside) >= 0).all()  # valid plant states, just not in X
    batch = np.concatenate([outside[:2], inside, outside[2:]])
    q = c.des_states(batch)
    assert q.dtype == np.int32
    assert (q[:2] == -1).all() and (q[-3:] == -1).all()
    assert np.array_equal(q[2:-3, -1], red.cells) and len(set(red.cells.tolist())) > 1
    assert np.array_equal(q[2:-3, :-1], comps.des_states(inside))


def test_reduced_tables_shapes_and_threshold():
    """R is one more component, padded to the widest of the plant's components and |Y| (no wider), its tables
    int32; the auto form's threshold is on the exact dense words (at it dense, one byte under it nodes)."""
    sup = synthesize(small_factory(), method="explicit")
    red = reduce(sup)
    comps = D.des_components(sup.model, sup)
    events = [n for n, _ in sup.model.events]
    assert len(events) > max(comps.next.shape[1], red.num_states)  # so a width by the event count would show
    c = with_reduced(comps, events, red)
    assert c.next.shape == (comps.next.shape[0] + 1, max(comps.next.shape[1], red.num_states), len(events))
    assert c.next.dtype == c.initial.dtype == np.int32 and c.sizes.dtype == np.int64
    tables = D.compile_supervisor(sup, reduced=red)
    assert tables.next.dtype == jnp.int32 and tables.next.shape == c.next.shape
    words = int(D.compile_supervisor(sup, form="dense", reduced=red).psi.words.nbytes)
    assert isinstance(D.compile_supervisor(sup, reduced=red, dense_max_bytes=words).psi, D.DenseTable)
    assert isinstance(D.compile_supervisor(sup, reduced=red, dense_max_bytes=words - 1).psi, D.NodeTable)


def _load_text(tmp_path, text: str):
    src = tmp_path / "model.cif"
    src.write_text(text)
    return load(src)


SEVERAL_INITIAL = """controllable c, d; uncontrollable u;
plant automaton p:
  disc int[0..2] x in any;
  location A: initial; marked; edge u when x = 1 do x := 2; edge c goto B;
  location B: edge d goto A; edge c goto C;
  location C: edge d goto B;
end
requirement invariant p.x != 2;
requirement invariant not p.C;
"""


def test_reduced_of_a_model_with_several_initial_states(tmp_path):
    """x ∈ {0, 1, 2} initially, supC keeps x = 0 only: compiled from the supervisor alone, R's tables start
    where S does (the supervisor chooses x0), and R's Ψ allows what S's does there."""
    sup = synthesize(_load_text(tmp_path, SEVERAL_INITIAL), method="explicit")
    assert sup.initial_count() == 1 and sup.controlled_states == 2
    with pytest.raises(ValueError, match="initial states"):
        D.des_components(sup.model)  # the model alone has three
    red = reduce(sup)
    small = D.compile_supervisor(sup, reduced=red)
    full = D.compile_supervisor(sup)
    comps = D.des_components(sup.model, sup)
    x0 = comps.des_states(sup.state_tuples()[:1])[0]
    assert np.array_equal(np.asarray(full.initial), x0)
    assert np.array_equal(np.asarray(small.initial), np.append(x0, 0))
    assert np.array_equal(np.asarray(_enabled(small, jnp.asarray(small.initial)[None])),
                          np.asarray(_enabled(full, jnp.asarray(full.initial)[None])))


OFFSET = """controllable c, d; uncontrollable u;
plant automaton p:
  disc int[1..4] x = 2;
  location A: initial; marked; edge c when x < 4 do x := x + 1; edge d when x > 1 do x := x - 1; edge u goto B;
  location B: edge u goto A;
end
requirement invariant p.x >= 2 and p.x <= 3;
"""


@pytest.mark.parametrize("source", ["transfer_line_2", "offset_cif"])
def test_with_reduced_appends_r_as_a_specification_component(source, tmp_path):
    """R = (Y, Σ, κ, y0, Ym) appended last: its name and locations, size |Y|, κ over the model's events (−1 where
    κ is undefined), marked Ym, not a plant, y0 = 0; the plant's components unchanged, padded with −1 and
    unmarked; the index from model states to R's cells spans exactly the box of X's rows (x ∈ 2..3 here)."""
    model = _load_text(tmp_path, OFFSET) if source == "offset_cif" else MODELS[source]()
    sup = synthesize(model, method="explicit")
    red = reduce(sup)
    r = red.automaton
    comps = D.des_components(sup.model, sup)
    events = [n for n, _ in sup.model.events]
    c = with_reduced(comps, events, red)
    assert c.names == comps.names + (r.name,) and c.locations == comps.locations + (tuple(r.states),)
    assert c.sizes.tolist() == comps.sizes.tolist() + [r.num_states] and c.sizes.dtype == np.int64
    assert c.plant.tolist() == comps.plant.tolist() + [False]
    assert c.initial.tolist() == comps.initial.tolist() + [0] and r.initial == 0
    w, ny = comps.next.shape[1], r.num_states
    assert (c.next[:-1, :w] == comps.next).all() and (c.next[:-1, w:] == -1).all()
    assert c.marked.dtype == bool and (c.marked[:-1, :w] == comps.marked).all() and not c.marked[:-1, w:].any()
    own = r.table()
    assert (own < 0).any() and set(events) == set(r.event_index)
    assert np.array_equal(c.next[-1, :ny], own[:, [r.event_index[n] for n in events]])
    assert (c.next[-1, ny:] == -1).all()
    assert np.array_equal(c.marked[-1, :ny], r.marked_mask()) and not c.marked[-1, ny:].any()
    coder = c.state_map.rows.coder
    assert np.array_equal(coder.low, red.rows.min(axis=0))
    assert np.array_equal(coder.size, red.rows.max(axis=0) - red.rows.min(axis=0) + 1)
    if source == "offset_cif":
        assert coder.low.tolist() == [0, 2] and coder.size.tolist() == [2, 2]
    else:
        assert 0 < r.marked_mask().sum() < ny  # Ym a proper subset: a marked row dropped would show


def test_reduced_of_an_empty_supervisor():
    """supC = ∅ (u leads out of E's language from x0): R has no states, the tables still compile, and every
    model state maps to −1 (off X) through an index of one code per variable."""
    g = Automaton.build("G", {"a": True, "u": False}, [("0", "u", "1"), ("1", "a", "0")], "0", ["0"])
    sup = synthesize(Problem([g], [Automaton.build("E", {"u": False}, [], "0", ["0"])]), method="explicit")
    red = reduce(sup)
    assert sup.empty and red.num_states == 0 and red.rows.shape == (0, 2)
    comps = D.des_components(sup.model, sup)
    c = with_reduced(comps, [n for n, _ in sup.model.events], red)
    coder = c.state_map.rows.coder
    assert coder.low.tolist() == [0, 0] and coder.size.tolist() == [1, 1]
    assert coder.low.dtype == coder.size.dtype == np.int64
    assert (c.des_states(np.array([[0, 0], [1, 0]])) == -1).all()
    assert D.compile_supervisor(sup, reduced=red).next.shape == (comps.next.shape[0] + 1, 2, 2)
