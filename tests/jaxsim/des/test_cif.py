"""CIF supervisors of both engines in the JAX DES runtime, and one DES for a problem whichever engine solved it.

The closed-loop exploration fires, from every reached DES state, every event the runtime enables
(``des.enabled``) through ``des.step``, jitted and vmapped over the frontier; the reached states, mapped back to
model states, must be exactly X, and the fired transitions exactly ξ, without violation or mismatch.
"""
from __future__ import annotations

import functools
import sys
from importlib.resources import files
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jaxsim import des as D
from symsup import synthesize
from symsup.cif import load
from symsup.examples.manipulation import manipulation_problem
from symsup.examples.textbook import dining_philosophers, small_factory, small_factory_chain, transfer_line

sys.path.insert(0, str(Path(__file__).parents[2] / "engines"))  # the suite's engine list (tests/engines/engines.py)
from engines import ENGINES  # noqa: E402

ENGINE_IDS = [e.name for e in ENGINES]

OFFSET = """
controllable inc, dec, up, down;
uncontrollable drop;
plant P:
  disc int[3..7] x = 3;
  disc int[-2..2] y = 0;
  location:
    initial; marked;
    edge inc when x < 7 do x := x + 1;
    edge dec when x > 3 do x := x - 1;
    edge up when y < 2 do y := y + 1;
    edge down when y > -2 do y := y - 1;
    edge drop when y = 2 do y := 1;
end
requirement P.x != 5 or P.y != -1;
requirement P.x <= 6;
"""
"""Domains that do not start at 0: Ψ's BDD reads the codes x − low."""
MUTEX = """
controllable s1, s2;
uncontrollable e1, e2;
requirement MUTEX:
  location free: initial; marked; edge s1, s2 goto busy;
  location busy: edge e1, e2 goto free;
end
plant M1:
  location idle: initial; marked; edge s1 goto work;
  location work: edge e1 goto idle;
end
plant M2:
  location idle: initial; marked; edge s2 goto work;
  location work: edge e2 goto idle;
end
"""
"""A plain model whose requirement comes first: components are ordered plants first, so Ψ's variables are
renumbered."""
INLINE = {"offset": OFFSET, "mutex": MUTEX}
DATA = ["offset",  # domains 3..7 and −2..2, two requirement invariants
        "simplify_ctrl_beh_off",  # guards and updates over integers, 25 of 36 states kept
        "switch_preds",  # switch expressions, marked predicate over two variables
        "mutex1",  # requirement invariants: states of G‖E that the specification forbids
        "multi_plants",
        "var_order_sorted_algos_off",  # 342 states, 1,467 transitions
        "req_monitor",  # monitored events, requirement-owned data only (the plant has one state)
        "req_evt_not_in_plant_ctrl",  # an event only a requirement has (the plant self-loops it)
        "initial_bad",  # 21 initial states, of which the supervisor keeps one
        "fig2a"]  # a plant with states G‖E never reaches
PLAIN = ["mutex", "dining_philosophers4", "diamond"]  # CIF without data: location components
CASES = [(m, f, c) for m in DATA + PLAIN for f, c in (("dense", "controlled"), ("nodes", "all"))]


@functools.partial(jax.jit, static_argnames="num_events")
def expand(tables: D.DESTables, q: jax.Array, num_events: int):
    """Per state of ``q`` (int32[n, C]): the enabled events and, for every event, the state and counters after
    ``step`` with that one event."""

    def one(q):
        s = D.DESState(q=q, mismatches=jnp.int32(0), violations=jnp.int32(0))
        after = jax.vmap(lambda e: D.step(tables, s, e[None]))(jnp.arange(num_events, dtype=jnp.int32))
        return D.enabled(tables, s), after.q, after.violations, after.mismatches

    return jax.vmap(one)(q)


def explore(tables: D.DESTables, sizes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(reached DES states, fired transitions as rows (q, e, q')) of the closed loop from q0, breadth first."""
    strides = np.concatenate([np.cumprod(sizes[::-1])[::-1][1:], [1]]).astype(np.int64)
    num_events = int(tables.controllable.shape[0])
    reached = np.asarray(tables.initial, dtype=np.int32)[None]
    frontier, fired = reached, []
    while len(frontier):
        padded = np.zeros((1 << (len(frontier) - 1).bit_length(), sizes.shape[0]), dtype=np.int32)
        padded[:len(frontier)] = frontier
        allowed, succ, violations, mismatches = (np.asarray(a)[:len(frontier)]
                                                 for a in expand(tables, jnp.asarray(padded), num_events))
        i, e = np.nonzero(allowed)
        assert violations[i, e].sum() == 0 and mismatches[i, e].sum() == 0
        fired.append(np.concatenate([frontier[i], e[:, None], succ[i, e]], axis=1))
        known = reached.astype(np.int64) @ strides
        new = _rows(succ[i, e])
        frontier = new[~np.isin(new.astype(np.int64) @ strides, known)]
        reached = np.concatenate([reached, frontier])
    return reached, np.concatenate(fired)


@pytest.fixture
def cif(request: pytest.FixtureRequest, tmp_path: Path):
    """The model of this name loaded: one of :data:`INLINE`, else an ESCET datasynth test model (skipped
    without ../shared)."""
    def load_model(name: str):
        if name in INLINE:
            path = tmp_path / f"{name}.cif"
            path.write_text(INLINE[name])
            return load(path)
        return load(request.getfixturevalue("shared_dir") / "models" / "cif" / "datasynth-tests" / f"{name}.cif")

    return load_model


def _rows(a: np.ndarray) -> np.ndarray:
    """The distinct rows of ``a``, sorted lexicographically."""
    a = np.asarray(a, dtype=np.int64)
    a = a[np.lexsort(a.T[::-1])]
    return a[np.concatenate([[True], (a[1:] != a[:-1]).any(axis=1)])] if len(a) else a


def check_closed_loop(sup, form: str, care: str, sample: int = 5000) -> None:
    """Explored closed loop = (X, ξ) of ``sup``: states (each checked with ``sup.contains`` — a random
    ``sample`` of them when there are more), their number, and the transitions, without duplicates."""
    comps = D.des_components(sup.model, sup)
    tables = D.compile_supervisor(sup, form=form, care=care, components=comps)
    assert isinstance(tables.psi, {"dense": D.DenseTable, "nodes": D.NodeTable}[form])
    reached, fired = explore(tables, comps.sizes)
    states = comps.model_states(reached)
    pick = np.random.default_rng(0).permutation(len(states))[:sample]
    assert all(sup.contains(x) for x in states[pick].tolist())
    assert len(reached) == len(_rows(reached)) == sup.controlled_states
    x = comps.des_states(sup.state_tuples(max_states=len(reached)))
    assert np.array_equal(_rows(x), _rows(reached))
    assert (comps.des_states(states) == reached).all()
    assert len(_rows(fired)) == len(fired) == sup.controlled_transitions
    src, ev, dst = sup.transitions(max_states=len(reached))
    assert np.array_equal(_rows(np.concatenate([x[src], ev[:, None], x[dst]], axis=1)), _rows(fired))


@pytest.mark.parametrize("engine", ENGINES, ids=ENGINE_IDS)
@pytest.mark.parametrize("model,form,care", CASES)
def test_cif_closed_loop_reaches_exactly_x_and_xi(model, form, care, engine, cif):
    sup = engine.synthesize(cif(model))
    assert not sup.empty
    check_closed_loop(sup, form, care)


@pytest.mark.parametrize("engine", ENGINES, ids=ENGINE_IDS)
@pytest.mark.parametrize("form", ["dense", "nodes"])
def test_plain_cif_components_are_plants_then_requirements(engine, form, cif):
    sup = engine.synthesize(cif("mutex"))
    comps = D.des_components(sup.model, sup)
    assert comps.names == ("M1", "M2", "MUTEX") and comps.plant.tolist() == [True, True, False]
    assert [v.name for v in sup.model.variables][0] == "MUTEX"
    assert (comps.des_states(sup.state_tuples()) == sup.state_tuples()[:, [1, 2, 0]]).all()
    assert (comps.model_states(comps.des_states(sup.state_tuples())) == sup.state_tuples()).all()
    assert comps.des_states(np.array([[0, 2, 0]])).tolist() == [[-1, -1, -1]]  # M1 has two locations
    assert sup.disabled_counts(), "Ψ disables nothing: the check could not fail"
    check_closed_loop(sup, form, "controlled")


@pytest.mark.parametrize("engine", ENGINES, ids=ENGINE_IDS)
@pytest.mark.parametrize("model, care", [("mutex", "controlled"), ("mutex", "all"), ("offset", "controlled"),
                                         ("offset", "all")])
def test_cif_psi_at_every_des_state(model, care, engine, cif, des):
    """Ψ as compiled, at every DES state, is sup.psi at its model state: on X, and with care="all" Σc disabled
    off X, for both forms and both kinds of components. MUTEX's requirement comes first, so component c is
    model variable ``variables[c]`` (plants first), not c; OFFSET runs as G and G‖E, whose 25 states hold 6
    off X (the closed-loop walks above never visit them)."""
    sup = engine.synthesize(cif(model))
    comps = D.des_components(sup.model, sup)
    grid = des.all_states(comps.sizes)
    q = grid[(comps.des_states(comps.model_states(grid)) == grid).all(axis=1)]  # the DES states
    rows = [tuple(int(v) for v in r) for r in comps.model_states(q)]
    inside = np.array([sup.contains(r) for r in rows])
    assert inside.any() and not inside.all()
    names = [n for n, _ in sup.model.events]
    controllable = np.array([c for _, c in sup.model.events])
    expected = np.array([[sup.psi(n, r) for n in names] for r in rows])
    assert (~expected[inside][:, controllable]).any()  # Ψ disables something on X
    checked = inside.copy()
    if care == "all":
        expected[~inside] = ~controllable
        checked[:] = True
    for form in ("dense", "nodes"):
        got = des.jax_psi(D.compile_supervisor(sup, form=form, care=care), q)
        assert np.array_equal(got[checked], expected[checked]), form


@pytest.mark.parametrize("model", DATA)
def test_cif_models_with_data_run_as_plant_and_system(model, cif):
    """Two components, the plant's and G‖E's reachable states; x ↔ q round trips on every state of G‖E, and
    values off the domains map to no state."""
    sup = synthesize(cif(model), method="explicit")
    comps = D.des_components(sup.model, sup)
    assert comps.names == ("G", "G||E") and comps.plant.tolist() == [True, False]
    system = np.arange(comps.sizes[1])
    x = comps.model_states(np.stack([np.zeros_like(system), system], axis=1))
    q = comps.des_states(x)
    assert (q[:, 1] == system).all() and (q[:, 0] >= 0).all() and q[:, 0].max() < comps.sizes[0]
    assert (comps.model_states(q) == x).all()
    assert (comps.des_states(x + np.array([v.size for v in sup.model.variables])) == -1).all()


def test_cif_manipulation_model_as_plant_and_system():
    """The bundled CIF manipulation model (counters as data): 277,830 controlled states, as the problem."""
    sup = synthesize(load(files("symsup.examples") / "data" / "manipulation4.cif"), method="explicit")
    check_closed_loop(sup, "nodes", "controlled")


@pytest.mark.parametrize("model", ["mutex1", "offset", "simplify_ctrl_beh_off", "req_evt_not_in_plant_ctrl",
                                   "switch_preds"])
def test_every_event_from_x_mismatches_and_violates_as_the_model_says(model, cif):
    """From every x ∈ X, each event alone: a model mismatch exactly where the plant does not enable σ, never a
    violation where Ψ allows it, and the runtime enables exactly plant ∧ Ψ. mutex1's requirement invariant
    (one machine producing at a time) makes some plant moves violations."""
    sup = synthesize(cif(model), method="explicit")
    comps = D.des_components(sup.model, sup)
    tables = D.compile_supervisor(sup, components=comps)
    x = sup.state_tuples()
    allowed, _, violations, mismatches = (np.asarray(a) for a in expand(tables, comps.des_states(x),
                                                                        len(comps.events)))
    plant = np.array([[sup.plant_enables(n, s) for n in comps.events] for s in x.tolist()])
    psi = np.array([[sup.psi(n, s) for n in comps.events] for s in x.tolist()])
    assert (mismatches == ~plant).all()
    assert (allowed == plant & psi).all() and violations[allowed].sum() == 0
    assert (model != "mutex1") or violations.any(), "no plant move violates the requirement invariant"


def test_nondeterministic_event_is_rejected(cif):
    sup = synthesize(cif("input_vars4"), method="explicit")
    with pytest.raises(ValueError, match=r"event '.*' is nondeterministic"):
        D.compile_supervisor(sup)


def test_several_initial_states_need_one_kept(cif):
    sup = synthesize(cif("edge_granularity_guards_updates1_per_event"), method="explicit")
    assert sup.initial_count() > 1
    with pytest.raises(ValueError, match="starts from one state"):
        D.compile_supervisor(sup)


PROBLEMS = {"small_factory": small_factory, "transfer_line": transfer_line,
            "factory_chain_4_2": lambda: small_factory_chain(4, 2), "philosophers_5": lambda: dining_philosophers(5),
            "manipulation_4": lambda: manipulation_problem(4)}


AUTOREF_SLOW = {"manipulation_4"}
"""Problems whose autoref run is slow (manipulation_4: enumerating its 277,830 states of X through autoref adds
about 7 s): the default run compares the explicit and CUDD supervisors, the slow run all three."""


def _problem_cases():
    for model in sorted(PROBLEMS):
        if model in AUTOREF_SLOW:
            yield pytest.param(model, [e for e in ENGINES if e.options.get("backend") != "autoref"], id=model)
            yield pytest.param(model, ENGINES, id=f"{model}-with-autoref", marks=pytest.mark.slow)
        else:
            yield pytest.param(model, ENGINES, id=model)


@pytest.mark.parametrize("model, engines", list(_problem_cases()))
def test_problem_tables_identical_across_engines(model, engines, des):
    """The location components of a problem are bit-identical for every engine's supervisor and are the
    problem's automata; Ψ agrees on X wherever the plant enables σ (the care set of its contract)."""
    problem = PROBLEMS[model]()
    sups = [e.synthesize(problem) for e in engines]
    assert sups[0].method == "explicit"  # the reference below (des.explicit_psi) reads the explicit supervisor
    tables = [D.compile_supervisor(s, form="nodes") for s in sups]
    assert D.des_components(problem.efa).names == tuple(a.name for a in problem.components)
    for field, value in des.problem_arrays(problem).items():
        for t in tables:
            got = np.asarray(getattr(t, field))
            assert got.dtype == value.dtype and got.shape == value.shape and (got == value).all(), field
    x = sups[0].state_tuples()
    assert all(np.array_equal(_rows(x), _rows(s.state_tuples(max_states=len(x)))) for s in sups[1:])
    care = des.plant_enabled(problem, x)
    psi = [des.jax_psi(t, x) for t in tables]
    assert all((p[care] == psi[0][care]).all() for p in psi[1:])
    assert (psi[0] == des.explicit_psi(sups[0], x)).all()
    controllable = np.array([e.controllable for e in problem.events])
    assert (~psi[0][care & controllable]).any(), "Ψ disables nothing on X: the check could not fail"


@pytest.mark.parametrize("engine", ENGINES, ids=ENGINE_IDS)
def test_problem_closed_loop_reaches_exactly_x_and_xi(engine):
    check_closed_loop(engine.synthesize(small_factory_chain(3, 2)), "dense", "controlled")
